//! Semidefinite programs (linear matrix inequalities), solved by Clarabel through
//! `super::clarabel`.
//!
//! A design problem is written the way the book writes it: declare matrix variables
//! ([`Sdp::symmetric`] for P, [`Sdp::matrix`] for Y), combine them into affine matrix
//! expressions ([`Affine`]: products with constant matrices, transposes, sums, block
//! matrices), and state
//!
//! ```text
//! maximize / minimize  c·x   s.t.  linear inequalities, equalities,
//!                                  LMIs  M0 + Σ x_k M_k ⪰ 0  (several, any size)
//! ```
//!
//! optionally with a `log det` term of one symmetric variable in the objective. Each LMI
//! becomes one PSD-triangle cone of Clarabel (the upper triangle column by column,
//! off-diagonal entries scaled by √2, so that the cone inner product is the trace inner
//! product); `log det P` uses the standard exponential-cone reformulation
//! `[P Z; Zᵀ diag(Z)] ⪰ 0`, `Z` lower triangular, `t_i <= log Z_ii`.
//!
//! Only Clarabel's `Solved` counts as success, unless [`Sdp::accept_reduced_accuracy`]
//! lets `AlmostSolved` through (the caller then checks the point itself).

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};

use super::clarabel::{self, Cone, ConicProgram, Settings};
use super::SolverError;

use crate::Tol;

/// Iteration cap of the interior-point method for SDPs (Clarabel's default is 200; the
/// book's design problems need 10–40).
const SDP_MAX_ITER: u32 = 400;

/// An affine matrix expression `C + Σ_k x_k M_k` in the scalar variables `x` of one
/// [`Sdp`]. Terms are stored sparsely by variable index.
#[derive(Debug, Clone, PartialEq)]
pub struct Affine {
    constant: DMatrix<f64>,
    terms: BTreeMap<usize, DMatrix<f64>>,
}

impl Affine {
    /// A constant matrix.
    pub fn constant(m: DMatrix<f64>) -> Self {
        Affine {
            constant: m,
            terms: BTreeMap::new(),
        }
    }

    /// The r×c zero matrix.
    pub fn zeros(r: usize, c: usize) -> Self {
        Self::constant(DMatrix::zeros(r, c))
    }

    /// The n×n identity.
    pub fn identity(n: usize) -> Self {
        Self::constant(DMatrix::identity(n, n))
    }

    /// A 1×1 constant.
    pub fn scalar(v: f64) -> Self {
        Self::constant(DMatrix::from_element(1, 1, v))
    }

    /// Rows of the expression's matrix.
    pub fn nrows(&self) -> usize {
        self.constant.nrows()
    }

    /// Columns of the expression's matrix.
    pub fn ncols(&self) -> usize {
        self.constant.ncols()
    }

    /// `M · self`.
    pub fn lmul(&self, m: &DMatrix<f64>) -> Self {
        assert_eq!(m.ncols(), self.nrows(), "bug in icgen: lmul shape mismatch");
        self.map(|t| m * t)
    }

    /// `self · M`.
    pub fn rmul(&self, m: &DMatrix<f64>) -> Self {
        assert_eq!(self.ncols(), m.nrows(), "bug in icgen: rmul shape mismatch");
        self.map(|t| t * m)
    }

    /// `s · self`.
    pub fn scale(&self, s: f64) -> Self {
        self.map(|t| t * s)
    }

    /// `s · M` for a 1×1 expression `s` and a constant matrix `M`.
    pub fn times(&self, m: &DMatrix<f64>) -> Self {
        assert_eq!(
            (self.nrows(), self.ncols()),
            (1, 1),
            "bug in icgen: times needs a scalar expression"
        );
        self.map(|t| m * t[(0, 0)])
    }

    /// `selfᵀ`.
    pub fn transpose(&self) -> Self {
        self.map(|t| t.transpose())
    }

    /// `self + other`.
    pub fn add(&self, other: &Affine) -> Self {
        assert_eq!(
            (self.nrows(), self.ncols()),
            (other.nrows(), other.ncols()),
            "bug in icgen: add shape mismatch"
        );
        let mut out = self.clone();
        out.constant += &other.constant;
        for (&k, t) in &other.terms {
            match out.terms.get_mut(&k) {
                Some(s) => *s += t,
                None => {
                    out.terms.insert(k, t.clone());
                }
            }
        }
        out
    }

    /// `self - other`.
    pub fn sub(&self, other: &Affine) -> Self {
        self.add(&other.scale(-1.0))
    }

