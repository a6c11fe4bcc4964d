
/// Outputs of the input–output model.
pub const NY: usize = {{ of.ny }};
/// Past outputs and past inputs the history keeps (the model's order minus one).
pub const PAST: usize = {{ of.past }};
/// Length of `z = [y(k), y(k-1), …, y(k-PAST), u(k-1), …, u(k-PAST)]`.
pub const HISTORY_LEN: usize = {{ of.nz }};

/// `x = T z` of the {{ of.kind }} realisation (rows: states; columns: the entries of z).
#[allow(clippy::approx_constant)]
static OUTPUT_FEEDBACK_T: [[Real; HISTORY_LEN]; NX] = [
{%- for row in of.t %}
    [{{ row|reals(m.real) }}],
{%- endfor %}
];

/// The caller-owned history of an output-feedback loop: the last `PAST` outputs and
/// inputs, newest first. One per control loop.
///
/// [`step`] takes the measured y(k), builds the state from it and the history, evaluates
/// the law as [`eval`] does and records y(k) and u(k). A non-finite y gives
/// `Status::NotFinite` (the safe input) for that step and, while it is in the history,
/// for the next `PAST` steps too: the state is unknown until then.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct History {
    /// y(k-1), y(k-2), …
    pub y_past: [[Real; NY]; PAST],
    /// u(k-1), u(k-2), …
    pub u_past: [[Real; NU]; PAST],
}

impl History {
    /// A history from the given past outputs and inputs (newest first).
    pub const fn new(y_past: [[Real; NY]; PAST], u_past: [[Real; NU]; PAST]) -> Self {
        History { y_past, u_past }
    }

    /// The history of a plant at rest at the origin.
    pub const fn zero() -> Self {
        History {
            y_past: [[0.0; NY]; PAST],
            u_past: [[0.0; NU]; PAST],
        }
    }

    /// Replaces the newest recorded input u(k-1) by the one the plant received (manual
    /// mode, an actuator limit), before the next [`step`].
    pub fn set_input(&mut self, u: &[Real; NU]) {
        if let Some(newest) = self.u_past.first_mut() {
            *newest = *u;
        }
    }
}

/// One control step from the measured output y(k): the status and input of [`eval`] at
/// `x = T z`{% if of.workspace %} (warm-started from `ws`){% endif %}; y(k) and u(k) are recorded in `h`.
#[must_use]
pub fn step(h: &mut History, y: &[Real; NY]{% if of.workspace %}, ws: &mut Workspace{% endif %}) -> (Status, [Real; NU]) {
    let mut z = [0.0; HISTORY_LEN];
    let (z_y, z_u) = z.split_at_mut((PAST + 1) * NY);
    for (zi, v) in z_y.iter_mut().zip(y.iter().chain(h.y_past.iter().flatten())) {
        *zi = *v;
    }
    for (zi, v) in z_u.iter_mut().zip(h.u_past.iter().flatten()) {
        *zi = *v;
    }
    let mut x = [0.0; NX];
    for (xi, row) in x.iter_mut().zip(OUTPUT_FEEDBACK_T.iter()) {
        let mut s: Real = 0.0;
        for (t, zj) in row.iter().zip(z.iter()) {
            s += t * zj;
        }
        *xi = s;
    }
    let (status, u) = eval(&x{% if of.workspace %}, ws{% endif %});
    push_front(&mut h.y_past, *y);
    push_front(&mut h.u_past, u);
    (status, u)
}

/// Puts `newest` in front of the history `past`, dropping its oldest entry (nothing
/// when the history is empty).
fn push_front<T: Copy>(past: &mut [T], newest: T) {
    if let Some(last) = past.len().checked_sub(1) {
        past.copy_within(..last, 1);
        if let Some(front) = past.first_mut() {
            *front = newest;
        }
    }
}
