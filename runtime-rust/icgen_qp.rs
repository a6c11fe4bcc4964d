// icgen runtime QP kernel (Rust): implicit MPC and implicit interpolating control via QP,
// solved online by a dense dual active-set method (Goldfarb–Idnani). `no_std`, no
// `unsafe`, no heap, no recursion, no global mutable state (the caller owns the
// `Workspace`); every loop is bounded by a compile-time constant.
//
// This file is written once by hand and copied verbatim into every emitted `<prefix>.rs`
// of an implicit QP law, after the tables. It mirrors `runtime-c/icgen_qp.c` step by step
// (same operations in the same order, so both round alike); the header of that file
// explains the QP, the method, the rules and the fallbacks. The including module
// provides:
//
//   Real, Index               f64; the smallest unsigned type holding every row index
//   NX, NU, NZ, N_ROWS        state and input dimensions, QP variables, QP rows
//   N_DOMAIN                  rows of the domain test
//   ITERATION_CAP             working-set changes per solve
//   TOL_PRIMAL, ZERO_PIVOT, C_ZERO   the tolerances
//   MPC                       true: an MPC law; false: an interpolation law
//   N_CONTROLLERS             interpolation: the controllers s (MPC: 1)
//   OUT_OF_DOMAIN_SAFE        true: outside the domain SAFE_INPUT; false: the input of
//                             status 4
//   QP_A, QP_B0, QP_E, QP_J0  the QP rows a·z <= b0 + e·x~ and J0 = L⁻ᵀ
//   linear_term(xs, f)        f = F x~ (zero for an interpolation law)
//   DOMAIN_A, DOMAIN_B        the domain rows, their slack folded into b
//   BOX_LOWER, BOX_UPPER      the domain's bounding box (normalised)
//   X_UNIT_INV, U_UNIT        1 / S_x and S_u
//   U_LOWER, U_UPPER          the box U (normalised; a polytopic U: its bounding box)
//   U_ROWS, U_RHS             the rows of a polytopic U (none for a box U), unit norm
//   SAFE_INPUT                in the user's units
//   mpc_gain(i), mpc_tail(i, xs, z)       MPC: row i of K x~ and of K x_N
//   GAINS, SATURATED          interpolation: K_1 .. K_s and which are saturated
//
// Indices that come from data (the workspace's working set) are checked before use: a
// corrupted workspace costs a cold start, never a panic.

/// What the call did; the banner above says which input each case gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// x is in the domain: u from the optimum of the QP.
    InDomain = 0,
    /// x is outside the domain (or the QP is infeasible there): no guarantee.
    OutOfDomain = 1,
    /// x has a NaN or an infinity: the safe input.
    NotFinite = 2,
    /// The solver failed; u from a point checked feasible for the QP at x.
    SolverFallback = 3,
    /// The solver failed and no feasible point was at hand; u lies in U, nothing more.
    SolverFallbackInputOnly = 4,
}

/// The solver's state (scratch: nothing in it is carried from one call to the next).
#[derive(Clone, Debug, PartialEq)]
struct Solver {
    j: [[Real; NZ]; NZ],
    r: [[Real; NZ]; NZ],
    z: [Real; NZ],
    lambda: [Real; NZ],
    f: [Real; NZ],
    w: [Real; N_ROWS],
    in_set: [bool; N_ROWS],
    act: [usize; NZ],
    q: usize,
}

/// The caller-owned state of the solver: the warm start (the rows of the last optimal
/// working set), for MPC the shifted sequence of the fallback, the working-set changes
/// of the last call, and the solver's scratch space. One per control loop.
#[derive(Clone, Debug, PartialEq)]
pub struct Workspace {
    active: [Index; NZ],
    n_active: usize,
    iterations: u32,
    candidate: [Real; NZ],
    candidate_valid: bool,
    scratch: Solver,
}

impl Workspace {
    /// A workspace for a cold start.
    pub const fn new() -> Workspace {
        Workspace {
            active: [0; NZ],
            n_active: 0,
            iterations: 0,
            candidate: [0.0; NZ],
            candidate_valid: false,
            scratch: Solver {
                j: [[0.0; NZ]; NZ],
                r: [[0.0; NZ]; NZ],
                z: [0.0; NZ],
                lambda: [0.0; NZ],
                f: [0.0; NZ],
                w: [0.0; N_ROWS],
                in_set: [false; N_ROWS],
                act: [0; NZ],
                q: 0,
            },
        }
    }

    /// The rows of the working set the next call starts from.
    pub fn active(&self) -> &[Index] {
        self.active.get(..self.n_active).unwrap_or(&[])
    }