    /// The trace, a 1×1 expression.
    pub fn trace(&self) -> Self {
        assert_eq!(
            self.nrows(),
            self.ncols(),
            "bug in icgen: trace of non-square"
        );
        self.map(|t| DMatrix::from_element(1, 1, t.trace()))
    }

    /// Entry (i, j) as a 1×1 expression.
    pub fn entry(&self, i: usize, j: usize) -> Self {
        self.map(|t| DMatrix::from_element(1, 1, t[(i, j)]))
    }

    /// Row i as a 1×c expression.
    pub fn row(&self, i: usize) -> Self {
        self.map(|t| t.rows(i, 1).into_owned())
    }

    /// The block matrix `[[B00, B01, …], [B10, …], …]`; every block of a block row has
    /// the same number of rows, every block of a block column the same number of columns.
    pub fn block(rows: &[Vec<Affine>]) -> Self {
        let heights: Vec<usize> = rows.iter().map(|r| r[0].nrows()).collect();
        let widths: Vec<usize> = rows[0].iter().map(Affine::ncols).collect();
        let (h, w) = (heights.iter().sum(), widths.iter().sum());
        let mut out = Affine::zeros(h, w);
        let mut r0 = 0;
        for (bi, row) in rows.iter().enumerate() {
            assert_eq!(row.len(), widths.len(), "bug in icgen: ragged block matrix");
            let mut c0 = 0;
            for (bj, blk) in row.iter().enumerate() {
                assert_eq!(
                    (blk.nrows(), blk.ncols()),
                    (heights[bi], widths[bj]),
                    "bug in icgen: block ({bi}, {bj}) has the wrong shape"
                );
                out.constant
                    .view_mut((r0, c0), (heights[bi], widths[bj]))
                    .copy_from(&blk.constant);
                for (&k, t) in &blk.terms {
                    out.terms
                        .entry(k)
                        .or_insert_with(|| DMatrix::zeros(h, w))
                        .view_mut((r0, c0), (heights[bi], widths[bj]))
                        .copy_from(t);
                }
                c0 += widths[bj];
            }
            r0 += heights[bi];
        }
        out
    }

    /// The value at the scalar variables `x`.
    pub fn value(&self, x: &DVector<f64>) -> DMatrix<f64> {
        let mut v = self.constant.clone();
        for (&k, t) in &self.terms {
            v += t * x[k];
        }
        v
    }

    fn map(&self, f: impl Fn(&DMatrix<f64>) -> DMatrix<f64>) -> Self {
        Affine {
            constant: f(&self.constant),
            terms: self.terms.iter().map(|(&k, t)| (k, f(t))).collect(),
        }
    }
}

/// A symmetric n×n matrix variable: n(n+1)/2 scalars, the upper triangle row by row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SymVar {
    offset: usize,
    n: usize,
}

impl SymVar {
    fn index(&self, i: usize, j: usize) -> usize {
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        // Rows 0..i of the upper triangle hold n + (n-1) + … + (n-i+1) entries.
        self.offset + i * self.n - i * (i + 1) / 2 + j
    }

    /// The variable as an n×n affine expression.
    pub fn expr(&self) -> Affine {
        let mut out = Affine::zeros(self.n, self.n);
        for i in 0..self.n {
            for j in i..self.n {
                let mut t = DMatrix::zeros(self.n, self.n);
                t[(i, j)] = 1.0;
                t[(j, i)] = 1.0;
                out.terms.insert(self.index(i, j), t);
            }
        }
        out
    }

    /// The matrix at the scalar variables `x`.
    pub fn value(&self, x: &DVector<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(self.n, self.n, |i, j| x[self.index(i, j)])
    }

    /// Writes the (symmetric part of) `m` into the scalar variables `x`.
    pub fn assign(&self, m: &DMatrix<f64>, x: &mut DVector<f64>) {
        for i in 0..self.n {
            for j in i..self.n {
                x[self.index(i, j)] = 0.5 * (m[(i, j)] + m[(j, i)]);
            }
        }
    }

    /// The side n of the n×n matrix (it has n(n+1)/2 scalar variables).
    pub fn dim(&self) -> usize {
        self.n
    }
}

/// A general r×c matrix variable: r·c scalars, row by row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MatVar {
    offset: usize,
    r: usize,
    c: usize,
}

impl MatVar {
    fn index(&self, i: usize, j: usize) -> usize {
        self.offset + i * self.c + j
    }

