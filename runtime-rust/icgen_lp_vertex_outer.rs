// icgen runtime LP kernel (Rust): vertex control (`icgen_lp_vertex.rs`) as the outer
// controller of the interpolating law of `icgen_lp.rs`, mirroring
// `runtime-c/icgen_lp_vertex_outer.c`; appended after both.

impl Workspace {
    /// A workspace warm-started from stored bases of LP (4.10) and of vertex control's
    /// LP; invalid ones cost a cold start on the next call.
    pub const fn from_bases(basis: [Index; NZ], vertex_basis: [VIndex; NX]) -> Workspace {
        let mut ws = Workspace::from_basis(basis);
        ws.outer.basis = vertex_basis;
        ws
    }

    /// The vertices of the basis vertex control's LP starts from next.
    pub fn vertex_basis(&self) -> [VIndex; NX] {
        self.outer.basis
    }

    /// The pivots vertex control's LP made in the last call.
    pub fn vertex_pivots(&self) -> u32 {
        self.outer.pivots
    }
}

/// Vertex control alone at xs, before the box.
fn outer_input(xs: &[Real; NX], ows: &mut OuterWorkspace) -> Option<[Real; NU]> {
    vertex_control(xs, ows)
}

/// Vertex control is positively homogeneous: its input for r' in c·C_N is its value at
/// r' (Σβ = gauge(r') <= c).
fn outer_part(z: &[Real; NZ], _coefficient: Real, ows: &mut OuterWorkspace) -> Option<[Real; NU]> {
    let mut r = [0.0; NX];
    for (ri, zi) in r.iter_mut().zip(z.iter()) {
        *ri = *zi;
    }
    vertex_control(&r, ows)
}
