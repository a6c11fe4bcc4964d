
/// The operating state x_eq (`[operating_point]` of law.toml), in the user's units.
pub const OPERATING_STATE: [Real; NX] = [{{ op.x|reals(m.real) }}];
/// The operating input u_eq.
pub const OPERATING_INPUT: [Real; NU] = [{{ op.u|reals(m.real) }}];
{%- if let Some(b) = op.u_box %}
/// The absolute box U (u_eq plus the deviation bounds).
const ABSOLUTE_INPUT_LOWER: [Real; NU] = [{{ b.0|reals(m.real) }}];
const ABSOLUTE_INPUT_UPPER: [Real; NU] = [{{ b.1|reals(m.real) }}];
{%- endif %}

/// The law in absolute signals: [`eval`] takes and returns deviations `x - OPERATING_STATE`,
/// `u - OPERATING_INPUT`; this takes the absolute state and returns the absolute input,
/// `u = OPERATING_INPUT + (the law at x - OPERATING_STATE)`{% if op.u_box.is_some() %}, clamped into the absolute box U{% endif %}. The status is
/// [`eval`]'s at `x - OPERATING_STATE`; a non-finite state gives `Status::NotFinite` and the safe
/// input plus `OPERATING_INPUT`.
#[must_use]
pub fn eval_absolute(x: &[Real; NX]{% if op.workspace %}, ws: &mut Workspace{% endif %}) -> (Status, [Real; NU]) {
    let mut dx = [0.0; NX];
    for ((d, xi), e) in dx.iter_mut().zip(x.iter()).zip(OPERATING_STATE.iter()) {
        *d = xi - e;
    }
    let (status, mut u) = eval(&dx{% if op.workspace %}, ws{% endif %});
{%- if op.u_box.is_some() %}
    let bounds = ABSOLUTE_INPUT_LOWER.iter().zip(ABSOLUTE_INPUT_UPPER.iter());
    for ((ui, e), (lo, hi)) in u.iter_mut().zip(OPERATING_INPUT.iter()).zip(bounds) {
        let v = *ui + e;
        // The deviation law is inside U - OPERATING_INPUT; the addition may round past U's bound.
        *ui = if v < *lo {
            *lo
        } else if v > *hi {
            *hi
        } else {
            v
        };
    }
{%- else %}
    for (ui, e) in u.iter_mut().zip(OPERATING_INPUT.iter()) {
        *ui += e;
    }
{%- endif %}
    (status, u)
}
