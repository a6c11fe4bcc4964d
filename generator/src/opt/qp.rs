//! Dense strictly convex quadratic programs
//! `minimize ½ zᵀH z + fᵀz s.t. G z <= w, E z = e` (H symmetric positive definite),
//! solved exactly by a dual active-set method, with Clarabel's interior-point method as
//! an independent cross-check ([`minimize_interior_point`]), as [`super::lp`] does for LPs.
//!
//! # Method
//!
//! The dual active-set method of Goldfarb and Idnani (1983, "A numerically stable dual
//! method for solving strictly convex quadratic programs"). It starts from the
//! unconstrained minimiser `-H⁻¹f`, which is dual feasible, and keeps a working set `A`
//! of linearly independent rows whose multipliers are `>= 0` and on which the iterate
//! is the equality-constrained minimiser. Each iteration adds the most violated row `p`:
//! it moves the primal point along the direction that reduces `p`'s violation inside the
//! subspace the working set leaves free, and the multipliers along the direction that
//! keeps stationarity; when a multiplier of `A` would become negative first, that row is
//! dropped (a partial step) and the step is recomputed. The objective increases strictly
//! with every row added, so no working set repeats and the method cannot cycle, also on
//! degenerate vertices (duplicate rows, more active rows than variables): a row the
//! working set already spans is never added, only exchanged for a row of the working
//! set. A violated row that the working set spans and that no row can be exchanged for
//! proves infeasibility (Goldfarb–Idnani, step 2(c)).
//!
//! A dual method suits icgen better than a primal one: it needs no feasible starting
//! point (no phase 1), it detects infeasibility itself, and a warm start only needs a
//! working set with non-negative multipliers, which [`solve_warm`] obtains from any
//! guess by dropping rows; its iterates approach the optimum from outside the feasible
//! set, adding about as many rows as end up active, which is few for MPC.
//!
//! H is factored once, `H = L Lᵀ`; the working set is represented by `J = L⁻ᵀ Q` and the
//! upper-triangular `R` with `Jᵀ N = [R; 0]` (`N` the working set's normals), so that
//! `Jᵀ H J = I`. Adding or dropping a row updates `J` and `R` by Givens rotations
//! (`O(n²)` each); after every added row the point and multipliers are recomputed from
//! the factors (`z = J₁ R⁻ᵀ c_A - J₂ J₂ᵀ f`, `λ = -R⁻¹(R⁻ᵀ c_A + J₁ᵀ f)`), so rounding
//! errors do not accumulate along the iterations.
//!
//! Rows are scaled to unit norm inside the solver, so the feasibility tolerance is a
//! distance and the linear-dependence test (a row is spanned by the working set when
//! the part of `L⁻¹ a` outside the span is below [`Tol::zero_pivot`] of its length) is
//! scale-free; the multipliers are scaled back for the caller.

use nalgebra::{DMatrix, DVector};

use super::clarabel::{self, Cone, ConicProgram, QuadraticTerm, Settings};
use super::SolverError;
use crate::tol::INTERIOR_POINT_KTRATIO;
use crate::Tol;

/// `minimize ½ zᵀH z + fᵀz s.t. G z <= w, E z = e_rhs`.
#[derive(Clone, Debug, PartialEq)]
pub struct QuadraticProgram {
    /// The Hessian H (n×n, symmetric positive definite).
    pub h: DMatrix<f64>,
    /// The linear term f (n).
    pub f: DVector<f64>,
    /// Inequality rows G (m×n).
    pub g: DMatrix<f64>,
    /// Inequality right-hand side w (m).
    pub w: DVector<f64>,
    /// Equality rows E (m_eq×n); always active.
    pub e: DMatrix<f64>,
    /// Equality right-hand side (m_eq).
    pub e_rhs: DVector<f64>,
}

impl QuadraticProgram {
    /// `minimize ½ zᵀH z + fᵀz s.t. G z <= w` (no equalities).
    pub fn new(h: DMatrix<f64>, f: DVector<f64>, g: DMatrix<f64>, w: DVector<f64>) -> Self {
        let n = f.len();
        QuadraticProgram {
            h,
            f,
            g,
            w,
            e: DMatrix::zeros(0, n),
            e_rhs: DVector::zeros(0),
        }
    }

