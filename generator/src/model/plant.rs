//! The polytopic model `x+ = A(k) x + B(k) u + D w`, `(A(k), B(k)) ∈ conv{(A_j, B_j)}`,
//! with an optional output `y = C x`.

use nalgebra::DMatrix;
use serde::Serialize;
use thiserror::Error;

use super::Disturbance;
use crate::geometry::{GeometryError, Polytope};
use crate::Tol;

/// A model whose parts do not fit together (a bug in the caller: validation of law.toml
/// reports such inputs with their key paths before a model is built).
#[derive(Clone, Debug, Error, PartialEq)]
#[error("inconsistent plant model: {0}")]
pub struct ModelError(pub String);

/// One vertex `(A_j, B_j)` of the polytopic model.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ModelVertex {
    /// n×n state matrix.
    pub a: DMatrix<f64>,
    /// n×m input matrix.
    pub b: DMatrix<f64>,
}

/// The polytopic plant: at least one model vertex, all of one shape, an optional
/// additive disturbance and an optional output matrix.
#[derive(Clone, Debug, Serialize)]
pub struct PolytopicModel {
    vertices: Vec<ModelVertex>,
    disturbance: Option<Disturbance>,
    output: Option<DMatrix<f64>>,
}

impl PolytopicModel {
    /// Checks that every vertex has the shape of the first, and that D and C fit.
    pub fn try_new(
        vertices: Vec<ModelVertex>,
        disturbance: Option<Disturbance>,
        output: Option<DMatrix<f64>>,
    ) -> Result<Self, ModelError> {
        let first = vertices
            .first()
            .ok_or_else(|| ModelError("the model has no vertices".into()))?;
        let (n, m) = (first.a.nrows(), first.b.ncols());
        for (j, v) in vertices.iter().enumerate() {
            if v.a.shape() != (n, n) || v.b.shape() != (n, m) {
                return Err(ModelError(format!(
                    "model vertex {j} has A {}×{} and B {}×{}, expected {n}×{n} and {n}×{m}",
                    v.a.nrows(),
                    v.a.ncols(),
                    v.b.nrows(),
                    v.b.ncols()
                )));
            }
        }
        if let Some(d) = &disturbance {
            if d.d().nrows() != n {
                return Err(ModelError(format!(
                    "D has {} rows for {n} states",
                    d.d().nrows()
                )));
            }
        }
        if let Some(c) = &output {
            if c.ncols() != n {
                return Err(ModelError(format!(
                    "C has {} columns for {n} states",
                    c.ncols()
                )));
            }
        }
        Ok(PolytopicModel {
            vertices,
            disturbance,
            output,
        })
    }

    /// A disturbance-free model with the given `(A_j, B_j)` pairs.
    pub fn from_pairs(pairs: &[(DMatrix<f64>, DMatrix<f64>)]) -> Result<Self, ModelError> {
        let vertices = pairs
            .iter()
            .map(|(a, b)| ModelVertex {
                a: a.clone(),
                b: b.clone(),
            })
            .collect();
        Self::try_new(vertices, None, None)
    }

    /// The same model with the disturbance `dist`.
    pub fn with_disturbance(self, dist: Disturbance) -> Result<Self, ModelError> {
        Self::try_new(self.vertices, Some(dist), self.output)
    }

    /// The model vertices `(A_j, B_j)`.
    pub fn vertices(&self) -> &[ModelVertex] {
        &self.vertices
    }

    /// The nominal model `(A_1, B_1)`, for which the LQR is designed.
    pub fn nominal(&self) -> &ModelVertex {
        &self.vertices[0]
    }

    /// The additive disturbance, when the plant has one.
    pub fn disturbance(&self) -> Option<&Disturbance> {
        self.disturbance.as_ref()
    }

    /// The output matrix C (`y = C x`), when given.
    pub fn output(&self) -> Option<&DMatrix<f64>> {
        self.output.as_ref()
    }

    /// State dimension n.
    pub fn nx(&self) -> usize {
        self.vertices[0].a.nrows()
    }

    /// Input dimension m.
    pub fn nu(&self) -> usize {
        self.vertices[0].b.ncols()
    }

    /// Disturbance dimension (0 without disturbance).
    pub fn nw(&self) -> usize {
        self.disturbance.as_ref().map_or(0, Disturbance::nw)
    }

    /// The closed-loop vertices `A_j + B_j K` of `u = K x`.
    pub fn closed_loop(&self, k: &DMatrix<f64>) -> Vec<DMatrix<f64>> {
        self.vertices.iter().map(|v| &v.a + &v.b * k).collect()
    }

    /// `set ⊖ D W`: the states that stay in `set` whatever the disturbance adds (the set
    /// itself without a disturbance).
    pub fn tighten(&self, set: &Polytope, tol: &Tol) -> Result<Polytope, GeometryError> {
        match &self.disturbance {
            Some(d) => d.tighten(set, tol),
            None => Ok(set.clone()),
        }
    }
}

impl super::Rescale for PolytopicModel {
    fn rescale(&self, s: &super::Scaling) -> Self {
        PolytopicModel {
            vertices: self
                .vertices
                .iter()
                .map(|v| ModelVertex {
                    a: s.state_matrix(&v.a),
                    b: s.input_matrix(&v.b),
                })
                .collect(),
            disturbance: self.disturbance.rescale(s),
            output: self.output.as_ref().map(|c| s.output_matrix(c)),
        }
    }
}
