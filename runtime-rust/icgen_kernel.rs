// icgen runtime kernel (Rust): evaluation of an explicit piecewise-affine law by
// binary-tree point location. `no_std`, no `unsafe`, no heap, no recursion, no mutable
// state; every loop is bounded by a compile-time constant.
//
// This file is written once by hand and copied verbatim into every emitted `<prefix>.rs`,
// after the tables. It mirrors `runtime-c/icgen_kernel.c` step by step (same operations
// in the same order, so both round alike). The including module provides:
//
//   Real                     f64 or f32
//   NX, NU                   state and input dimensions
//   NOUT                     rows of every affine law: NU, or NU + 1 when the last row is
//                            the interpolation coefficient c*(x)
//   COEFFICIENT_MAX          the coefficient of the outer controller alone (1; 2 for a
//                            two-level law, 1 + c_1* on its outer level)
//   N_INTERNAL, ROOT         internal tree nodes and the root code
//   TREE_DEPTH               longest root-to-leaf path
//   MAX_LEAF_ROWS            the most domain rows one leaf tests (0: none ever)
//   U_IS_BOX                 true: U is the box U_LOWER <= u <= U_UPPER; false: U is
//                            {u : U_A u <= U_B} (U_B > 0, the origin inside U)
//   OUT_OF_DOMAIN_SAFE       true: a state outside the domain gets SAFE_INPUT; false: it
//                            gets the law of the leaf it reaches, brought into U
//   HYPERPLANE_A, HYPERPLANE_B            the tested hyperplanes
//   NODE_HYPERPLANE, NODE_LEFT, NODE_RIGHT per internal node: the hyperplane and the
//                            child codes (below N_INTERNAL a node; a code c >= N_INTERNAL
//                            is leaf c - N_INTERNAL)
//   LEAF_LAW                 per leaf: its law
//   LEAF_ROWS_BEGIN, LEAF_ROWS  per leaf l: the domain rows LEAF_ROWS[begin[l]..begin[l+1]]
//                            its cell reaches beyond (empty tables when MAX_LEAF_ROWS = 0)
//   LAW_F, LAW_G, LAW_X0     out = g + F (x - x0): each law is written around a point x0
//                            of its regions, so g is a value the law takes there (of the
//                            size of u) and the float evaluation does not cancel
//   BOX_LOWER, BOX_UPPER     the domain's bounding box
//   DOMAIN_A, DOMAIN_B       the domain rows (empty when MAX_LEAF_ROWS = 0); the box and
//                            DOMAIN_B include the domain check's slack
//   U_LOWER, U_UPPER, U_A, U_B  the input set (the tables of the other form are empty)
//   SAFE_INPUT
//
// Tables are read with `get`, never by indexing: corrupted tables give the
// out-of-domain status with the safe input, never a panic.
//
// Tie rule (identical in the generator and the C kernel): a node with hyperplane (a, b)
// sends x left when a.x <= b, right otherwise.

/// What the state was; the banner above says which input each case gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// x is in the domain: the certified law.
    InDomain = 0,
    /// x is outside the domain: the documented fallback, no guarantee.
    OutOfDomain = 1,
    /// x has a NaN or an infinity: the safe input.
    NotFinite = 2,
}

/// Sums from the first term, like the C kernel, so both round alike.
fn dot(a: &[Real], x: &[Real]) -> Real {
    let mut s: Real = 0.0;
    for (ai, xi) in a.iter().zip(x.iter()) {
        s += ai * xi;
    }
    s
}

/// The output for a non-finite state (and, with OUT_OF_DOMAIN_SAFE, for a state outside
/// the domain): the safe input, and the coefficient of the outer controller alone.
fn safe_output() -> [Real; NOUT] {
    let mut out = [0.0; NOUT];
    for (o, s) in out.iter_mut().zip(SAFE_INPUT.iter()) {
        *o = *s;
    }
    if let Some(c) = out.get_mut(NU) {
        *c = COEFFICIENT_MAX;
    }
    out
}

/// Brings the inputs part of `out` into U. Inside the domain the law already lies in U
/// (the certificate proves it up to rounding), so this is a last safety net there;
/// outside the domain it is the documented fallback. A box is clamped per channel; a
/// polytope is scaled radially towards the origin, which lies inside U.
fn into_input_set(out: &mut [Real; NOUT]) {
    if U_IS_BOX {
        for ((v, lower), upper) in out.iter_mut().zip(U_LOWER.iter()).zip(U_UPPER.iter()) {
            if *v < *lower {
                *v = *lower;
            } else if *v > *upper {
                *v = *upper;
            }
        }
    } else {
        let mut scale: Real = 1.0;
        for (a, b) in U_A.iter().zip(U_B.iter()) {
            let s = dot(a, &out[..NU]);
            if s > *b {
                let q = *b / s;
                if q < scale {
                    scale = q;
                }
            }
        }
        if scale < 1.0 {
            for v in out[..NU].iter_mut() {
                *v *= scale;
            }
        }
    }
}

