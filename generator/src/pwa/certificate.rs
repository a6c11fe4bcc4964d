//! The recursive-feasibility certificate of an explicit law.
//!
//! On each region the law is affine and so is the successor map for a fixed model
//! vertex and disturbance, so the image of a region is the convex hull of the images of
//! its vertices. Checking every region vertex against every model vertex and every
//! vertex of W (u ∈ U, successor in the domain) therefore proves that every state of
//! the domain stays in the domain with an admissible input, exactly up to tolerance.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::PwaLaw;
use crate::geometry::{GeometryError, Polytope};
use crate::sets::Disturbance;
use crate::Tol;

/// One failed check.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Violation {
    pub region: usize,
    pub vertex: Vec<f64>,
    pub what: String,
    pub amount: f64,
}

/// The outcome of [`verify`].
#[derive(Clone, Debug, Serialize)]
pub struct Certificate {
    /// Region vertices × model vertices × disturbance vertices checked.
    pub checks: usize,
    /// Smallest slack of `u ∈ U` over all region vertices (negative: violated).
    pub input_margin: f64,
    /// Smallest slack of "successor in the domain" (negative: violated).
    pub domain_margin: f64,
    /// Largest increase of c* along a successor (nominal, disturbance-free checks);
    /// `None` for laws without a coefficient or with disturbances.
    pub coefficient_increase: Option<f64>,
    pub violations: Vec<Violation>,
}

impl Certificate {
    pub fn holds(&self) -> bool {
        self.violations.is_empty()
    }
}

/// Checks recursive feasibility (and, for interpolating laws without disturbance, that
/// c* never increases along a successor) of `law` for the model vertices `model`, input
/// set `u` and disturbance `dist`. Violations beyond `tol.containment()` are reported with
/// the region and vertex.
pub fn verify(
    law: &PwaLaw,
    model: &[(DMatrix<f64>, DMatrix<f64>)],
    u: &Polytope,
    dist: Option<&Disturbance>,
    tol: &Tol,
) -> Result<Certificate, GeometryError> {
    let w_points: Vec<DVector<f64>> = match dist {
        Some(d) => d.w.vertices(tol)?.iter().map(|w| &d.d * w).collect(),
        None => vec![DVector::zeros(law.nx)],
    };
    let mut checks = 0;
    let mut input_margin = f64::INFINITY;
    let mut domain_margin = f64::INFINITY;
    let mut coefficient_increase: Option<f64> = None;
    let check_coefficient = dist.is_none() && law.regions.iter().all(|r| r.coefficient.is_some());
    let mut violations = Vec::new();
    for (ri, region) in law.regions.iter().enumerate() {
        let affine = &law.laws[region.law];
        for v in &region.vertices {
            let uv = affine.eval(v);
            let slack_u = -u.max_violation(&uv);
            input_margin = input_margin.min(slack_u);
            if slack_u < -tol.containment() {
                violations.push(Violation {
                    region: ri,
                    vertex: v.iter().copied().collect(),
                    what: format!("u = {:?} is outside U", uv.as_slice()),
                    amount: -slack_u,
                });
            }
            let c_here = region.coefficient.as_ref().map(|(a, b)| a.dot(v) + b);
            for (j, (a, b)) in model.iter().enumerate() {
                for w in &w_points {
                    checks += 1;
                    let next = a * v + b * &uv + w;
                    let slack = -law.domain.max_violation(&next);
                    domain_margin = domain_margin.min(slack);
                    if slack < -tol.containment() {
                        violations.push(Violation {
                            region: ri,
                            vertex: v.iter().copied().collect(),
                            what: format!(
                                "the successor {:?} under model vertex {j} leaves the domain",
                                next.as_slice()
                            ),
                            amount: -slack,
                        });
                        continue;
                    }
                    if check_coefficient {
                        let c_next = coefficient_at(law, &next, tol);
                        if let (Some(c0), Some(c1)) = (c_here, c_next) {
                            let inc = c1 - c0;
                            coefficient_increase =
                                Some(coefficient_increase.map_or(inc, |m: f64| m.max(inc)));
                            if inc > tol.containment() {
                                violations.push(Violation {
                                    region: ri,
                                    vertex: v.iter().copied().collect(),
                                    what: format!(
                                        "c* increases from {c0:.6} to {c1:.6} along model vertex {j}"
                                    ),
                                    amount: inc,
                                });
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(Certificate {
        checks,
        input_margin,
        domain_margin,
        coefficient_increase,
        violations,
    })
}

/// The smallest c* over the regions containing `x` (a point on a shared facet belongs
/// to several; c* is continuous, so they agree up to rounding).
fn coefficient_at(law: &PwaLaw, x: &DVector<f64>, tol: &Tol) -> Option<f64> {
    let loose = tol.loosened_to_containment();
    law.regions
        .iter()
        .filter(|r| r.set.contains_point(x, &loose))
        .filter_map(|r| r.coefficient.as_ref().map(|(a, b)| a.dot(x) + b))
        .reduce(f64::min)
}
