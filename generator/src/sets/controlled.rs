//! N-step robustly controlled invariant sets C_N (Definition 2.31, Procedure 2.3).

use nalgebra::DMatrix;
use serde::Serialize;

use super::{SetError, SetOptions};
use crate::geometry::{Adjacency, Polytope};
use crate::model::{ConstrainedSystem, ModelVertex, PolytopicModel};
use crate::Tol;

/// The result of Procedure 2.3.
#[derive(Clone, Debug, Serialize)]
pub struct ControlledSet {
    /// `C_N` (equal to the maximal robustly controlled invariant set when
    /// `converged_at` is set).
    pub set: Polytope,
    /// The N asked for.
    pub horizon: usize,
    /// The first index i with `C_i = C_{i+1}`, if it is at most N.
    pub converged_at: Option<usize>,
    /// Number of rows of every `C_i`, i = 0..=N (or up to convergence).
    pub rows_per_step: Vec<usize>,
}

/// Target sets with at least this many facets get their ridge adjacency computed, which
/// restricts the first Fourier–Motzkin step to pairs of neighbouring facets. Below it
/// the pairs are few and the adjacency (one small redundancy removal per facet) costs
/// more than it saves.
const ADJACENCY_MIN_FACETS: usize = 100;

/// The target of a one-step set, prepared once for every system that steers into it:
/// tightened by the disturbance of the model, and with the ridges of its facets when it
/// is large.
pub(crate) struct Target {
    tight: Polytope,
    adjacency: Option<Adjacency>,
}

impl Target {
    pub(crate) fn new(
        target: &Polytope,
        model: &PolytopicModel,
        tol: &Tol,
    ) -> Result<Self, SetError> {
        let tight = model.tighten(target, tol)?;
        if tight.n_rows() < ADJACENCY_MIN_FACETS {
            return Ok(Target {
                tight,
                adjacency: None,
            });
        }
        // The adjacency needs every row to be a facet of a full-dimensional set.
        let tight = tight.minimal(tol)?;
        let adjacency = if tight.is_full_dimensional(tol)? {
            Some(tight.facet_adjacency(tol)?)
        } else {
            None
        };
        Ok(Target { tight, adjacency })
    }

    /// The target tightened by the disturbance (`target ⊖ D W`).
    pub(crate) fn tightened(&self) -> &Polytope {
        &self.tight
    }
}

/// One-step robustly controlled set (2.36) of `target` inside X:
/// `{x ∈ X : ∃u ∈ U, A_j x + B_j u + D w ∈ target ∀j, ∀w ∈ W}`, by projecting the
/// `(x, u)` polytope onto `x`.
pub fn one_step_controlled_set(
    sys: &ConstrainedSystem,
    target: &Polytope,
    tol: &Tol,
) -> Result<Polytope, SetError> {
    let target = Target::new(target, sys.model(), tol)?;
    one_step_into(sys.model().vertices(), sys.x(), sys.u(), &target, tol)
}

