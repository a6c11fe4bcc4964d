//! Deterministic random problems for tests and benchmarks.
//!
//! A tiny SplitMix64 generator keeps random instances identical across machines and
//! dependency upgrades, so a benchmark or a failing seed means the same thing everywhere.

use nalgebra::{DMatrix, DVector};

/// SplitMix64 (Steele, Lea, Flood 2014): 64-bit state, passes BigCrush, trivially seedable.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform integer in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// Standard normal by Box–Muller.
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(f64::MIN_POSITIVE);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// A point uniform on the unit sphere in R^n.
    pub fn unit_vector(&mut self, n: usize) -> DVector<f64> {
        loop {
            let v = DVector::from_fn(n, |_, _| self.normal());
            let norm = v.norm();
            if norm > 1e-12 {
                return v / norm;
            }
        }
    }
}

/// `m` random half-spaces `a·x <= b` with `a` uniform on the sphere and `b` in [0.5, 1.5]:
/// a bounded polytope containing the unit-radius-0.5 ball when `m` is large enough to
/// surround the origin (about 4n rows or more), with many redundant rows.
pub fn random_halfspaces(rng: &mut SplitMix64, n: usize, m: usize) -> (DMatrix<f64>, DVector<f64>) {
    let mut a = DMatrix::zeros(m, n);
    let mut b = DVector::zeros(m);
    for i in 0..m {
        let ai = rng.unit_vector(n);
        a.set_row(i, &ai.transpose());
        b[i] = rng.range(0.5, 1.5);
    }
    (a, b)
}

/// `k` random points uniform in the cube [-1, 1]^n.
pub fn random_points(rng: &mut SplitMix64, n: usize, k: usize) -> Vec<DVector<f64>> {
    (0..k)
        .map(|_| DVector::from_fn(n, |_, _| rng.range(-1.0, 1.0)))
        .collect()
}
