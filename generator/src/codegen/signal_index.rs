//! The index constants of named signals in the emitted code: for each `[signals]` name,
//! `#define <PREFIX>_X_<NAME> i` in C and `pub const X_<NAME>: usize = i;` in Rust, so
//! that a caller writes `x[CSTR_X_TEMPERATURE]` instead of `x[1]`. Emitted only when
//! law.toml names its signals (the default names `x1 …` would add nothing).

use serde::Serialize;

use crate::spec::Problem;

/// One named component of x, u or y.
#[derive(Clone, Debug, Serialize, PartialEq, Eq)]
pub struct SignalIndex {
    /// `X_<NAME>`, `U_<NAME>` or `Y_<NAME>`, upper case (names are identifiers, unique
    /// in their list without regard to case: checked by the spec layer).
    pub constant: String,
    /// The component's index in its array.
    pub index: usize,
    /// `x[i] name [unit]`, for the comment.
    pub label: String,
}

/// The index constants of `p`'s named signals: states, inputs, then outputs (empty
/// when law.toml has no `[signals]`).
pub fn signal_indices(p: &Problem) -> Vec<SignalIndex> {
    let s = &p.signals;
    if !s.given {
        return Vec::new();
    }
    let mut out = Vec::new();
    for (letter, list, label) in [
        ("x", &s.x, &(|i| s.x_label(i)) as &dyn Fn(usize) -> String),
        ("u", &s.u, &|i| s.u_label(i)),
        ("y", &s.y, &|i| s.y_label(i)),
    ] {
        for (i, signal) in list.iter().enumerate() {
            out.push(SignalIndex {
                constant: format!(
                    "{}_{}",
                    letter.to_ascii_uppercase(),
                    signal.name.to_ascii_uppercase()
                ),
                index: i,
                label: format!("{letter}[{i}] {}", label(i)),
            });
        }
    }
    out
}
