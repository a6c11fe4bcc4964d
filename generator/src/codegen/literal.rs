//! Exact number literals for the emitted code.
//!
//! Rust's `{:?}` for floats prints the shortest decimal string that reads back to the
//! same value (`0.1`, `-0.5609`, `1e-7`, `5e-324`, `-0.0`), and that string is a valid
//! literal in C, C++ and Rust alike. For `float`, the value is first rounded to `f32`
//! (round to nearest, as a C compiler would) and printed as the shortest `f32` string,
//! with an `f` suffix in C.

use crate::spec::Real;

/// The literal of `v` (finite, checked by the emission model) in the real type `real`:
/// the shortest decimal that reads back to the same `f64`, or to the same `f32` after
/// rounding, with `float_suffix` appended for `float` (C's `f`).
fn real_literal(v: f64, real: Real, float_suffix: &str) -> String {
    match real {
        Real::Double => format!("{v:?}"),
        Real::Float => format!("{:?}{float_suffix}", v as f32),
    }
}

/// `values` as literals separated by ", ".
pub(super) fn real_list(values: &[f64], real: Real, float_suffix: &str) -> String {
    values
        .iter()
        .map(|v| real_literal(*v, real, float_suffix))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The filters every target shares: its templates' `filters` modules re-export them.
pub(super) mod shared_filters {
    use askama::{Result, Values};

    /// Indices separated by ", ".
    #[askama::filter_fn]
    pub fn indices(v: &[usize], _: &dyn Values) -> Result<String> {
        Ok(v.iter()
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lit(v: f64, real: Real, suffix: &str) -> String {
        real_literal(v, real, suffix)
    }

    #[test]
    fn double_literals_round_trip() {
        let values = [
            0.0,
            -0.0,
            1.0,
            0.1,
            -0.5609,
            1e-7,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            1.0 / 3.0,
        ];
        for v in values {
            let s = lit(v, Real::Double, "f");
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v:e} printed as {s}");
            assert!(
                s.contains('.') || s.contains('e'),
                "{s} must read as a float"
            );
        }
        assert_eq!(lit(1.0, Real::Double, "f"), "1.0");
        assert_eq!(lit(-0.0, Real::Double, ""), "-0.0");
    }

    #[test]
    fn float_literals_are_the_rounded_f32() {
        let s = lit(0.1, Real::Float, "f");
        assert_eq!(s, "0.1f");
        let v = 1.0 / 3.0;
        let s = lit(v, Real::Float, "");
        assert_eq!(s.parse::<f32>().unwrap(), v as f32);
    }
}
