//! `maximize d·x s.t. F x <= g` for many objectives `d` over a row set that only grows,
//! warm-started from the previous optimal vertex.
//!
//! Clarkson's redundancy removal asks this question once per input row, always over the
//! rows proven to be facets so far: after Fourier–Motzkin elimination that can be
//! 10^5 questions about one polytope with a few hundred facets. Solving each from scratch
//! (phase 1 and all) costs dozens of pivots over all rows; walking from the last
//! optimal vertex usually takes a few. The state is one vertex: `n` linearly
//! independent rows held with equality (the basis).
//!
//! - A new objective keeps the vertex feasible: the primal simplex method walks along
//!   edges until the multipliers `y` of the basis rows (`F_Bᵀ y = d`) are non-negative,
//!   or finds an unbounded edge.
//! - A new row that cuts off the vertex keeps the basis optimal for the objective it was
//!   optimal for (dual feasible): the dual simplex method restores feasibility.
//! - Otherwise (no vertex yet, or a cut vertex that was not optimal) a vertex is built
//!   from the interior point by moving along the objective, projected onto the null space
//!   of the rows hit so far, until `n` rows are tight.
//!
//! Every pivot solves the `n×n` basis system afresh, so no error accumulates. The sets
//! this serves are very degenerate (many rows through one vertex, nearly parallel
//! facets), so the ratio test is Harris's: among the rows that block the edge within
//! the feasibility tolerance it takes the one most across the edge, which keeps the
//! basis well conditioned; a basis that is nearly singular anyway is refused (an error
//! the caller answers with the from-scratch solver). Dantzig's rule (steepest edge) is
//! replaced by Bland's after a run of degenerate pivots, which cannot cycle.

use nalgebra::{DMatrix, DVector};

use super::SolverError;
use crate::tol::DEGENERATE_RUN_BEFORE_BLAND;
use crate::Tol;

/// What one `maximize` call found.
#[derive(Debug, Clone)]
pub(crate) enum Outcome {
    /// An optimal vertex and the objective value there.
    Optimal { x: DVector<f64>, value: f64 },
    /// A ray from a feasible point along which the objective grows without bound
    /// (`F e <= 0` up to the zero-pivot tolerance, `d·e > 0`).
    Unbounded { direction: DVector<f64> },
    /// The rows leave a line `{z + t e}` free (`F e = 0`) and the objective is constant
    /// along it, so there is no vertex to report.
    Line { direction: DVector<f64> },
}

/// Rows `F x <= g` (unit norm, in insertion order), a strictly interior point, and the
/// current vertex.
pub(crate) struct GrowingLp {
    n: usize,
    /// Row-major `F`.
    f: Vec<f64>,
    g: Vec<f64>,
    interior: DVector<f64>,
    /// Row indices of the current vertex's basis, if there is one.
    basis: Option<Vec<usize>>,
    /// The objective for which `basis` was last proven optimal (dual feasible).
    optimal_for: Option<DVector<f64>>,
    /// Rows `0..checked` are known to hold at the current vertex.
    checked: usize,
}

/// The current vertex: the basis rows, the inverse of their matrix and the point.
struct Vertex {
    basis: Vec<usize>,
    inverse: DMatrix<f64>,
    x: DVector<f64>,
}

impl GrowingLp {
    /// An empty row set in R^n; `interior` must satisfy every row that will be added
    /// with a positive margin.
    pub(crate) fn new(interior: DVector<f64>) -> Self {
        GrowingLp {
            n: interior.len(),
            f: Vec::new(),
            g: Vec::new(),
            interior,
            basis: None,
            optimal_for: None,
            checked: 0,
        }
    }

    pub(crate) fn n_rows(&self) -> usize {
        self.g.len()
    }

    /// Adds the row `a·x <= b`.
    pub(crate) fn add_row(&mut self, a: &DVector<f64>, b: f64) {
        debug_assert_eq!(a.len(), self.n);
        self.f.extend(a.iter());
        self.g.push(b);
    }

    fn row(&self, j: usize) -> &[f64] {
        &self.f[j * self.n..(j + 1) * self.n]
    }

    fn dot_row(&self, j: usize, v: &DVector<f64>) -> f64 {
        self.row(j).iter().zip(v.iter()).map(|(p, q)| p * q).sum()
    }