    /// Sets the working set the next call starts from (e.g. kept across a restart); rows
    /// out of range are skipped, and any set is a valid start (a poor one costs
    /// iterations).
    pub fn set_active(&mut self, rows: &[Index]) {
        let n = rows.len().min(NZ);
        self.active[..n].copy_from_slice(&rows[..n]);
        self.n_active = n;
    }

    /// The working-set changes of the last call.
    pub fn iterations(&self) -> u32 {
        self.iterations
    }

    /// Back to the cold start (no working set, no MPC fallback sequence).
    pub fn reset(&mut self) {
        self.n_active = 0;
        self.iterations = 0;
        self.candidate_valid = false;
    }
}

impl Default for Workspace {
    fn default() -> Self {
        Workspace::new()
    }
}

/// Outcomes of one solve.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Run {
    Optimal,
    Infeasible,
    Failed,
}

/// Sums from the first term, like the C kernel, so both round alike.
fn dot(a: &[Real], x: &[Real]) -> Real {
    let mut s: Real = 0.0;
    for (ai, xi) in a.iter().zip(x.iter()) {
        s += ai * xi;
    }
    s
}

/// The square root without `std`: the same operations as the C kernel's `icgen_sqrt`.
fn sqrt(mut v: Real) -> Real {
    const TWO64: Real = 18446744073709551616.0;
    const TWO_M64: Real = 5.421010862427522e-20;
    // 0 and negative rounding residues give 0; NaN and infinity pass through.
    if v.is_nan() || v.is_infinite() {
        return v;
    }
    if v <= 0.0 {
        return 0.0;
    }
    let mut scale: Real = 1.0;
    let mut k = 0;
    while k < 17 && v >= TWO64 {
        v *= TWO_M64;
        scale *= 4294967296.0;
        k += 1;
    }
    k = 0;
    while k < 18 && v < TWO_M64 {
        v *= TWO64;
        scale *= 2.3283064365386963e-10;
        k += 1;
    }
    k = 0;
    while k < 33 && v >= 4.0 {
        v *= 0.25;
        scale *= 2.0;
        k += 1;
    }
    k = 0;
    while k < 33 && v < 0.25 {
        v *= 4.0;
        scale *= 0.5;
        k += 1;
    }
    let mut y = 0.5 * (1.0 + v);
    for _ in 0..6 {
        y = 0.5 * (y + v / y);
    }
    y * scale
}

/// A Givens rotation `(c, s, r)` with `c x + s y = r`, `-s x + c y = 0`.
fn givens(x: Real, y: Real) -> (Real, Real, Real) {
    if y == 0.0 {
        return (1.0, 0.0, x);
    }
    let m = if x.abs() > y.abs() { x.abs() } else { y.abs() };
    let (xs, ys) = (x / m, y / m);
    let h = m * sqrt(xs * xs + ys * ys);
    (x / h, y / h, h)
}

#[allow(clippy::needless_range_loop)]
impl Solver {
    /// Columns k and k + 1 of J replaced by `c J_k + s J_{k+1}` and `-s J_k + c J_{k+1}`.
    fn rotate_j(&mut self, k: usize, c: Real, s: Real) {
        for row in self.j.iter_mut() {
            if let [x, y, ..] = row.get_mut(k..).unwrap_or(&mut []) {
                let (a, b) = (*x, *y);
                *x = c * a + s * b;
                *y = -s * a + c * b;
            }
        }
    }

    /// `d = Jᵀ a_k`; whether the working set spans row k.
    fn direction(&self, k: usize, d: &mut [Real; NZ]) -> bool {
        // (k is a row index: the callers check it; a bad one counts as spanned.)
        let Some(a) = QP_A.get(k) else {
            return true;
        };
        let mut all: Real = 0.0;
        let mut free: Real = 0.0;
        for col in 0..NZ {
            let mut v: Real = 0.0;
            for i in 0..NZ {
                v += self.j[i][col] * a[i];
            }
            d[col] = v;
            all += v * v;
            if col >= self.q {
                free += v * v;
            }
        }
        free <= ZERO_PIVOT * ZERO_PIVOT * all
    }