/// [`one_step_controlled_set`] for the vertices `model` inside `x` with inputs in `u`,
/// into a target prepared by [`Target::new`].
pub(crate) fn one_step_into(
    model: &[ModelVertex],
    x: &Polytope,
    u: &Polytope,
    target: &Target,
    tol: &Tol,
) -> Result<Polytope, SetError> {
    let n = x.dim();
    let m = u.dim();
    let tight = &target.tight;
    let mut rows = Vec::new();
    // The model vertices whose map (x, u) ↦ A x + B u is onto R^n (fibres of dimension
    // m): for those, a pair of target rows forms a facet of the first elimination only
    // if the two target facets meet in a ridge (a face of dimension n + m - 2 upstairs
    // maps onto one of dimension n - 2 at least).
    let mut onto = Vec::with_capacity(model.len());
    for ModelVertex { a, b } in model {
        if a.shape() != (n, n) || b.shape() != (n, m) {
            return Err(SetError::Dimensions(format!(
                "model vertex is A {}x{}, B {}x{} for n = {n}, m = {m}",
                a.nrows(),
                a.ncols(),
                b.nrows(),
                b.ncols()
            )));
        }
        let mut ab = DMatrix::zeros(n, n + m);
        ab.view_mut((0, 0), (n, n)).copy_from(a);
        ab.view_mut((0, n), (n, m)).copy_from(b);
        onto.push(ab.svd(false, false).rank(tol.zero_pivot()) == n);
        let fa = tight.a() * a;
        let fb = tight.a() * b;
        for i in 0..tight.n_rows() {
            let mut r = nalgebra::DVector::zeros(n + m);
            r.rows_mut(0, n).copy_from(&fa.row(i).transpose());
            r.rows_mut(n, m).copy_from(&fb.row(i).transpose());
            rows.push((r, tight.b()[i]));
        }
    }
    for (f, g) in x.rows() {
        let mut r = nalgebra::DVector::zeros(n + m);
        r.rows_mut(0, n).copy_from(&f);
        rows.push((r, g));
    }
    for (f, g) in u.rows() {
        let mut r = nalgebra::DVector::zeros(n + m);
        r.rows_mut(n, m).copy_from(&f);
        rows.push((r, g));
    }
    let mut a_xu = DMatrix::zeros(rows.len(), n + m);
    let mut b_xu = nalgebra::DVector::zeros(rows.len());
    for (i, (r, g)) in rows.iter().enumerate() {
        a_xu.set_row(i, &r.transpose());
        b_xu[i] = *g;
    }
    let xu = Polytope::try_new(a_xu, b_xu, tol)?;
    let keep: Vec<usize> = (0..n).collect();
    let k = tight.n_rows();
    let n_target_rows = model.len() * k;
    // `try_new` drops zero rows, which would shift the row indices the pairing uses.
    let same_rows = xu.n_rows() == rows.len();
    let projected = match &target.adjacency {
        // Rows `l k + i` are target row i through model vertex l. Two of them can form
        // a facet of the projection only if, through the same vertex, their target
        // facets meet in a ridge.
        Some(adj) if same_rows => xu.project_pairing(
            &keep,
            &|p, q| {
                if p >= n_target_rows || q >= n_target_rows || p / k != q / k || !onto[p / k] {
                    return true;
                }
                adj.may_meet(p % k, q % k)
            },
            tol,
        )?,
        _ => xu.project(&keep, tol)?,
    };
    Ok(projected)
}

/// Procedure 2.3: `C_0 = target` (usually Ω_max), `C_{i+1}` the one-step controlled set
/// of `C_i` in X. Stops at `C_N`, or earlier when `C_{i+1} = C_i`; when N is reached
/// first, one more step tells whether `C_N` is already the maximal set. Every step is
/// reported to `opts.observer`.
pub fn controlled_invariant_set(
    sys: &ConstrainedSystem,
    target: &Polytope,
    horizon: usize,
    opts: &SetOptions,
    tol: &Tol,
) -> Result<ControlledSet, SetError> {
    let mut current = target.minimal(tol)?;
    let mut rows_per_step = vec![current.n_rows()];
    let mut work = super::options::Work::default();
    for i in 0..=horizon {
        opts.observer.iteration("C_N", i, current.n_rows());
        work.charge(
            "C_N (Procedure 2.3)",
            i,
            (
                current.n_rows(),
                current.dim(),
                sys.model().vertices().len(),
            ),
            "a smaller outer.horizon gives a smaller controlled invariant set within the budget",
        )?;
        let next = one_step_controlled_set(sys, &current, tol)?;
        if next.is_empty(tol)? {
            return Err(SetError::Empty {
                what: format!("C_{}", i + 1),
                hint: "no admissible input keeps any state inside the target set; is the \
                       target set (Ω_max) robustly invariant and non-empty?"
                    .into(),
            });
        }
        if next.set_eq(&current, tol)? {
            return Ok(ControlledSet {
                set: current,
                horizon,
                converged_at: Some(i),
                rows_per_step,
            });
        }
        if i == horizon {
            break;
        }
        current = next;
        rows_per_step.push(current.n_rows());
    }
    Ok(ControlledSet {
        set: current,
        horizon,
        converged_at: None,
        rows_per_step,
    })
}
