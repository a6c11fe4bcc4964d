//! No input makes the parser and validator panic: random and mutated TOML text.

use proptest::prelude::*;

const SEED: &str = r#"
version = 1
name = "fuzz"
[plant]
A = [[[1.1, 1.0], [0.0, 1.0]], [[0.6, 1.0], [0.0, 1.0]]]
B = [[[0.0], [1.0]]]
D = [[1.0, 0.0], [0.0, 1.0]]
C = [[1.0, 0.0]]
[constraints]
x = { F = [[1, 0], [0, 1], [-1, 0], [0, -1]], g = [3, 3, 3, 3] }
u = { lower = [-1], upper = [1] }
w = { F = [[1, 0], [0, 1], [-1, 0], [0, -1]], g = [0.2, 0.2, 0.2, 0.2] }
y = { lower = [-2], upper = [2] }
[inner]
lqr = { Q = [[1, 0], [0, 1]], R = [[1]] }
[outer]
kind = "vertex"
horizon = 7
[law]
kind = "interpolating-two-level"
intermediate_horizon = 3
explicit = false
merge = true
[codegen]
prefix = "fz"
real = "float"
out_of_domain = "safe"
safe_input = [0.5]
emit_coefficient = true
[tolerances]
feasibility = 1e-8
"#;

/// Tokens that make mutations hit interesting paths.
const TOKENS: &[&str] = &[
    "nan", "inf", "-inf", "0", "-1", "1e308", "-1e308", "1e-320", "[]", "[[]]", "[[[]]]", ",", "[",
    "]", "{", "}", "=", "\"", "\n", "#", "2", "0.0", "-0", "true", "x", "[plant]", "1e400",
];

fn mutate(ops: &[(usize, usize, usize)]) -> String {
    let mut s: Vec<char> = SEED.chars().collect();
    for &(pos, tok, kind) in ops {
        if s.is_empty() {
            break;
        }
        let p = pos % s.len();
        match kind % 3 {
            0 => {
                s.remove(p);
            }
            1 => {
                for (i, c) in TOKENS[tok % TOKENS.len()].chars().enumerate() {
                    s.insert(p + i, c);
                }
            }
            _ => {
                // Replace a number-ish run starting at p with a token.
                let end = (p..s.len())
                    .find(|&i| !(s[i].is_ascii_digit() || s[i] == '.' || s[i] == '-'))
                    .unwrap_or(s.len());
                let tokc: Vec<char> = TOKENS[tok % TOKENS.len()].chars().collect();
                s.splice(p..end.max(p), tokc);
            }
        }
    }
    s.into_iter().collect()
}

#[test]
fn seed_is_valid() {
    icgen::spec::parse_problem(SEED).expect("the fuzz seed must be valid");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn mutated_files_never_panic(ops in prop::collection::vec((0usize..10_000, 0usize..100, 0usize..3), 1..8)) {
        let text = mutate(&ops);
        if let Err(e) = icgen::spec::parse_problem(&text) {
            prop_assert!(!e.to_string().is_empty());
            let code = icgen::Error::from(e).exit_code();
            prop_assert!(code == 1 || code == 2);
        }
    }

    #[test]
    fn random_text_never_panics(text in "[a-zA-Z0-9_ =\\[\\]{},.\"\n#-]{0,200}") {
        let _ = icgen::spec::parse_problem(&text);
    }

    #[test]
    fn random_numbers_never_panic(
        a in prop::collection::vec(prop::num::f64::ANY, 4),
        g in prop::collection::vec(prop::num::f64::ANY, 4),
    ) {
        let fmt = |v: f64| if v.is_nan() { "nan".to_string() } else if v.is_infinite() {
            if v > 0.0 { "inf".into() } else { "-inf".into() } } else { format!("{v:e}") };
        let text = SEED.replacen(
            "x = { F = [[1, 0], [0, 1], [-1, 0], [0, -1]], g = [3, 3, 3, 3] }",
            &format!(
                "x = {{ F = [[{}, {}], [{}, {}], [-1, 0], [0, -1]], g = [{}, {}, {}, {}] }}",
                fmt(a[0]), fmt(a[1]), fmt(a[2]), fmt(a[3]), fmt(g[0]), fmt(g[1]), fmt(g[2]), fmt(g[3])
            ),
            1,
        );
        let _ = icgen::spec::parse_problem(&text);
    }
}