    /// Appends row k with `d = Jᵀ a_k` (not spanned).
    fn add(&mut self, k: usize, d: &mut [Real; NZ], lambda: Real) {
        let q = self.q;
        // A full working set takes no row (the callers never ask it to).
        if q >= NZ {
            return;
        }
        let mut i = NZ - 1;
        while i > q {
            let (c, s, r) = givens(d[i - 1], d[i]);
            if s != 0.0 {
                self.rotate_j(i - 1, c, s);
                d[i - 1] = r;
                d[i] = 0.0;
            }
            i -= 1;
        }
        for i in 0..=q {
            self.r[i][q] = d[i];
        }
        self.act[q] = k;
        self.lambda[q] = lambda;
        if let Some(member) = self.in_set.get_mut(k) {
            *member = true;
        }
        self.q = q + 1;
    }

    /// Removes the row at working-set position `pos`.
    fn remove(&mut self, pos: usize) {
        let q = self.q;
        // Only a position of the working set can go (the callers never ask otherwise).
        if pos >= q || q > NZ {
            return;
        }
        for col in pos..q.saturating_sub(1) {
            for i in 0..q {
                self.r[i][col] = self.r[i][col + 1];
            }
        }
        for i in 0..q {
            self.r[i][q - 1] = 0.0;
        }
        for i in pos..q.saturating_sub(1) {
            let (c, s, rr) = givens(self.r[i][i], self.r[i + 1][i]);
            if s != 0.0 {
                for col in i + 1..q - 1 {
                    let (x, y) = (self.r[i][col], self.r[i + 1][col]);
                    self.r[i][col] = c * x + s * y;
                    self.r[i + 1][col] = -s * x + c * y;
                }
                self.r[i][i] = rr;
                self.r[i + 1][i] = 0.0;
                self.rotate_j(i, c, s);
            }
        }
        if let Some(member) = self.in_set.get_mut(self.act[pos]) {
            *member = false;
        }
        for i in pos..q.saturating_sub(1) {
            self.act[i] = self.act[i + 1];
            self.lambda[i] = self.lambda[i + 1];
        }
        self.q = q - 1;
    }

    /// The minimiser on the working set and its multipliers, from the factors.
    fn refresh(&mut self) {
        let q = self.q.min(NZ);
        let mut y = [0.0; NZ];
        let mut jtf = [0.0; NZ];
        for i in 0..q {
            let mut v = self.w.get(self.act[i]).copied().unwrap_or(0.0);
            for k in 0..i {
                v -= self.r[k][i] * y[k];
            }
            y[i] = v / self.r[i][i];
        }
        for k in 0..NZ {
            let mut v: Real = 0.0;
            for i in 0..NZ {
                v += self.j[i][k] * self.f[i];
            }
            jtf[k] = v;
        }
        for i in q..NZ {
            y[i] = -jtf[i];
        }
        for i in 0..NZ {
            let mut v: Real = 0.0;
            for k in 0..NZ {
                v += self.j[i][k] * y[k];
            }
            self.z[i] = v;
        }
        for i in (0..q).rev() {
            let mut v = -(y[i] + jtf[i]);
            for k in i + 1..q {
                v -= self.r[i][k] * self.lambda[k];
            }
            self.lambda[i] = v / self.r[i][i];
        }
    }