    /// The variable as an r×c affine expression.
    pub fn expr(&self) -> Affine {
        let mut out = Affine::zeros(self.r, self.c);
        for i in 0..self.r {
            for j in 0..self.c {
                let mut t = DMatrix::zeros(self.r, self.c);
                t[(i, j)] = 1.0;
                out.terms.insert(self.index(i, j), t);
            }
        }
        out
    }

    /// The matrix at the scalar variables `x`.
    pub fn value(&self, x: &DVector<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(self.r, self.c, |i, j| x[self.index(i, j)])
    }

    /// Writes `m` into the scalar variables `x`.
    pub fn assign(&self, m: &DMatrix<f64>, x: &mut DVector<f64>) {
        for i in 0..self.r {
            for j in 0..self.c {
                x[self.index(i, j)] = m[(i, j)];
            }
        }
    }
}

/// Objective sense.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// Find the smallest value of the objective.
    Minimize,
    /// Find the largest value of the objective (the only sense with a `log det` term,
    /// see [`Sdp::maximize_with_log_det`]).
    Maximize,
}

/// An optimal point of a semidefinite program.
#[derive(Debug, Clone)]
pub struct SdpSolution {
    /// The scalar variables (read matrices with [`SymVar::value`], [`MatVar::value`],
    /// [`Affine::value`]).
    pub x: DVector<f64>,
    /// The objective at `x`, with the sign of the stated sense (including the log det
    /// term when there is one).
    pub objective: f64,
    /// Clarabel stopped with `AlmostSolved` (only possible after
    /// [`Sdp::accept_reduced_accuracy`]): the caller must verify the point itself.
    pub reduced_accuracy: bool,
}

/// A semidefinite program under construction.
#[derive(Debug, Clone, Default)]
pub struct Sdp {
    n_vars: usize,
    /// `expr >= 0` entrywise.
    nonneg: Vec<Affine>,
    /// `expr = 0` entrywise.
    zero: Vec<Affine>,
    /// `expr ⪰ 0` (symmetric).
    lmis: Vec<Affine>,
    /// Return `AlmostSolved` answers as solutions (flagged) instead of errors.
    accept_reduced_accuracy: bool,
}

impl Sdp {
    /// A program with no variables and no constraints; `AlmostSolved` is an error.
    pub fn new() -> Self {
        Self::default()
    }

    /// Accept Clarabel's `AlmostSolved` (reduced accuracy) as a solution, flagged in
    /// [`SdpSolution::reduced_accuracy`]. Only for callers that verify the returned
    /// point themselves (e.g. with [`Sdp::margin`]); otherwise it is an error.
    pub fn accept_reduced_accuracy(&mut self, accept: bool) {
        self.accept_reduced_accuracy = accept;
    }

    /// Number of scalar variables declared so far.
    pub fn n_vars(&self) -> usize {
        self.n_vars
    }

    /// A new scalar variable, as a 1×1 expression.
    pub fn scalar(&mut self) -> Affine {
        let v = MatVar {
            offset: self.n_vars,
            r: 1,
            c: 1,
        };
        self.n_vars += 1;
        v.expr()
    }

    /// A new symmetric n×n matrix variable.
    pub fn symmetric(&mut self, n: usize) -> SymVar {
        let v = SymVar {
            offset: self.n_vars,
            n,
        };
        self.n_vars += n * (n + 1) / 2;
        v
    }

    /// A new general r×c matrix variable.
    pub fn matrix(&mut self, r: usize, c: usize) -> MatVar {
        let v = MatVar {
            offset: self.n_vars,
            r,
            c,
        };
        self.n_vars += r * c;
        v
    }

    /// `expr >= 0`, entrywise.
    pub fn nonneg(&mut self, expr: Affine) {
        self.nonneg.push(expr);
    }

    /// `lhs <= rhs`, entrywise.
    pub fn leq(&mut self, lhs: &Affine, rhs: &Affine) {
        self.nonneg.push(rhs.sub(lhs));
    }

    /// `lhs = rhs`, entrywise.
    pub fn eq(&mut self, lhs: &Affine, rhs: &Affine) {
        self.zero.push(lhs.sub(rhs));
    }

    /// The linear matrix inequality `expr ⪰ 0`; `expr` must be square and symmetric
    /// (checked when solving).
    pub fn psd(&mut self, expr: Affine) {
        assert_eq!(expr.nrows(), expr.ncols(), "bug in icgen: non-square LMI");
        self.lmis.push(expr);
    }