    /// The same program with the equalities `E z = e_rhs`.
    pub fn with_equalities(mut self, e: DMatrix<f64>, e_rhs: DVector<f64>) -> Self {
        self.e = e;
        self.e_rhs = e_rhs;
        self
    }

    /// Number of variables n.
    pub fn n_vars(&self) -> usize {
        self.f.len()
    }

    /// `½ zᵀH z + fᵀz`.
    pub fn objective(&self, z: &DVector<f64>) -> f64 {
        0.5 * z.dot(&(&self.h * z)) + self.f.dot(z)
    }
}

/// The optimum of a [`QuadraticProgram`], unique because H is positive definite.
#[derive(Clone, Debug, PartialEq)]
pub struct QpSolution {
    /// The minimiser z (n).
    pub z: DVector<f64>,
    /// `½ zᵀH z + fᵀz` at `z`.
    pub objective: f64,
    /// Multipliers of the inequality rows (`>= 0`, zero off the working set), in row
    /// order: `H z + f + Gᵀ duals + Eᵀ eq_duals = 0`.
    pub duals: DVector<f64>,
    /// Multipliers of the equality rows (either sign), in row order.
    pub eq_duals: DVector<f64>,
    /// The final working set: inequality rows, sorted, linearly independent together
    /// with the (independent) equality rows, each satisfied with equality at `z`.
    pub active: Vec<usize>,
    /// Working-set changes made by the iterations (a row added or dropped). The initial
    /// working set of [`solve_warm`] is factored directly and not counted. For
    /// [`minimize_interior_point`], the interior-point iterations.
    pub iterations: usize,
}

/// The iteration cap of the dual active-set method: `10·(n + m) + 100` working-set
/// changes for n variables and m rows (inequalities and equalities). Every row added
/// strictly increases the objective, so the method ends after finitely many; a run of
/// drops between two additions is at most n long, and MPC problems end after about as
/// many additions as active rows. The cap only stops a run that rounding errors keep
/// from terminating.
pub fn iteration_cap(n: usize, m: usize) -> usize {
    10 * (n + m) + 100
}

/// Solves `problem` from the unconstrained minimiser (a cold start).
pub fn solve(problem: &QuadraticProgram, tol: &Tol) -> Result<QpSolution, SolverError> {
    solve_warm(problem, &[], tol)
}

/// Solves `problem` from the working set `initial_active` (inequality row indices, in
/// any order; duplicates are ignored). Rows linearly dependent on the equalities and
/// the rows before them are left out, then rows whose multiplier is negative on the
/// resulting set are dropped, most negative first, until the working set is dual
/// feasible; the iterations continue from there. The answer is the optimum, the same as
/// [`solve`]'s (the program is strictly convex): a good guess (the previous MPC step's
/// working set) only saves iterations.
pub fn solve_warm(
    problem: &QuadraticProgram,
    initial_active: &[usize],
    tol: &Tol,
) -> Result<QpSolution, SolverError> {
    check_shapes(problem)?;
    let prepared = PreparedQp::new(&problem.h, &problem.g, &problem.e, tol)?;
    prepared.solve_warm(&problem.f, &problem.w, &problem.e_rhs, initial_active, tol)
}

/// The shapes of a whole program, named from f's length (the caller's view).
fn check_shapes(p: &QuadraticProgram) -> Result<(), SolverError> {
    let n = p.f.len();
    let (m, m_eq) = (p.g.nrows(), p.e.nrows());
    if p.h.shape() != (n, n)
        || p.g.ncols() != n
        || p.w.len() != m
        || p.e.ncols() != n
        || p.e_rhs.len() != m_eq
    {
        return Err(SolverError::BadData(format!(
            "f has {n} entries, so H must be {n}x{n}, G and E must have {n} columns: \
             found H {}x{}, G {}x{} with w of {}, E {}x{} with e of {}",
            p.h.nrows(),
            p.h.ncols(),
            p.g.nrows(),
            p.g.ncols(),
            p.w.len(),
            p.e.nrows(),
            p.e.ncols(),
            p.e_rhs.len()
        )));
    }
    Ok(())
}

