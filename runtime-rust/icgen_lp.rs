// icgen runtime LP kernel (Rust): implicit interpolating control via LP (4.10), solved
// online by a dense dual simplex method, with a saturated outer controller
// (`icgen_lp_saturated.rs`) or vertex control in its LP form (3.46)
// (`icgen_lp_vertex.rs`), whichever file the generator appends. `no_std`, no
// `unsafe`, no heap, no recursion, no global mutable state (the caller owns the
// `Workspace`); every loop is bounded by a compile-time constant.
//
// This file is written once by hand and copied verbatim into every emitted `<prefix>.rs`
// of an implicit law, after the tables. It mirrors `runtime-c/icgen_lp.c` step by step
// (same operations in the same order, so both round alike); the header of that file
// explains the LP, why a dual simplex over a basis of NZ rows, and the rules. The
// including module provides:
//
//   Real, Index               f64; the smallest unsigned type holding every row index
//   NX, NU, NZ                state and input dimensions, LP variables NX + 1
//   N_ROWS, N_PARAM, N_DOMAIN LP rows; the first N_PARAM depend on x (Ω_max), the next
//                             N_DOMAIN are the outer set's (the domain)
//   ITERATION_CAP             pivots per call
//   DEGENERATE_RUN            degenerate pivots in a row before Bland's rule
//   TOL_PRIMAL, TOL_DUAL, TOL_PIVOT, TOL_SINGULAR, C_ZERO   the tolerances
//   INNER_IN_DOMAIN           Ω_max lies in the domain: a state in Ω_max skips the rows
//   DOMAIN_IMPLIED            every accepted LP point proves the domain test: the rows are
//                             tested only after a failed LP
//   OUT_OF_DOMAIN_SAFE        true: outside the domain SAFE_INPUT; false: the outer
//                             controller alone
//   LP_A, LP_B0, LP_E         rows a·z <= b0 + e·x~ (e for the first N_PARAM rows)
//   DOMAIN_SLACK              per outer row: its slack at z = (x~, 1)
//   COLD_BASIS                the cold basis (a const, so `Workspace::new` is const)
//   BOX_LOWER, BOX_UPPER      the domain's bounding box (normalised, with the slack)
//   X_UNIT_INV, U_UNIT        1 / S_x and S_u
//   GAIN_K                    the inner gain K (normalised)
//   U_LOWER, U_UPPER          the box U (normalised), also the saturation bounds (a
//                             polytopic U, vertex outer controller only: its bounding box)
//   U_ROWS, U_RHS             the rows of a polytopic U (none for a box U), unit norm
//   SAFE_INPUT                in the user's units
// and the outer controller's file defines `OuterWorkspace` (its part of the workspace),
// `outer_input(xs, ows)` (the outer controller alone) and `outer_part(z, c, ows)` (its
// part for r' in c·C), both `Option<[Real; NU]>`, normalised, before the box: `None`
// when the controller's own solver failed; and the inner controller's file after it defines
// `inner_part(r)` (`icgen_lp_inner_gain.rs`: K r; on the upper level of a two-level law
// the lower level's vertex control over C_s), `Option<[Real; NU]>` as well.
//
// Tables are read with `get` where an index comes from data (the workspace, the basis):
// a corrupted workspace costs a cold start, never a panic. The row scans skip the rows
// that cannot be violated (see `Scan`), as the C kernel's do: the same decisions.

/// What the call did; the banner above says which input each case gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// x is in the domain: u from the optimal split of LP (4.10).
    InDomain = 0,
    /// x is outside the domain: the documented fallback, no guarantee.
    OutOfDomain = 1,
    /// x has a NaN or an infinity: the safe input.
    NotFinite = 2,
    /// The solver failed (iteration cap, singular basis, numerical failure): the outer
    /// controller alone, which is admissible at every state of the domain (the safe
    /// input should vertex control's own LP fail too).
    SolverFallback = 3,
}

/// The caller-owned state of the solver: the warm start (the rows of the last optimal
/// basis), the pivots of the last call, and scratch space for the row scans (no value in
/// it is carried from one call to the next). One per control loop.
#[derive(Clone, Debug, PartialEq)]
pub struct Workspace {
    basis: [Index; NZ],
    pivots: u32,
    scratch: [Real; N_ROWS],
    outer: OuterWorkspace,
}

impl Workspace {
    /// A workspace at the cold basis.
    pub const fn new() -> Workspace {
        Workspace {
            basis: COLD_BASIS,
            pivots: 0,
            scratch: [0.0; N_ROWS],
            outer: OuterWorkspace::new(),
        }
    }

