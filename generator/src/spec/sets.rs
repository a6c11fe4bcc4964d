//! `[constraints]`: one constraint set in box or polytope form.

use super::check::{origin_interior, to_matrix, to_vector};
use super::error::{assumption, dimension, invalid, missing, num, numerical, SpecError};
use super::raw::RawSet;
use crate::geometry::Polytope;
use crate::model::BoxBounds;

use crate::Tol;

/// A constraint set in either form, checked for shape, finiteness, `lower < upper` and the
/// origin in its interior. Returns the polytope and, for the box form, its bounds.
pub(crate) fn set(
    key: &str,
    raw: &RawSet,
    dim: usize,
    what: &str,
    var: &str,
    tol: &Tol,
) -> Result<(Polytope, Option<BoxBounds>), SpecError> {
    let is_box = raw.lower.is_some() || raw.upper.is_some();
    let is_poly = raw.f.is_some() || raw.g.is_some();
    match (is_box, is_poly) {
        (true, true) => Err(invalid(
            key,
            "mixes the box form (lower, upper) and the polytope form (F, g); use one: \
             { lower = [...], upper = [...] } or { F = [[...]], g = [...] }",
        )),
        (false, false) => Err(missing(
            key,
            "expected a box { lower = [...], upper = [...] } or a polytope { F = [[...]], g = [...] }",
        )),
        (true, false) => {
            let lower = raw.lower.as_ref().ok_or_else(|| {
                missing(format!("{key}.lower"), "the box form needs both lower and upper")
            })?;
            let upper = raw.upper.as_ref().ok_or_else(|| {
                missing(format!("{key}.upper"), "the box form needs both lower and upper")
            })?;
            let lower = to_vector(&format!("{key}.lower"), lower, dim, what)?;
            let upper = to_vector(&format!("{key}.upper"), upper, dim, what)?;
            for i in 0..dim {
                if lower[i] >= upper[i] {
                    return Err(invalid(
                        format!("{key}.lower[{i}]"),
                        format!(
                            "lower bound {} is not below the upper bound {} ({key}.upper[{i}]); a box needs lower < upper",
                            lower[i], upper[i]
                        ),
                    ));
                }
            }
            for i in 0..dim {
                if !(lower[i] < 0.0 && upper[i] > 0.0) {
                    return Err(assumption(
                        key,
                        format!(
                            "the origin must lie in the interior of every constraint set (the book's \
                             standing assumption), so lower[{i}] < 0 < upper[{i}] is needed; found \
                             lower[{i}] = {}, upper[{i}] = {}; shift the set or the operating point",
                            num(lower[i]), num(upper[i])
                        ),
                    ));
                }
            }
            let p = Polytope::from_box(lower.as_slice(), upper.as_slice())
                .and_then(|p| Polytope::try_new(p.a().clone(), p.b().clone(), tol))
                .map_err(numerical(key))?;
            origin_interior(key, &p, |i| format!("row {i} of the box"), tol)?;
            Ok((p, Some(BoxBounds { lower, upper })))
        }
        (false, true) => {
            let f = raw.f.as_ref().ok_or_else(|| {
                missing(format!("{key}.F"), "the polytope form needs both F and g ({var} satisfies F·{var} <= g)")
            })?;
            let g = raw.g.as_ref().ok_or_else(|| {
                missing(format!("{key}.g"), "the polytope form needs both F and g ({var} satisfies F·{var} <= g)")
            })?;
            let f = to_matrix(&format!("{key}.F"), f)?;
            if f.ncols() != dim {
                return Err(dimension(
                    format!("{key}.F"),
                    format!("expected {dim} columns ({what}), found {}", f.ncols()),
                ));
            }
            let g = to_vector(&format!("{key}.g"), g, f.nrows(), &format!("one per row of {key}.F"))?;
            for i in 0..f.nrows() {
                if f.row(i).iter().all(|v| *v == 0.0) {
                    return Err(invalid(
                        format!("{key}.F[{i}]"),
                        "is all zeros, which constrains nothing (or everything); remove the row",
                    ));
                }
            }
            // Check the origin on the rows as written, before normalisation drops any row.
            let p = Polytope::try_new(f, g, tol).map_err(numerical(key))?;
            origin_interior(key, &p, |i| format!("row {i} ({key}.F[{i}]·{var} <= {key}.g[{i}])"), tol)?;
            Ok((p, None))
        }
    }
}
