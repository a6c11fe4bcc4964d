//! Piecewise-affine (PWA) control laws: regions with minimal H-representations, the
//! distinct affine laws they use, in-process evaluation, and the certificate.

mod certificate;
mod merge;
mod partition;

pub use certificate::{certify, verify, Certificate, Violation};
pub use partition::Partition;

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::geometry::Polytope;
use crate::model::{Rescale, Scaling};
use crate::Tol;

/// `u = F x + g`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AffineLaw {
    /// Gain F, `n_out × nx` (`n_out` is `nu`, or `nu + 1` with the c* row).
    pub f: DMatrix<f64>,
    /// Offset g, length `n_out`.
    pub g: DVector<f64>,
}

impl AffineLaw {
    /// `F x + g`: every output row, including the c* row when the law carries one.
    pub fn eval(&self, x: &DVector<f64>) -> DVector<f64> {
        &self.f * x + &self.g
    }

    /// Same law up to `eps` in every coefficient.
    pub fn approx_eq(&self, other: &AffineLaw, eps: f64) -> bool {
        (&self.f - &other.f).amax() <= eps && (&self.g - &other.g).amax() <= eps
    }
}

/// A region before its law is shared: set, vertices, affine law, coefficient.
pub type RegionParts = (
    Polytope,
    Vec<DVector<f64>>,
    AffineLaw,
    Option<(DVector<f64>, f64)>,
);

/// One region of the partition.
#[derive(Clone, Debug, Serialize)]
pub struct Region {
    /// Minimal, normalised H-representation.
    pub set: Polytope,
    /// Vertices (the certificate checks them).
    pub vertices: Vec<DVector<f64>>,
    /// Index into [`PwaLaw::laws`].
    pub law: usize,
    /// The interpolation coefficient `c*(x) = a·x + b` on this region, for IC laws.
    pub coefficient: Option<(DVector<f64>, f64)>,
}

/// An explicit PWA law over a polytopic domain.
#[derive(Clone, Debug, Serialize)]
pub struct PwaLaw {
    /// State dimension.
    pub nx: usize,
    /// Input dimension.
    pub nu: usize,
    /// The set the law is defined (and certified) on.
    pub domain: Polytope,
    /// The partition of the domain.
    pub regions: Vec<Region>,
    /// The distinct affine laws the regions use: `nu` rows each, or `nu + 1` when
    /// `coefficient_row` (the last row is then c*(x)).
    pub laws: Vec<AffineLaw>,
    /// Every affine law carries the interpolation coefficient c*(x) as a last output
    /// row, so that one affine evaluation (and one tree walk) gives u and c*, and
    /// merging keeps c* affine on every region ([`PwaLaw::with_coefficient_row`]).
    pub coefficient_row: bool,
    /// Regions before merging (equal to `regions.len()` for an unmerged law).
    pub regions_before_merge: usize,
}

/// What the law says at one state.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// Index into [`PwaLaw::regions`] of the first region containing the state.
    pub region: usize,
    /// The input (length nu; the c* row, if any, is not included).
    pub u: DVector<f64>,
    /// c*(x) on that region, unclamped; `None` for laws without a coefficient (vertex
    /// control).
    pub coefficient: Option<f64>,
}

impl PwaLaw {
    /// Assembles a law from regions with explicit affine laws, sharing identical laws.
    /// Laws equal to within [`Tol::law_identity`] are one law.
    pub fn from_regions(domain: Polytope, regions: Vec<RegionParts>, tol: &Tol) -> PwaLaw {
        let nx = domain.dim();
        let mut laws: Vec<AffineLaw> = Vec::new();
        let mut out = Vec::new();
        for (set, vertices, law, coefficient) in regions {
            let idx = match laws
                .iter()
                .position(|l| l.approx_eq(&law, tol.law_identity()))
            {
                Some(i) => i,
                None => {
                    laws.push(law);
                    laws.len() - 1
                }
            };
            out.push(Region {
                set,
                vertices,
                law: idx,
                coefficient,
            });
        }
        let nu = laws.first().map_or(0, |l| l.g.len());
        let n = out.len();
        PwaLaw {
            nx,
            nu,
            domain,
            regions: out,
            laws,
            coefficient_row: false,
            regions_before_merge: n,
        }
    }

