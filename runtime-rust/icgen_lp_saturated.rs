// icgen runtime LP kernel (Rust), the outer controller: sat(K_s x) over its invariant
// set Ω_s, mirroring `runtime-c/icgen_lp_saturated.c`. Appended after `icgen_lp.rs`;
// reads GAIN_KS (the outer gain K_s, normalised) and U_LOWER, U_UPPER (the saturation
// bounds). Closed form: it cannot fail, and it keeps nothing in the workspace.

/// The outer controller's part of the workspace: nothing, for a saturated gain.
#[derive(Clone, Debug, PartialEq)]
struct OuterWorkspace;

impl OuterWorkspace {
    const fn new() -> OuterWorkspace {
        OuterWorkspace
    }

    fn start_call(&mut self) {}

    fn count_pivots_of(&mut self, _other: &OuterWorkspace) {}
}

/// sat(K_s xs) before the box.
fn outer_input(xs: &[Real; NX], _ows: &mut OuterWorkspace) -> Option<[Real; NU]> {
    let mut u = [0.0; NU];
    for (v, k) in u.iter_mut().zip(GAIN_KS.iter()) {
        *v = dot(k, xs);
    }
    Some(u)
}

/// c sat(K_s r' / c) as clamp(K_s r', c u_lower, c u_upper).
fn outer_part(z: &[Real; NZ], coefficient: Real, _ows: &mut OuterWorkspace) -> Option<[Real; NU]> {
    let mut u = [0.0; NU];
    for (i, v) in u.iter_mut().enumerate() {
        let lo = coefficient * U_LOWER.get(i).copied().unwrap_or(0.0);
        let hi = coefficient * U_UPPER.get(i).copied().unwrap_or(0.0);
        let mut part = GAIN_KS
            .get(i)
            .map_or(0.0, |k| dot(k, z.get(..NX).unwrap_or(&[])));
        if part < lo {
            part = lo;
        } else if part > hi {
            part = hi;
        }
        *v = part;
    }
    Some(u)
}