/// The part of a QP that an MPC keeps from step to step — H, G and E — prepared once:
/// H checked and factored (`H = L Lᵀ`, `J₀ = L⁻ᵀ`), the rows scaled to unit norm. Each
/// [`PreparedQp::solve_warm`] then only brings f and the right-hand sides, so a step
/// costs the iterations alone (for the truck's N = 40 MPC, 80 variables and 1016 rows,
/// the preparation is several times the cost of a warm-started solve).
#[derive(Clone, Debug)]
pub struct PreparedQp {
    h: DMatrix<f64>,
    j0: DMatrix<f64>,
    /// Rows `[E; G]`, each divided by its norm (a zero row stays zero).
    a: DMatrix<f64>,
    /// The norm each row was divided by; 0 for a zero row (never in a working set).
    norm: Vec<f64>,
    m_eq: usize,
}

impl PreparedQp {
    /// Checks shapes and finiteness, factors H (symmetric positive definite) and
    /// scales the rows of E and G.
    pub fn new(
        h: &DMatrix<f64>,
        g: &DMatrix<f64>,
        e: &DMatrix<f64>,
        tol: &Tol,
    ) -> Result<PreparedQp, SolverError> {
        let n = h.nrows();
        let (m, m_eq) = (g.nrows(), e.nrows());
        if h.shape() != (n, n) || g.ncols() != n || e.ncols() != n {
            return Err(SolverError::BadData(format!(
                "H must be square and G and E must have its {} columns: found H {}x{}, \
                 G {}x{}, E {}x{}",
                h.ncols(),
                h.nrows(),
                h.ncols(),
                g.nrows(),
                g.ncols(),
                e.nrows(),
                e.ncols()
            )));
        }
        if let Some(v) = h
            .iter()
            .chain(g.iter())
            .chain(e.iter())
            .find(|v| !v.is_finite())
        {
            return Err(SolverError::BadData(format!(
                "non-finite coefficient {v} in the quadratic program"
            )));
        }
        let j0 = inverse_factor(h, tol)?;
        let rows = m_eq + m;
        let mut a = DMatrix::zeros(rows, n);
        let mut norm = vec![0.0; rows];
        let largest = (0..m_eq)
            .map(|k| e.row(k).norm())
            .chain((0..m).map(|i| g.row(i).norm()))
            .fold(1.0_f64, f64::max);
        for (k, scale) in norm.iter_mut().enumerate() {
            let row = if k < m_eq { e.row(k) } else { g.row(k - m_eq) };
            let r = row.norm();
            if r > tol.zero_pivot() * largest {
                *scale = r;
                a.set_row(k, &(row / r));
            }
        }
        Ok(PreparedQp {
            h: h.clone(),
            j0,
            a,
            norm,
            m_eq,
        })
    }

    /// Number of variables.
    pub fn n_vars(&self) -> usize {
        self.h.nrows()
    }

    /// Number of inequality rows (of G).
    pub fn n_inequalities(&self) -> usize {
        self.norm.len() - self.m_eq
    }

    /// `minimize ½ zᵀH z + fᵀz s.t. G z <= w, E z = e_rhs` from the working set
    /// `initial_active`, as [`solve_warm`].
    pub fn solve_warm(
        &self,
        f: &DVector<f64>,
        w: &DVector<f64>,
        e_rhs: &DVector<f64>,
        initial_active: &[usize],
        tol: &Tol,
    ) -> Result<QpSolution, SolverError> {
        let data = Data::new(self, f, w, e_rhs, tol)?;
        let m_ineq = self.n_inequalities();
        if let Some(&i) = initial_active.iter().find(|&&i| i >= m_ineq) {
            return Err(SolverError::BadData(format!(
                "the initial working set names row {i}, but G has {m_ineq} rows"
            )));
        }
        DualActiveSet::new(&data).run(&data, initial_active, tol)
    }
}

/// The [`PreparedQp`] of `minimize ½ zᵀ(2H)z + fᵀz s.t. G z <= w`, whose H and G an
/// implicit law keeps for all its steps: prepared on the first step, reused after.
#[derive(Clone, Debug, Default)]
pub struct StepQp(std::sync::OnceLock<PreparedQp>);

