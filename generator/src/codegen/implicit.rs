//! What the LP and QP emission models of implicit laws share: the domain test (the
//! domain's bounding box, and the slack of each row relative to its own scale, as for
//! explicit laws, [`super::Emission::slack_rel`]), the input set U as the kernels'
//! safety net reads it, and the list of real table entries that is checked finite and
//! counted.

use nalgebra::DVector;

use super::CodegenError;
use crate::{Polytope, Tol};

/// The bounding box of a domain (two support LPs per axis) and its reach per axis.
pub(super) struct DomainExtent {
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// `M_j`, the largest `|x_j|` on the domain.
    reach: Vec<f64>,
}

impl DomainExtent {
    pub(super) fn of(set: &Polytope, tol: &Tol) -> Result<DomainExtent, CodegenError> {
        let geometry = |e: crate::GeometryError| {
            CodegenError::Internal(format!("the bounding box of the domain: {e}"))
        };
        let nx = set.dim();
        let mut lo = vec![0.0; nx];
        let mut hi = vec![0.0; nx];
        for j in 0..nx {
            let mut d = DVector::zeros(nx);
            d[j] = 1.0;
            hi[j] = set.support(&d, tol).map_err(geometry)?.0;
            d[j] = -1.0;
            lo[j] = -set.support(&d, tol).map_err(geometry)?.0;
        }
        let reach = (0..nx).map(|j| lo[j].abs().max(hi[j].abs())).collect();
        Ok(DomainExtent { lo, hi, reach })
    }

    /// `Σ_j |a_j|·M_j`, the scale of the row `a·x <= b` on the domain.
    pub(super) fn row_scale(&self, a: &DVector<f64>) -> f64 {
        a.iter()
            .zip(&self.reach)
            .map(|(aj, mj)| aj.abs() * mj)
            .sum()
    }

    /// The box widened by `slack_rel` of the reach on every axis: (lower, upper).
    pub(super) fn widened(&self, slack_rel: f64) -> (Vec<f64>, Vec<f64>) {
        let lower = self
            .lo
            .iter()
            .zip(&self.reach)
            .map(|(l, m)| l - slack_rel * m)
            .collect();
        let upper = self
            .hi
            .iter()
            .zip(&self.reach)
            .map(|(h, m)| h + slack_rel * m)
            .collect();
        (lower, upper)
    }
}

/// The input set U in normalised units, as the kernels' safety net reads it: a box as its
/// bounds (no rows), a polytope as its bounding box and its rows scaled to unit norm
/// (`rows·u~ <= rhs`). The kernels clamp into the box and then scale a polytope's input
/// radially towards the origin (which lies inside U) until every row holds.
pub(super) struct InputSetTables {
    pub(super) lower: Vec<f64>,
    pub(super) upper: Vec<f64>,
    pub(super) rows: Vec<Vec<f64>>,
    pub(super) rhs: Vec<f64>,
}

impl InputSetTables {
    pub(super) fn of(
        p: &crate::spec::Problem,
        units: &crate::model::Scaling,
        tol: &Tol,
    ) -> Result<InputSetTables, CodegenError> {
        if let Some(b) = p.system.u_box() {
            return Ok(InputSetTables {
                lower: units.input(&b.lower).iter().copied().collect(),
                upper: units.input(&b.upper).iter().copied().collect(),
                rows: Vec::new(),
                rhs: Vec::new(),
            });
        }
        let u_set = p.system.u().in_units(units.u());
        let (lower, upper) = DomainExtent::of(&u_set, tol)?.widened(0.0);
        let mut rows = Vec::with_capacity(u_set.n_rows());
        let mut rhs = Vec::with_capacity(u_set.n_rows());
        for (f, g) in u_set.rows() {
            let norm = f.norm();
            rows.push(f.iter().map(|a| a / norm).collect());
            rhs.push(g / norm);
        }
        Ok(InputSetTables {
            lower,
            upper,
            rows,
            rhs,
        })
    }
}

/// Every real entry of a model's tables as `(table, index, value)`, for the finiteness
/// check and the byte count.
#[derive(Default)]
pub(super) struct RealEntries(pub(super) Vec<(&'static str, String, f64)>);

impl RealEntries {
    /// A vector table.
    pub(super) fn list(&mut self, name: &'static str, v: &[f64]) {
        self.list_at(name, v, "");
    }

    /// A matrix table, row by row.
    pub(super) fn rows(&mut self, name: &'static str, m: &[Vec<f64>]) {
        for (i, r) in m.iter().enumerate() {
            self.list_at(name, r, &format!("{i}]["));
        }
    }

    fn list_at(&mut self, name: &'static str, v: &[f64], prefix: &str) {
        for (j, x) in v.iter().enumerate() {
            self.0.push((name, format!("{prefix}{j}"), *x));
        }
    }

    /// `NotRepresentable` naming the first non-finite entry.
    pub(super) fn check_finite(&self, real: crate::spec::Real) -> Result<(), CodegenError> {
        match self.0.iter().find(|e| !e.2.is_finite()) {
            Some((table, index, value)) => Err(CodegenError::NotRepresentable {
                table: table.to_string(),
                index: index.clone(),
                value: *value,
                real: real.as_str(),
                hint: "the law has a non-finite coefficient; check the problem with `icgen sets`",
            }),
            None => Ok(()),
        }
    }
}