    /// Rounding in `F_j·x` grows with the size of `x`: the scale below which a
    /// violation or a slack counts as zero.
    fn noise(&self, x: &DVector<f64>, tol: &Tol) -> f64 {
        tol.zero_pivot() * (1.0 + x.amax())
    }

    /// `maximize d·x` over the rows added so far.
    pub(crate) fn maximize(&mut self, d: &DVector<f64>, tol: &Tol) -> Result<Outcome, SolverError> {
        let result = self.maximize_once(d, tol);
        if result.is_err() {
            // Start the next call afresh rather than from a doubtful basis.
            self.basis = None;
            self.optimal_for = None;
        }
        result
    }

    fn maximize_once(&mut self, d: &DVector<f64>, tol: &Tol) -> Result<Outcome, SolverError> {
        let mut vertex = match self.basis.take() {
            Some(basis) => self.factor(basis, tol)?,
            None => None,
        };
        if let Some(v) = vertex.take() {
            if self.most_violated(&v.x, self.checked, tol).is_none() {
                vertex = Some(v);
            } else if let Some(previous) = self.optimal_for.clone() {
                // The basis was optimal for `previous`; the dual simplex method keeps it
                // so while it restores feasibility.
                vertex = self.dual_simplex(v, &previous, tol)?;
            }
        }
        self.optimal_for = None;
        let vertex = match vertex {
            Some(v) => v,
            None => match self.vertex_from_interior(d, tol)? {
                Ok(v) => v,
                Err(outcome) => return Ok(outcome),
            },
        };
        self.primal_simplex(vertex, d, tol)
    }

    /// Inverts the basis matrix and solves for its vertex; `None` when it is singular or
    /// so badly conditioned that the vertex would be mostly rounding error.
    fn factor(&self, basis: Vec<usize>, tol: &Tol) -> Result<Option<Vertex>, SolverError> {
        let n = self.n;
        let m = DMatrix::from_fn(n, n, |i, k| self.f[basis[i] * n + k]);
        let Some(inverse) = m.try_inverse() else {
            return Ok(None);
        };
        // Unit rows give a basis matrix of norm at most sqrt(n), so the size of the
        // inverse is the condition number up to that factor.
        let size = inverse.amax();
        if size.is_nan() || size * tol.zero_pivot() >= 1.0 {
            return Ok(None);
        }
        let g_b = DVector::from_iterator(n, basis.iter().map(|&j| self.g[j]));
        let x = &inverse * g_b;
        if x.iter().any(|v| !v.is_finite()) {
            return Err(SolverError::Numerical {
                status: "non-finite vertex in the warm-started simplex".into(),
            });
        }
        Ok(Some(Vertex { basis, inverse, x }))
    }

    /// The row from `from` on that `x` violates most, if any violation exceeds rounding.
    fn most_violated(&self, x: &DVector<f64>, from: usize, tol: &Tol) -> Option<usize> {
        let noise = self.noise(x, tol);
        let mut worst: Option<(usize, f64)> = None;
        for j in from..self.n_rows() {
            let v = self.dot_row(j, x) - self.g[j];
            if v > noise && worst.is_none_or(|(_, w)| v > w) {
                worst = Some((j, v));
            }
        }
        worst.map(|(j, _)| j)
    }

    /// Dual simplex method from a basis that is optimal for `d` but whose vertex
    /// violates rows. `None` if it gives up (then a vertex is rebuilt from the interior).
    fn dual_simplex(
        &self,
        mut v: Vertex,
        d: &DVector<f64>,
        tol: &Tol,
    ) -> Result<Option<Vertex>, SolverError> {
        let max_pivots = 10 * (self.n_rows() + self.n) + 100;
        for _ in 0..max_pivots {
            let Some(r) = self.most_violated(&v.x, 0, tol) else {
                return Ok(Some(v));
            };
            let y = v.inverse.transpose() * d;
            // Row r enters; it is F_r = Σ w_k F_{B_k}. The leaving row keeps y >= 0:
            // smallest y_k / w_k over w_k > 0 (ties: smallest row index).
            let f_r = DVector::from_column_slice(self.row(r));
            let w = v.inverse.transpose() * f_r;
            let pivot_floor = tol.zero_pivot() * w.amax();
            let mut leave: Option<(usize, f64)> = None;
            for k in 0..self.n {
                if w[k] > pivot_floor {
                    let ratio = y[k].max(0.0) / w[k];
                    let better = match leave {
                        None => true,
                        Some((lk, best)) => {
                            ratio < best - tol.zero_pivot()
                                || (ratio <= best + tol.zero_pivot() && v.basis[k] < v.basis[lk])
                        }
                    };
                    if better {
                        leave = Some((k, ratio));
                    }
                }
            }
            let Some((k, _)) = leave else {
                return Ok(None);
            };
            let mut basis = v.basis;
            basis[k] = r;
            match self.factor(basis, tol)? {
                Some(next) => v = next,
                None => return Ok(None),
            }
        }
        Ok(None)
    }