    /// One solve from the working set `warm`; the outcome and the working-set changes.
    fn solve(&mut self, warm: &[Index]) -> (Run, u32) {
        let mut d = [0.0; NZ];
        let mut step = [0.0; NZ];
        let mut changes: usize = 0;
        // As the C kernel: J = J0 + 0 and R = 0 * J0 (the same signs of zeros).
        for ((j, r), j0) in self.j.iter_mut().zip(self.r.iter_mut()).zip(QP_J0.iter()) {
            for ((jv, rv), v) in j.iter_mut().zip(r.iter_mut()).zip(j0.iter()) {
                *jv = v + 0.0;
                *rv = v * 0.0;
            }
        }
        self.in_set = [false; N_ROWS];
        self.q = 0;
        for &row in warm.iter().take(NZ) {
            let row = row as usize;
            if row < N_ROWS && !self.in_set[row] && !self.direction(row, &mut d) {
                self.add(row, &mut d, 0.0);
            }
        }
        // Dual feasibility of the initial working set (at most NZ drops).
        for _ in 0..=NZ {
            self.refresh();
            let mut worst = NZ;
            let mut most: Real = 0.0;
            for i in 0..self.q.min(NZ) {
                if self.lambda[i] < most {
                    most = self.lambda[i];
                    worst = i;
                }
            }
            if worst == NZ {
                break;
            }
            self.remove(worst);
        }

        for _ in 0..=ITERATION_CAP {
            // Step 1: the most violated row.
            let mut best = TOL_PRIMAL;
            let mut p = N_ROWS;
            for k in 0..N_ROWS {
                if !self.in_set[k] {
                    let v = dot(&QP_A[k], &self.z) - self.w[k];
                    if v > best {
                        best = v;
                        p = k;
                    }
                }
            }
            if p == N_ROWS {
                // A NaN point violates no row: only a finite one is an optimum.
                let finite = self.z.iter().all(|v| v.is_finite());
                let run = if finite { Run::Optimal } else { Run::Failed };
                return (run, changes as u32);
            }
            // Step 2: raise p's multiplier until p holds, dropping rows on the way.
            let mut lambda_p: Real = 0.0;
            loop {
                let spanned = self.direction(p, &mut d);
                let q = self.q.min(NZ);
                changes += 1;
                if changes > ITERATION_CAP {
                    return (Run::Failed, (changes - 1) as u32);
                }
                for i in (0..q).rev() {
                    let mut v = d[i];
                    for k in i + 1..q {
                        v -= self.r[i][k] * step[k];
                    }
                    step[i] = v / self.r[i][i];
                }
                let viol = QP_A.get(p).map_or(0.0, |a| dot(a, &self.z))
                    - self.w.get(p).copied().unwrap_or(0.0);
                let mut d2: Real = 0.0;
                for i in q..NZ {
                    d2 += d[i] * d[i];
                }
                let mut pos = NZ;
                let mut t1: Real = 0.0;
                for i in 0..q {
                    if step[i] > ZERO_PIVOT {
                        let li = if self.lambda[i] > 0.0 {
                            self.lambda[i]
                        } else {
                            0.0
                        };
                        let ti = li / step[i];
                        if pos == NZ || ti < t1 {
                            t1 = ti;
                            pos = i;
                        }
                    }
                }
                let (full, t) = if spanned {
                    if pos == NZ {
                        return (Run::Infeasible, changes as u32);
                    }
                    (false, t1)
                } else if pos != NZ && t1 < viol / d2 {
                    (false, t1)
                } else {
                    (true, viol / d2)
                };
                if !spanned {
                    for i in 0..NZ {
                        let mut v: Real = 0.0;
                        for k in q..NZ {
                            v += self.j[i][k] * d[k];
                        }
                        self.z[i] -= t * v;
                    }
                }
                for i in 0..q {
                    self.lambda[i] -= t * step[i];
                }
                lambda_p += t;
                if full {
                    self.add(p, &mut d, lambda_p);
                    self.refresh();
                    break;
                }
                self.remove(pos);
            }
        }
        (Run::Failed, changes as u32)
    }
}

/// Whether z satisfies every row within TOL_PRIMAL (a NaN fails).
fn feasible(z: &[Real; NZ], w: &[Real; N_ROWS]) -> bool {
    QP_A
        .iter()
        .zip(w.iter())
        .all(|(a, wk)| dot(a, z) - wk <= TOL_PRIMAL)
}

