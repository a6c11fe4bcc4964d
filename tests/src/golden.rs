//! Comparison of emitted files with their goldens (`tests/golden`), up to the last bits
//! of the numbers that LMI designs produce.
//!
//! The interior-point SDP solver's answers (P_i of a QP interpolation, the ISS P, and the
//! margins computed from them) differ in their last digits between machines: LAPACK's
//! eigenvalue routines inside Clarabel take the BLAS kernels the CPU dispatches to. A
//! golden is a snapshot of the emitted text, not of those bits (the equivalence tests
//! check the numbers the code computes), so the comparison treats every number literal
//! as a number: the text between numbers must be equal, and each pair of numbers equal
//! to `REL` relative or `ABS` absolute (rounding-level figures such as a certificate
//! margin of 4e-11).

/// Relative tolerance on a number literal.
const REL: f64 = 1e-7;
/// Absolute tolerance on a number literal.
const ABS: f64 = 1e-9;

/// One token: a number literal or one other character.
#[derive(Debug, PartialEq)]
enum Token<'a> {
    Number(&'a str, f64),
    Char(char),
}

/// The tokens of `text`. A number starts at a digit (or a sign or point followed by a
/// digit) that does not continue an identifier, so `ex4_4` and `x1` stay text.
fn tokens(text: &str) -> Vec<Token<'_>> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            || ((b[i] == b'-' || b[i] == b'+' || b[i] == b'.')
                && i + 1 < b.len()
                && (b[i + 1].is_ascii_digit()
                    || (b[i + 1] == b'.' && i + 2 < b.len() && b[i + 2].is_ascii_digit())));
        if starts && (i == 0 || !ident(b[i - 1])) {
            let mut j = i + 1;
            while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.') {
                j += 1;
            }
            if j + 1 < b.len()
                && (b[j] == b'e' || b[j] == b'E')
                && (b[j + 1].is_ascii_digit()
                    || ((b[j + 1] == b'-' || b[j + 1] == b'+')
                        && j + 2 < b.len()
                        && b[j + 2].is_ascii_digit()))
            {
                j += 2;
                while j < b.len() && b[j].is_ascii_digit() {
                    j += 1;
                }
            }
            let s = &text[i..j];
            if let Ok(v) = s.parse::<f64>() {
                out.push(Token::Number(s, v));
                i = j;
                continue;
            }
        }
        let c = text[i..]
            .chars()
            .next()
            .expect("a character at a char boundary");
        out.push(Token::Char(c));
        i += c.len_utf8();
    }
    out
}

/// `Ok` when `emitted` equals `expected` up to the rounding of its numbers (see the
/// module docs); otherwise the first difference, with its line.
pub fn same_up_to_rounding(expected: &str, emitted: &str) -> Result<(), String> {
    let (a, b) = (tokens(expected), tokens(emitted));
    let mut line = 1;
    for (x, y) in a.iter().zip(&b) {
        let same = match (x, y) {
            (Token::Char(p), Token::Char(q)) => p == q,
            (Token::Number(_, p), Token::Number(_, q)) => {
                (p - q).abs() <= REL * p.abs().max(q.abs()) + ABS
            }
            _ => false,
        };
        if !same {
            return Err(format!("line {line}: {x:?} in the golden, {y:?} emitted"));
        }
        if *x == Token::Char('\n') {
            line += 1;
        }
    }
    if a.len() != b.len() {
        return Err(format!(
            "line {line}: one file ends first ({} tokens in the golden, {} emitted)",
            a.len(),
            b.len()
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::same_up_to_rounding;

    #[test]
    fn numbers_compare_as_numbers_and_text_as_text() {
        let golden = "P_2 = [[5.191738182487672, 9.98]] margin -4.765e-11; ex4_4 x1 21 regions\n";
        assert!(same_up_to_rounding(
            golden,
            "P_2 = [[5.19173818258412, 9.98]] margin -4.160e-11; ex4_4 x1 21 regions\n"
        )
        .is_ok());
        for changed in [
            "P_2 = [[5.1917, 9.98]] margin -4.765e-11; ex4_4 x1 21 regions\n",
            "P_2 = [[5.191738182487672, 9.98]] margin -4.765e-11; ex4_5 x1 21 regions\n",
            "P_2 = [[5.191738182487672, 9.98]] margin -4.765e-11; ex4_4 x1 22 regions\n",
            "P_2 = [[5.191738182487672, 9.98]] margin -4.765e-11; ex4_4 x2 21 regions\n",
            "P_2 = [[5.191738182487672, 9.98]] margin -4.765e-11; ex4_4 x1 21 regions\nmore",
        ] {
            assert!(same_up_to_rounding(golden, changed).is_err(), "{changed}");
        }
    }
}
