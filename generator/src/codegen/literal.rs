//! Exact number literals for the emitted code.
//!
//! Rust's `{:?}` for floats prints the shortest decimal string that reads back to the
//! same value (`0.1`, `-0.5609`, `1e-7`, `5e-324`, `-0.0`), and that string is a valid
//! literal in C, C++ and Rust alike. For `float`, the value is first rounded to `f32`
//! (round to nearest, as a C compiler would) and printed as the shortest `f32` string,
//! with an `f` suffix in C.

use super::{CodegenError, Target};
use crate::spec::Real;

/// The literal of `v` in the real type `real` for `target`; `table` and `index` name
/// the entry in the error.
pub(super) fn real_literal(
    v: f64,
    real: Real,
    target: Target,
    table: &str,
    index: &str,
) -> Result<String, CodegenError> {
    let bad = |hint: &'static str| CodegenError::NotRepresentable {
        table: table.to_string(),
        index: index.to_string(),
        value: v,
        real: real.as_str(),
        hint,
    };
    if !v.is_finite() {
        return Err(bad(
            "the law has a non-finite coefficient; check the problem with `icgen law`",
        ));
    }
    Ok(match real {
        Real::Double => format!("{v:?}"),
        Real::Float => {
            let s = v as f32;
            if !s.is_finite() {
                return Err(bad(
                    "it overflows float; use codegen.real = \"double\" or rescale the plant",
                ));
            }
            match target {
                Target::C => format!("{s:?}f"),
                Target::Rust => format!("{s:?}"),
            }
        }
    })
}

/// The C and Rust names of the smallest unsigned integer type holding `max`.
pub(super) fn index_type(max: usize) -> (&'static str, &'static str, usize) {
    if max <= u8::MAX as usize {
        ("uint8_t", "u8", 1)
    } else if max <= u16::MAX as usize {
        ("uint16_t", "u16", 2)
    } else {
        ("uint32_t", "u32", 4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lit(v: f64, real: Real, target: Target) -> String {
        real_literal(v, real, target, "t", "0").unwrap()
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
            let s = lit(v, Real::Double, Target::C);
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v:e} printed as {s}");
            assert!(
                s.contains('.') || s.contains('e'),
                "{s} must read as a float"
            );
        }
        assert_eq!(lit(1.0, Real::Double, Target::C), "1.0");
        assert_eq!(lit(-0.0, Real::Double, Target::Rust), "-0.0");
    }

    #[test]
    fn float_literals_are_the_rounded_f32() {
        let s = lit(0.1, Real::Float, Target::C);
        assert_eq!(s, "0.1f");
        let v = 1.0 / 3.0;
        let s = lit(v, Real::Float, Target::Rust);
        assert_eq!(s.parse::<f32>().unwrap(), v as f32);
        assert!(real_literal(1e300, Real::Float, Target::C, "law_f", "0][0").is_err());
    }

    #[test]
    fn non_finite_is_an_error_naming_the_entry() {
        let e = real_literal(f64::NAN, Real::Double, Target::C, "law_g", "3][1").unwrap_err();
        assert!(e.to_string().contains("law_g[3][1]"), "{e}");
    }
}