    /// Builds a vertex from the interior point: move along the objective projected onto
    /// the null space of the rows hit so far (or along another null-space direction
    /// when the objective has no component left there) until `n` rows are tight.
    fn vertex_from_interior(
        &self,
        d: &DVector<f64>,
        tol: &Tol,
    ) -> Result<Result<Vertex, Outcome>, SolverError> {
        let n = self.n;
        let mut z = self.interior.clone();
        let mut tight: Vec<usize> = Vec::with_capacity(n);
        // Orthonormal basis of the span of the tight rows.
        let mut span: Vec<DVector<f64>> = Vec::with_capacity(n);
        let project = |v: &DVector<f64>, span: &[DVector<f64>]| {
            let mut p = v.clone();
            for q in span {
                let c = q.dot(&p);
                p -= q * c;
            }
            p
        };
        while tight.len() < n {
            let p = project(d, &span);
            let along_objective = p.norm() > tol.zero_pivot() * (1.0 + d.norm());
            let dir = if along_objective {
                p
            } else {
                // The objective is constant on the null space: any direction in it will
                // do; take the projected unit vector that survives best.
                (0..n)
                    .map(|k| project(&DVector::from_fn(n, |i, _| f64::from(i == k)), &span))
                    .max_by(|a, b| a.norm().total_cmp(&b.norm()))
                    .expect("bug in icgen: a vertex search in R^0")
            };
            let dir = &dir / dir.norm();
            let hit = self
                .first_hit(&z, &dir, &tight, tol)
                .map(|h| (h, dir.clone()))
                .or_else(|| {
                    if along_objective {
                        None
                    } else {
                        let back = -&dir;
                        self.first_hit(&z, &back, &tight, tol).map(|h| (h, back))
                    }
                });
            let Some(((j, t), dir)) = hit else {
                return Ok(Err(if along_objective {
                    Outcome::Unbounded { direction: dir }
                } else {
                    Outcome::Line { direction: dir }
                }));
            };
            z += &dir * t;
            let mut q = project(&DVector::from_column_slice(self.row(j)), &span);
            let norm = q.norm();
            if norm <= tol.zero_pivot() {
                return Err(SolverError::Numerical {
                    status: "dependent row while building a simplex vertex".into(),
                });
            }
            q /= norm;
            span.push(q);
            tight.push(j);
        }
        match self.factor(tight, tol)? {
            Some(v) => Ok(Ok(v)),
            None => Err(SolverError::Numerical {
                status: "ill-conditioned basis while building a simplex vertex".into(),
            }),
        }
    }

    /// Harris's ratio test along the unit direction `dir` from `z`, over the rows not in
    /// `skip`: the largest step any row allows when each may be exceeded by rounding,
    /// then, among the rows that block within that step, the one most across the edge
    /// (or, under `bland`, the lowest index). Returns the row and its exact step.
    fn ratio_test(
        &self,
        z: &DVector<f64>,
        dir: &DVector<f64>,
        skip: impl Fn(usize) -> bool,
        bland: bool,
        tol: &Tol,
    ) -> Option<(usize, f64)> {
        let noise = self.noise(z, tol);
        let m = self.n_rows();
        let mut rate = vec![0.0; m];
        let mut slack = vec![0.0; m];
        let mut bound = f64::INFINITY;
        for j in 0..m {
            if skip(j) {
                continue;
            }
            let r = self.dot_row(j, dir);
            if r <= tol.zero_pivot() {
                continue;
            }
            let s = (self.g[j] - self.dot_row(j, z)).max(0.0);
            rate[j] = r;
            slack[j] = s;
            bound = bound.min((s + noise) / r);
        }
        if bound == f64::INFINITY {
            return None;
        }
        let mut best: Option<(usize, f64)> = None;
        for j in 0..m {
            let r = rate[j];
            if r == 0.0 || slack[j] / r > bound {
                continue;
            }
            let better = match best {
                None => true,
                Some((_, br)) if !bland => r > br,
                Some(_) => false,
            };
            if better {
                best = Some((j, r));
            }
        }
        best.map(|(j, r)| (j, slack[j] / r))
    }

