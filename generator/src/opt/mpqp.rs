//! Multiparametric quadratic programs
//! `minimize ½ zᵀH z + (F θ + f)ᵀz s.t. G z <= w + S θ`, θ ∈ Θ = {θ : A_θ θ <= b_θ}
//! (H positive definite, Θ a bounded polytope): the critical regions, each a polytope
//! of parameters on which one working set `W` is optimal, with the affine optimiser
//! `z*(θ) = K θ + k` and multipliers `λ(θ)` there.
//!
//! # The regions
//!
//! For a linearly independent working set W, the equality-constrained minimiser
//! `z_W(θ)` and its multipliers `λ_W(θ)` are affine in θ (with `M = G_W H⁻¹ G_Wᵀ`:
//! `λ_W = -M⁻¹(w_W + S_W θ + G_W H⁻¹(F θ + f))`, `z_W = -H⁻¹(F θ + f + G_Wᵀ λ_W)`), and
//! W is optimal exactly on `R_W = {θ ∈ Θ : λ_W(θ) >= 0, G_j z_W(θ) <= w_j + S_j θ for
//! j ∉ W}` (the KKT conditions). These sets cover the feasible parameter set Θ_f
//! (Carathéodory: some independent subset of the active rows carries a multiplier), but
//! in degenerate problems several of them can overlap: with duplicate rows, or a row
//! that is a combination of others, one region's row is identically zero (`λ_i ≡ 0`, or
//! a row `j ∉ W` active on all of `R_W`), and the sets W that differ in those rows give
//! the same region.
//!
//! The overlap is resolved by the lexicographic perturbation `w_i → w_i + ε^(i+1)`,
//! `ε → 0`: the perturbed problem has no identically zero region rows, so its regions
//! have disjoint interiors and tile its feasible set; their limits are the regions
//! returned here. A row that is identically zero in θ gets the sign of its perturbation
//! term, the first nonzero coefficient (in row order) of its dependence on the
//! perturbation: positive, the row always holds and is dropped; negative, `R_W` is
//! empty in the limit and W is not a region. Exact duplicates and weakly active rows are
//! then decided by row order, and the regions returned cover Θ_f without overlap.
//! Regions of zero volume (Chebyshev radius at most [`Tol::feasibility`]) are not
//! returned.
//!
//! # Enumeration
//!
//! Implicit enumeration over the graph of working sets, as in Ahmadi-Moshkenani,
//! Johansen and Chesi (2018, "Combinatorial approach toward multiparametric quadratic
//! programming based on characterizing adjacent critical regions") and Arnström and
//! Axehill's ParametricDAQP (2024), rather than the plain combinatorial tree of Gupta,
//! Bhartiya and Nataraj (2011): that tree tests every primal-feasible subset of rows,
//! and an MPC problem with a long horizon has millions of those (every pattern of
//! saturated inputs) for a few hundred regions. Crossing a facet of a region of the
//! perturbed (non-degenerate) problem changes the working set by one row: a row whose
//! multiplier reaches zero leaves (`W \ {i}`), a row that becomes active joins
//! (`W ∪ {j}`), or, when `W ∪ {j}` is linearly dependent, joins in exchange for a row of
//! its unique circuit (`W ∪ {j} \ {k}`, the step of a degenerate vertex). The search
//! starts from the optimal working set at an interior point θ₀ of Θ_f (solved by
//! [`super::qp`]) and from every other working set that is optimal at θ₀ (a degenerate
//! θ₀ has several), and evaluates each candidate set once, with one Chebyshev LP in θ:
//!
//! - empty, linearly dependent or rejected by the perturbation: not explored further;
//! - full-dimensional: a region; its neighbours are the sets its facets name (each
//!   facet with every row of the region that coincides with it);
//! - non-empty but of zero volume: not a region, but a stepping stone (in the perturbed
//!   problem, a thin region between two that meet in a facet of several coinciding
//!   rows); all its ±1 and exchange neighbours are explored.
//!
//! Θ_f is convex and tiled by the perturbed regions, so their adjacency graph is
//! connected and the search reaches every region. The caps of [`MpqpOptions`] bound the
//! regions and the evaluated sets; the output is sorted by working set.

use std::collections::{BTreeSet, VecDeque};

