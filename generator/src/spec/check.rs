//! Small numerical checks used by validation: shapes, finiteness, the origin in the
//! interior, boundedness, symmetry and definiteness.
//!
//! They use [`crate::opt::lp`] directly, so validation does not depend on the rest
//! of the polytope library.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use super::error::{assumption, dimension, matrix, num, numerical, quoted, SpecError};
use super::raw::RawMatrix;
use crate::geometry::{GeometryError, Polytope};
use crate::opt::lp;
use crate::opt::SolverError;

use crate::Tol;

/// Converts a list of rows into a matrix, checking that it is non-empty, not ragged and
/// finite. Shape requirements are checked by the caller, which knows what to say.
pub(crate) fn to_matrix(key: &str, raw: &RawMatrix) -> Result<DMatrix<f64>, SpecError> {
    if raw.is_empty() {
        return Err(dimension(
            key,
            "expected a matrix (a non-empty list of rows), found an empty list",
        ));
    }
    let cols = raw[0].len();
    for (i, row) in raw.iter().enumerate() {
        if row.is_empty() {
            return Err(dimension(
                format!("{key}[{i}]"),
                "expected a non-empty row of numbers, found an empty list",
            ));
        }
        if row.len() != cols {
            return Err(dimension(
                format!("{key}[{i}]"),
                format!(
                    "has {} numbers but {key}[0] has {cols}; every row of a matrix needs the same length",
                    row.len()
                ),
            ));
        }
        for (j, v) in row.iter().enumerate() {
            finite(&format!("{key}[{i}][{j}]"), *v)?;
        }
    }
    Ok(DMatrix::from_fn(raw.len(), cols, |i, j| raw[i][j]))
}

/// Converts a list of numbers into a vector of length `len`; `what` explains where the
/// length comes from, e.g. "the state dimension from plant.A".
pub(crate) fn to_vector(
    key: &str,
    raw: &[f64],
    len: usize,
    what: &str,
) -> Result<DVector<f64>, SpecError> {
    if raw.len() != len {
        return Err(dimension(
            key,
            format!(
                "expected {len} number{} ({what}), found {}",
                if len == 1 { "" } else { "s" },
                raw.len()
            ),
        ));
    }
    for (i, v) in raw.iter().enumerate() {
        finite(&format!("{key}[{i}]"), *v)?;
    }
    Ok(DVector::from_column_slice(raw))
}

/// Rejects NaN and infinities (TOML can write `nan` and `inf`).
pub(crate) fn finite(key: &str, v: f64) -> Result<(), SpecError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(SpecError::NonFinite {
            key: key.to_string(),
            message: format!("expected a finite number, found {}", num(v)),
        })
    }
}

/// `"2×3"`.
pub(crate) fn shape(m: &DMatrix<f64>) -> String {
    format!("{}×{}", m.nrows(), m.ncols())
}

/// The origin lies strictly inside `p`: with unit-norm rows, every `b_i` (the distance of
/// facet i from the origin) exceeds the feasibility tolerance. This also proves `p`
/// non-empty. `rows` describes how the rows were written, for the message.
pub(crate) fn origin_interior(
    key: &str,
    p: &Polytope,
    row_name: impl Fn(usize) -> String,
    tol: &Tol,
) -> Result<(), SpecError> {
    for (i, bi) in p.b().iter().enumerate() {
        if *bi <= tol.feasibility() {
            let where_ = if *bi < -tol.feasibility() {
                "outside"
            } else {
                "on the boundary"
            };
            return Err(assumption(
                key,
                format!(
                    "the origin must lie in the interior of every constraint set (the book's \
                     standing assumption), but it is {where_} of {} (its distance from the \
                     origin is {}); shift the set or the operating point so that 0 is \
                     strictly inside",
                    row_name(i),
                    num(*bi)
                ),
            ));
        }
    }
    Ok(())
}

/// `p` is bounded: `±x_i` is bounded above on `p` for every coordinate i (2n LPs). `p`
/// must be non-empty (checked before by [`origin_interior`]). Returns the half-extents
/// `max(|min x_i|, |max x_i|)` of its bounding box, which set the normalised units
/// ([`crate::model::Scaling`]).
pub(crate) fn bounded(
    key: &str,
    p: &Polytope,
    var: &str,
    tol: &Tol,
) -> Result<DVector<f64>, SpecError> {
    let n = p.dim();
    let mut extent = DVector::zeros(n);
    for i in 0..n {
        for sign in [1.0, -1.0] {
            let mut c = DVector::zeros(n);
            c[i] = sign;
            match lp::maximize(&c, p.a(), p.b(), tol) {
                Ok(s) => extent[i] = f64::max(extent[i], s.x[i].abs()),
                Err(SolverError::Unbounded) => {
                    let dir = if sign > 0.0 { "+" } else { "-" };
                    return Err(assumption(
                        key,
                        format!(
                            "the set is unbounded in direction {dir}{var}_{}; the state and input \
                             sets must be bounded polytopes — add rows that limit every \
                             component (or use the box form lower/upper)",
                            i + 1
                        ),
                    ));
                }
                Err(SolverError::Infeasible) => {
                    return Err(assumption(
                        key,
                        "the set is empty; it must contain the origin",
                    ))
                }
                Err(e) => {
                    return Err(numerical(key)(GeometryError::lp(format!(
                        "checking that {key} is bounded"
                    ))(e)))
                }
            }
        }
    }
    Ok(extent)
}