impl StepQp {
    /// Solves this step's program from the working set `warm` (rows beyond G's are
    /// ignored). `h` and `g` must be the same at every call.
    pub fn solve(
        &self,
        h: &DMatrix<f64>,
        g: &DMatrix<f64>,
        f: &DVector<f64>,
        w: &DVector<f64>,
        warm: &[usize],
        tol: &Tol,
    ) -> Result<QpSolution, SolverError> {
        let prepared = match self.0.get() {
            Some(p) => p,
            None => {
                let p = PreparedQp::new(&(h * 2.0), g, &DMatrix::zeros(0, h.nrows()), tol)?;
                self.0.get_or_init(|| p)
            }
        };
        let warm: Vec<usize> = warm.iter().copied().filter(|&i| i < g.nrows()).collect();
        prepared.solve_warm(f, w, &DVector::zeros(0), &warm, tol)
    }
}

/// One solve's program: the prepared rows and factors, and this call's f and
/// right-hand sides, scaled with the rows: the equalities first (ids `0..m_eq`), then
/// the inequalities (ids `m_eq..`); a row `a·z <= c` (or `= c`).
struct Data<'p> {
    prepared: &'p PreparedQp,
    f: &'p DVector<f64>,
    c: DVector<f64>,
}

impl<'p> Data<'p> {
    fn new(
        prepared: &'p PreparedQp,
        f: &'p DVector<f64>,
        w: &DVector<f64>,
        e_rhs: &DVector<f64>,
        tol: &Tol,
    ) -> Result<Data<'p>, SolverError> {
        let n = prepared.n_vars();
        let (m, m_eq) = (prepared.n_inequalities(), prepared.m_eq);
        if f.len() != n || w.len() != m || e_rhs.len() != m_eq {
            return Err(SolverError::BadData(format!(
                "the program has {n} variables, {m} inequality and {m_eq} equality rows: \
                 found f of {}, w of {}, e of {}",
                f.len(),
                w.len(),
                e_rhs.len()
            )));
        }
        if let Some(v) = f
            .iter()
            .chain(w.iter())
            .chain(e_rhs.iter())
            .find(|v| !v.is_finite())
        {
            return Err(SolverError::BadData(format!(
                "non-finite coefficient {v} in the quadratic program"
            )));
        }
        let mut c = DVector::zeros(m_eq + m);
        for k in 0..m_eq + m {
            let rhs = if k < m_eq { e_rhs[k] } else { w[k - m_eq] };
            let r = prepared.norm[k];
            if r == 0.0 {
                // `0 = c` or `0 <= c`: holds or makes the program infeasible.
                let violated = if k < m_eq { rhs.abs() } else { -rhs };
                if violated > tol.feasibility() {
                    return Err(SolverError::Infeasible);
                }
                continue;
            }
            c[k] = rhs / r;
        }
        Ok(Data { prepared, f, c })
    }

    fn rows(&self) -> usize {
        self.c.len()
    }

    fn a(&self) -> &DMatrix<f64> {
        &self.prepared.a
    }

    fn norm(&self) -> &[f64] {
        &self.prepared.norm
    }

    fn m_eq(&self) -> usize {
        self.prepared.m_eq
    }
}

/// `L⁻ᵀ` for the Cholesky factor L of `H = L Lᵀ` (upper triangular): the factors of the
/// empty working set, which the dual active-set method (and the emitted QP kernel, which
/// stores it as a table) starts from.
pub(crate) fn inverse_factor(h: &DMatrix<f64>, tol: &Tol) -> Result<DMatrix<f64>, SolverError> {
    let l = cholesky_factor(h, tol)?;
    l.tr_solve_lower_triangular(&DMatrix::identity(h.nrows(), h.nrows()))
        .ok_or_else(|| {
            SolverError::BadData("H's Cholesky factor is singular within rounding".into())
        })
}