use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use thiserror::Error;

use super::qp::{self, QuadraticProgram};
use super::{lp, SolverError};
use crate::geometry::{ChebyshevBall, GeometryError, Polytope};
use crate::Tol;

/// `minimize ½ zᵀH z + (F θ + f)ᵀz s.t. G z <= w + S θ`, θ ∈ `{A_θ θ <= b_θ}`.
#[derive(Clone, Debug, PartialEq)]
pub struct MultiparametricQp {
    /// The Hessian H (n×n, symmetric positive definite).
    pub h: DMatrix<f64>,
    /// F (n×p): the linear term's dependence on θ.
    pub f_theta: DMatrix<f64>,
    /// f (n).
    pub f: DVector<f64>,
    /// G (m×n).
    pub g: DMatrix<f64>,
    /// w (m).
    pub w: DVector<f64>,
    /// S (m×p): the right-hand side's dependence on θ.
    pub s: DMatrix<f64>,
    /// Θ as `(A_θ, b_θ)` (q×p, q): a bounded polytope.
    pub theta_set: (DMatrix<f64>, DVector<f64>),
}

impl MultiparametricQp {
    /// Number of parameters p.
    pub fn n_params(&self) -> usize {
        self.f_theta.ncols()
    }

    /// The QP at the parameter `theta`.
    pub fn at(&self, theta: &DVector<f64>) -> QuadraticProgram {
        QuadraticProgram::new(
            self.h.clone(),
            &self.f_theta * theta + &self.f,
            self.g.clone(),
            &self.w + &self.s * theta,
        )
    }
}

/// Caps of [`critical_regions`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MpqpOptions {
    /// More critical regions than this is [`MpqpError::RegionCap`].
    pub max_regions: usize,
    /// More working sets evaluated (one LP each) than this is
    /// [`MpqpError::ExploredCap`].
    pub max_explored: usize,
}

impl Default for MpqpOptions {
    /// 10⁵ regions and 10⁶ evaluated sets: far above the few hundred regions of an
    /// explicit MPC law that fits a controller's memory, and about a minute of LPs.
    fn default() -> Self {
        MpqpOptions {
            max_regions: 100_000,
            max_explored: 1_000_000,
        }
    }
}

/// One critical region: the parameters on which `active` is an optimal working set.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CriticalRegion {
    /// The working set: rows of G, sorted, linearly independent.
    pub active: Vec<usize>,
    /// The region `{θ ∈ Θ : λ(θ) >= 0 on active, G_j z*(θ) <= w_j + S_j θ off it}`, as a
    /// minimal H-representation (unit rows, canonical order), full-dimensional.
    pub polytope: Polytope,
    /// K of `z*(θ) = K θ + k` (n×p).
    pub z_gain: DMatrix<f64>,
    /// k of `z*(θ) = K θ + k` (n).
    pub z_offset: DVector<f64>,
    /// The multipliers' gain (m×p; zero rows off `active`).
    pub dual_gain: DMatrix<f64>,
    /// The multipliers' offset (m; zero off `active`).
    pub dual_offset: DVector<f64>,
}

impl CriticalRegion {
    /// `z*(θ) = K θ + k`.
    pub fn z(&self, theta: &DVector<f64>) -> DVector<f64> {
        &self.z_gain * theta + &self.z_offset
    }

    /// `λ(θ)`, one multiplier per row of G.
    pub fn duals(&self, theta: &DVector<f64>) -> DVector<f64> {
        &self.dual_gain * theta + &self.dual_offset
    }
}

/// Why the critical regions could not be computed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MpqpError {
    /// Inconsistent shapes, non-finite data, H not positive definite, Θ unbounded.
    #[error("bad multiparametric QP: {0}")]
    BadData(String),
    /// An LP or QP behind the enumeration failed.
    #[error("{context}: {source}")]
    Solver {
        /// What was being computed.
        context: String,
        /// The solver's failure.
        #[source]
        source: SolverError,
    },
    /// A polytope operation (Chebyshev ball, redundancy removal) failed.
    #[error("{context}: {source}")]
    Geometry {
        /// What was being computed.
        context: String,
        /// The failure.
        #[source]
        source: GeometryError,
    },
    /// More regions than [`MpqpOptions::max_regions`].
    #[error(
        "more than {cap} critical regions (found {found}, {pending} working sets still to \
         explore); raise the region cap, or shorten the horizon / reduce the constraints"
    )]
    RegionCap {
        /// The cap.
        cap: usize,
        /// Regions found when it was passed.
        found: usize,
        /// Candidate working sets still queued.
        pending: usize,
    },
    /// More evaluated working sets than [`MpqpOptions::max_explored`].
    #[error(
        "evaluated more than {cap} working sets ({regions} critical regions found so far); \
         raise the cap on explored sets, or simplify the problem"
    )]
    ExploredCap {
        /// The cap.
        cap: usize,
        /// Regions found when it was passed.
        regions: usize,
    },
}

