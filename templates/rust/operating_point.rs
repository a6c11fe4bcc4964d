
/// The operating state x_eq (`[operating_point]` of law.toml), in the user's units.
pub const X_EQ: [Real; NX] = [{{ op.x|reals(m.real) }}];
/// The operating input u_eq.
pub const U_EQ: [Real; NU] = [{{ op.u|reals(m.real) }}];
{%- if let Some(b) = op.u_box %}
/// The absolute box U (u_eq plus the deviation bounds).
const U_ABS_LOWER: [Real; NU] = [{{ b.0|reals(m.real) }}];
const U_ABS_UPPER: [Real; NU] = [{{ b.1|reals(m.real) }}];
{%- endif %}

/// The law in absolute signals: [`eval`] takes and returns deviations `x - X_EQ`,
/// `u - U_EQ`; this takes the absolute state and returns the absolute input,
/// `u = U_EQ + (the law at x - X_EQ)`{% if op.u_box.is_some() %}, clamped into the absolute box U{% endif %}. The status is
/// [`eval`]'s at `x - X_EQ`; a non-finite state gives `Status::NotFinite` and the safe
/// input plus `U_EQ`.
#[must_use]
pub fn eval_absolute(x: &[Real; NX]{% if op.workspace %}, ws: &mut Workspace{% endif %}) -> (Status, [Real; NU]) {
    let mut dx = [0.0; NX];
    for ((d, xi), e) in dx.iter_mut().zip(x.iter()).zip(X_EQ.iter()) {
        *d = xi - e;
    }
    let (status, mut u) = eval(&dx{% if op.workspace %}, ws{% endif %});
{%- if op.u_box.is_some() %}
    let bounds = U_ABS_LOWER.iter().zip(U_ABS_UPPER.iter());
    for ((ui, e), (lo, hi)) in u.iter_mut().zip(U_EQ.iter()).zip(bounds) {
        let v = *ui + e;
        // The deviation law is inside U - U_EQ; the addition may round past U's bound.
        *ui = if v < *lo {
            *lo
        } else if v > *hi {
            *hi
        } else {
            v
        };
    }
{%- else %}
    for (ui, e) in u.iter_mut().zip(U_EQ.iter()) {
        *ui += e;
    }
{%- endif %}
    (status, u)
}
