// icgen runtime LP kernel (Rust): the implicit vertex control law (law.kind = "vertex",
// law.explicit = false), vertex control's LP (3.46) at x over the stored vertices of
// C_N, solved by `icgen_lp_vertex.rs` (appended after this file), with the domain check,
// the units, the statuses and the fallback. `no_std`, no `unsafe`, no heap, no
// recursion, no global mutable state (the caller owns the `Workspace`); every loop is
// bounded by a compile-time constant. It mirrors `runtime-c/icgen_lp_vertex_law.c` step
// by step (same operations in the same order, so both round alike); the header of that
// file explains the steps and the fallback. The including module provides
//
//   Real                      f64
//   NX, NU                    state and input dimensions
//   N_DOMAIN                  rows of C_N
//   VX_DOMAIN, DOMAIN_SLACK   the rows (F_i, -g_i) / |(F_i, -g_i)| and their slack
//   BOX_LOWER, BOX_UPPER      the bounding box of C_N (normalised, with the slack)
//   X_UNIT_INV, U_UNIT        1 / S_x and S_u
//   U_LOWER, U_UPPER          the box U (normalised; a polytopic U: its bounding box)
//   U_ROWS, U_RHS, U_TOL      the rows of a polytopic U (none for a box U), unit norm,
//                             and how far an input may violate one
//   SAFE_INPUT                in the user's units
//   OUT_OF_DOMAIN_SAFE        true: outside, SAFE_INPUT; false: vertex control
//
// and the tables of `icgen_lp_vertex.rs`.

/// What the call did; the banner above says which input each case gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// x is in the domain: u from vertex control's LP (3.46).
    InDomain = 0,
    /// x is outside the domain: the documented fallback, no guarantee.
    OutOfDomain = 1,
    /// x has a NaN or an infinity: the safe input.
    NotFinite = 2,
    /// The LP failed from the warm and from the cold basis (iteration cap, singular
    /// basis): the safe input.
    SolverFallback = 3,
}

/// The caller-owned state of the solver: the warm start (the vertices of the last
/// optimal basis) and the pivots of the last call. One per control loop.
#[derive(Clone, Debug, PartialEq)]
pub struct Workspace {
    outer: OuterWorkspace,
}

impl Workspace {
    /// A workspace at the cold basis.
    pub const fn new() -> Workspace {
        Workspace {
            outer: OuterWorkspace::new(),
        }
    }

    /// A workspace warm-started from a stored basis (e.g. kept across a restart); one
    /// that is not a feasible basis costs a cold start on the next call.
    pub const fn from_basis(basis: [VIndex; NX]) -> Workspace {
        let mut ws = Workspace::new();
        ws.outer.basis = basis;
        ws
    }

    /// The vertices of the basis the next call starts from.
    pub fn basis(&self) -> [VIndex; NX] {
        self.outer.basis
    }

    /// The pivots the last call made.
    pub fn pivots(&self) -> u32 {
        self.outer.pivots
    }
}

impl Default for Workspace {
    fn default() -> Self {
        Workspace::new()
    }
}

/// Sums from the first term, like the C kernel, so both round alike.
fn dot(a: &[Real], x: &[Real]) -> Real {
    let mut s: Real = 0.0;
    for (ai, xi) in a.iter().zip(x.iter()) {
        s += ai * xi;
    }
    s
}

/// u (normalised) clamped into the box U (a polytopic U: its bounding box), checked
/// against the rows of a polytopic U and scaled into the user's units; `None` when a
/// row fails by more than U_TOL, or on a NaN.
fn vx_user_output(mut u: [Real; NU]) -> Option<[Real; NU]> {
    for ((v, lower), upper) in u.iter_mut().zip(U_LOWER.iter()).zip(U_UPPER.iter()) {
        if *v < *lower {
            *v = *lower;
        } else if *v > *upper {
            *v = *upper;
        }
    }
    // Written so that a NaN fails.
    let admissible = U_ROWS
        .iter()
        .zip(U_RHS.iter())
        .all(|(row, rhs)| dot(row, &u) - rhs <= U_TOL);
    if !admissible {
        return None;
    }
    for (v, s) in u.iter_mut().zip(U_UNIT.iter()) {
        *v *= s;
    }
    Some(u)
}

/// Vertex control at xs from the workspace (updated as `vertex_control` does): u
/// (normalised) and the gauge Σβ*, from the multipliers of the optimal basis.
fn vx_law_run(xs: &[Real; NX], ows: &mut OuterWorkspace) -> Option<([Real; NU], Real)> {
    let u = vertex_control(xs, ows)?;
    let f = vertex_factor(&ows.basis)?;
    let lambda = f.solve_transposed(xs);
    let mut gauge: Real = 0.0;
    for l in lambda.iter() {
        if *l > 0.0 {
            gauge += *l;
        }
    }
    Some((u, gauge))
}

/// Evaluates vertex control at x (user units): the status, u (user units) and the gauge
/// of x in C_N (1 for the statuses 1, 2 and 3).
fn vx_evaluate(x: &[Real; NX], ws: &mut Workspace) -> (Status, [Real; NU], Real) {
    ws.outer.start_call();
    if x.iter().any(|v| !v.is_finite()) {
        return (Status::NotFinite, SAFE_INPUT, 1.0);
    }
    let mut xs = [0.0; NX];
    for (s, (xi, inv)) in xs.iter_mut().zip(x.iter().zip(X_UNIT_INV.iter())) {
        *s = xi * inv;
    }
    // The box first, so that the rows only meet bounded states; written so that a NaN
    // fails.
    let in_box = xs
        .iter()
        .zip(BOX_LOWER.iter().zip(BOX_UPPER.iter()))
        .all(|(v, (lo, hi))| *v >= *lo && *v <= *hi);
    let in_domain = in_box
        && VX_DOMAIN
            .iter()
            .zip(DOMAIN_SLACK.iter())
            .all(|(a, slack)| {
                let v = dot(a.get(..NX).unwrap_or(&[]), &xs) + a.get(NX).copied().unwrap_or(0.0);
                v <= *slack
            });
    if !in_domain {
        if OUT_OF_DOMAIN_SAFE {
            return (Status::OutOfDomain, SAFE_INPUT, 1.0);
        }
        // Vertex control from the cold basis (the workspace is left as it is outside
        // the domain, but for the pivot count); the safe input should its LP fail.
        let mut cold = OuterWorkspace::new();
        let u = vertex_control(&xs, &mut cold)
            .and_then(vx_user_output)
            .unwrap_or(SAFE_INPUT);
        ws.outer.count_pivots_of(&cold);
        return (Status::OutOfDomain, u, 1.0);
    }
    // The warm run, and after a failure (which resets the workspace to the cold basis)
    // once more from the cold basis.
    let solved = match vx_law_run(&xs, &mut ws.outer) {
        Some(s) => Some(s),
        None => {
            ws.outer.basis = VX_COLD_BASIS;
            vx_law_run(&xs, &mut ws.outer)
        }
    };
    match solved {
        Some((u, gauge)) => match vx_user_output(u) {
            Some(u) => (Status::InDomain, u, gauge),
            // A row of a polytopic U failed: the optimal basis stays.
            None => (Status::SolverFallback, SAFE_INPUT, 1.0),
        },
        None => {
            ws.outer.basis = VX_COLD_BASIS;
            (Status::SolverFallback, SAFE_INPUT, 1.0)
        }
    }
}