/// The critical regions of `problem`, sorted by working set; empty when no θ ∈ Θ makes
/// the QP feasible on a set of positive volume. See the module documentation.
pub fn critical_regions(
    problem: &MultiparametricQp,
    options: &MpqpOptions,
    tol: &Tol,
) -> Result<Vec<CriticalRegion>, MpqpError> {
    let prep = Prepared::new(problem, tol)?;
    let Some(theta0) = prep.interior_parameter(tol)? else {
        return Ok(Vec::new());
    };
    let start = match qp::solve(&problem.at(&theta0), tol) {
        Ok(s) => s,
        Err(SolverError::Infeasible) => return Ok(Vec::new()),
        Err(e) => {
            return Err(MpqpError::Solver {
                context: "solving the QP at the starting parameter".into(),
                source: e,
            })
        }
    };
    let mut search = Search {
        prep: &prep,
        options,
        tol,
        seen: BTreeSet::new(),
        queue: VecDeque::new(),
        explored: 0,
        regions: Vec::new(),
    };
    search.seed(&theta0, &start.z, start.active)?;
    search.run()?;
    let mut regions = search.regions;
    regions.sort_by(|x, y| x.active.cmp(&y.active));
    Ok(regions)
}

/// The problem with the rows of G scaled to unit norm and the factors every candidate
/// uses: `V = L⁻¹ Gᵀ`, `Y = L⁻¹ [F f]`, `Q = [S w]` (H = L Lᵀ).
struct Prepared<'p> {
    problem: &'p MultiparametricQp,
    n: usize,
    p: usize,
    l: DMatrix<f64>,
    v: DMatrix<f64>,
    y: DMatrix<f64>,
    q: DMatrix<f64>,
    /// ‖G_i‖, or 0 for a zero row (a constraint on θ alone, moved into Θ).
    norm: Vec<f64>,
    /// Θ's unit rows, with the zero rows of G as `-S_i θ <= w_i`.
    theta_rows: Vec<(DVector<f64>, f64)>,
    tol: Tol,
}

