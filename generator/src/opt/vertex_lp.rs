//! Vertex control in its LP form (3.46), by the method of the emitted kernels
//! (`runtime-c/icgen_lp_vertex.c`, `runtime-rust/icgen_lp_vertex.rs`), in process: the
//! code generator uses it to choose the cold basis and the iteration cap of an emitted
//! law, and the tests use it as the kernels' oracle.
//!
//! (3.46) is `min Σ β_i` subject to `Σ β_i v_i = r`, `0 <= β_i <= 1`, over the vertices
//! v_i of C_N, and u = Σ β_i u_i. For r in C_N (the origin in its interior) Σ β* is the
//! gauge of r, at most 1, so the upper bounds never bind and are dropped. What is left
//! is the dual of `max r·y` subject to `v_i·y <= 1` for every vertex: an LP over the
//! polar set of C_N, which is bounded and does not depend on r. The kernels solve it by
//! the primal simplex method over bases of `nx` vertices: a basis B gives the point
//! `y = V_B⁻¹ 1` and the multipliers `λ = V_B⁻ᵀ r`, which are the β of the basis vertices
//! (r = Σ λ_k v_{B_k}). Because feasibility of a basis does not depend on r, every basis
//! the kernel stored (the warm start of the previous step) is a feasible start for the
//! next state: no phase 1, and the cold basis is any facet of C_N.
//!
//! Rules (identical in the kernels):
//!   leaving vertex  the most negative multiplier below `-dual` (the first on ties);
//!                   after `degenerate_run` pivots in a row without progress, Bland's
//!                   rule for the rest of the call (the smallest vertex index)
//!   entering vertex the ratio test over the vertices outside the basis with
//!                   `a_j = v_j·d > pivot` (d the edge direction, `V_B d = -e_leave`):
//!                   the least `max(0, 1 - v_j·y) / a_j`, ties to the larger a_j (Bland:
//!                   to the smaller index)
//!   optimal         every multiplier at least `-dual`; β = max(λ, 0)
//!   failure         an LU pivot below `singular`, no entering vertex, or the cap; a bad
//!                   start (an index out of range, a singular basis, or a point y outside
//!                   the polar by more than `primal`) is told apart so that the caller
//!                   can restart from the cold basis.
//!
//! Every table is in the normalised units of the sets, where vertices have unit-size
//! coordinates and the absolute tolerances mean the same for every plant.

use serde::Serialize;

use super::embedded_lp::KernelRules;

/// How a run of the vertex LP ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum VertexOutcome {
    /// An optimal basis.
    Optimal {
        /// `u = Σ_k β_k u_{B_k}` (normalised).
        u: Vec<f64>,
        /// β of the basis vertices, in basis positions.
        beta: Vec<f64>,
        /// The optimal basis (vertex indices).
        basis: Vec<usize>,
        /// Pivots made.
        pivots: usize,
    },
    /// The start is not a feasible basis.
    BadStart,
    /// A failure after the first pivot (singular basis, no entering vertex, the cap).
    Failed,
}

/// The vertices and their control values in the kernels' form.
#[derive(Clone, Debug, Serialize)]
pub struct VertexLp {
    /// State dimension (the basis size).
    pub nx: usize,
    /// Input dimension.
    pub nu: usize,
    /// Row-major `n_vertices × nx`.
    pub vertices: Vec<f64>,
    /// Row-major `n_vertices × nu`: the vertex control value of each vertex.
    pub values: Vec<f64>,
}

/// An LU factorisation with partial pivoting of the `nx × nx` matrix whose rows are the
/// basis vertices, in the order the kernels compute it.
struct Factored {
    n: usize,
    /// Row-major, L below the diagonal (unit diagonal implied), U on and above.
    lu: Vec<f64>,
    /// `perm[i]`: the original row at position i.
    perm: Vec<usize>,
}