    /// The smallest constraint margin at `x`: the minimum over the smallest eigenvalue
    /// of every LMI, the slack of every inequality and minus the violation of every
    /// equality. Non-negative (up to rounding) exactly when `x` is feasible.
    pub fn margin(&self, x: &DVector<f64>) -> f64 {
        let mut m = f64::INFINITY;
        for l in &self.lmis {
            let v = l.value(x);
            let v = (&v + v.transpose()) * 0.5;
            m = m.min(v.symmetric_eigenvalues().min());
        }
        for e in &self.nonneg {
            m = m.min(e.value(x).min());
        }
        for e in &self.zero {
            m = m.min(-e.value(x).abs().max());
        }
        m
    }

    /// Like [`Sdp::margin`], but each constraint's margin is divided by the size of its
    /// value (largest absolute entry, at least 1), so that it can be compared with a
    /// relative tolerance.
    pub fn relative_margin(&self, x: &DVector<f64>) -> f64 {
        let rel = |v: &DMatrix<f64>, margin: f64| margin / v.amax().max(1.0);
        let mut m = f64::INFINITY;
        for l in &self.lmis {
            let v = l.value(x);
            let v = (&v + v.transpose()) * 0.5;
            m = m.min(rel(&v, v.symmetric_eigenvalues().min()));
        }
        for e in &self.nonneg {
            let v = e.value(x);
            m = m.min(rel(&v, v.min()));
        }
        for e in &self.zero {
            let v = e.value(x);
            m = m.min(rel(&v, -v.abs().max()));
        }
        m
    }

    /// Optimises the linear objective `objective` (a 1×1 expression).
    pub fn solve(
        &self,
        sense: Sense,
        objective: &Affine,
        tol: &Tol,
    ) -> Result<SdpSolution, SolverError> {
        self.solve_with_log_det(sense, objective, None, tol)
    }

    /// Maximises `objective + log det(P)` (P must be a variable of this program).
    pub fn maximize_with_log_det(
        &self,
        objective: &Affine,
        p: &SymVar,
        tol: &Tol,
    ) -> Result<SdpSolution, SolverError> {
        self.solve_with_log_det(Sense::Maximize, objective, Some(p), tol)
    }