impl<'p> Prepared<'p> {
    fn new(pr: &'p MultiparametricQp, tol: &Tol) -> Result<Prepared<'p>, MpqpError> {
        let n = pr.f.len();
        let p = pr.f_theta.ncols();
        let m = pr.g.nrows();
        let (a_t, b_t) = &pr.theta_set;
        if pr.h.shape() != (n, n)
            || pr.f_theta.nrows() != n
            || pr.g.ncols() != n
            || pr.w.len() != m
            || pr.s.shape() != (m, p)
            || a_t.ncols() != p
            || a_t.nrows() != b_t.len()
        {
            return Err(MpqpError::BadData(format!(
                "f has {n} entries and F has {p} columns, so H must be {n}x{n}, F {n}x{p}, G \
                 {m}x{n} (its {m} rows fix w and S), S {m}x{p}, A_θ with {p} columns: found H \
                 {}x{}, F {}x{}, G {}x{}, w {}, S {}x{}, A_θ {}x{}, b_θ {}",
                pr.h.nrows(),
                pr.h.ncols(),
                pr.f_theta.nrows(),
                pr.f_theta.ncols(),
                pr.g.nrows(),
                pr.g.ncols(),
                pr.w.len(),
                pr.s.nrows(),
                pr.s.ncols(),
                a_t.nrows(),
                a_t.ncols(),
                b_t.len()
            )));
        }
        if p == 0 {
            return Err(MpqpError::BadData(
                "the problem has no parameter (F has 0 columns); solve it with opt::qp".into(),
            ));
        }
        let data = [&pr.h, &pr.f_theta, &pr.g, &pr.s, a_t];
        let vectors = [&pr.f, &pr.w, b_t];
        let mut all = data
            .iter()
            .flat_map(|x| x.iter())
            .chain(vectors.iter().flat_map(|x| x.iter()));
        if let Some(v) = all.find(|v| !v.is_finite()) {
            return Err(MpqpError::BadData(format!("non-finite coefficient {v}")));
        }
        let l = qp::cholesky_factor(&pr.h, tol).map_err(|e| match e {
            SolverError::BadData(m) => MpqpError::BadData(m),
            other => MpqpError::BadData(other.to_string()),
        })?;
        let theta =
            Polytope::try_new(a_t.clone(), b_t.clone(), tol).map_err(|e| MpqpError::Geometry {
                context: "reading Θ".into(),
                source: e,
            })?;
        let bounded = theta.is_bounded(tol).map_err(|e| MpqpError::Geometry {
            context: "checking that Θ is bounded".into(),
            source: e,
        })?;
        if !bounded {
            return Err(MpqpError::BadData(
                "Θ = {θ : A_θ θ <= b_θ} is unbounded; give bounds on every parameter".into(),
            ));
        }
        let mut theta_rows = theta.rows();
        let largest = (0..m).map(|i| pr.g.row(i).norm()).fold(1.0_f64, f64::max);
        let mut norm = vec![0.0; m];
        let mut gs = DMatrix::zeros(m, n);
        let mut q = DMatrix::zeros(m, p + 1);
        for i in 0..m {
            let r = pr.g.row(i).norm();
            if r <= tol.zero_pivot() * largest {
                // 0 <= w_i + S_i θ: a row of Θ (or empty / void).
                let a: DVector<f64> = -pr.s.row(i).transpose();
                let an = a.norm();
                if an <= tol.zero_pivot() * pr.w[i].abs().max(1.0) {
                    if pr.w[i] < -tol.feasibility() {
                        theta_rows = Polytope::canonical_empty(p).rows();
                    }
                } else {
                    theta_rows.push((a / an, pr.w[i] / an));
                }
                continue;
            }
            norm[i] = r;
            gs.set_row(i, &(pr.g.row(i) / r));
            for k in 0..p {
                q[(i, k)] = pr.s[(i, k)] / r;
            }
            q[(i, p)] = pr.w[i] / r;
        }
        let v = l
            .solve_lower_triangular(&gs.transpose())
            .unwrap_or_else(|| panic!("bug in icgen: a checked Cholesky factor is singular"));
        let mut ff = DMatrix::zeros(n, p + 1);
        ff.view_mut((0, 0), (n, p)).copy_from(&pr.f_theta);
        ff.set_column(p, &pr.f);
        let y = l
            .solve_lower_triangular(&ff)
            .unwrap_or_else(|| panic!("bug in icgen: a checked Cholesky factor is singular"));
        Ok(Prepared {
            problem: pr,
            n,
            p,
            l,
            v,
            y,
            q,
            norm,
            theta_rows,
            tol: *tol,
        })
    }

    fn m(&self) -> usize {
        self.norm.len()
    }

    /// A parameter in the interior of Θ_f: θ of `max r s.t. G z - S θ + r‖(G_i, S_i)‖ <=
    /// w, A_θ θ + r <= b_θ, r <= 1`, when r is positive. Otherwise (Θ_f without interior
    /// in (z, θ), e.g. a pair of opposite rows forming an equality) the margin is kept on
    /// Θ's rows only. `None` when Θ_f is empty.
    fn interior_parameter(&self, tol: &Tol) -> Result<Option<DVector<f64>>, MpqpError> {
        let (n, p) = (self.n, self.p);
        let rows: Vec<usize> = (0..self.m()).filter(|&i| self.norm[i] > 0.0).collect();
        let n_rows = rows.len() + self.theta_rows.len() + 1;
        let dim = n + p + 1;
        let build = |margin_on_g: bool| {
            let mut a = DMatrix::zeros(n_rows, dim);
            let mut b = DVector::zeros(n_rows);
            for (r, &i) in rows.iter().enumerate() {
                let pr = self.problem;
                let mut norm2 = 0.0;
                for j in 0..n {
                    a[(r, j)] = pr.g[(i, j)];
                    norm2 += pr.g[(i, j)] * pr.g[(i, j)];
                }
                for k in 0..p {
                    a[(r, n + k)] = -pr.s[(i, k)];
                    norm2 += pr.s[(i, k)] * pr.s[(i, k)];
                }
                if margin_on_g {
                    a[(r, n + p)] = norm2.sqrt();
                }
                b[r] = pr.w[i];
            }
            for (k, (at, bt)) in self.theta_rows.iter().enumerate() {
                let r = rows.len() + k;
                for j in 0..p {
                    a[(r, n + j)] = at[j];
                }
                a[(r, n + p)] = 1.0;
                b[r] = *bt;
            }
            a[(n_rows - 1, n + p)] = 1.0;
            b[n_rows - 1] = 1.0;
            (a, b)
        };
        let mut c = DVector::zeros(dim);
        c[n + p] = 1.0;
        for margin_on_g in [true, false] {
            let (a, b) = build(margin_on_g);
            match lp::maximize(&c, &a, &b, tol) {
                Ok(s) if s.x[n + p] > tol.feasibility() => {
                    return Ok(Some(s.x.rows(n, p).into_owned()));
                }
                Ok(_) | Err(SolverError::Infeasible) => {}
                Err(e) => {
                    return Err(MpqpError::Solver {
                        context: "finding an interior parameter".into(),
                        source: e,
                    })
                }
            }
        }
        Ok(None)
    }

    /// The affine law of the working set `set` (sorted), or `None` when its rows are
    /// linearly dependent.
    fn law(&self, set: &[usize]) -> Option<Law> {
        let (n, p) = (self.n, self.p);
        let k = set.len();
        if k > n {
            return None;
        }
        let zero_pivot = self.tol.zero_pivot();
        let mut vw = DMatrix::zeros(n, k);
        for (c, &i) in set.iter().enumerate() {
            vw.set_column(c, &self.v.column(i));
        }
        // V_W = Q R; a diagonal entry of R is the part of its column outside the span of
        // the columns before it.
        let (q_factor, r) = if k == 0 {
            (DMatrix::zeros(n, 0), DMatrix::zeros(0, 0))
        } else {
            let qr = vw.clone().qr();
            (qr.q(), qr.r())
        };
        for c in 0..k {
            if r[(c, c)].abs() <= zero_pivot * vw.column(c).norm() {
                return None;
            }
        }
        // M⁻¹ = R⁻¹ R⁻ᵀ.
        let r_inv = r
            .solve_upper_triangular(&DMatrix::identity(k, k))
            .unwrap_or_else(|| panic!("bug in icgen: a checked triangle is singular"));
        let m_inv = &r_inv * r_inv.transpose();
        // T = -Vᵀ Y - Q_W; λ = M⁻¹ T; U = Y + V λ; z = -L⁻ᵀ U; slack = Q + Vᵀ U.
        let mut t = -(vw.transpose() * &self.y);
        for (c, &i) in set.iter().enumerate() {
            for j in 0..=p {
                t[(c, j)] -= self.q[(i, j)];
            }
        }
        let lambda = &m_inv * &t;
        let u = &self.y + &vw * &lambda;
        let z = -self
            .l
            .tr_solve_lower_triangular(&u)
            .unwrap_or_else(|| panic!("bug in icgen: a checked Cholesky factor is singular"));
        let slack = &self.q + self.v.transpose() * &u;
        let mut rows = Vec::new();
        let mut outcome = LawRows::Valid;
        let t_norms: Vec<f64> = (0..k).map(|c| t.row(c).norm()).collect();
        for c in 0..k {
            let scale: f64 = (0..k).map(|d| m_inv[(c, d)].abs() * t_norms[d]).sum();
            // The perturbation term of λ_c: -M⁻¹ δ_W.
            let perturbation = || (0..k).map(|d| (set[d], -m_inv[(c, d)])).collect();
            let source = Source::Multiplier(set[c]);
            let row = lambda.row(c).transpose();
            let verdict = classify(&row, scale, perturbation, source, zero_pivot, &mut rows);
            outcome = outcome.and(verdict);
        }
        let u_norm = u.norm();
        let mut in_set = vec![false; self.m()];
        for &i in set {
            in_set[i] = true;
        }
        for j in (0..self.m()).filter(|&j| self.norm[j] > 0.0 && !in_set[j]) {
            let scale = self.q.row(j).norm() + self.v.column(j).norm() * u_norm;
            let row = slack.row(j).transpose();
            // The perturbation term of the slack: δ_j - V_jᵀ V_W M⁻¹ δ_W.
            let perturbation = || {
                let beta = &m_inv * (vw.transpose() * self.v.column(j));
                let mut terms: Vec<(usize, f64)> =
                    set.iter().copied().zip(beta.iter().map(|b| -b)).collect();
                terms.push((j, 1.0));
                terms.sort_by_key(|&(i, _)| i);
                terms
            };
            let source = Source::Slack(j);
            let verdict = classify(&row, scale, perturbation, source, zero_pivot, &mut rows);
            outcome = outcome.and(verdict);
        }
        Some(Law {
            set: set.to_vec(),
            q_factor,
            r_factor: r,
            lambda,
            z,
            rows,
            outcome,
        })
    }
}

/// Where a row of a region comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Source {
    /// A row of Θ (or a zero row of G).
    Theta,
    /// `λ_i(θ) >= 0` for row i of the working set.
    Multiplier(usize),
    /// `G_j z(θ) <= w_j + S_j θ` for row j off the working set.
    Slack(usize),
}