impl Factored {
    fn of(lp: &VertexLp, basis: &[usize], singular: f64) -> Option<Factored> {
        let n = lp.nx;
        let mut lu = vec![0.0; n * n];
        for (k, &b) in basis.iter().enumerate() {
            lu[k * n..(k + 1) * n].copy_from_slice(lp.vertex(b));
        }
        let mut perm: Vec<usize> = (0..n).collect();
        for j in 0..n {
            let mut p = j;
            for i in j + 1..n {
                if lu[i * n + j].abs() > lu[p * n + j].abs() {
                    p = i;
                }
            }
            // Written so that a NaN pivot fails too.
            let pivot = lu[p * n + j].abs();
            if pivot.is_nan() || pivot < singular {
                return None;
            }
            if p != j {
                for k in 0..n {
                    lu.swap(j * n + k, p * n + k);
                }
                perm.swap(j, p);
            }
            for i in j + 1..n {
                let l = lu[i * n + j] / lu[j * n + j];
                lu[i * n + j] = l;
                for k in j + 1..n {
                    lu[i * n + k] -= l * lu[j * n + k];
                }
            }
        }
        Some(Factored { n, lu, perm })
    }

    /// `M x = b`.
    fn solve(&self, b: &[f64]) -> Vec<f64> {
        let n = self.n;
        let mut x: Vec<f64> = self.perm.iter().map(|&p| b[p]).collect();
        // Each sum subtracts its terms in index order, as the kernels do.
        for i in 0..n {
            let row = &self.lu[i * n..i * n + i];
            x[i] = row.iter().zip(&x[..i]).fold(x[i], |s, (l, xk)| s - l * xk);
        }
        for i in (0..n).rev() {
            let row = &self.lu[i * n + i + 1..(i + 1) * n];
            let s = row
                .iter()
                .zip(&x[i + 1..])
                .fold(x[i], |s, (u, xk)| s - u * xk);
            x[i] = s / self.lu[i * n + i];
        }
        x
    }

    /// `Mᵀ x = b`.
    fn solve_transposed(&self, b: &[f64]) -> Vec<f64> {
        let n = self.n;
        let mut w = b.to_vec();
        for i in 0..n {
            let s = (0..i).fold(w[i], |s, k| s - self.lu[k * n + i] * w[k]);
            w[i] = s / self.lu[i * n + i];
        }
        for i in (0..n).rev() {
            w[i] = (i + 1..n).fold(w[i], |s, k| s - self.lu[k * n + i] * w[k]);
        }
        let mut x = vec![0.0; n];
        for (i, &p) in self.perm.iter().enumerate() {
            x[p] = w[i];
        }
        x
    }
}

/// `a·x`, summed from the first term (as the kernels do).
fn dot(a: &[f64], x: &[f64]) -> f64 {
    let mut s = 0.0;
    for (ai, xi) in a.iter().zip(x) {
        s += ai * xi;
    }
    s
}

impl VertexLp {
    /// Vertices.
    pub fn n_vertices(&self) -> usize {
        self.vertices.len() / self.nx.max(1)
    }

    /// Vertex `i`.
    pub fn vertex(&self, i: usize) -> &[f64] {
        &self.vertices[i * self.nx..(i + 1) * self.nx]
    }

    /// The control value of vertex `i`.
    pub fn value(&self, i: usize) -> &[f64] {
        &self.values[i * self.nu..(i + 1) * self.nu]
    }