    /// The first row (not in `skip`) that the ray `z + t·dir`, `t >= 0`, reaches.
    fn first_hit(
        &self,
        z: &DVector<f64>,
        dir: &DVector<f64>,
        skip: &[usize],
        tol: &Tol,
    ) -> Option<(usize, f64)> {
        self.ratio_test(z, dir, |j| skip.contains(&j), false, tol)
    }

    /// Primal simplex method from a feasible vertex.
    fn primal_simplex(
        &mut self,
        mut v: Vertex,
        d: &DVector<f64>,
        tol: &Tol,
    ) -> Result<Outcome, SolverError> {
        let n = self.n;
        let m = self.n_rows();
        let max_pivots = 50 * (m + n) + 1000;
        let mut in_basis = vec![false; m];
        for &j in &v.basis {
            in_basis[j] = true;
        }
        let mut degenerate_run = 0usize;
        for _ in 0..max_pivots {
            let y = v.inverse.transpose() * d;
            let bland = degenerate_run >= DEGENERATE_RUN_BEFORE_BLAND;
            // Leaving basis row: a negative multiplier. Steepest edge: the largest
            // objective gain per unit length of the edge (`-y_k / |e_k|`, with `e_k`
            // column k of the inverse), or under Bland the smallest row index.
            let threshold = tol.zero_pivot() * (1.0 + d.amax());
            let mut leave: Option<(usize, f64)> = None;
            for k in 0..n {
                if y[k] < -threshold {
                    let gain = -y[k] / v.inverse.column(k).norm();
                    let better = match leave {
                        None => true,
                        Some((lk, _)) if bland => v.basis[k] < v.basis[lk],
                        Some((_, best)) => gain > best,
                    };
                    if better {
                        leave = Some((k, gain));
                    }
                }
            }
            let Some((k, _)) = leave else {
                let value = d.dot(&v.x);
                let x = v.x.clone();
                self.basis = Some(v.basis);
                self.optimal_for = Some(d.clone());
                self.checked = m;
                return Ok(Outcome::Optimal { x, value });
            };
            // Edge that releases row B_k and keeps the others tight: F_B e = -e_k.
            let e: DVector<f64> = -v.inverse.column(k);
            let e = &e / e.norm();
            let Some((j, t)) = self.ratio_test(&v.x, &e, |j| in_basis[j], bland, tol) else {
                self.basis = Some(v.basis);
                self.checked = m;
                return Ok(Outcome::Unbounded { direction: e });
            };
            if t <= self.noise(&v.x, tol) {
                degenerate_run += 1;
            } else {
                degenerate_run = 0;
            }
            in_basis[v.basis[k]] = false;
            in_basis[j] = true;
            let mut basis = v.basis;
            basis[k] = j;
            v = match self.factor(basis, tol)? {
                Some(next) => next,
                None => {
                    return Err(SolverError::Numerical {
                        status: "ill-conditioned basis in the warm-started simplex".into(),
                    })
                }
            };
        }
        Err(SolverError::Numerical {
            status: format!("warm-started simplex exceeded {max_pivots} pivots"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box(lp: &mut GrowingLp, n: usize) {
        for i in 0..n {
            let e = DVector::from_fn(n, |k, _| f64::from(k == i));
            lp.add_row(&e, 1.0);
            lp.add_row(&-e, 1.0);
        }
    }

    fn value(o: Outcome) -> f64 {
        match o {
            Outcome::Optimal { value, .. } => value,
            other => panic!("expected an optimum, found {other:?}"),
        }
    }

    #[test]
    fn box_support_and_warm_start() {
        let t = Tol::default();
        let mut lp = GrowingLp::new(DVector::zeros(3));
        unit_box(&mut lp, 3);
        for d in [
            DVector::from_vec(vec![1.0, 2.0, -3.0]),
            DVector::from_vec(vec![-1.0, 0.5, 0.25]),
            DVector::from_vec(vec![0.0, 0.0, 1.0]),
        ] {
            let expected: f64 = d.iter().map(|v: &f64| v.abs()).sum();
            let got = value(lp.maximize(&d, &t).unwrap());
            assert!((got - expected).abs() < 1e-12, "{got} vs {expected}");
        }
    }

    #[test]
    fn cut_vertex_is_repaired_by_the_dual_simplex() {
        let t = Tol::default();
        let mut lp = GrowingLp::new(DVector::zeros(2));
        unit_box(&mut lp, 2);
        let d = DVector::from_vec(vec![1.0, 1.0]);
        assert!((value(lp.maximize(&d, &t).unwrap()) - 2.0).abs() < 1e-12);
        // x + y <= 1 cuts off the corner (1, 1).
        let s = 0.5f64.sqrt();
        lp.add_row(&DVector::from_vec(vec![s, s]), s);
        assert!((value(lp.maximize(&d, &t).unwrap()) - 1.0).abs() < 1e-12);
        // A new objective after the repair.
        let d2 = DVector::from_vec(vec![-1.0, 0.5]);
        assert!((value(lp.maximize(&d2, &t).unwrap()) - 1.5).abs() < 1e-12);
    }

    #[test]
    fn unbounded_and_line() {
        let t = Tol::default();
        let mut lp = GrowingLp::new(DVector::zeros(2));
        lp.add_row(&DVector::from_vec(vec![1.0, 0.0]), 1.0);
        lp.add_row(&DVector::from_vec(vec![-1.0, 0.0]), 1.0);
        match lp.maximize(&DVector::from_vec(vec![0.0, 1.0]), &t).unwrap() {
            Outcome::Unbounded { direction } => assert!(direction[1] > 0.0),
            other => panic!("{other:?}"),
        }
        match lp.maximize(&DVector::from_vec(vec![1.0, 0.0]), &t).unwrap() {
            Outcome::Line { direction } => assert!(direction[0].abs() < 1e-12),
            other => panic!("{other:?}"),
        }
        lp.add_row(&DVector::from_vec(vec![0.0, 1.0]), 2.0);
        let got = value(lp.maximize(&DVector::from_vec(vec![1.0, 1.0]), &t).unwrap());
        assert!((got - 3.0).abs() < 1e-12);
    }

    /// Many rows through one vertex (a pyramid apex) and nearly parallel rows: the
    /// warm-started answers agree with the from-scratch simplex method.
    #[test]
    fn degenerate_rows_agree_with_the_dense_simplex() {
        let t = Tol::default();
        let n = 3;
        let mut rows: Vec<(DVector<f64>, f64)> = Vec::new();
        for k in 0..24 {
            let phi = k as f64 * std::f64::consts::TAU / 24.0;
            // Side faces of a cone with apex (0, 0, 1), plus near-copies tilted by 1e-7.
            for tilt in [0.0, 1e-7] {
                let a = DVector::from_vec(vec![(phi + tilt).cos(), (phi + tilt).sin(), 1.0]);
                let norm = a.norm();
                rows.push((a / norm, 1.0 / norm));
            }
        }
        let bottom = DVector::from_vec(vec![0.0, 0.0, -1.0]);
        rows.push((bottom, 1.0));
        let mut lp = GrowingLp::new(DVector::from_vec(vec![0.0, 0.0, -0.5]));
        for (a, b) in &rows {
            lp.add_row(a, *b);
        }
        let a = DMatrix::from_fn(rows.len(), n, |i, j| rows[i].0[j]);
        let b = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
        for k in 0..40 {
            let th = k as f64 * 0.7;
            let d = DVector::from_vec(vec![th.cos(), th.sin(), (0.3 * th).sin()]);
            let warm = value(lp.maximize(&d, &t).unwrap());
            let cold = super::super::lp::maximize(&d, &a, &b, &t)
                .unwrap()
                .objective;
            assert!((warm - cold).abs() < 1e-9, "d = {d}: {warm} vs {cold}");
        }
    }
}