/// The Cholesky factor L of `H = L Lᵀ`, or `BadData` saying why H is not symmetric
/// positive definite.
pub(crate) fn cholesky_factor(h: &DMatrix<f64>, tol: &Tol) -> Result<DMatrix<f64>, SolverError> {
    let n = h.nrows();
    let scale = h.amax().max(f64::MIN_POSITIVE);
    let asym = (h - h.transpose()).amax();
    if asym > tol.zero_pivot() * scale {
        return Err(SolverError::BadData(format!(
            "H is not symmetric (H - Hᵀ has an entry of {asym:.3e}, H's largest is \
             {scale:.3e}); a QP needs a symmetric positive definite H"
        )));
    }
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let sym = (h + h.transpose()) * 0.5;
    let largest_diag = (0..n).map(|i| sym[(i, i)]).fold(0.0_f64, f64::max);
    let Some(chol) = sym.cholesky() else {
        return Err(SolverError::BadData(
            "H is not positive definite (its Cholesky factorisation fails); the QP solver \
             needs a strictly convex objective"
                .into(),
        ));
    };
    let l = chol.unpack();
    // The pivots L_ii² bound H's smallest eigenvalue from above.
    let smallest_pivot = (0..n)
        .map(|i| l[(i, i)] * l[(i, i)])
        .fold(f64::INFINITY, f64::min);
    if smallest_pivot <= tol.zero_pivot() * largest_diag {
        return Err(SolverError::BadData(format!(
            "H is positive definite only within rounding (a Cholesky pivot of \
             {smallest_pivot:.3e} against a largest diagonal entry of {largest_diag:.3e}); \
             the QP solver needs a strictly convex objective"
        )));
    }
    Ok(l)
}

/// A Givens rotation `(c, s)` with `c·x + s·y = r`, `-s·x + c·y = 0`.
fn givens(x: f64, y: f64) -> (f64, f64, f64) {
    if y == 0.0 {
        (1.0, 0.0, x)
    } else {
        let r = x.hypot(y);
        (x / r, y / r, r)
    }
}

/// Columns `k` and `k + 1` of `m` replaced by `c·m_k + s·m_{k+1}` and `-s·m_k + c·m_{k+1}`.
fn rotate_columns(m: &mut DMatrix<f64>, k: usize, c: f64, s: f64) {
    for i in 0..m.nrows() {
        let (x, y) = (m[(i, k)], m[(i, k + 1)]);
        m[(i, k)] = c * x + s * y;
        m[(i, k + 1)] = -s * x + c * y;
    }
}

/// The dual active-set method's state: the factors `J`, `R` of the working set, its row
/// ids in order, their multipliers, and the current point.
struct DualActiveSet {
    n: usize,
    j: DMatrix<f64>,
    r: DMatrix<f64>,
    working: Vec<usize>,
    lambda: Vec<f64>,
    z: DVector<f64>,
    in_working: Vec<bool>,
}

/// How a violated row's step ends.
enum Step {
    /// The row is added (full step).
    Full(f64),
    /// Working-set position whose multiplier reaches zero first (partial step).
    Partial(f64, usize),
}

impl DualActiveSet {
    fn new(data: &Data) -> DualActiveSet {
        let n = data.prepared.n_vars();
        DualActiveSet {
            n,
            // J = L⁻ᵀ, the factors of the empty working set.
            j: data.prepared.j0.clone(),
            r: DMatrix::zeros(n, n),
            working: Vec::new(),
            lambda: Vec::new(),
            z: DVector::zeros(n),
            in_working: vec![false; data.rows()],
        }
    }

    fn q(&self) -> usize {
        self.working.len()
    }

    /// `d = Jᵀ a` for row `k`, and whether the working set spans the row: the part of
    /// `d` outside the first q entries is below `zero_pivot` of `|d|`.
    fn direction(&self, data: &Data, k: usize, tol: &Tol) -> (DVector<f64>, bool) {
        let d = self.j.tr_mul(&data.a().row(k).transpose());
        let q = self.q();
        let spanned = d.rows(q, self.n - q).norm() <= tol.zero_pivot() * d.norm();
        (d, spanned)
    }