/// A region row `a·θ <= b` (unit a).
struct Row {
    a: DVector<f64>,
    b: f64,
    source: Source,
}

/// What the identically zero and constant rows of a working set say.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum LawRows {
    /// Every such row holds.
    Valid,
    /// An identically zero row has a negative perturbation term: the set is optimal
    /// nowhere in the perturbed problem (but on a region of the unperturbed one).
    LexRejected,
    /// A constant row is negative: the set is optimal nowhere.
    Empty,
}

impl LawRows {
    fn and(self, other: LawRows) -> LawRows {
        self.max(other)
    }
}

/// Files the affine function `φ(θ) = a·θ + c` (`row = [a; c]`) that must be `>= 0`:
/// as the region row `-a·θ <= c` (scaled to unit norm), or, when `a` vanishes (below
/// `zero_pivot` of `scale`, the size of the terms `φ` was computed from), as a constant
/// that holds, fails, or is identically zero and decided by the sign of the first
/// significant coefficient of `perturbation()` (`(row of G, coefficient)` pairs in row
/// order: how φ depends on the lexicographic perturbation of w).
fn classify(
    row: &DVector<f64>,
    scale: f64,
    perturbation: impl FnOnce() -> Vec<(usize, f64)>,
    source: Source,
    zero_pivot: f64,
    rows: &mut Vec<Row>,
) -> LawRows {
    let p = row.len() - 1;
    let a = row.rows(0, p);
    let c = row[p];
    let an = a.norm();
    let threshold = zero_pivot * scale;
    if an > threshold {
        rows.push(Row {
            a: -a / an,
            b: c / an,
            source,
        });
        return LawRows::Valid;
    }
    if c.abs() > threshold {
        return if c > 0.0 {
            LawRows::Valid
        } else {
            LawRows::Empty
        };
    }
    let perturbation = perturbation();
    let largest = perturbation
        .iter()
        .map(|x| x.1.abs())
        .fold(0.0_f64, f64::max);
    match perturbation
        .iter()
        .find(|x| x.1.abs() > zero_pivot * largest)
    {
        Some(&(_, v)) if v < 0.0 => LawRows::LexRejected,
        _ => LawRows::Valid,
    }
}

