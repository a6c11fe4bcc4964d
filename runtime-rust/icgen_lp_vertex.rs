// icgen runtime LP kernel (Rust), the outer controller: vertex control over C_N in its
// LP form (3.46), over the stored vertices, by the primal simplex method over bases of
// NX vertices. It mirrors `runtime-c/icgen_lp_vertex.c` step by step (same operations in
// the same order, so both round alike); the header of that file explains the LP and the
// rules. Appended after `icgen_lp.rs` (then followed by `icgen_lp_vertex_outer.rs`, the
// outer controller of the interpolating law) or after `icgen_lp_vertex_law.rs` (the
// implicit vertex control law); uses `dot` of either and reads
//
//   VIndex                    the smallest unsigned type holding every vertex index
//   N_VERTICES, VX_ITERATION_CAP, VX_DEGENERATE_RUN, VX_TOL_PRIMAL, VX_TOL_DUAL,
//   VX_TOL_PIVOT, VX_TOL_SINGULAR   the vertex count and the rules
//   VX_V, VX_U                the vertices and their control values (normalised)
//   VX_COLD_BASIS             the cold basis
//
// Tables are read with `get` where an index comes from data (the workspace's basis): a
// corrupted workspace costs a cold start, never a panic.

/// The outer controller's part of the workspace: vertex control's warm start and the
/// pivots of the last call.
#[derive(Clone, Debug, PartialEq)]
struct OuterWorkspace {
    basis: [VIndex; NX],
    pivots: u32,
}

impl OuterWorkspace {
    const fn new() -> OuterWorkspace {
        OuterWorkspace {
            basis: VX_COLD_BASIS,
            pivots: 0,
        }
    }

    fn start_call(&mut self) {
        self.pivots = 0;
    }

    /// Adds the pivots of a solve made in a scratch workspace.
    fn count_pivots_of(&mut self, other: &OuterWorkspace) {
        self.pivots += other.pivots;
    }
}

/// `P M = L U` of the matrix whose rows are the basis vertices.
struct VertexFactored {
    m: [[Real; NX]; NX],
    perm: [usize; NX],
}

fn vertex(j: usize) -> &'static [Real; NX] {
    VX_V.get(j).unwrap_or(&[0.0; NX])
}