    /// Appends row `k` with `d = Jᵀ a_k` (not spanned): rotations zero `d` below
    /// position q, and the rest becomes R's new column.
    fn add(&mut self, k: usize, mut d: DVector<f64>, lambda: f64) {
        let q = self.q();
        for i in (q + 1..self.n).rev() {
            let (c, s, r) = givens(d[i - 1], d[i]);
            if s != 0.0 {
                rotate_columns(&mut self.j, i - 1, c, s);
                d[i - 1] = r;
                d[i] = 0.0;
            }
        }
        for i in 0..=q {
            self.r[(i, q)] = d[i];
        }
        self.working.push(k);
        self.lambda.push(lambda);
        self.in_working[k] = true;
    }

    /// Removes the row at working-set position `pos`: R's columns shift left and
    /// rotations of rows `i, i+1` (and of J's columns) restore the triangle.
    fn remove(&mut self, pos: usize) {
        let q = self.q();
        for col in pos..q - 1 {
            for i in 0..q {
                self.r[(i, col)] = self.r[(i, col + 1)];
            }
        }
        for i in 0..q {
            self.r[(i, q - 1)] = 0.0;
        }
        for i in pos..q - 1 {
            let (c, s, rr) = givens(self.r[(i, i)], self.r[(i + 1, i)]);
            if s != 0.0 {
                for col in i + 1..q - 1 {
                    let (x, y) = (self.r[(i, col)], self.r[(i + 1, col)]);
                    self.r[(i, col)] = c * x + s * y;
                    self.r[(i + 1, col)] = -s * x + c * y;
                }
                self.r[(i, i)] = rr;
                self.r[(i + 1, i)] = 0.0;
                rotate_columns(&mut self.j, i, c, s);
            }
        }
        let k = self.working.remove(pos);
        self.lambda.remove(pos);
        self.in_working[k] = false;
    }

    /// `x` with `R x = b` (R's leading q×q triangle).
    fn r_solve(&self, b: &[f64]) -> Vec<f64> {
        let q = b.len();
        let mut x = b.to_vec();
        for i in (0..q).rev() {
            let v: f64 = x[i] - (i + 1..q).map(|k| self.r[(i, k)] * x[k]).sum::<f64>();
            x[i] = v / self.r[(i, i)];
        }
        x
    }

    /// `x` with `Rᵀ x = b`.
    fn rt_solve(&self, b: &[f64]) -> Vec<f64> {
        let q = b.len();
        let mut x = b.to_vec();
        for i in 0..q {
            let v: f64 = x[i] - (0..i).map(|k| self.r[(k, i)] * x[k]).sum::<f64>();
            x[i] = v / self.r[(i, i)];
        }
        x
    }

    /// The minimiser on the working set and its multipliers, from the factors:
    /// `z = J₁ R⁻ᵀ c_A - J₂ J₂ᵀ f`, `λ = -R⁻¹(R⁻ᵀ c_A + J₁ᵀ f)`.
    fn refresh(&mut self, data: &Data) {
        let (n, q) = (self.n, self.q());
        let c_a: Vec<f64> = self.working.iter().map(|&k| data.c[k]).collect();
        let y1 = self.rt_solve(&c_a);
        let jtf = self.j.tr_mul(data.f);
        let mut y = DVector::zeros(n);
        for i in 0..q {
            y[i] = y1[i];
        }
        for i in q..n {
            y[i] = -jtf[i];
        }
        self.z = &self.j * &y;
        let rhs: Vec<f64> = (0..q).map(|i| -(y1[i] + jtf[i])).collect();
        self.lambda = self.r_solve(&rhs);
    }