/// The affine law of one linearly independent working set, and its region's rows.
struct Law {
    set: Vec<usize>,
    /// `V_W = Q R` (n×k, k×k).
    q_factor: DMatrix<f64>,
    r_factor: DMatrix<f64>,
    /// `λ_W(θ) = lambda · [θ; 1]` for the unit rows (k×(p+1)).
    lambda: DMatrix<f64>,
    /// `z_W(θ) = z · [θ; 1]` (n×(p+1)).
    z: DMatrix<f64>,
    /// The rows that depend on θ (Θ's not included).
    rows: Vec<Row>,
    outcome: LawRows,
}

impl Law {
    /// The unperturbed KKT conditions hold at `theta` (identically zero rows count as
    /// holding).
    fn holds_at(&self, theta: &DVector<f64>, tol: &Tol) -> bool {
        self.outcome != LawRows::Empty
            && self
                .rows
                .iter()
                .all(|r| r.a.dot(theta) <= r.b + tol.feasibility())
    }

    /// `W \ {i}` for every row of W.
    fn removals(&self) -> Vec<Vec<usize>> {
        (0..self.set.len())
            .map(|c| {
                let mut s = self.set.clone();
                s.remove(c);
                s
            })
            .collect()
    }

    fn without(&self, i: usize) -> Vec<usize> {
        self.set.iter().copied().filter(|&k| k != i).collect()
    }

