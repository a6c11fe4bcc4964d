// icgen runtime LP kernel (Rust): the two-level interpolating law of Sect. 4.4, mirroring
// `runtime-c/icgen_lp_two_level.c` (its header explains the law and the rules). Each level
// is an implicit LP law with a vertex outer controller in a module of its own: the lower
// level, LP (4.40) on C_s (vertex control over C_s and the gain K), is the module
// `lower`; the upper level, LP (4.39) on C_N outside C_s (vertex control over C_N and
// over C_s), is its child module `upper`, so that it may call the lower level's private
// vertex control and evaluation. This file is appended inside `upper`.

/// The upper level's inner controller: the lower level's vertex control over C_s at r
/// (normalised, in (1 - c) C_s), from its cold basis.
fn inner_part(r: &[Real; NX]) -> Option<[Real; NU]> {
    super::vertex_control(r, &mut super::OuterWorkspace::new())
}

/// Whether x (user units) lies in C_s, tested as this level tests its inner set: in
/// normalised units, every state-dependent right-hand side of LP (4.39) at least
/// -TOL_PRIMAL. A NaN fails.
fn in_c_s(x: &[Real; NX]) -> bool {
    let mut xs = [0.0; NX];
    for (s, (xi, inv)) in xs.iter_mut().zip(x.iter().zip(X_UNIT_INV.iter())) {
        *s = xi * inv;
    }
    LP_B0
        .iter()
        .zip(LP_E.iter())
        .all(|(b0, e)| b0 + dot(e, &xs) >= -TOL_PRIMAL)
}

/// The two-level law at x (user units): the status code of the level that answered (the
/// same numbers on both levels), u (user units) and c* in [0, 2]. The pivot counts of the
/// level that did not run are set to 0.
pub(crate) fn two_level_evaluate(
    x: &[Real; NX],
    hi: &mut Workspace,
    lo: &mut super::Workspace,
) -> (u8, [Real; NU], Real) {
    if in_c_s(x) {
        let (status, u, c) = super::lp_evaluate(x, lo);
        if status != super::Status::OutOfDomain {
            hi.pivots = 0;
            hi.outer.start_call();
            return (status as u8, u, c);
        }
    }
    lo.pivots = 0;
    lo.outer.start_call();
    let (status, u, c) = lp_evaluate(x, hi);
    (status as u8, u, 1.0 + c)
}