    fn run(
        mut self,
        data: &Data,
        initial_active: &[usize],
        tol: &Tol,
    ) -> Result<QpSolution, SolverError> {
        let m_eq = data.m_eq();
        // Equalities first: always in the working set. One spanned by those before it
        // is consistent with them or makes the program infeasible (checked below).
        let mut spanned_eq = Vec::new();
        for k in (0..m_eq).filter(|&k| data.norm()[k] > 0.0) {
            let (d, spanned) = self.direction(data, k, tol);
            if spanned {
                spanned_eq.push(k);
            } else {
                self.add(k, d, 0.0);
            }
        }
        let mut seen = vec![false; data.rows()];
        for &i in initial_active {
            let k = m_eq + i;
            if seen[k] || data.norm()[k] == 0.0 {
                continue;
            }
            seen[k] = true;
            let (d, spanned) = self.direction(data, k, tol);
            if !spanned {
                self.add(k, d, 0.0);
            }
        }
        // Dual feasibility of the initial working set: drop the most negative multiplier
        // until none is negative.
        loop {
            self.refresh(data);
            let worst = (0..self.q())
                .filter(|&p| self.working[p] >= m_eq && self.lambda[p] < 0.0)
                .min_by(|&x, &y| self.lambda[x].total_cmp(&self.lambda[y]));
            match worst {
                Some(p) => self.remove(p),
                None => break,
            }
        }
        for &k in &spanned_eq {
            if (data.a().row(k).dot(&self.z.transpose()) - data.c[k]).abs() > tol.feasibility() {
                return Err(SolverError::Infeasible);
            }
        }
        let iterations = self.iterate(data, tol)?;
        Ok(self.solution(data, iterations))
    }

    /// Goldfarb–Idnani steps 1 and 2 from a dual feasible working set; returns the
    /// number of working-set changes.
    fn iterate(&mut self, data: &Data, tol: &Tol) -> Result<usize, SolverError> {
        let m_eq = data.m_eq();
        let n_rows = data.rows();
        let cap = iteration_cap(self.n, n_rows);
        let mut iterations = 0usize;
        loop {
            // Step 1: the most violated inequality row.
            let az = data.a() * &self.z;
            let mut chosen: Option<(usize, f64)> = None;
            for k in m_eq..n_rows {
                if self.in_working[k] || data.norm()[k] == 0.0 {
                    continue;
                }
                let s = az[k] - data.c[k];
                if s > tol.feasibility() && chosen.is_none_or(|(_, best)| s > best) {
                    chosen = Some((k, s));
                }
            }
            let Some((p, _)) = chosen else {
                return Ok(iterations);
            };
            // Step 2: raise p's multiplier until p holds, dropping rows on the way.
            let mut lambda_p = 0.0;
            loop {
                iterations += 1;
                if iterations > cap {
                    let s = data.a().row(p).dot(&self.z.transpose()) - data.c[p];
                    return Err(SolverError::Numerical {
                        status: format!(
                            "the dual active-set method reached its cap of {cap} iterations \
                             ({} variables, {n_rows} rows) while adding row {} (violated by \
                             {s:.3e}, {} rows in the working set)",
                            self.n,
                            p - m_eq,
                            self.q()
                        ),
                    });
                }
                let (d, spanned) = self.direction(data, p, tol);
                let q = self.q();
                let r = self.r_solve(&d.as_slice()[..q]);
                let s = data.a().row(p).dot(&self.z.transpose()) - data.c[p];
                let d2_sq = d.rows(q, self.n - q).norm_squared();
                // Partial step: the first inequality multiplier to reach zero.
                let mut partial: Option<(f64, usize)> = None;
                for (pos, &k) in self.working.iter().enumerate() {
                    if k < m_eq || r[pos] <= tol.zero_pivot() {
                        continue;
                    }
                    let t = self.lambda[pos].max(0.0) / r[pos];
                    if partial.is_none_or(|(best, _)| t < best) {
                        partial = Some((t, pos));
                    }
                }
                let step = match (spanned, partial) {
                    (true, None) => return Err(SolverError::Infeasible),
                    (true, Some((t1, pos))) => Step::Partial(t1, pos),
                    (false, Some((t1, pos))) if t1 < s / d2_sq => Step::Partial(t1, pos),
                    (false, _) => Step::Full(s / d2_sq),
                };
                let t = match step {
                    Step::Full(t) | Step::Partial(t, _) => t,
                };
                if !spanned {
                    // dz = -J₂ d₂.
                    let dz = self.j.columns(q, self.n - q) * d.rows(q, self.n - q);
                    self.z -= dz * t;
                }
                for (pos, l) in self.lambda.iter_mut().enumerate() {
                    *l -= t * r[pos];
                }
                lambda_p += t;
                match step {
                    Step::Full(_) => {
                        self.add(p, d, lambda_p);
                        self.refresh(data);
                        break;
                    }
                    Step::Partial(_, pos) => self.remove(pos),
                }
            }
        }
    }