    /// Solves (3.46) at `r` from the basis `start` by the kernels' method.
    pub fn run(&self, r: &[f64], start: &[usize], rules: &KernelRules) -> VertexOutcome {
        let n = self.nx;
        let nv = self.n_vertices();
        if start.len() != n || start.iter().any(|&b| b >= nv) {
            return VertexOutcome::BadStart;
        }
        let mut basis = start.to_vec();
        let ones = vec![1.0; n];
        let mut pivots = 0usize;
        let mut bland = false;
        let mut degenerate = 0usize;
        loop {
            let Some(f) = Factored::of(self, &basis, rules.singular) else {
                return if pivots == 0 {
                    VertexOutcome::BadStart
                } else {
                    VertexOutcome::Failed
                };
            };
            let y = f.solve(&ones);
            if pivots == 0 {
                // The start must be a point of the polar set (every warm basis is, up to
                // rounding; a corrupted one need not be).
                let outside = (0..nv).any(|j| {
                    let excess = dot(self.vertex(j), &y) - 1.0;
                    excess.is_nan() || excess > rules.primal
                });
                if outside {
                    return VertexOutcome::BadStart;
                }
            }
            let lambda = f.solve_transposed(r);
            let mut leave: Option<usize> = None;
            let mut worst = -rules.dual;
            for (k, &l) in lambda.iter().enumerate() {
                if bland {
                    if l < -rules.dual && leave.is_none_or(|q| basis[k] < basis[q]) {
                        leave = Some(k);
                    }
                } else if l < worst {
                    worst = l;
                    leave = Some(k);
                }
            }
            let Some(leave) = leave else {
                let beta: Vec<f64> = lambda
                    .iter()
                    .map(|&l| if l < 0.0 { 0.0 } else { l })
                    .collect();
                let mut u = vec![0.0; self.nu];
                for (i, ui) in u.iter_mut().enumerate() {
                    let mut s = 0.0;
                    for (k, &b) in basis.iter().enumerate() {
                        s += beta[k] * self.value(b)[i];
                    }
                    *ui = s;
                }
                return VertexOutcome::Optimal {
                    u,
                    beta,
                    basis,
                    pivots,
                };
            };
            if pivots >= rules.iteration_cap {
                return VertexOutcome::Failed;
            }
            let mut e = vec![0.0; n];
            e[leave] = -1.0;
            let d = f.solve(&e);
            let mut enter: Option<(usize, f64, f64)> = None;
            for j in 0..nv {
                if basis.contains(&j) {
                    continue;
                }
                let v = self.vertex(j);
                let a = dot(v, &d);
                if a.is_nan() || a <= rules.pivot {
                    continue;
                }
                let mut slack = 1.0 - dot(v, &y);
                if slack < 0.0 {
                    slack = 0.0;
                }
                let t = slack / a;
                let better = match enter {
                    None => true,
                    Some((_, bt, ba)) => t < bt || (!bland && t == bt && a > ba),
                };
                if better {
                    enter = Some((j, t, a));
                }
            }
            let Some((j, t, _)) = enter else {
                return VertexOutcome::Failed;
            };
            if t <= 0.0 {
                degenerate += 1;
                if degenerate >= rules.degenerate_run {
                    bland = true;
                }
            } else {
                degenerate = 0;
            }
            basis[leave] = j;
            pivots += 1;
        }
    }