fn vertex_factor(basis: &[VIndex; NX]) -> Option<VertexFactored> {
    let mut m = [[0.0; NX]; NX];
    let mut perm = [0usize; NX];
    for (k, (row, b)) in m.iter_mut().zip(basis.iter()).enumerate() {
        *row = *VX_V.get(*b as usize)?;
        if let Some(p) = perm.get_mut(k) {
            *p = k;
        }
    }
    for k in 0..NX {
        let mut p = k;
        let mut best = m.get(k)?.get(k)?.abs();
        for i in k + 1..NX {
            let v = m.get(i)?.get(k)?.abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        // A NaN pivot fails too.
        if best.is_nan() || best < VX_TOL_SINGULAR {
            return None;
        }
        if p != k {
            perm.swap(k, p);
            m.swap(k, p);
        }
        let pivot_row = *m.get(k)?;
        let pivot = *pivot_row.get(k)?;
        for row in m.iter_mut().skip(k + 1) {
            let l = *row.get(k)? / pivot;
            if let Some(v) = row.get_mut(k) {
                *v = l;
            }
            for (v, u) in row.iter_mut().zip(pivot_row.iter()).skip(k + 1) {
                *v -= l * *u;
            }
        }
    }
    Some(VertexFactored { m, perm })
}

impl VertexFactored {
    /// `M x = b`: L w = P b, then U x = w.
    fn solve(&self, b: &[Real; NX]) -> [Real; NX] {
        let mut x = [0.0; NX];
        for (xi, p) in x.iter_mut().zip(self.perm.iter()) {
            *xi = b.get(*p).copied().unwrap_or(0.0);
        }
        for i in 0..NX {
            let mut s = x.get(i).copied().unwrap_or(0.0);
            if let Some(row) = self.m.get(i) {
                for (mik, xk) in row.iter().zip(x.iter()).take(i) {
                    s -= mik * xk;
                }
            }
            if let Some(xi) = x.get_mut(i) {
                *xi = s;
            }
        }
        for i in (0..NX).rev() {
            let Some(row) = self.m.get(i) else { continue };
            let mut s = x.get(i).copied().unwrap_or(0.0);
            for (mik, xk) in row.iter().zip(x.iter()).skip(i + 1) {
                s -= mik * xk;
            }
            if let (Some(xi), Some(d)) = (x.get_mut(i), row.get(i)) {
                *xi = s / d;
            }
        }
        x
    }

    /// `Mᵀ x = b`: Uᵀ w = b, Lᵀ v = w, x = Pᵀ v.
    fn solve_transposed(&self, b: &[Real; NX]) -> [Real; NX] {
        let mut w = [0.0; NX];
        for i in 0..NX {
            let mut s = b.get(i).copied().unwrap_or(0.0);
            for (row, wk) in self.m.iter().zip(w.iter()).take(i) {
                s -= row.get(i).copied().unwrap_or(0.0) * wk;
            }
            let d = self.m.get(i).and_then(|r| r.get(i)).copied().unwrap_or(1.0);
            if let Some(wi) = w.get_mut(i) {
                *wi = s / d;
            }
        }
        for i in (0..NX).rev() {
            let mut s = w.get(i).copied().unwrap_or(0.0);
            for (row, wk) in self.m.iter().zip(w.iter()).skip(i + 1) {
                s -= row.get(i).copied().unwrap_or(0.0) * wk;
            }
            if let Some(wi) = w.get_mut(i) {
                *wi = s;
            }
        }
        let mut x = [0.0; NX];
        for (p, wi) in self.perm.iter().zip(w.iter()) {
            if let Some(xp) = x.get_mut(*p) {
                *xp = *wi;
            }
        }
        x
    }
}

/// How one run of vertex control's LP ended.
enum VertexRun {
    Optimal([Real; NU]),
    BadStart,
    Failed,
}

/// One run of the primal simplex method at r from `basis` (updated in place).
fn vertex_run(r: &[Real; NX], basis: &mut [VIndex; NX], made: &mut u32) -> VertexRun {
    *made = 0;
    if basis.iter().any(|b| *b as usize >= N_VERTICES) {
        return VertexRun::BadStart;
    }
    let ones = [1.0; NX];
    let mut degenerate = 0usize;
    let mut bland = false;
    for iteration in 0..=VX_ITERATION_CAP {
        let Some(f) = vertex_factor(basis) else {
            return if *made == 0 {
                VertexRun::BadStart
            } else {
                VertexRun::Failed
            };
        };
        let y = f.solve(&ones);
        // The start must be a point of the polar set (every stored basis is, up to
        // rounding; a corrupted one need not be). Written so that a NaN fails.
        if *made == 0 && !VX_V.iter().all(|v| dot(v, &y) - 1.0 <= VX_TOL_PRIMAL) {
            return VertexRun::BadStart;
        }
        let lambda = f.solve_transposed(r);
        let mut leave = NX;
        let mut worst = -VX_TOL_DUAL;
        for (k, l) in lambda.iter().enumerate() {
            if bland {
                let earlier = match (basis.get(k), basis.get(leave)) {
                    (Some(b), Some(q)) => b < q,
                    _ => true,
                };
                if *l < -VX_TOL_DUAL && (leave == NX || earlier) {
                    leave = k;
                }
            } else if *l < worst {
                worst = *l;
                leave = k;
            }
        }
        if leave == NX {
            let mut u = [0.0; NU];
            for (i, ui) in u.iter_mut().enumerate() {
                let mut s: Real = 0.0;
                for (l, b) in lambda.iter().zip(basis.iter()) {
                    let beta = if *l < 0.0 { 0.0 } else { *l };
                    s += beta
                        * VX_U
                            .get(*b as usize)
                            .and_then(|v| v.get(i))
                            .copied()
                            .unwrap_or(0.0);
                }
                *ui = s;
            }
            return VertexRun::Optimal(u);
        }
        if iteration == VX_ITERATION_CAP {
            return VertexRun::Failed;
        }
        let mut e = [0.0; NX];
        if let Some(el) = e.get_mut(leave) {
            *el = -1.0;
        }
        let d = f.solve(&e);
        let mut enter = N_VERTICES;
        let mut best_t: Real = 0.0;
        let mut best_a: Real = 0.0;
        for j in 0..N_VERTICES {
            if basis.iter().any(|b| *b as usize == j) {
                continue;
            }
            let v = vertex(j);
            let a = dot(v, &d);
            if a.is_nan() || a <= VX_TOL_PIVOT {
                continue;
            }
            let mut slack = 1.0 - dot(v, &y);
            if slack < 0.0 {
                slack = 0.0;
            }
            let t = slack / a;
            if enter == N_VERTICES || t < best_t || (!bland && t == best_t && a > best_a) {
                enter = j;
                best_t = t;
                best_a = a;
            }
        }
        if enter == N_VERTICES {
            return VertexRun::Failed;
        }
        if best_t <= 0.0 {
            degenerate += 1;
            if degenerate >= VX_DEGENERATE_RUN {
                bland = true;
            }
        } else {
            degenerate = 0;
        }
        if let Some(b) = basis.get_mut(leave) {
            *b = enter as VIndex;
        }
        *made += 1;
    }
    VertexRun::Failed
}

/// Vertex control at r from the workspace's basis, with one cold restart after a bad
/// warm start; the workspace gets the optimal basis, or the cold basis after a failure.
fn vertex_control(r: &[Real; NX], ows: &mut OuterWorkspace) -> Option<[Real; NU]> {
    let mut work = ows.basis;
    let mut made = 0u32;
    let mut outcome = vertex_run(r, &mut work, &mut made);
    if matches!(outcome, VertexRun::BadStart) {
        work = VX_COLD_BASIS;
        outcome = vertex_run(r, &mut work, &mut made);
    }
    ows.pivots += made;
    match outcome {
        VertexRun::Optimal(u) => {
            ows.basis = work;
            Some(u)
        }
        VertexRun::BadStart | VertexRun::Failed => {
            ows.basis = VX_COLD_BASIS;
            None
        }
    }
}