    fn solve_with_log_det(
        &self,
        sense: Sense,
        objective: &Affine,
        log_det: Option<&SymVar>,
        tol: &Tol,
    ) -> Result<SdpSolution, SolverError> {
        if (objective.nrows(), objective.ncols()) != (1, 1) {
            return Err(SolverError::BadData(
                "the objective must be a scalar".into(),
            ));
        }
        let mut prog = self.clone();
        // log det P >= Σ t_i via [P Z; Zᵀ diag(Z)] ⪰ 0, Z lower triangular, t_i <= log Z_ii.
        let mut exp_cones: Vec<(usize, usize)> = Vec::new();
        let mut obj = objective.clone();
        if let Some(p) = log_det {
            let n = p.dim();
            let mut z = Affine::zeros(n, n);
            let mut zdiag = Affine::zeros(n, n);
            for i in 0..n {
                for j in 0..=i {
                    let k = prog.n_vars;
                    prog.n_vars += 1;
                    let mut e = DMatrix::zeros(n, n);
                    e[(i, j)] = 1.0;
                    if i == j {
                        zdiag.terms.insert(k, e.clone());
                        let t = prog.n_vars;
                        prog.n_vars += 1;
                        exp_cones.push((t, k));
                        obj.terms.insert(t, DMatrix::from_element(1, 1, 1.0));
                    }
                    z.terms.insert(k, e);
                }
            }
            prog.psd(Affine::block(&[
                vec![p.expr(), z.clone()],
                vec![z.transpose(), zdiag],
            ]));
        }
        let sign = match sense {
            Sense::Minimize => 1.0,
            Sense::Maximize => -1.0,
        };
        let n = prog.n_vars;
        let mut q = vec![0.0; n];
        for (&k, t) in &obj.terms {
            q[k] = sign * t[(0, 0)];
        }

        // Rows in cone order: equalities, inequalities, exponential cones, PSD cones.
        // Each row is s_r = b_r - A_r x with s in the cone; for an affine expression
        // C + Σ x_k M_k that means b_r = C_r and A_{r,k} = -(M_k)_r.
        let mut rows_b: Vec<f64> = Vec::new();
        let mut cols: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        let mut cones = Vec::new();
        for (list, is_eq) in [(&prog.zero, true), (&prog.nonneg, false)] {
            let start = rows_b.len();
            for e in list {
                for j in 0..e.ncols() {
                    for i in 0..e.nrows() {
                        push_entry(&mut rows_b, &mut cols, e, i, j, 1.0);
                    }
                }
            }
            let cnt = rows_b.len() - start;
            if cnt > 0 {
                cones.push(if is_eq {
                    Cone::Zero(cnt)
                } else {
                    Cone::Nonnegative(cnt)
                });
            }
        }
        for &(t, z) in &exp_cones {
            // (t, 1, z) in K_exp = {(a, b, c) : b > 0, b exp(a / b) <= c}.
            let r = rows_b.len();
            rows_b.extend([0.0, 1.0, 0.0]);
            cols[t].push((r, -1.0));
            cols[z].push((r + 2, -1.0));
            cones.push(Cone::Exponential);
        }
        let sqrt2 = std::f64::consts::SQRT_2;
        for (li, l) in prog.lmis.iter().enumerate() {
            check_symmetric(l, li, tol)?;
            let d = l.nrows();
            for j in 0..d {
                for i in 0..=j {
                    let s = if i == j { 1.0 } else { sqrt2 };
                    push_entry(&mut rows_b, &mut cols, l, i, j, s);
                }
            }
            cones.push(Cone::PsdTriangle(d));
        }
        let all = q
            .iter()
            .chain(rows_b.iter())
            .chain(cols.iter().flatten().map(|(_, v)| v));
        if let Some(v) = all.into_iter().find(|v| !v.is_finite()) {
            return Err(SolverError::BadData(format!("non-finite coefficient {v}")));
        }
        if rows_b.is_empty() {
            return Err(SolverError::BadData("no constraints".into()));
        }
        let program = ConicProgram {
            q,
            columns: cols,
            b: rows_b,
            cones,
        };
        let settings = Settings {
            accuracy: tol.sdp(),
            ktratio: None,
            max_iter: Some(SDP_MAX_ITER),
            equilibrate: true,
        };
        let sol = clarabel::solve(&program, &settings, self.accept_reduced_accuracy)?;
        let x = DVector::from_vec(sol.x);
        let mut objective = objective.value(&x)[(0, 0)];
        if let Some(p) = log_det {
            // The exact log det rather than its lower bound Σ t_i.
            let eig = p.value(&x).symmetric_eigenvalues();
            objective += eig.iter().map(|v| v.ln()).sum::<f64>();
        }
        Ok(SdpSolution {
            x: x.rows(0, self.n_vars).into_owned(),
            objective,
            reduced_accuracy: sol.reduced_accuracy,
        })
    }
}

/// Appends the row of entry (i, j) of `e`, scaled by `s`, to `b` and to the columns of A.
fn push_entry(
    rows_b: &mut Vec<f64>,
    cols: &mut [Vec<(usize, f64)>],
    e: &Affine,
    i: usize,
    j: usize,
    s: f64,
) {
    let r = rows_b.len();
    rows_b.push(s * e.constant[(i, j)]);
    for (&k, t) in &e.terms {
        let v = t[(i, j)];
        if v != 0.0 {
            cols[k].push((r, -s * v));
        }
    }
}

