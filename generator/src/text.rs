//! Wording shared by the command line's reports and the emitted banners: counts with the
//! right plural, fixed-point numbers without a negative zero, and affine offsets with
//! their sign.

/// `n` and the noun in the right number: `1 iteration`, `3 iterations`.
pub fn count(n: usize, singular: &str, plural: &str) -> String {
    format!("{n} {}", if n == 1 { singular } else { plural })
}

/// `v` with `digits` decimals, never `-0.0000` (a value that rounds to zero is written
/// unsigned).
pub fn fixed(v: f64, digits: usize) -> String {
    let s = format!("{v:.digits$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// The offset of an affine expression as it follows a term: `+ 0.0248` or `- 0.0248`.
pub fn offset(v: f64, digits: usize) -> String {
    let magnitude = fixed(v.abs(), digits);
    if v < 0.0 && fixed(v, digits).starts_with('-') {
        format!("- {magnitude}")
    } else {
        format!("+ {magnitude}")
    }
}

/// `v` to `digits` significant digits in its shortest form (`5`, `-7.5`, `0.000075`,
/// `1.2e-9`), the same for a value in any unit; zero (and −0) as `0`.
pub fn significant(v: f64, digits: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 { "0".into() } else { format!("{v}") };
    }
    let rounded: f64 = format!("{v:.*e}", digits.saturating_sub(1))
        .parse()
        .unwrap_or(v);
    format!("{rounded}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_numbers_and_offsets_read_as_written_by_hand() {
        assert_eq!(count(1, "iteration", "iterations"), "1 iteration");
        assert_eq!(count(0, "iteration", "iterations"), "0 iterations");
        assert_eq!(
            count(2, "model vertex", "model vertices"),
            "2 model vertices"
        );
        assert_eq!(fixed(-0.00001, 4), "0.0000");
        assert_eq!(fixed(-0.0, 4), "0.0000");
        assert_eq!(fixed(-0.5, 4), "-0.5000");
        assert_eq!(fixed(2.0, 4), "2.0000");
        assert_eq!(offset(-0.0248, 4), "- 0.0248");
        assert_eq!(offset(0.0248, 4), "+ 0.0248");
        assert_eq!(offset(-0.00001, 4), "+ 0.0000");
        assert_eq!(offset(-2.0, 4), "- 2.0000");
        assert_eq!(significant(-7.5, 6), "-7.5");
        assert_eq!(significant(7.500000000001, 6), "7.5");
        assert_eq!(significant(7.5e-5, 6), "0.000075");
        assert_eq!(significant(1.23456789e-12, 6), "0.00000000000123457");
        assert_eq!(significant(-0.0, 6), "0");
    }
}