/// u~ clamped into the box U (a polytopic U: into its bounding box, then scaled
/// radially towards the origin, which lies inside U, until every row of U holds), then
/// in the user's units.
fn output(u: &mut [Real; NU]) {
    for (v, (lo, hi)) in u.iter_mut().zip(U_LOWER.iter().zip(U_UPPER.iter())) {
        if *v < *lo {
            *v = *lo;
        } else if *v > *hi {
            *v = *hi;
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
    for (v, s) in u.iter_mut().zip(U_UNIT.iter()) {
        *v *= s;
    }
}

/// The input of the QP point z at the normalised state xs, in the user's units.
#[allow(clippy::needless_range_loop)]
fn input(xs: &[Real; NX], z: &[Real; NZ]) -> [Real; NU] {
    let mut u = [0.0; NU];
    if MPC {
        for i in 0..NU {
            u[i] = z[i] + 0.0;
        }
    } else {
        for i in 0..NU {
            // K_1 r_1 with r_1 = x~ - Σ r_i (r_2 … r_s: the first s - 1 blocks of z).
            let mut v: Real = 0.0;
            for j in 0..NX {
                let mut r1 = xs[j];
                for r in z.chunks_exact(NX).take(N_CONTROLLERS - 1) {
                    r1 -= r[j];
                }
                v += GAINS[0][i][j] * r1;
            }
            for (c, gain) in GAINS.iter().enumerate().skip(1) {
                let r = &z[(c - 1) * NX..c * NX];
                let lambda = z[(N_CONTROLLERS - 1) * NX + c - 1];
                let kr = dot(&gain[i], r);
                if !SATURATED[c] {
                    v += kr;
                } else if lambda > C_ZERO {
                    let lo = lambda * U_LOWER[i];
                    let hi = lambda * U_UPPER[i];
                    v += if kr < lo {
                        lo
                    } else if kr > hi {
                        hi
                    } else {
                        kr
                    };
                }
            }
            u[i] = v;
        }
    }
    output(&mut u);
    u
}

/// MPC: the shifted sequence `(z_1 .. z_{N-1}, K x_N)` of z at the state xs.
fn shift(xs: &[Real; NX], z: &[Real; NZ]) -> [Real; NZ] {
    let mut out = [0.0; NZ];
    for (o, v) in out.iter_mut().zip(z.iter().skip(NU)) {
        *o = *v + 0.0;
    }
    for (i, o) in out.iter_mut().skip(NZ - NU).enumerate() {
        *o = mpc_tail(i, xs, z);
    }
    out
}

/// The input of status 4 (and, with the "clamp" policy, of a state outside the domain):
/// MPC the terminal gain, interpolation the last controller alone; into U.
fn simple_input(xs: &[Real; NX]) -> [Real; NU] {
    if MPC {
        let mut u = [0.0; NU];
        for (i, v) in u.iter_mut().enumerate() {
            *v = mpc_gain(i, xs);
        }
        output(&mut u);
        u
    } else {
        let mut z = [0.0; NZ];
        let base = N_CONTROLLERS.saturating_sub(2) * NX;
        z[base..base + NX].copy_from_slice(xs);
        z[NZ - 1] = 1.0;
        input(xs, &z)
    }
}

/// The output for a finite state outside the domain.
fn outside(xs: &[Real; NX]) -> [Real; NU] {
    if OUT_OF_DOMAIN_SAFE {
        SAFE_INPUT
    } else {
        simple_input(xs)
    }
}

/// A point for the fallback, checked feasible at this call's right-hand sides.
fn candidate(xs: &[Real; NX], ws: &Workspace) -> Option<[Real; NZ]> {
    if MPC {
        return (ws.candidate_valid && feasible(&ws.candidate, &ws.scratch.w))
            .then_some(ws.candidate);
    }
    for c in (0..N_CONTROLLERS).rev() {
        let mut z = [0.0; NZ];
        if c > 0 {
            z[(c - 1) * NX..c * NX].copy_from_slice(xs);
            z[(N_CONTROLLERS - 1) * NX + c - 1] = 1.0;
        }
        if feasible(&z, &ws.scratch.w) {
            return Some(z);
        }
    }
    None
}

/// Evaluates the law at x (user units): the status and u (user units). The workspace
/// holds the warm start and receives this call's working set (and for MPC the shifted
/// sequence).
fn qp_evaluate(x: &[Real; NX], ws: &mut Workspace) -> (Status, [Real; NU]) {
    ws.iterations = 0;
    if x.iter().any(|v| !v.is_finite()) {
        return (Status::NotFinite, SAFE_INPUT);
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
    if !in_box
        || !DOMAIN_A
            .iter()
            .zip(DOMAIN_B.iter())
            .all(|(a, b)| dot(a, &xs) <= *b)
    {
        return (Status::OutOfDomain, outside(&xs));
    }
    for ((w, b0), e) in ws.scratch.w.iter_mut().zip(QP_B0.iter()).zip(QP_E.iter()) {
        *w = b0 + dot(e, &xs);
    }
    linear_term(&xs, &mut ws.scratch.f);

    let warm = ws.active;
    let n_warm = ws.n_active.min(NZ);
    let (mut run, mut made) = ws.scratch.solve(&warm[..n_warm]);
    if run == Run::Failed && n_warm > 0 {
        let (again, more) = ws.scratch.solve(&[]);
        run = again;
        made += more;
    }
    ws.iterations = made;
    if run == Run::Optimal {
        let q = ws.scratch.q;
        for (a, &k) in ws.active.iter_mut().zip(ws.scratch.act.iter()).take(q) {
            *a = k as Index;
        }
        ws.n_active = q;
        let z = ws.scratch.z;
        let u = input(&xs, &z);
        if MPC {
            ws.candidate = shift(&xs, &z);
            ws.candidate_valid = true;
        }
        return (Status::InDomain, u);
    }
    ws.n_active = 0;
    if let Some(z) = candidate(&xs, ws) {
        if MPC {
            ws.candidate = shift(&xs, &z);
        }
        return (Status::SolverFallback, input(&xs, &z));
    }
    ws.candidate_valid = false;
    if run == Run::Infeasible {
        return (Status::OutOfDomain, outside(&xs));
    }
    (Status::SolverFallbackInputOnly, simple_input(&xs))
}