    /// `W ∪ {j}` when independent; otherwise `W ∪ {j} \ {k}` for every k of the circuit,
    /// the rows of W that `j` is a combination of (in the metric of H⁻¹).
    fn additions(&self, prep: &Prepared, j: usize) -> Vec<Vec<usize>> {
        let zero_pivot = prep.tol.zero_pivot();
        let vj = prep.v.column(j);
        let proj = self.q_factor.tr_mul(&vj);
        let residual = vj - &self.q_factor * &proj;
        let with = |set: Vec<usize>| {
            let mut s = set;
            s.push(j);
            s.sort_unstable();
            s
        };
        if residual.norm() > zero_pivot * vj.norm() {
            return vec![with(self.set.clone())];
        }
        let alpha = self
            .r_factor
            .solve_upper_triangular(&proj)
            .unwrap_or_else(|| panic!("bug in icgen: a checked triangle is singular"));
        let largest = alpha.amax();
        (0..self.set.len())
            .filter(|&c| alpha[c].abs() > zero_pivot * largest)
            .map(|c| with(self.without(self.set[c])))
            .collect()
    }

    /// Every ±1 and exchange neighbour.
    fn all_neighbours(&self, prep: &Prepared) -> Vec<Vec<usize>> {
        let mut out = self.removals();
        for j in (0..prep.m()).filter(|&j| prep.norm[j] > 0.0 && !self.set.contains(&j)) {
            out.extend(self.additions(prep, j));
        }
        out
    }

    fn region(&self, prep: &Prepared, polytope: Polytope) -> CriticalRegion {
        let (n, p, m) = (prep.n, prep.p, prep.m());
        let mut dual_gain = DMatrix::zeros(m, p);
        let mut dual_offset = DVector::zeros(m);
        for (c, &i) in self.set.iter().enumerate() {
            for k in 0..p {
                dual_gain[(i, k)] = self.lambda[(c, k)] / prep.norm[i];
            }
            dual_offset[i] = self.lambda[(c, p)] / prep.norm[i];
        }
        CriticalRegion {
            active: self.set.clone(),
            polytope,
            z_gain: self.z.view((0, 0), (n, p)).into_owned(),
            z_offset: self.z.column(p).into_owned(),
            dual_gain,
            dual_offset,
        }
    }
}

/// A candidate's region.
enum Verdict {
    Empty,
    /// Non-empty, of zero volume.
    Thin,
    Full {
        polytope: Polytope,
        /// The sources of every row that coincides with a facet.
        facets: Vec<Source>,
    },
}

/// The state of the enumeration.
struct Search<'a> {
    prep: &'a Prepared<'a>,
    options: &'a MpqpOptions,
    tol: &'a Tol,
    seen: BTreeSet<Vec<usize>>,
    queue: VecDeque<Vec<usize>>,
    explored: usize,
    regions: Vec<CriticalRegion>,
}

