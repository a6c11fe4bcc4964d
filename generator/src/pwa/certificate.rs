//! The recursive-feasibility certificate of an explicit law.
//!
//! On each region the law is affine and so is the successor map for a fixed model
//! vertex and disturbance, so the image of a region is the convex hull of the images of
//! its vertices. Checking every region vertex against every model vertex and every
//! vertex of W (u ∈ U, successor in the domain) therefore proves that every state of
//! the regions stays in the domain with an admissible input, exactly up to tolerance;
//! the partition check (`partition.rs`: regions inside the domain, interiors disjoint,
//! volumes adding up to the domain's) proves that the regions are the whole domain.
//!
//! For interpolating laws c* is convex on the domain (the value of a parametric LP) and
//! affine on each region, so `c*(successor) - c*(x)` is convex in (x, w) on a region ×
//! W and its maximum is at the vertices: the vertex checks prove that c* never
//! increases, with or without disturbance (Theorems 4.2 and 5.2), and for any convex
//! combination of the model vertices.

use nalgebra::DVector;
use serde::Serialize;

use super::partition::check_partition;
use super::{Partition, PwaLaw};
use crate::geometry::GeometryError;
use crate::model::ConstrainedSystem;
use crate::Tol;

/// One failed check.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Violation {
    /// Index into [`PwaLaw::regions`] of the region whose vertex fails.
    pub region: usize,
    /// The region vertex checked (length nx).
    pub vertex: Vec<f64>,
    /// Which condition fails, as a sentence with the offending input, successor or c*
    /// values (and, for the last two, the model vertex).
    pub what: String,
    /// By how much (positive): the distance outside U or the domain, or the increase
    /// of c*; always above `tol.containment()`.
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
    /// Largest increase of c* along a successor, over every model vertex and every
    /// vertex of W; `None` for laws without a coefficient.
    pub coefficient_increase: Option<f64>,
    /// The partition check (`None` for the c*-only check of an unmerged law).
    pub partition: Option<Partition>,
    /// Every failed check, in region, vertex, model-vertex order (for [`certify`], the
    /// c* checks on the unmerged law follow); empty when the law is certified.
    pub violations: Vec<Violation>,
}

impl Certificate {
    /// Whether the law is certified: no check failed beyond `tol.containment()`.
    pub fn holds(&self) -> bool {
        self.violations.is_empty()
    }
}

/// Checks recursive feasibility (and, for interpolating laws, that c* never increases
/// along a successor) of `law` for the model vertices, input set and disturbance of
/// `sys`, and that its regions partition its domain. Violations beyond `tol.containment()` are reported with the
/// region and vertex.
pub fn verify(
    law: &PwaLaw,
    sys: &ConstrainedSystem,
    tol: &Tol,
) -> Result<Certificate, GeometryError> {
    check(law, sys, Checks::All, tol)
}

/// The certificate of a law to emit: [`verify`] on `law`, and, where merging left some
/// regions without an affine c*, the c* condition checked on `unmerged` (the same
/// function, on regions where c* is affine).
pub fn certify(
    law: &PwaLaw,
    unmerged: &PwaLaw,
    sys: &ConstrainedSystem,
    tol: &Tol,
) -> Result<Certificate, GeometryError> {
    let mut c = verify(law, sys, tol)?;
    if c.coefficient_increase.is_none() {
        let cu = check(unmerged, sys, Checks::CoefficientOnly, tol)?;
        c.coefficient_increase = cu.coefficient_increase;
        c.violations.extend(cu.violations);
    }
    Ok(c)
}

/// Which conditions [`check`] tests.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Checks {
    /// Inputs in U, successors in the domain, c* not increasing.
    All,
    /// Only that c* does not increase.
    CoefficientOnly,
}

fn check(
    law: &PwaLaw,
    sys: &ConstrainedSystem,
    which: Checks,
    tol: &Tol,
) -> Result<Certificate, GeometryError> {
    let feasibility = which == Checks::All;
    let u = sys.u();
    let dist = sys.model().disturbance();
    let w_points: Vec<DVector<f64>> = match dist {
        Some(d) => d.extreme_inputs(tol)?,
        None => vec![DVector::zeros(law.nx)],
    };
    let mut checks = 0;
    let mut input_margin = f64::INFINITY;
    let mut domain_margin = f64::INFINITY;
    let mut coefficient_increase: Option<f64> = None;
    let check_coefficient =
        law.coefficient_row || law.regions.iter().all(|r| r.coefficient.is_some());
    let mut violations = Vec::new();
    for (ri, region) in law.regions.iter().enumerate() {
        for v in &region.vertices {
            let uv = law.input(region.law, v);
            let slack_u = -u.max_violation(&uv);
            input_margin = input_margin.min(slack_u);
            if feasibility && slack_u < -tol.containment() {
                violations.push(Violation {
                    region: ri,
                    vertex: v.iter().copied().collect(),
                    what: "u is outside U".to_string(),
                    amount: -slack_u,
                });
            }
            let c_here = law.coefficient(ri, v);
            for (j, vertex) in sys.model().vertices().iter().enumerate() {
                for w in &w_points {
                    checks += 1;
                    let next = &vertex.a * v + &vertex.b * &uv + w;
                    let slack = -law.domain.max_violation(&next);
                    domain_margin = domain_margin.min(slack);
                    if slack < -tol.containment() {
                        if !feasibility {
                            continue;
                        }
                        violations.push(Violation {
                            region: ri,
                            vertex: v.iter().copied().collect(),
                            what: format!("the successor under model vertex {j} leaves the domain"),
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
    let partition = if feasibility {
        Some(check_partition(law, &mut violations, tol)?)
    } else {
        None
    };
    Ok(Certificate {
        checks,
        input_margin,
        domain_margin,
        coefficient_increase,
        partition,
        violations,
    })
}

/// The smallest c* over the regions containing `x` (a point on a shared facet belongs
/// to several; c* is continuous, so they agree up to rounding).
fn coefficient_at(law: &PwaLaw, x: &DVector<f64>, tol: &Tol) -> Option<f64> {
    let loose = tol.loosened_to_containment();
    (0..law.regions.len())
        .filter(|&i| law.regions[i].set.contains_point(x, &loose))
        .filter_map(|i| law.coefficient(i, x))
        .reduce(f64::min)
}

impl crate::model::Rescale for Certificate {
    /// The violating vertices change units; the margins and amounts stay the
    /// normalised figures the certificate was computed with.
    fn rescale(&self, s: &crate::model::Scaling) -> Self {
        Certificate {
            violations: self
                .violations
                .iter()
                .map(|v| Violation {
                    // A partition failure names no vertex (an empty list).
                    vertex: if v.vertex.len() == s.x().len() {
                        s.state(&DVector::from_column_slice(&v.vertex))
                            .iter()
                            .copied()
                            .collect()
                    } else {
                        v.vertex.clone()
                    },
                    ..v.clone()
                })
                .collect(),
            ..self.clone()
        }
    }
}