    /// The same law with c*(x) appended to every affine law as a last output row
    /// (regions with equal inputs but different c* then use different laws). `None`
    /// when a region has no coefficient (vertex control).
    pub fn with_coefficient_row(&self, tol: &Tol) -> Option<PwaLaw> {
        if self.coefficient_row {
            return Some(self.clone());
        }
        let mut parts: Vec<RegionParts> = Vec::with_capacity(self.regions.len());
        for r in &self.regions {
            let (a, b) = r.coefficient.as_ref()?;
            let law = &self.laws[r.law];
            let mut f = law.f.clone().insert_row(self.nu, 0.0);
            f.row_mut(self.nu).copy_from(&a.transpose());
            let g = law.g.clone().insert_row(self.nu, *b);
            parts.push((
                r.set.clone(),
                r.vertices.clone(),
                AffineLaw { f, g },
                Some((a.clone(), *b)),
            ));
        }
        let mut law = PwaLaw::from_regions(self.domain.clone(), parts, tol);
        law.nu = self.nu;
        law.coefficient_row = true;
        law.regions_before_merge = self.regions_before_merge;
        Some(law)
    }

    /// Rows of every affine law: `nu`, plus one with the coefficient row.
    pub fn n_out(&self) -> usize {
        self.nu + usize::from(self.coefficient_row)
    }

    /// The input part of law `law` at `x`.
    pub fn input(&self, law: usize, x: &DVector<f64>) -> DVector<f64> {
        let l = &self.laws[law];
        l.f.rows(0, self.nu) * x + l.g.rows(0, self.nu)
    }

    /// c*(x) on region `region`, for laws that have it.
    pub fn coefficient(&self, region: usize, x: &DVector<f64>) -> Option<f64> {
        let r = &self.regions[region];
        if self.coefficient_row {
            let l = &self.laws[r.law];
            return Some(l.f.row(self.nu).transpose().dot(x) + l.g[self.nu]);
        }
        r.coefficient.as_ref().map(|(a, b)| a.dot(x) + b)
    }

    /// The first region containing `x` (sequential search).
    pub fn locate(&self, x: &DVector<f64>, tol: &Tol) -> Option<usize> {
        self.regions
            .iter()
            .position(|r| r.set.contains_point(x, tol))
    }

    /// Evaluates the law at `x`; `None` outside the domain.
    pub fn eval(&self, x: &DVector<f64>, tol: &Tol) -> Option<Evaluation> {
        let region = self.locate(x, tol)?;
        Some(Evaluation {
            region,
            u: self.input(self.regions[region].law, x),
            coefficient: self.coefficient(region, x),
        })
    }

    /// A Lipschitz constant of the (continuous) input law in the Euclidean norm: the
    /// largest spectral norm of the region gains (Theorem 4.7).
    pub fn lipschitz(&self) -> f64 {
        self.laws
            .iter()
            .map(|l| {
                l.f.rows(0, self.nu)
                    .into_owned()
                    .svd(false, false)
                    .singular_values
                    .max()
            })
            .fold(0.0, f64::max)
    }