/// The leaf reached by walking the tree from the root, at most TREE_DEPTH tests; `None`
/// when the walk does not end at a leaf (corrupted tables).
fn leaf_of(x: &[Real; NX]) -> Option<usize> {
    let mut node = ROOT;
    // A path visits an internal node at most once and has at most TREE_DEPTH of them.
    for _ in NODE_HYPERPLANE.iter().take(TREE_DEPTH) {
        let (Some(&h), Some(&left), Some(&right)) = (
            NODE_HYPERPLANE.get(node),
            NODE_LEFT.get(node),
            NODE_RIGHT.get(node),
        ) else {
            break;
        };
        let (a, b) = (HYPERPLANE_A.get(h as usize)?, HYPERPLANE_B.get(h as usize)?);
        node = if dot(a, x) <= *b {
            left as usize
        } else {
            right as usize
        };
    }
    node.checked_sub(N_INTERNAL)
}

/// Whether x, inside the bounding box and at `leaf`, satisfies the domain rows that the
/// leaf's cell reaches beyond (every other row holds on the whole cell).
fn inside_leaf_rows(x: &[Real; NX], leaf: usize) -> bool {
    if MAX_LEAF_ROWS == 0 {
        return true;
    }
    let (Some(&begin), Some(&end)) = (LEAF_ROWS_BEGIN.get(leaf), LEAF_ROWS_BEGIN.get(leaf + 1))
    else {
        return false;
    };
    let rows = LEAF_ROWS.get(begin as usize..end as usize).unwrap_or(&[]);
    for &r in rows.iter().take(MAX_LEAF_ROWS) {
        let (Some(a), Some(b)) = (DOMAIN_A.get(r as usize), DOMAIN_B.get(r as usize)) else {
            return false;
        };
        if dot(a, x) > *b {
            return false;
        }
    }
    true
}

/// Evaluates the law at x: the status and the NOUT outputs. Domain membership is decided
/// in two parts: the bounding box before the walk, and after it only the domain rows the
/// reached leaf's cell extends beyond.
fn evaluate(x: &[Real; NX]) -> (Status, [Real; NOUT]) {
    if x.iter().any(|v| !v.is_finite()) {
        return (Status::NotFinite, safe_output());
    }
    let in_box = x
        .iter()
        .zip(BOX_LOWER.iter().zip(BOX_UPPER.iter()))
        .all(|(v, (lo, hi))| *v >= *lo && *v <= *hi);
    // Unreachable with the emitted tables: every path ends at a leaf within TREE_DEPTH
    // tests. Kept so that corrupted tables cannot make the kernel read out of bounds.
    let Some(leaf) = leaf_of(x) else {
        return (Status::OutOfDomain, safe_output());
    };
    let inside = in_box && inside_leaf_rows(x, leaf);
    if OUT_OF_DOMAIN_SAFE && !inside {
        return (Status::OutOfDomain, safe_output());
    }
    let Some((f, g, x0)) = LEAF_LAW.get(leaf).and_then(|&law| {
        let law = law as usize;
        Some((LAW_F.get(law)?, LAW_G.get(law)?, LAW_X0.get(law)?))
    }) else {
        return (Status::OutOfDomain, safe_output());
    };
    let mut dx = [0.0; NX];
    for (d, (xi, ci)) in dx.iter_mut().zip(x.iter().zip(x0.iter())) {
        *d = *xi - *ci;
    }
    let mut out = [0.0; NOUT];
    for (o, (f, g)) in out.iter_mut().zip(f.iter().zip(g.iter())) {
        *o = *g + dot(f, &dx);
    }
    if out.iter().any(|v| !v.is_finite()) {
        // A finite state so far outside the domain that the affine law overflows: the
        // safe input, so that every output of every status is finite.
        return (Status::OutOfDomain, safe_output());
    }
    into_input_set(&mut out);
    if let Some(c) = out.get_mut(NU) {
        // The coefficient lies in [0, COEFFICIENT_MAX] on the domain (up to rounding);
        // outside it the outer controller is in charge.
        if !inside || *c > COEFFICIENT_MAX {
            *c = COEFFICIENT_MAX;
        } else if *c < 0.0 {
            *c = 0.0;
        }
    }
    let status = if inside {
        Status::InDomain
    } else {
        Status::OutOfDomain
    };
    (status, out)
}

/// The entry points' common body: the status, the inputs, and the coefficient
/// (COEFFICIENT_MAX for a law without a coefficient row, which has none to report).
fn evaluate_split(x: &[Real; NX]) -> (Status, [Real; NU], Real) {
    let (status, out) = evaluate(x);
    let mut u = [0.0; NU];
    for (ui, oi) in u.iter_mut().zip(out.iter()) {
        *ui = *oi;
    }
    (status, u, out.get(NU).copied().unwrap_or(COEFFICIENT_MAX))
}
