//! The constrained system: the polytopic model with its state and input constraints.

use nalgebra::DVector;
use serde::Serialize;

use super::{ModelError, PolytopicModel};
use crate::geometry::Polytope;

/// Lower and upper bounds of a box, `lower < upper` componentwise.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct BoxBounds {
    /// Lower bounds.
    pub lower: DVector<f64>,
    /// Upper bounds.
    pub upper: DVector<f64>,
}

/// The model with X (state constraints, output constraints folded in) and U (input
/// constraints): what every set procedure and every law takes.
#[derive(Clone, Debug, Serialize)]
pub struct ConstrainedSystem {
    model: PolytopicModel,
    x: Polytope,
    u: Polytope,
    u_box: Option<BoxBounds>,
}

impl ConstrainedSystem {
    /// Checks the dimensions of X, U and the box of U against the model.
    pub fn try_new(
        model: PolytopicModel,
        x: Polytope,
        u: Polytope,
        u_box: Option<BoxBounds>,
    ) -> Result<Self, ModelError> {
        if x.dim() != model.nx() || u.dim() != model.nu() {
            return Err(ModelError(format!(
                "X lives in R^{} and U in R^{} for a model with {} states and {} inputs",
                x.dim(),
                u.dim(),
                model.nx(),
                model.nu()
            )));
        }
        if let Some(bx) = &u_box {
            if bx.lower.len() != model.nu() || bx.upper.len() != model.nu() {
                return Err(ModelError(format!(
                    "the box of U has {} bounds for {} inputs",
                    bx.lower.len(),
                    model.nu()
                )));
            }
        }
        Ok(ConstrainedSystem { model, x, u, u_box })
    }

    /// The plant.
    pub fn model(&self) -> &PolytopicModel {
        &self.model
    }

    /// State constraints X.
    pub fn x(&self) -> &Polytope {
        &self.x
    }

    /// Input constraints U.
    pub fn u(&self) -> &Polytope {
        &self.u
    }

    /// The bounds of U when it was given as a box (saturation and the emitted clamp work
    /// per channel then).
    pub fn u_box(&self) -> Option<&BoxBounds> {
        self.u_box.as_ref()
    }

    /// State dimension n.
    pub fn nx(&self) -> usize {
        self.model.nx()
    }

    /// Input dimension m.
    pub fn nu(&self) -> usize {
        self.model.nu()
    }

    /// Disturbance dimension (0 without disturbance).
    pub fn nw(&self) -> usize {
        self.model.nw()
    }
}

impl super::Rescale for ConstrainedSystem {
    fn rescale(&self, s: &super::Scaling) -> Self {
        ConstrainedSystem {
            model: self.model.rescale(s),
            x: s.state_set(&self.x),
            u: s.input_set(&self.u),
            u_box: self.u_box.as_ref().map(|bx| BoxBounds {
                lower: s.input(&bx.lower),
                upper: s.input(&bx.upper),
            }),
        }
    }
}