    /// The JSON document of `icgen law --json`.
    pub fn to_json(&self) -> serde_json::Value {
        use serde_json::json;
        let rows = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
            (0..m.nrows())
                .map(|i| m.row(i).iter().copied().collect())
                .collect()
        };
        let regions: Vec<serde_json::Value> = self
            .regions
            .iter()
            .map(|r| {
                let mut v = json!({
                    "A": rows(r.set.a()),
                    "b": r.set.b().as_slice(),
                    "law": r.law,
                });
                let coefficient = if self.coefficient_row {
                    let l = &self.laws[r.law];
                    Some((l.f.row(self.nu).transpose(), l.g[self.nu]))
                } else {
                    r.coefficient.clone()
                };
                if let Some((a, b)) = coefficient {
                    v["coefficient"] = json!({ "a": a.as_slice(), "b": b });
                }
                v
            })
            .collect();
        let laws: Vec<serde_json::Value> = self
            .laws
            .iter()
            .map(|l| {
                json!({
                    "F": rows(&l.f.rows(0, self.nu).into_owned()),
                    "g": l.g.rows(0, self.nu).as_slice(),
                })
            })
            .collect();
        json!({
            "state_dim": self.nx,
            "input_dim": self.nu,
            "domain": { "A": rows(self.domain.a()), "b": self.domain.b().as_slice() },
            "regions": regions,
            "laws": laws,
            "regions_before_merge": self.regions_before_merge,
            "regions_after_merge": self.regions.len(),
            "lipschitz": self.lipschitz(),
        })
    }
}

/// The affine function through `n + 1` points `(x_k, y_k)` of a simplex:
/// `y = F x + g`. `None` when the points are affinely dependent.
pub fn affine_interpolant(xs: &[DVector<f64>], ys: &[DVector<f64>]) -> Option<AffineLaw> {
    let n = xs[0].len();
    let p = ys[0].len();
    let m = DMatrix::from_fn(n + 1, n + 1, |k, j| if j < n { xs[k][j] } else { 1.0 });
    let inv = m.try_inverse()?;
    let y = DMatrix::from_fn(n + 1, p, |k, j| ys[k][j]);
    let coef = inv * y; // (n+1) x p: [Fᵀ; gᵀ]
    Some(AffineLaw {
        f: coef.rows(0, n).transpose(),
        g: coef.row(n).transpose(),
    })
}

/// H-representation of the simplex `conv{x_0, …, x_n}` from its barycentric
/// coordinates: `λ(x) = M⁻¹ [x; 1] >= 0`.
pub fn simplex_polytope(xs: &[DVector<f64>], tol: &Tol) -> Option<Polytope> {
    let n = xs[0].len();
    let m = DMatrix::from_fn(n + 1, n + 1, |i, k| if i < n { xs[k][i] } else { 1.0 });
    let inv = m.try_inverse()?;
    // λ_k = inv[k, :n]·x + inv[k, n] >= 0  ⇔  -inv[k, :n]·x <= inv[k, n].
    let a = DMatrix::from_fn(n + 1, n, |k, j| -inv[(k, j)]);
    let b = DVector::from_fn(n + 1, |k, _| inv[(k, n)]);
    Polytope::try_new(a, b, tol)
        .ok()
        .map(|p| p.canonical_order())
}

impl Rescale for AffineLaw {
    /// Rows beyond the inputs (c* of [`PwaLaw::coefficient_row`]) are unitless.
    fn rescale(&self, s: &Scaling) -> Self {
        AffineLaw {
            f: s.gain(&self.f),
            g: s.input_offset(&self.g),
        }
    }
}

impl Rescale for Region {
    fn rescale(&self, s: &Scaling) -> Self {
        Region {
            set: s.state_set(&self.set),
            vertices: self.vertices.iter().map(|v| s.state(v)).collect(),
            law: self.law,
            coefficient: self
                .coefficient
                .as_ref()
                .map(|(a, b)| (s.state_functional(a), *b)),
        }
    }
}

impl Rescale for PwaLaw {
    fn rescale(&self, s: &Scaling) -> Self {
        PwaLaw {
            nx: self.nx,
            nu: self.nu,
            domain: s.state_set(&self.domain),
            regions: self.regions.iter().map(|r| r.rescale(s)).collect(),
            laws: self.laws.iter().map(|l| l.rescale(s)).collect(),
            coefficient_row: self.coefficient_row,
            regions_before_merge: self.regions_before_merge,
        }
    }
}
