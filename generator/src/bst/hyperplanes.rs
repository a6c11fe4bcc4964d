//! The distinct hyperplanes of a partition, identified up to sign and tolerance.

use nalgebra::DVector;

use crate::pwa::PwaLaw;
use crate::Tol;

/// The distinct hyperplanes `a·x = b` of all region rows, in order of first appearance
/// (regions in order, rows in order). Rows are unit-norm, so `a·x = b` and `-a·x = -b`
/// are the same hyperplane when they agree up to `tol.redundancy()` in every coefficient
/// (the tolerance under which two rows are duplicates).
///
/// Each hyperplane is stored with a canonical sign: the first coefficient of magnitude at
/// least `1/(2√n)` is positive. A unit vector always has a coefficient of magnitude at least
/// `1/√n`, so this coefficient is far from zero and the sign cannot flip under rounding.
pub(crate) fn distinct_hyperplanes(law: &PwaLaw, tol: &Tol) -> Vec<(DVector<f64>, f64)> {
    let n = law.nx;
    let threshold = 0.5 / (n as f64).sqrt();
    let mut out: Vec<(DVector<f64>, f64)> = Vec::new();
    for region in &law.regions {
        for (a, b) in region.set.rows() {
            let known = out.iter().any(|(c, d)| {
                let same = (&a - c).amax() <= tol.redundancy() && (b - d).abs() <= tol.redundancy();
                let opposite =
                    (&a + c).amax() <= tol.redundancy() && (b + d).abs() <= tol.redundancy();
                same || opposite
            });
            if known {
                continue;
            }
            let lead = a
                .iter()
                .find(|v| v.abs() >= threshold)
                .copied()
                .unwrap_or(1.0);
            if lead < 0.0 {
                out.push((-a, -b));
            } else {
                out.push((a, b));
            }
        }
    }
    out
}
