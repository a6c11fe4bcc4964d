// icgen runtime LP kernel (Rust), the inner controller: the gain K of Ω_max, mirroring
// `runtime-c/icgen_lp_inner_gain.c`. Appended after the outer controller's file; reads
// GAIN_K (normalised). Linear: it cannot fail.

/// K r before the box.
fn inner_part(r: &[Real; NX]) -> Option<[Real; NU]> {
    let mut u = [0.0; NU];
    for (v, k) in u.iter_mut().zip(GAIN_K.iter()) {
        *v = dot(k, r);
    }
    Some(u)
}