/// Symmetric up to a tolerance relative to the largest entry.
pub(crate) fn symmetric(key: &str, m: &DMatrix<f64>, tol: &Tol) -> Result<(), SpecError> {
    let scale = m.amax().max(1.0);
    for i in 0..m.nrows() {
        for j in (i + 1)..m.ncols() {
            if (m[(i, j)] - m[(j, i)]).abs() > tol.feasibility() * scale {
                return Err(matrix(
                    key,
                    format!(
                        "must be symmetric, but entry [{i}][{j}] = {} differs from [{j}][{i}] = {}",
                        m[(i, j)],
                        m[(j, i)]
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Smallest eigenvalue of a symmetric matrix.
pub(crate) fn min_eigenvalue(m: &DMatrix<f64>) -> f64 {
    SymmetricEigen::new(m.clone())
        .eigenvalues
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
}

/// Symmetric positive semidefinite (`strict = false`) or definite (`strict = true`).
pub(crate) fn definite(
    key: &str,
    m: &DMatrix<f64>,
    strict: bool,
    tol: &Tol,
) -> Result<(), SpecError> {
    symmetric(key, m, tol)?;
    let lambda = min_eigenvalue(m);
    let margin = tol.feasibility() * m.amax().max(1.0);
    if strict && lambda <= margin {
        return Err(matrix(
            key,
            format!(
                "must be positive definite, but its smallest eigenvalue is {lambda:.3e}; \
                 use a weight with strictly positive eigenvalues (e.g. a positive diagonal)"
            ),
        ));
    }
    if !strict && lambda < -margin {
        return Err(matrix(
            key,
            format!(
                "must be positive semidefinite, but its smallest eigenvalue is {lambda:.3e}; \
                 use a weight with non-negative eigenvalues (e.g. a non-negative diagonal)"
            ),
        ));
    }
    Ok(())
}

/// C99/C11/C23 keywords (and C++ keywords that are common pitfalls), which cannot be a
/// symbol prefix on their own.
const C_KEYWORDS: &[&str] = &[
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "_Alignas",
    "_Alignof",
    "_Atomic",
    "_Bool",
    "_Complex",
    "_Generic",
    "_Imaginary",
    "_Noreturn",
    "_Static_assert",
    "_Thread_local",
    "alignas",
    "alignof",
    "bool",
    "constexpr",
    "false",
    "nullptr",
    "static_assert",
    "thread_local",
    "true",
    "typeof",
    "typeof_unqual",
    "class",
    "delete",
    "new",
    "namespace",
    "operator",
    "private",
    "protected",
    "public",
    "template",
    "this",
    "throw",
    "try",
    "catch",
    "virtual",
];

/// Longest accepted prefix, so that `<prefix>_<name>` stays well within the identifier
/// lengths every C toolchain handles.
pub(crate) const MAX_PREFIX_LEN: usize = 48;

/// A valid, non-reserved C identifier that is not a keyword.
pub(crate) fn c_identifier(key: &str, s: &str) -> Result<(), SpecError> {
    let bad = |why: String| {
        super::error::invalid(
            key,
            format!(
                "expected a C identifier (letters, digits and _, not starting with a digit), found \"{}\": {why}",
                quoted(s)
            ),
        )
    };
    let first = match s.chars().next() {
        None => return Err(bad("it is empty".into())),
        Some(c) => c,
    };
    if let Some(c) = s
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_'))
    {
        return Err(bad(format!("'{}' is not allowed", quoted(&c.to_string()))));
    }
    if first.is_ascii_digit() {
        return Err(bad("it starts with a digit".into()));
    }
    if s.starts_with("__")
        || (first == '_' && s.chars().nth(1).is_some_and(|c| c.is_ascii_uppercase()))
    {
        return Err(bad(
            "identifiers starting with __ or _ and a capital letter are reserved by C".into(),
        ));
    }
    if C_KEYWORDS.contains(&s) {
        return Err(bad("it is a C (or C++) keyword".into()));
    }
    if s.len() > MAX_PREFIX_LEN {
        return Err(bad(format!(
            "it is longer than {MAX_PREFIX_LEN} characters"
        )));
    }
    Ok(())
}
