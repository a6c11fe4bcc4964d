//! `[signals]`: names and units of the states, inputs and outputs, for the text, the
//! CSV and the pictures (the numbers never depend on them).

use serde::Serialize;

use super::error::{dimension, invalid, SpecError};
use super::raw::{RawSignal, RawSignals};

/// Longest accepted name and unit.
const MAX_NAME: usize = 32;
const MAX_UNIT: usize = 16;

/// One named signal.
#[derive(Clone, Debug, Serialize, PartialEq, Eq)]
pub struct Signal {
    /// An identifier: letters, digits and `_`, starting with a letter.
    pub name: String,
    /// The unit, when given.
    pub unit: Option<String>,
}

/// The names of x, u and y: given, or `x1 … xn`, `u1 … um`, `y1 … yp`.
#[derive(Clone, Debug, Serialize, PartialEq, Eq)]
pub struct Signals {
    /// The states.
    pub x: Vec<Signal>,
    /// The inputs.
    pub u: Vec<Signal>,
    /// The outputs (empty without outputs).
    pub y: Vec<Signal>,
    /// Whether any name or unit was given (the default names are not listed then).
    pub given: bool,
}

impl Signals {
    /// The default names of a plant with `nx` states, `nu` inputs and `ny` outputs.
    pub fn numbered(nx: usize, nu: usize, ny: usize) -> Signals {
        let list = |c: &str, n: usize| {
            (1..=n)
                .map(|i| Signal {
                    name: format!("{c}{i}"),
                    unit: None,
                })
                .collect()
        };
        Signals {
            x: list("x", nx),
            u: list("u", nu),
            y: list("y", ny),
            given: false,
        }
    }

    /// State i's label for a picture or a table: `name [unit]`, or `name`.
    pub fn x_label(&self, i: usize) -> String {
        label(self.x.get(i), "x", i)
    }

    /// Input i's label.
    pub fn u_label(&self, i: usize) -> String {
        label(self.u.get(i), "u", i)
    }

    /// Output i's label.
    pub fn y_label(&self, i: usize) -> String {
        label(self.y.get(i), "y", i)
    }
}

impl Signals {
    /// State i as a function of time for a panel title: `name(k) [unit]`.
    pub fn x_series(&self, i: usize) -> String {
        series(self.x.get(i), "x", i)
    }

    /// Input i as a function of time.
    pub fn u_series(&self, i: usize) -> String {
        series(self.u.get(i), "u", i)
    }
}

fn series(s: Option<&Signal>, c: &str, i: usize) -> String {
    match s {
        Some(Signal {
            name,
            unit: Some(u),
        }) => format!("{name}(k) [{u}]"),
        Some(Signal { name, unit: None }) => format!("{name}(k)"),
        None => format!("{c}{}(k)", i + 1),
    }
}

fn label(s: Option<&Signal>, c: &str, i: usize) -> String {
    match s {
        Some(Signal {
            name,
            unit: Some(u),
        }) => format!("{name} [{u}]"),
        Some(Signal { name, unit: None }) => name.clone(),
        None => format!("{c}{}", i + 1),
    }
}

/// Validates `[signals]` against the dimensions; `states_named`: whether the plant's
/// state is its own (a state-space plant) rather than a history of outputs and inputs.
pub(crate) fn signals(
    raw: Option<&RawSignals>,
    nx: usize,
    nu: usize,
    ny: usize,
    states_named: bool,
) -> Result<Signals, SpecError> {
    let mut out = Signals::numbered(nx, nu, ny);
    let Some(raw) = raw else {
        return Ok(out);
    };
    if raw.x.is_some() && !states_named {
        return Err(invalid(
            "signals.x",
            "the state of an input–output plant is its history of outputs and inputs, \
             named by signals.y and signals.u; remove signals.x",
        ));
    }
    for (key, list, n, what, target) in [
        ("signals.x", &raw.x, nx, "states (from plant.A)", &mut out.x),
        ("signals.u", &raw.u, nu, "inputs (from plant.B)", &mut out.u),
        (
            "signals.y",
            &raw.y,
            ny,
            "outputs (rows of plant.C)",
            &mut out.y,
        ),
    ] {
        let Some(list) = list else { continue };
        if list.len() != n {
            return Err(dimension(
                key,
                format!(
                    "lists {} signal{} but the plant has {n} {what}",
                    list.len(),
                    if list.len() == 1 { "" } else { "s" }
                ),
            ));
        }
        let mut checked = Vec::with_capacity(n);
        for (i, s) in list.iter().enumerate() {
            checked.push(signal(&format!("{key}[{}]", i + 1), s)?);
        }
        for (i, s) in checked.iter().enumerate() {
            if let Some(t) = checked[..i]
                .iter()
                .find(|t| t.name.eq_ignore_ascii_case(&s.name))
            {
                let why = if t.name == s.name {
                    format!("\"{}\" names two signals", s.name)
                } else {
                    format!(
                        "\"{}\" and \"{}\" differ only in case, but they become the same \
                         upper-case index constant in the emitted code",
                        t.name, s.name
                    )
                };
                return Err(invalid(
                    format!("{key}[{}].name", i + 1),
                    format!("{why}; give each its own name"),
                ));
            }
        }
        *target = checked;
        out.given = true;
    }
    Ok(out)
}

fn signal(key: &str, raw: &RawSignal) -> Result<Signal, SpecError> {
    let name = &raw.name;
    let mut chars = name.chars();
    let identifier = chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !identifier || name.len() > MAX_NAME {
        return Err(invalid(
            format!("{key}.name"),
            format!(
                "\"{name}\" is not a signal name: use letters, digits and _, starting with a \
                 letter, at most {MAX_NAME} characters (it becomes a CSV column and an index \
                 name in the emitted code)"
            ),
        ));
    }
    if let Some(unit) = &raw.unit {
        let printable = unit
            .chars()
            .all(|c| !c.is_control() && !matches!(c, '"' | '\\' | '*' | '(' | ')' | ','));
        if unit.is_empty() || unit.chars().count() > MAX_UNIT || !printable {
            return Err(invalid(
                format!("{key}.unit"),
                format!(
                    "\"{unit}\" is not a unit: give 1 to {MAX_UNIT} printable characters \
                     without quotes, backslashes, commas, parentheses or '*' (e.g. \"m/s\", \
                     \"degC\")"
                ),
            ));
        }
    }
    Ok(Signal {
        name: name.clone(),
        unit: raw.unit.clone(),
    })
}