    fn solution(&self, data: &Data, iterations: usize) -> QpSolution {
        let m_eq = data.m_eq();
        let mut duals = DVector::zeros(data.prepared.n_inequalities());
        let mut eq_duals = DVector::zeros(m_eq);
        let mut active = Vec::new();
        for (pos, &k) in self.working.iter().enumerate() {
            let v = self.lambda[pos] / data.norm()[k];
            if k < m_eq {
                eq_duals[k] = v;
            } else {
                duals[k - m_eq] = v.max(0.0);
                active.push(k - m_eq);
            }
        }
        active.sort_unstable();
        QpSolution {
            objective: 0.5 * self.z.dot(&(&data.prepared.h * &self.z)) + data.f.dot(&self.z),
            z: self.z.clone(),
            duals,
            eq_duals,
            active,
            iterations,
        }
    }
}

/// `problem` by Clarabel's interior-point method: an independent second solver, used to
/// cross-check the dual active-set method in tests. Only Clarabel's `Solved` counts.
/// An interior point has no exact working set: `active` lists the rows whose
/// multiplier exceeds their slack.
pub fn minimize_interior_point(
    problem: &QuadraticProgram,
    tol: &Tol,
) -> Result<QpSolution, SolverError> {
    // The same validation as the active-set method (shapes, finiteness, H definite).
    check_shapes(problem)?;
    let prepared = PreparedQp::new(&problem.h, &problem.g, &problem.e, tol)?;
    Data::new(&prepared, &problem.f, &problem.w, &problem.e_rhs, tol)?;
    let n = problem.f.len();
    let (m, m_eq) = (problem.g.nrows(), problem.e.nrows());
    // Rows [E; G]; with none, one empty row `0 <= 1` (Clarabel needs at least one).
    let empty = m + m_eq == 0;
    let columns: Vec<Vec<(usize, f64)>> = (0..n)
        .map(|j| {
            let eq = (0..m_eq).map(|i| (i, problem.e[(i, j)]));
            let ineq = (0..m).map(|i| (m_eq + i, problem.g[(i, j)]));
            eq.chain(ineq).filter(|&(_, v)| v != 0.0).collect()
        })
        .collect();
    let mut rhs: Vec<f64> = problem
        .e_rhs
        .iter()
        .chain(problem.w.iter())
        .copied()
        .collect();
    let mut cones = Vec::new();
    if m_eq > 0 {
        cones.push(Cone::Zero(m_eq));
    }
    if m > 0 {
        cones.push(Cone::Nonnegative(m));
    }
    if empty {
        rhs.push(1.0);
        cones.push(Cone::Nonnegative(1));
    }
    let program = ConicProgram {
        q: problem.f.iter().copied().collect(),
        columns,
        b: rhs,
        cones,
    };
    let quadratic = QuadraticTerm {
        columns: (0..n)
            .map(|j| {
                (0..=j)
                    .map(|i| (i, 0.5 * (problem.h[(i, j)] + problem.h[(j, i)])))
                    .filter(|&(_, v)| v != 0.0)
                    .collect()
            })
            .collect(),
    };
    let first = Settings {
        accuracy: tol.solver(),
        ktratio: Some(INTERIOR_POINT_KTRATIO),
        max_iter: None,
        equilibrate: true,
    };
    let sol = clarabel::solve_with_retry(&program, &quadratic, &first)?;
    let z = DVector::from_vec(sol.x);
    let duals = DVector::from_iterator(m, sol.z[m_eq..m_eq + m].iter().map(|v| v.max(0.0)));
    let slack = &problem.w - &problem.g * &z;
    let active = (0..m).filter(|&i| duals[i] > slack[i]).collect();
    Ok(QpSolution {
        objective: problem.objective(&z),
        z,
        duals,
        eq_duals: DVector::from_iterator(m_eq, sol.z[..m_eq].iter().copied()),
        active,
        iterations: sol.iterations as usize,
    })
}