fn check_symmetric(l: &Affine, index: usize, tol: &Tol) -> Result<(), SolverError> {
    let asym = |m: &DMatrix<f64>| {
        let scale = m.amax().max(1.0);
        (m - m.transpose()).amax() / scale
    };
    let worst = l
        .terms
        .values()
        .chain(std::iter::once(&l.constant))
        .map(asym)
        .fold(0.0, f64::max);
    if worst > tol.zero_pivot() {
        return Err(SolverError::BadData(format!(
            "LMI {index} is not symmetric (relative asymmetry {worst:e})"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    fn tol() -> Tol {
        Tol::default()
    }

    #[test]
    fn off_diagonal_bound_of_a_2x2_lmi() {
        // max x s.t. [1 x; x 1] ⪰ 0 gives x = 1.
        let mut sdp = Sdp::new();
        let x = sdp.scalar();
        sdp.psd(Affine::block(&[
            vec![Affine::scalar(1.0), x.clone()],
            vec![x.clone(), Affine::scalar(1.0)],
        ]));
        let s = sdp.solve(Sense::Maximize, &x, &tol()).unwrap();
        assert!((s.objective - 1.0).abs() < 1e-6, "{}", s.objective);
    }

    #[test]
    fn largest_eigenvalue_of_a_3x3_matrix() {
        // min t s.t. t I - M ⪰ 0 gives t = λ_max(M): exercises the triangle order and
        // the √2 scaling of every off-diagonal position.
        let m = dmatrix![2.0, -1.0, 0.5; -1.0, 3.0, 0.25; 0.5, 0.25, 1.0];
        let mut sdp = Sdp::new();
        let t = sdp.scalar();
        sdp.psd(
            t.times(&DMatrix::identity(3, 3))
                .sub(&Affine::constant(m.clone())),
        );
        let s = sdp.solve(Sense::Minimize, &t, &tol()).unwrap();
        let want = m.symmetric_eigenvalues().max();
        assert!(
            (s.objective - want).abs() < 1e-6,
            "{} vs {want}",
            s.objective
        );
    }

    #[test]
    fn symmetric_and_matrix_variables_round_trip() {
        let mut sdp = Sdp::new();
        let _ = sdp.scalar();
        let p = sdp.symmetric(3);
        let y = sdp.matrix(2, 3);
        assert_eq!(sdp.n_vars(), 1 + 6 + 6);
        let pm = dmatrix![1.0, 2.0, 3.0; 2.0, 4.0, 5.0; 3.0, 5.0, 6.0];
        let ym = dmatrix![1.0, 2.0, 3.0; 4.0, 5.0, 6.0];
        let mut x = DVector::zeros(sdp.n_vars());
        p.assign(&pm, &mut x);
        y.assign(&ym, &mut x);
        assert_eq!(p.value(&x), pm);
        assert_eq!(p.expr().value(&x), pm);
        assert_eq!(y.expr().value(&x), ym);
        // Every scalar of P is used exactly once.
        let mut seen: Vec<usize> = (0..3)
            .flat_map(|i| (i..3).map(move |j| (i, j)))
            .map(|(i, j)| p.index(i, j))
            .collect();
        seen.sort();
        assert_eq!(seen, (1..7).collect::<Vec<_>>());
    }

    #[test]
    fn log_det_under_a_trace_budget_is_a_multiple_of_the_identity() {
        // max log det P s.t. trace P <= 3, P 2×2: P = 1.5 I.
        let mut sdp = Sdp::new();
        let p = sdp.symmetric(2);
        sdp.leq(&p.expr().trace(), &Affine::scalar(3.0));
        let s = sdp
            .maximize_with_log_det(&Affine::scalar(0.0), &p, &tol())
            .unwrap();
        let v = p.value(&s.x);
        assert!((&v - DMatrix::identity(2, 2) * 1.5).amax() < 1e-5, "{v}");
        assert!((s.objective - 2.0 * 1.5f64.ln()).abs() < 1e-5);
    }

    #[test]
    fn statuses_map_to_errors() {
        let mut sdp = Sdp::new();
        let x = sdp.scalar();
        sdp.psd(Affine::block(&[
            vec![Affine::scalar(-1.0), Affine::scalar(0.0)],
            vec![Affine::scalar(0.0), x.clone()],
        ]));
        assert_eq!(
            sdp.solve(Sense::Maximize, &x, &tol()).unwrap_err(),
            SolverError::Infeasible
        );
        let mut sdp = Sdp::new();
        let x = sdp.scalar();
        sdp.psd(x.clone());
        assert_eq!(
            sdp.solve(Sense::Maximize, &x, &tol()).unwrap_err(),
            SolverError::Unbounded
        );
        let mut sdp = Sdp::new();
        let x = sdp.scalar();
        let mut asym = Affine::zeros(2, 2);
        asym = asym.add(&Affine::constant(dmatrix![1.0, 1.0; 0.0, 1.0]));
        sdp.psd(asym);
        assert!(matches!(
            sdp.solve(Sense::Maximize, &x, &tol()),
            Err(SolverError::BadData(_))
        ));
    }

    #[test]
    fn equalities_and_margin() {
        // max x + y s.t. x = 2 y, [1 x; x 4] ⪰ 0 (|x| <= 2): x = 2, y = 1.
        let mut sdp = Sdp::new();
        let x = sdp.scalar();
        let y = sdp.scalar();
        sdp.eq(&x, &y.scale(2.0));
        sdp.psd(Affine::block(&[
            vec![Affine::scalar(1.0), x.clone()],
            vec![x.clone(), Affine::scalar(4.0)],
        ]));
        let s = sdp.solve(Sense::Maximize, &x.add(&y), &tol()).unwrap();
        assert!((s.objective - 3.0).abs() < 1e-6);
        assert!(sdp.margin(&s.x) > -1e-7);
        assert!(sdp.margin(&DVector::from_vec(vec![3.0, 1.5])) < 0.0);
    }
}