    /// A workspace warm-started from a stored basis (e.g. kept across a restart); one
    /// that is not a valid dual-feasible basis costs a cold start on the next call.
    pub const fn from_basis(basis: [Index; NZ]) -> Workspace {
        Workspace {
            basis,
            pivots: 0,
            scratch: [0.0; N_ROWS],
            outer: OuterWorkspace::new(),
        }
    }

    /// The rows of the basis the next call starts from.
    pub fn basis(&self) -> [Index; NZ] {
        self.basis
    }

    /// The pivots the last call made.
    pub fn pivots(&self) -> u32 {
        self.pivots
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

/// `P M = L U` of a basis matrix, in place (L below the diagonal, unit diagonal
/// implied); `perm[k]` is the row of M at position k.
struct Factored {
    m: [[Real; NZ]; NZ],
    perm: [usize; NZ],
}

/// The LU factorisation of the basis matrix (rows `LP_A[basis[k]]`); `None` when a pivot
/// is below TOL_SINGULAR or a row index is out of range.
fn factor(basis: &[Index; NZ]) -> Option<Factored> {
    let mut m = [[0.0; NZ]; NZ];
    let mut perm = [0usize; NZ];
    for (k, (row, &r)) in m.iter_mut().zip(basis.iter()).enumerate() {
        *row = *LP_A.get(r as usize)?;
        if let Some(p) = perm.get_mut(k) {
            *p = k;
        }
    }
    for k in 0..NZ {
        let mut p = k;
        let mut best = m.get(k)?.get(k)?.abs();
        for i in k + 1..NZ {
            let v = m.get(i)?.get(k)?.abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        // A NaN pivot fails too.
        if best.is_nan() || best < TOL_SINGULAR {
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
    Some(Factored { m, perm })
}

impl Factored {
    /// `M z = b`: L w = P b, then U z = w.
    fn solve(&self, b: &[Real; NZ]) -> [Real; NZ] {
        let mut z = [0.0; NZ];
        for i in 0..NZ {
            let mut s = b.get(*self.perm.get(i).unwrap_or(&0)).copied().unwrap_or(0.0);
            if let Some(row) = self.m.get(i) {
                for (mij, zj) in row.iter().zip(z.iter()).take(i) {
                    s -= mij * zj;
                }
            }
            if let Some(zi) = z.get_mut(i) {
                *zi = s;
            }
        }
        for i in (0..NZ).rev() {
            let Some(row) = self.m.get(i) else { continue };
            let mut s = z.get(i).copied().unwrap_or(0.0);
            for (mij, zj) in row.iter().zip(z.iter()).skip(i + 1) {
                s -= mij * zj;
            }
            if let (Some(zi), Some(d)) = (z.get_mut(i), row.get(i)) {
                *zi = s / d;
            }
        }
        z
    }

    /// `Mᵀ y = c`: Uᵀ s = c, Lᵀ t = s, y = Pᵀ t.
    fn solve_transposed(&self, c: &[Real; NZ]) -> [Real; NZ] {
        let mut t = [0.0; NZ];
        for i in 0..NZ {
            let mut s = c.get(i).copied().unwrap_or(0.0);
            for (row, tj) in self.m.iter().zip(t.iter()).take(i) {
                s -= row.get(i).copied().unwrap_or(0.0) * tj;
            }
            let d = self.m.get(i).and_then(|r| r.get(i)).copied().unwrap_or(1.0);
            if let Some(ti) = t.get_mut(i) {
                *ti = s / d;
            }
        }
        for i in (0..NZ).rev() {
            let mut s = t.get(i).copied().unwrap_or(0.0);
            for (row, tj) in self.m.iter().zip(t.iter()).skip(i + 1) {
                s -= row.get(i).copied().unwrap_or(0.0) * tj;
            }
            if let Some(ti) = t.get_mut(i) {
                *ti = s;
            }
        }
        let mut y = [0.0; NZ];
        for (&p, ti) in self.perm.iter().zip(t.iter()) {
            if let Some(yp) = y.get_mut(p) {
                *yp = *ti;
            }
        }
        y
    }
}

/// How one simplex run ended.
enum Run {
    Optimal([Real; NZ]),
    BadStart,
    Failed,
}

/// The right-hand side of row `r` at the state (`bp` holds the state-dependent ones).
fn rhs(bp: &[Real; N_PARAM], r: usize) -> Real {
    if r < N_PARAM {
        bp.get(r).copied().unwrap_or(0.0)
    } else {
        LP_B0.get(r).copied().unwrap_or(0.0)
    }
}

/// The row scans of one run (see `icgen_lp_scan_state` in the C kernel): a full scan
/// records every row's violation `v_i` at the vertex `z_ref`; a later scan at z skips the
/// rows with `v_i < -ρ`, `ρ >= |z - z_ref|₂` (`radius`), which cannot be violated at z (a
/// row has unit norm), so it picks the same row as a full scan. After a scan that visited
/// more than half of the rows the next one is full again.
struct Scan<'a> {
    w: &'a mut [Real; N_ROWS],
    z_ref: [Real; NZ],
    full: bool,
}

/// An upper bound on `|z - z_ref|₂` without a square root (as `icgen_lp_radius` in the C
/// kernel): three Newton steps for `sqrt(m)` from `max_k |z_k - z_ref_k|`, which never go
/// below `sqrt(m)`, times 1 + 1e-9 for the rounding.
fn radius(z: &[Real; NZ], z_ref: &[Real; NZ]) -> Real {
    let mut m: Real = 0.0;
    let mut g: Real = 0.0;
    for (zk, rk) in z.iter().zip(z_ref.iter()) {
        let d = zk - rk;
        m += d * d;
        if d.abs() > g {
            g = d.abs();
        }
    }
    if g.is_nan() || g <= 0.0 {
        return 0.0;
    }
    for _ in 0..3 {
        g = 0.5 * (g + m / g);
    }
    g * 1.000000001
}

/// Pricing of row r with violation v: the most violated row so far, or with Bland's rule
/// the first violated one.
fn price(r: usize, v: Real, bland: bool, worst: &mut Real, entering: &mut usize) {
    if v > *worst && !(bland && *entering != N_ROWS) {
        *worst = v;
        *entering = r;
    }
}

impl Scan<'_> {
    /// One scan at z: the entering row (N_ROWS when none is violated).
    fn scan(&mut self, bp: &[Real; N_PARAM], z: &[Real; NZ], bland: bool) -> usize {
        let mut worst = TOL_PRIMAL;
        let mut entering = N_ROWS;
        if self.full {
            for (i, (a, w)) in LP_A.iter().zip(self.w.iter_mut()).enumerate() {
                let v = dot(a, z) - rhs(bp, i);
                *w = v;
                price(i, v, bland, &mut worst, &mut entering);
            }
            self.z_ref = *z;
            self.full = false;
        } else {
            let radius = radius(z, &self.z_ref);
            let mut visited = 0usize;
            for (i, (a, w)) in LP_A.iter().zip(self.w.iter()).enumerate() {
                if *w < -radius {
                    continue;
                }
                visited += 1;
                price(i, dot(a, z) - rhs(bp, i), bland, &mut worst, &mut entering);
            }
            self.full = visited > N_ROWS / 2;
        }
        entering
    }
}

/// One simplex run from `basis` (replaced by the last basis); `pivots` counts the
/// pivots made; `scratch` is the row scans' space.
fn run(
    bp: &[Real; N_PARAM],
    basis: &mut [Index; NZ],
    pivots: &mut u32,
    scratch: &mut [Real; N_ROWS],
) -> Run {
    *pivots = 0;
    let mut scan = Scan {
        w: scratch,
        z_ref: [0.0; NZ],
        full: true,
    };
    if basis.iter().any(|&r| r as usize >= N_ROWS) {
        return Run::BadStart;
    }
    let mut cost = [0.0; NZ];
    if let Some(c) = cost.last_mut() {
        *c = -1.0;
    }
    let mut degenerate = 0usize;
    let mut bland = false;
    for it in 0..=ITERATION_CAP {
        let failure = if it == 0 { Run::BadStart } else { Run::Failed };
        let Some(f) = factor(basis) else {
            return failure;
        };
        // Multipliers: A_Bᵀ y = -e_c.
        let y = f.solve_transposed(&cost);
        if y.iter().any(|v| v.is_nan() || *v < -TOL_DUAL) {
            return failure;
        }
        // Vertex: A_B z = b_B.
        let mut b_basis = [0.0; NZ];
        for (bk, &r) in b_basis.iter_mut().zip(basis.iter()) {
            *bk = rhs(bp, r as usize);
        }
        let z = f.solve(&b_basis);
        if z.iter().any(|v| !v.is_finite()) {
            return failure;
        }
        // Pricing: the most violated row (Bland: the first violated one).
        let entering = scan.scan(bp, &z, bland);
        let Some(a_entering) = LP_A.get(entering) else {
            return Run::Optimal(z);
        };
        if it == ITERATION_CAP {
            break;
        }
        // Ratio test (Harris): the bound, then the largest direction within it.
        let d = f.solve_transposed(a_entering);
        let mut t_max: Real = -1.0;
        for (dk, yk) in d.iter().zip(y.iter()) {
            if *dk > TOL_PIVOT {
                let t = (yk + TOL_DUAL / 2.0) / dk;
                if t_max < 0.0 || t < t_max {
                    t_max = t;
                }
            }
        }
        if t_max < 0.0 {
            // No multiplier limits the step: the dual is unbounded, the LP infeasible.
            return Run::Failed;
        }
        let mut leaving = NZ;
        for (k, (dk, yk)) in d.iter().zip(y.iter()).enumerate() {
            if *dk > TOL_PIVOT && yk / dk <= t_max {
                let better = match (basis.get(k), basis.get(leaving), d.get(leaving)) {
                    (Some(rk), Some(rl), Some(dl)) => {
                        if bland {
                            rk < rl
                        } else {
                            dk > dl || (dk == dl && rk < rl)
                        }
                    }
                    _ => true,
                };
                if better {
                    leaving = k;
                }
            }
        }
        // Unreachable: the k that attains t_max qualifies. Kept for corrupted tables.
        let Some(y_leaving) = y.get(leaving) else {
            return Run::Failed;
        };
        if *y_leaving <= 0.0 {
            degenerate += 1;
            if degenerate >= DEGENERATE_RUN {
                bland = true;
            }
        } else {
            degenerate = 0;
        }
        if let Some(slot) = basis.get_mut(leaving) {
            *slot = entering as Index;
        }
        *pivots += 1;
    }
    Run::Failed
}

/// Clamps u (normalised) into the box U; a polytopic U (vertex outer controller only):
/// into its bounding box, then scaled radially towards the origin (inside U) until every
/// row of U holds, as the explicit laws' safety net does.
fn into_input_box(u: &mut [Real; NU]) {
    for ((v, lower), upper) in u.iter_mut().zip(U_LOWER.iter()).zip(U_UPPER.iter()) {
        if *v < *lower {
            *v = *lower;
        } else if *v > *upper {
            *v = *upper;
        }
    }
    let mut scale: Real = 1.0;
    for (row, rhs) in U_ROWS.iter().zip(U_RHS.iter()) {
        let mut s: Real = 0.0;
        for (a, v) in row.iter().zip(u.iter()) {
            s += a * v;
        }
        if s > *rhs {
            let q = *rhs / s;
            if q < scale {
                scale = q;
            }
        }
    }
    if scale < 1.0 {
        for v in u.iter_mut() {
            *v *= scale;
        }
    }
}

/// Scales the normalised input u into the user's units.
fn to_user_input(u: &mut [Real; NU]) {
    for (v, s) in u.iter_mut().zip(U_UNIT.iter()) {
        *v *= s;
    }
}

/// The outer controller alone at the normalised state xs, clamped into U, in the user's
/// units; the safe input when its solver fails.
fn outer_alone(xs: &[Real; NX], ows: &mut OuterWorkspace) -> [Real; NU] {
    let Some(mut u) = outer_input(xs, ows) else {
        return SAFE_INPUT;
    };
    into_input_box(&mut u);
    to_user_input(&mut u);
    u
}

/// The input for a finite state outside the domain: the safe input, or with the "clamp"
/// policy the outer controller alone (vertex control from its cold basis: the workspace
/// is left as it is outside the domain, but for the pivot count).
fn outside_output(xs: &[Real; NX], ows: &mut OuterWorkspace) -> [Real; NU] {
    if OUT_OF_DOMAIN_SAFE {
        SAFE_INPUT
    } else {
        let mut cold = OuterWorkspace::new();
        let u = outer_alone(xs, &mut cold);
        ows.count_pivots_of(&cold);
        u
    }
}

/// Whether the normalised state xs, inside the bounding box, is in the domain: every
/// outer row holds at z = (xs, 1) within its slack. Written so that a NaN fails.
fn in_domain(xs: &[Real; NX]) -> bool {
    LP_A
        .iter()
        .skip(N_PARAM)
        .zip(DOMAIN_SLACK.iter())
        .all(|(a, slack)| {
            let v = dot(a.get(..NX).unwrap_or(&[]), xs) + a.get(NX).copied().unwrap_or(0.0);
            v <= *slack
        })
}

/// Evaluates the law at x (user units): the status, u (user units) and c*. The
/// workspace's basis is the warm start, replaced by this call's optimal basis (by the
/// cold basis after a fallback).
fn lp_evaluate(x: &[Real; NX], ws: &mut Workspace) -> (Status, [Real; NU], Real) {
    ws.pivots = 0;
    ws.outer.start_call();
    if x.iter().any(|v| !v.is_finite()) {
        return (Status::NotFinite, SAFE_INPUT, 1.0);
    }
    let mut xs = [0.0; NX];
    for (s, (xi, inv)) in xs.iter_mut().zip(x.iter().zip(X_UNIT_INV.iter())) {
        *s = xi * inv;
    }
    // The box first, so that the rows below only meet bounded states.
    let in_box = xs
        .iter()
        .zip(BOX_LOWER.iter().zip(BOX_UPPER.iter()))
        .all(|(v, (lo, hi))| *v >= *lo && *v <= *hi);
    let mut bp = [0.0; N_PARAM];
    let mut in_omega_max = true;
    if in_box {
        for ((b, b0), e) in bp.iter_mut().zip(LP_B0.iter()).zip(LP_E.iter()) {
            *b = b0 + dot(e, &xs);
            if b.is_nan() || *b < -TOL_PRIMAL {
                in_omega_max = false;
            }
        }
    }
    // The domain rows: skipped in Ω_max when it lies in the domain, and deferred to a
    // failed LP when every solved LP implies them (DOMAIN_IMPLIED).
    if !in_box || !((INNER_IN_DOMAIN && in_omega_max) || DOMAIN_IMPLIED || in_domain(&xs)) {
        return (Status::OutOfDomain, outside_output(&xs, &mut ws.outer), 1.0);
    }
    if in_omega_max {
        // In Ω_max: z = 0 is the only optimum, u = K x~ (the inner controller alone).
        let Some(mut u) = inner_part(&xs) else {
            return (Status::SolverFallback, outer_alone(&xs, &mut ws.outer), 1.0);
        };
        into_input_box(&mut u);
        to_user_input(&mut u);
        return (Status::InDomain, u, 0.0);
    }

    let mut work = ws.basis;
    let mut pivots = 0u32;
    let mut outcome = run(&bp, &mut work, &mut pivots, &mut ws.scratch);
    if matches!(outcome, Run::BadStart) {
        work = COLD_BASIS;
        outcome = run(&bp, &mut work, &mut pivots, &mut ws.scratch);
    }
    ws.pivots = pivots;
    let z = match outcome {
        Run::Optimal(z) => z,
        Run::BadStart | Run::Failed => {
            if DOMAIN_IMPLIED && !in_domain(&xs) {
                // The status the domain test would have given before the LP; the
                // workspace's basis is left as it is.
                return (Status::OutOfDomain, outside_output(&xs, &mut ws.outer), 1.0);
            }
            ws.basis = COLD_BASIS;
            return (Status::SolverFallback, outer_alone(&xs, &mut ws.outer), 1.0);
        }
    };
    ws.basis = work;

    // z is finite (checked by the run), so the clamp equals the C kernel's comparisons.
    let coefficient = z.get(NX).copied().unwrap_or(1.0).clamp(0.0, 1.0);
    let mut outer = [0.0; NU];
    if coefficient > C_ZERO {
        match outer_part(&z, coefficient, &mut ws.outer) {
            Some(part) => outer = part,
            // Vertex control's LP failed at r': the outer controller alone (the LP's
            // basis, optimal, stays).
            None => return (Status::SolverFallback, outer_alone(&xs, &mut ws.outer), 1.0),
        }
    }
    // The inner part at x~ - r' (K (x~ - r'), summed as `dot` sums).
    let mut rest = [0.0; NX];
    for ((r, xj), zj) in rest.iter_mut().zip(xs.iter()).zip(z.iter()) {
        *r = xj - zj;
    }
    let Some(inner) = inner_part(&rest) else {
        return (Status::SolverFallback, outer_alone(&xs, &mut ws.outer), 1.0);
    };
    let mut u = [0.0; NU];
    for ((v, o), i) in u.iter_mut().zip(outer.iter()).zip(inner.iter()) {
        *v = o + i;
    }
    into_input_box(&mut u);
    to_user_input(&mut u);
    (Status::InDomain, u, coefficient)
}