    /// A feasible start that needs no solve: `nx` linearly independent vertices of one
    /// facet `f·x <= g` of C_N (picked by pivoted Gram–Schmidt, so that the basis is well
    /// conditioned); its point is `y = f / g`. `rows` are C_N's rows in the units of the
    /// vertices; the facet tried first is the one with the most vertices on it.
    pub fn facet_basis(&self, rows: &[(Vec<f64>, f64)], singular: f64) -> Option<Vec<usize>> {
        let n = self.nx;
        let nv = self.n_vertices();
        let mut facets: Vec<(usize, Vec<usize>)> = rows
            .iter()
            .enumerate()
            .map(|(i, (f, g))| {
                let scale = f
                    .iter()
                    .map(|v| v.abs())
                    .sum::<f64>()
                    .max(g.abs())
                    .max(1e-300);
                let on: Vec<usize> = (0..nv)
                    .filter(|&j| ((dot(f, self.vertex(j)) - g) / scale).abs() <= 1e-7)
                    .collect();
                (i, on)
            })
            .collect();
        facets.sort_by(|a, b| b.1.len().cmp(&a.1.len()).then(a.0.cmp(&b.0)));
        for (_, on) in facets {
            if on.len() < n {
                continue;
            }
            let mut chosen: Vec<usize> = Vec::with_capacity(n);
            let mut q: Vec<Vec<f64>> = Vec::with_capacity(n);
            for _ in 0..n {
                let mut best: Option<(usize, f64, Vec<f64>)> = None;
                for &j in &on {
                    if chosen.contains(&j) {
                        continue;
                    }
                    let mut v = self.vertex(j).to_vec();
                    for qk in &q {
                        let p = dot(qk, &v);
                        for (vi, qi) in v.iter_mut().zip(qk) {
                            *vi -= p * qi;
                        }
                    }
                    let norm = dot(&v, &v).sqrt();
                    if best.as_ref().is_none_or(|(_, b, _)| norm > *b) {
                        best = Some((j, norm, v));
                    }
                }
                match best {
                    Some((j, norm, v)) if norm > singular.sqrt() => {
                        chosen.push(j);
                        q.push(v.iter().map(|x| x / norm).collect());
                    }
                    _ => break,
                }
            }
            if chosen.len() == n {
                return Some(chosen);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::SplitMix64;

    fn rules() -> KernelRules {
        KernelRules {
            primal: 1e-10,
            dual: 1e-10,
            pivot: 1e-11,
            singular: 1e-12,
            degenerate_run: 8,
            iteration_cap: 1000,
        }
    }

    /// The square [-1, 1]² and the cube [-1, 1]³ (non-simplicial facets: four vertices
    /// each), values u = K v.
    fn box_lp(n: usize) -> (VertexLp, Vec<(Vec<f64>, f64)>) {
        let mut vertices = Vec::new();
        let mut values = Vec::new();
        for m in 0..(1usize << n) {
            let v: Vec<f64> = (0..n)
                .map(|i| if m >> i & 1 == 1 { 1.0 } else { -1.0 })
                .collect();
            values.push(v.iter().enumerate().map(|(i, x)| (i + 1) as f64 * x).sum());
            vertices.extend(v);
        }
        let mut rows = Vec::new();
        for i in 0..n {
            for s in [1.0, -1.0] {
                let mut f = vec![0.0; n];
                f[i] = s;
                rows.push((f, 1.0));
            }
        }
        (
            VertexLp {
                nx: n,
                nu: 1,
                vertices,
                values,
            },
            rows,
        )
    }

    /// The optimum is Σβ = the gauge of r (‖r‖_∞ for the box), β >= 0 reproduces r, and
    /// the linear values give u = K r (vertex control of a linear law is that law).
    #[test]
    fn solves_the_lp_form_of_vertex_control_on_boxes() {
        for n in [2, 3, 4] {
            let (lp, rows) = box_lp(n);
            let start = lp.facet_basis(&rows, 1e-12).unwrap();
            let mut rng = SplitMix64::new(n as u64);
            let mut warm = start.clone();
            for _ in 0..300 {
                let r: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
                for from in [&start, &warm.clone()] {
                    let VertexOutcome::Optimal { u, beta, basis, .. } = lp.run(&r, from, &rules())
                    else {
                        panic!("n = {n}, r = {r:?}");
                    };
                    let gauge = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    let total: f64 = beta.iter().sum();
                    assert!((total - gauge).abs() <= 1e-9, "{total} vs {gauge}");
                    for (i, ri) in r.iter().enumerate() {
                        let back: f64 = basis
                            .iter()
                            .zip(&beta)
                            .map(|(&b, bk)| bk * lp.vertex(b)[i])
                            .sum();
                        assert!((back - ri).abs() <= 1e-9);
                    }
                    let k_r: f64 = r.iter().enumerate().map(|(i, x)| (i + 1) as f64 * x).sum();
                    assert!((u[0] - k_r).abs() <= 1e-9, "u = {} vs {k_r}", u[0]);
                    warm = basis;
                }
            }
        }
    }

    /// An infeasible, singular or out-of-range start is a bad start, never an answer.
    #[test]
    fn bad_starts_are_reported() {
        let (lp, _) = box_lp(2);
        let r = [0.3, -0.2];
        assert_eq!(lp.run(&r, &[0, 0], &rules()), VertexOutcome::BadStart);
        assert_eq!(lp.run(&r, &[0, 9], &rules()), VertexOutcome::BadStart);
        // (-1,-1) and (1,1): y = 0 on the line through them is singular.
        assert_eq!(lp.run(&r, &[0, 3], &rules()), VertexOutcome::BadStart);
        // (-1,-1) and (1,-1) span the facet x2 = -1: feasible.
        assert!(matches!(
            lp.run(&r, &[0, 1], &rules()),
            VertexOutcome::Optimal { .. }
        ));
    }
}