impl Search<'_> {
    fn count(&mut self) -> Result<(), MpqpError> {
        self.explored += 1;
        if self.explored > self.options.max_explored {
            return Err(MpqpError::ExploredCap {
                cap: self.options.max_explored,
                regions: self.regions.len(),
            });
        }
        Ok(())
    }

    fn push(&mut self, set: Vec<usize>) {
        if !self.seen.contains(&set) {
            self.seen.insert(set.clone());
            self.queue.push_back(set);
        }
    }

    /// Queues every working set that is optimal at θ₀: from the QP's working set, the
    /// ±1 and exchange moves among the rows active at `(z0, θ0)` that keep the KKT
    /// conditions at θ₀ (the vertices of θ₀'s multiplier polytope and the sets between
    /// them). One of them is optimal for the perturbed problem at θ₀.
    fn seed(
        &mut self,
        theta0: &DVector<f64>,
        z0: &DVector<f64>,
        active0: Vec<usize>,
    ) -> Result<(), MpqpError> {
        let prep = self.prep;
        let pr = prep.problem;
        let rhs = &pr.w + &pr.s * theta0;
        let gz = &pr.g * z0;
        let tight: Vec<usize> = (0..prep.m())
            .filter(|&j| {
                prep.norm[j] > 0.0
                    && (rhs[j] - gz[j]).abs() <= self.tol.feasibility() * prep.norm[j]
            })
            .collect();
        let mut start = active0;
        start.sort_unstable();
        let mut seen = BTreeSet::from([start.clone()]);
        let mut queue = VecDeque::from([start]);
        while let Some(set) = queue.pop_front() {
            self.count()?;
            let Some(law) = prep.law(&set) else {
                continue;
            };
            if !law.holds_at(theta0, self.tol) {
                continue;
            }
            let mut next = law.removals();
            for &j in tight.iter().filter(|j| !set.contains(j)) {
                next.extend(law.additions(prep, j));
            }
            self.push(set);
            for s in next {
                if seen.insert(s.clone()) {
                    queue.push_back(s);
                }
            }
        }
        Ok(())
    }

    fn run(&mut self) -> Result<(), MpqpError> {
        let prep = self.prep;
        while let Some(set) = self.queue.pop_front() {
            self.count()?;
            let Some(law) = prep.law(&set) else {
                continue;
            };
            if law.outcome != LawRows::Valid {
                continue;
            }
            match self.verdict(&law)? {
                Verdict::Empty => {}
                Verdict::Thin => {
                    for s in law.all_neighbours(prep) {
                        self.push(s);
                    }
                }
                Verdict::Full { polytope, facets } => {
                    self.regions.push(law.region(prep, polytope));
                    if self.regions.len() > self.options.max_regions {
                        return Err(MpqpError::RegionCap {
                            cap: self.options.max_regions,
                            found: self.regions.len(),
                            pending: self.queue.len(),
                        });
                    }
                    for source in facets {
                        match source {
                            Source::Theta => {}
                            Source::Multiplier(i) => self.push(law.without(i)),
                            Source::Slack(j) => {
                                for s in law.additions(prep, j) {
                                    self.push(s);
                                }
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// The region of `law`: one Chebyshev LP, and for a full-dimensional one the minimal
    /// representation with the sources of its facets.
    fn verdict(&self, law: &Law) -> Result<Verdict, MpqpError> {
        let prep = self.prep;
        let tol = self.tol;
        let mut rows: Vec<(DVector<f64>, f64)> = prep.theta_rows.clone();
        let mut sources = vec![Source::Theta; rows.len()];
        for r in &law.rows {
            rows.push((r.a.clone(), r.b));
            sources.push(r.source);
        }
        let poly = Polytope::from_rows(prep.p, &rows);
        let geometry = |context: &str| {
            let context = format!("{context} of the working set {:?}", law.set);
            move |source| MpqpError::Geometry { context, source }
        };
        let ball: ChebyshevBall = poly
            .chebyshev_ball(tol)
            .map_err(geometry("the Chebyshev ball"))?;
        if ball.radius < -tol.feasibility() {
            return Ok(Verdict::Empty);
        }
        if ball.radius <= tol.feasibility() {
            return Ok(Verdict::Thin);
        }
        let polytope = poly
            .minimal_inside(Some(&ball), tol)
            .map_err(geometry("the minimal representation of the region"))?;
        let mut facets = BTreeSet::new();
        for k in 0..polytope.n_rows() {
            let (a, b) = polytope.row(k);
            for (i, (ai, bi)) in rows.iter().enumerate() {
                if (bi - b).abs() <= tol.redundancy() && (ai - &a).amax() <= tol.redundancy() {
                    facets.insert(sources[i]);
                }
            }
        }
        Ok(Verdict::Full {
            polytope,
            facets: facets.into_iter().collect(),
        })
    }
}
