//! Deterministic hostile random plants, written as law.toml text (issue 19).
//!
//! Every case is a function of `(seed, index)` alone: the family is `CYCLE[index % 16]`
//! and every random choice comes from one [`SplitMix64`] seeded from both, so a failing
//! case is rebuilt by its number.

use std::fmt::Write as _;

use icgen::testing::SplitMix64;
use nalgebra::{DMatrix, DVector};

/// The plant families of issue 19.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// A random stabilisable plant in natural units.
    Plain,
    /// The same, in other units: `x' = T x`, `T = diag(10^k)`, `k ∈ [-4, 4]`.
    Scaled,
    /// X as F/g with rows duplicated up to a 1e-6 perturbation.
    Parallel,
    /// One state's bounds 1e-3 of the others.
    Thin,
    /// U (and W) scaled by 1e-6..1e-3.
    TinyU,
    /// U as F/g (redundant rows for one input, a random polygon for two).
    PolyU,
    /// A box X in 16, 20 or 30 states with a diagonal stable A (`check` and `sets` only).
    Large,
    /// Absurd values: bounds 1e9, gains 1e155, tiny or loose tolerances, a huge W.
    Absurd,
}

impl Family {
    pub fn as_str(self) -> &'static str {
        match self {
            Family::Plain => "plain",
            Family::Scaled => "scaled",
            Family::Parallel => "parallel",
            Family::Thin => "thin",
            Family::TinyU => "tiny-u",
            Family::PolyU => "poly-u",
            Family::Large => "large",
            Family::Absurd => "absurd",
        }
    }
}

/// The family of case `index`: the first eight cases cover every family once; large
/// plants come once in sixteen, badly scaled ones twice.
pub const CYCLE: [Family; 16] = [
    Family::Plain,
    Family::Scaled,
    Family::Parallel,
    Family::Thin,
    Family::TinyU,
    Family::PolyU,
    Family::Absurd,
    Family::Large,
    Family::Plain,
    Family::Scaled,
    Family::Parallel,
    Family::Thin,
    Family::TinyU,
    Family::PolyU,
    Family::Absurd,
    Family::Scaled,
];

/// Which icgen commands a case runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Commands {
    /// `check`, `law --json`, `verify`, `--target c`, then the emitted C in closed loop.
    Full,
    /// `check` and `sets` (large plants: they must finish quickly or fail clearly).
    CheckAndSets,
}

/// What the closed loop through the emitted C needs: the model vertices (expanded
/// pairs), X and U as `F v <= g`, and `D` with the vertices of W.
#[derive(Clone, Debug)]
pub struct PlantData {
    pub nx: usize,
    pub nu: usize,
    pub a: Vec<DMatrix<f64>>,
    pub b: Vec<DMatrix<f64>>,
    pub xf: DMatrix<f64>,
    pub xg: DVector<f64>,
    pub uf: DMatrix<f64>,
    pub ug: DVector<f64>,
    /// n×nw; `w_vertices` is empty without a disturbance.
    pub d: DMatrix<f64>,
    pub w_vertices: Vec<DVector<f64>>,
    /// `codegen.prefix`: the emitted files are `<prefix>.h` and `<prefix>.c`.
    pub prefix: String,
    pub float: bool,
}

/// One generated (or loaded) law.toml with what the harness needs to judge it.
#[derive(Clone, Debug)]
pub struct Case {
    /// `case 12 (parallel)`, or the file name.
    pub label: String,
    /// Dimensions, controllers and law in one line.
    pub description: String,
    pub toml: String,
    pub commands: Commands,
    /// `None` when the file could not be read back (then there is no closed loop).
    pub plant: Option<PlantData>,
    /// For badly scaled plants: the same plant in its original units. Its law must
    /// succeed or fail together with the scaled one.
    pub twin: Option<String>,
    /// Why the file is invalid input (exit 2 expected), for absurd gains.
    pub expect_invalid: Option<String>,
}

// ---------------------------------------------------------------------------------
// Linear algebra the generator needs (independent of icgen's own).

/// Largest eigenvalue modulus; infinity when the eigenvalues are not finite.
pub fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    if a.iter().any(|v| !v.is_finite()) {
        return f64::INFINITY;
    }
    let mut r = 0.0f64;
    for l in a.complex_eigenvalues().iter() {
        let v = l.norm();
        if !v.is_finite() {
            return f64::INFINITY;
        }
        r = r.max(v);
    }
    r
}

/// Discrete LQR by plain Riccati iteration: `u = K x` (book sign), `None` unless the
/// iteration converges to a stabilising gain.
pub fn dlqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let mut p = q.clone();
    let mut converged = false;
    for _ in 0..20_000 {
        let s = r + b.transpose() * &p * b;
        let s_inv = s.try_inverse()?;
        let pb = &p * b;
        let next = q + a.transpose() * &p * a - a.transpose() * &pb * &s_inv * pb.transpose() * a;
        let next = (&next + next.transpose()) * 0.5;
        if next.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let change = (&next - &p).amax();
        p = next;
        if change <= 1e-13 * p.amax().max(1.0) {
            converged = true;
            break;
        }
    }
    if !converged {
        return None;
    }
    let s = r + b.transpose() * &p * b;
    let k = -(s.try_inverse()? * b.transpose() * &p * a);
    (spectral_radius(&(a + b * &k)) < 1.0 - 1e-9).then_some(k)
}

fn stabilises_all(k: &DMatrix<f64>, a: &[DMatrix<f64>], b: &[DMatrix<f64>]) -> bool {
    a.iter()
        .zip(b)
        .all(|(a, b)| spectral_radius(&(a + b * k)) < 0.999)
}

// ---------------------------------------------------------------------------------
// A plant specification and its law.toml text.

/// A constraint set in either law.toml form.
#[derive(Clone, Debug)]
enum Set {
    Box { lo: DVector<f64>, hi: DVector<f64> },
    Poly { f: DMatrix<f64>, g: DVector<f64> },
}

impl Set {
    fn centred_box(lo: DVector<f64>, hi: DVector<f64>) -> Set {
        Set::Box { lo, hi }
    }

    fn fg(&self) -> (DMatrix<f64>, DVector<f64>) {
        match self {
            Set::Box { lo, hi } => {
                let n = lo.len();
                let mut f = DMatrix::zeros(2 * n, n);
                let mut g = DVector::zeros(2 * n);
                for i in 0..n {
                    f[(2 * i, i)] = 1.0;
                    g[2 * i] = hi[i];
                    f[(2 * i + 1, i)] = -1.0;
                    g[2 * i + 1] = -lo[i];
                }
                (f, g)
            }
            Set::Poly { f, g } => (f.clone(), g.clone()),
        }
    }

    /// The vertices of a box (W is always a box here).
    fn box_vertices(&self) -> Vec<DVector<f64>> {
        let Set::Box { lo, hi } = self else {
            unreachable!("W is generated as a box")
        };
        let n = lo.len();
        (0..1usize << n)
            .map(|mask| DVector::from_fn(n, |i, _| if mask >> i & 1 == 1 { hi[i] } else { lo[i] }))
            .collect()
    }

    /// The set in the coordinates `x' = T x`, `T = diag(t)`.
    fn scale_states(&mut self, t: &DVector<f64>) {
        match self {
            Set::Box { lo, hi } => {
                *lo = lo.component_mul(t);
                *hi = hi.component_mul(t);
            }
            Set::Poly { f, .. } => {
                for j in 0..t.len() {
                    f.column_mut(j).scale_mut(1.0 / t[j]);
                }
            }
        }
    }

    /// The set times `s > 0`.
    fn scale(&mut self, s: f64) {
        match self {
            Set::Box { lo, hi } => {
                *lo *= s;
                *hi *= s;
            }
            Set::Poly { g, .. } => *g *= s,
        }
    }

    fn toml(&self) -> String {
        match self {
            Set::Box { lo, hi } => format!(
                "{{ lower = {}, upper = {} }}",
                vec_text(lo.as_slice()),
                vec_text(hi.as_slice())
            ),
            Set::Poly { f, g } => {
                format!("{{ F = {}, g = {} }}", mat_text(f), vec_text(g.as_slice()))
            }
        }
    }
}

#[derive(Clone, Debug)]
enum Inner {
    Gain(DMatrix<f64>),
    Lqr { q: DMatrix<f64>, r: DMatrix<f64> },
}

#[derive(Clone, Debug)]
enum Outer {
    Vertex {
        horizon: usize,
    },
    Saturated {
        gain: DMatrix<f64>,
        max_iterations: Option<usize>,
    },
}

#[derive(Clone, Copy, Debug)]
enum LawChoice {
    Vertex,
    Lp,
    TwoLevel { s: usize },
}

#[derive(Clone, Debug)]
struct Spec {
    /// One entry per model vertex, or one shared entry.
    a: Vec<DMatrix<f64>>,
    b: Vec<DMatrix<f64>>,
    x: Set,
    u: Set,
    w: Option<Set>,
    inner: Inner,
    outer: Outer,
    law: LawChoice,
    float: bool,
    tolerances: Vec<(&'static str, f64)>,
    /// What the family did to the plant, for the description.
    notes: Vec<String>,
    /// Gains the generator computed (kept to build absurd variants).
    k_inner: DMatrix<f64>,
    k_outer: DMatrix<f64>,
}

impl Spec {
    fn nx(&self) -> usize {
        self.a[0].nrows()
    }

    fn nu(&self) -> usize {
        self.b[0].ncols()
    }

    /// The expanded model vertices `(A_j, B_j)`.
    fn vertices(&self) -> (Vec<DMatrix<f64>>, Vec<DMatrix<f64>>) {
        let q = self.a.len().max(self.b.len());
        let a = (0..q)
            .map(|j| self.a[j.min(self.a.len() - 1)].clone())
            .collect();
        let b = (0..q)
            .map(|j| self.b[j.min(self.b.len() - 1)].clone())
            .collect();
        (a, b)
    }

    /// The same problem in the coordinates `x' = T x`, `T = diag(t)`: `A' = T A T⁻¹`,
    /// `B' = T B`, X and W mapped by T, `Q' = T⁻¹ Q T⁻¹`, gains `K' = K T⁻¹`.
    fn scale_states(&mut self, t: &DVector<f64>) {
        let n = t.len();
        for a in &mut self.a {
            for i in 0..n {
                for j in 0..n {
                    a[(i, j)] *= t[i] / t[j];
                }
            }
        }
        for b in &mut self.b {
            for i in 0..n {
                b.row_mut(i).scale_mut(t[i]);
            }
        }
        self.x.scale_states(t);
        if let Some(w) = &mut self.w {
            w.scale_states(t);
        }
        let unscale_columns = |k: &mut DMatrix<f64>| {
            for j in 0..n {
                k.column_mut(j).scale_mut(1.0 / t[j]);
            }
        };
        match &mut self.inner {
            Inner::Gain(k) => unscale_columns(k),
            Inner::Lqr { q, .. } => {
                for i in 0..n {
                    for j in 0..n {
                        q[(i, j)] /= t[i] * t[j];
                    }
                }
            }
        }
        if let Outer::Saturated { gain, .. } = &mut self.outer {
            unscale_columns(gain);
        }
        unscale_columns(&mut self.k_inner);
        unscale_columns(&mut self.k_outer);
    }

    fn describe(&self, q: usize) -> String {
        let outer = match &self.outer {
            Outer::Vertex { horizon } => format!("vertex(N={horizon})"),
            Outer::Saturated { max_iterations, .. } => match max_iterations {
                Some(i) => format!("saturated(max_it={i})"),
                None => "saturated".into(),
            },
        };
        let law = match self.law {
            LawChoice::Vertex => "vertex".to_string(),
            LawChoice::Lp => "lp".to_string(),
            LawChoice::TwoLevel { s } => format!("two-level(s={s})"),
        };
        let inner = match self.inner {
            Inner::Gain(_) => "gain",
            Inner::Lqr { .. } => "lqr",
        };
        let mut s = format!(
            "n={} m={} q={} w={} inner={} outer={} law={} real={}",
            self.nx(),
            self.nu(),
            q,
            if self.w.is_some() { "yes" } else { "no" },
            inner,
            outer,
            law,
            if self.float { "float" } else { "double" }
        );
        for note in &self.notes {
            s += " ";
            s += note;
        }
        s
    }

    fn toml(&self, name: &str, header: &str) -> String {
        let mut t = String::new();
        for line in header.lines() {
            let _ = writeln!(t, "# {line}");
        }
        let _ = writeln!(t, "name = \"{name}\"");
        let _ = writeln!(t, "\n[plant]");
        let _ = writeln!(t, "A = {}", mats_text(&self.a));
        let _ = writeln!(t, "B = {}", mats_text(&self.b));
        let _ = writeln!(t, "\n[constraints]");
        let _ = writeln!(t, "x = {}", self.x.toml());
        let _ = writeln!(t, "u = {}", self.u.toml());
        if let Some(w) = &self.w {
            let _ = writeln!(t, "w = {}", w.toml());
        }
        let _ = writeln!(t, "\n[inner]");
        match &self.inner {
            Inner::Gain(k) => {
                let _ = writeln!(t, "gain = {}", mat_text(k));
            }
            Inner::Lqr { q, r } => {
                let _ = writeln!(t, "lqr = {{ Q = {}, R = {} }}", mat_text(q), mat_text(r));
            }
        }
        let _ = writeln!(t, "\n[outer]");
        match &self.outer {
            Outer::Vertex { horizon } => {
                let _ = writeln!(t, "kind = \"vertex\"\nhorizon = {horizon}");
            }
            Outer::Saturated {
                gain,
                max_iterations,
            } => {
                let _ = writeln!(t, "kind = \"saturated\"\ngain = {}", mat_text(gain));
                if let Some(i) = max_iterations {
                    let _ = writeln!(t, "max_iterations = {i}");
                }
            }
        }
        let _ = writeln!(t, "\n[law]");
        match self.law {
            LawChoice::Vertex => {
                let _ = writeln!(t, "kind = \"vertex\"");
            }
            LawChoice::Lp => {
                let _ = writeln!(t, "kind = \"interpolating-lp\"");
            }
            LawChoice::TwoLevel { s } => {
                let _ = writeln!(
                    t,
                    "kind = \"interpolating-two-level\"\nintermediate_horizon = {s}"
                );
            }
        }
        if self.float {
            let _ = writeln!(t, "\n[codegen]\nreal = \"float\"");
        }
        if !self.tolerances.is_empty() {
            let _ = writeln!(t, "\n[tolerances]");
            for (k, v) in &self.tolerances {
                let _ = writeln!(t, "{k} = {v:?}");
            }
        }
        t
    }

    fn plant_data(&self, prefix: &str) -> PlantData {
        let (a, b) = self.vertices();
        let (xf, xg) = self.x.fg();
        let (uf, ug) = self.u.fg();
        let n = self.nx();
        let (d, w_vertices) = match &self.w {
            Some(w) => (DMatrix::identity(n, n), w.box_vertices()),
            None => (DMatrix::zeros(n, 1), Vec::new()),
        };
        PlantData {
            nx: n,
            nu: self.nu(),
            a,
            b,
            xf,
            xg,
            uf,
            ug,
            d,
            w_vertices,
            prefix: prefix.to_string(),
            float: self.float,
        }
    }
}

/// Full-precision TOML numbers: `{:?}` is the shortest text that reads back exactly.
fn num(v: f64) -> String {
    assert!(v.is_finite(), "the generator made a non-finite number");
    format!("{v:?}")
}

fn vec_text(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|&x| num(x)).collect();
    format!("[{}]", parts.join(", "))
}

fn mat_text(m: &DMatrix<f64>) -> String {
    let rows: Vec<String> = (0..m.nrows())
        .map(|i| vec_text(&m.row(i).iter().copied().collect::<Vec<_>>()))
        .collect();
    format!("[{}]", rows.join(", "))
}

fn mats_text(ms: &[DMatrix<f64>]) -> String {
    let parts: Vec<String> = ms.iter().map(mat_text).collect();
    format!("[{}]", parts.join(", "))
}

// ---------------------------------------------------------------------------------
// Random plants.

fn log_uniform(rng: &mut SplitMix64, lo_exp: f64, hi_exp: f64) -> f64 {
    10f64.powf(rng.range(lo_exp, hi_exp))
}

fn normal_matrix(rng: &mut SplitMix64, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| rng.normal())
}

/// A random stabilisable (A, B), spectral radius of A in [0.7, 1.3].
fn nominal(rng: &mut SplitMix64, n: usize, m: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    loop {
        let mut a = normal_matrix(rng, n, n);
        let rho = spectral_radius(&a);
        if !(1e-3..1e6).contains(&rho) {
            continue;
        }
        a *= rng.range(0.7, 1.3) / rho;
        let b = normal_matrix(rng, n, m);
        let eye_n = DMatrix::identity(n, n);
        let eye_m = DMatrix::identity(m, m);
        if dlqr(&a, &b, &eye_n, &eye_m).is_some() {
            return (a, b);
        }
    }
}

/// A random plant in natural units: 2–4 states (or `n`), 1–2 inputs, 1–3 model vertices
/// close to a nominal stabilisable (A, B), box X and U, an optional small box W, an LQR
/// or explicit inner gain that stabilises every vertex, a vertex or saturated outer
/// controller and a law that fits it.
fn base(rng: &mut SplitMix64, n: usize, m: usize, q: usize, disturbance: bool) -> Spec {
    let (a0, b0) = nominal(rng, n, m);
    let xlo = DVector::from_fn(n, |_, _| -rng.range(1.0, 5.0));
    let xhi = DVector::from_fn(n, |_, _| rng.range(1.0, 5.0));
    let ulo = DVector::from_fn(m, |_, _| -rng.range(0.5, 2.0));
    let uhi = DVector::from_fn(m, |_, _| rng.range(0.5, 2.0));
    let qd = DVector::from_fn(n, |_, _| log_uniform(rng, -1.0, 1.0));
    let q_mat = DMatrix::from_diagonal(&qd);
    let r_mat = DMatrix::identity(m, m) * log_uniform(rng, -1.0, 1.0);
    // Which matrices vary over the model vertices: both, only A, or only B.
    let varying = rng.below(3);
    let mut a_list = vec![a0.clone()];
    let mut b_list = vec![b0.clone()];
    let mut k_inner = dlqr(&a0, &b0, &q_mat, &r_mat).expect("nominal is stabilisable");
    let mut shrink = 1.0;
    if q > 1 {
        let mut found = false;
        for _ in 0..30 {
            let delta = rng.range(0.005, 0.05) * shrink;
            let mut al = Vec::new();
            let mut bl = Vec::new();
            for _ in 0..q {
                al.push(&a0 + normal_matrix(rng, n, n) * (delta * a0.amax()));
                bl.push(&b0 + normal_matrix(rng, n, m) * (delta * b0.amax()));
            }
            match varying {
                1 => bl = vec![b0.clone()],
                2 => al = vec![a0.clone()],
                _ => {}
            }
            let spec_a: Vec<_> = (0..q).map(|j| al[j.min(al.len() - 1)].clone()).collect();
            let spec_b: Vec<_> = (0..q).map(|j| bl[j.min(bl.len() - 1)].clone()).collect();
            // icgen computes the LQR gain from the first model vertex.
            if let Some(k) = dlqr(&spec_a[0], &spec_b[0], &q_mat, &r_mat) {
                if stabilises_all(&k, &spec_a, &spec_b) {
                    a_list = al;
                    b_list = bl;
                    k_inner = k;
                    found = true;
                    break;
                }
            }
            shrink *= 0.7;
        }
        if !found {
            a_list = vec![a0.clone()];
            b_list = vec![b0.clone()];
        }
    }
    let q_eff = a_list.len().max(b_list.len());
    let all_a: Vec<_> = (0..q_eff)
        .map(|j| a_list[j.min(a_list.len() - 1)].clone())
        .collect();
    let all_b: Vec<_> = (0..q_eff)
        .map(|j| b_list[j.min(b_list.len() - 1)].clone())
        .collect();
    let inner = if rng.uniform() < 0.7 {
        Inner::Lqr {
            q: q_mat.clone(),
            r: r_mat.clone(),
        }
    } else {
        Inner::Gain(k_inner.clone())
    };
    // A saturated gain: LQR with a larger R, stabilising every vertex.
    let mut k_outer = k_inner.clone();
    for factor in [10.0, 100.0, 1000.0, 1.0] {
        if let Some(k) = dlqr(&all_a[0], &all_b[0], &q_mat, &(&r_mat * factor)) {
            if stabilises_all(&k, &all_a, &all_b) {
                k_outer = k;
                break;
            }
        }
    }
    let outer = if rng.uniform() < 0.6 {
        Outer::Vertex {
            horizon: 1 + rng.below(4),
        }
    } else {
        Outer::Saturated {
            gain: k_outer.clone(),
            max_iterations: (rng.uniform() < 0.75).then(|| 10 + rng.below(51)),
        }
    };
    let law = match &outer {
        Outer::Vertex { horizon } => match rng.below(3) {
            0 => LawChoice::Vertex,
            2 if *horizon >= 2 => LawChoice::TwoLevel {
                s: 1 + rng.below(horizon - 1),
            },
            _ => LawChoice::Lp,
        },
        Outer::Saturated { .. } => LawChoice::Lp,
    };
    let w = disturbance.then(|| {
        let hw = DVector::from_fn(n, |i, _| rng.range(0.002, 0.02) * (-xlo[i]).min(xhi[i]));
        let lo = DVector::from_fn(n, |i, _| -hw[i] * rng.range(0.5, 1.0));
        let hi = DVector::from_fn(n, |i, _| hw[i] * rng.range(0.5, 1.0));
        Set::centred_box(lo, hi)
    });
    Spec {
        a: a_list,
        b: b_list,
        x: Set::centred_box(xlo, xhi),
        u: Set::centred_box(ulo, uhi),
        w,
        inner,
        outer,
        law,
        float: rng.uniform() < 0.4,
        tolerances: Vec::new(),
        notes: Vec::new(),
        k_inner,
        k_outer,
    }
}

fn random_dims(rng: &mut SplitMix64) -> (usize, usize, usize, bool) {
    let n = match rng.below(20) {
        0..=7 => 2,
        8..=14 => 3,
        _ => 4,
    };
    let m = if rng.uniform() < 0.35 { 2 } else { 1 };
    let q = 1 + rng.below(3);
    let w = rng.uniform() < 0.4;
    (n, m, q, w)
}

/// Case `index` of the campaign with `seed`.
pub fn generate(seed: u64, index: usize) -> Case {
    let family = CYCLE[index % CYCLE.len()];
    let mut rng = SplitMix64::new(
        seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (index as u64).wrapping_mul(0xD1B5_4A32_D192_ED03),
    );
    rng.next_u64();
    let name = format!("hp{index}");
    let mut commands = Commands::Full;
    let mut twin = None;
    let mut expect_invalid = None;
    let header_for = |spec: &Spec, q: usize| {
        format!(
            "hostile plant: seed {seed}, case {index}, family {}\n{}\ngenerated by generator/tests/hostile_plants.rs (icgen issue 19)",
            family.as_str(),
            spec.describe(q)
        )
    };
    let spec = match family {
        Family::Plain => {
            let (n, m, q, w) = random_dims(&mut rng);
            base(&mut rng, n, m, q, w)
        }
        Family::Scaled => {
            let (n, m, q, w) = random_dims(&mut rng);
            let mut spec = base(&mut rng, n, m, q, w);
            let original = spec.clone();
            let k = DVector::from_fn(n, |_, _| rng.range(-4.0, 4.0));
            let t = k.map(|k| 10f64.powf(k));
            spec.scale_states(&t);
            spec.notes.push(format!(
                "scaled(log10 T = {:?})",
                k.iter()
                    .map(|v| (v * 100.0).round() / 100.0)
                    .collect::<Vec<_>>()
            ));
            let mut o = original;
            o.notes.push("(unscaled twin)".into());
            let q_eff = o.vertices().0.len();
            twin = Some(o.toml(&format!("{name}_twin"), &header_for(&o, q_eff)));
            spec
        }
        Family::Parallel => {
            let (n, m, q, w) = random_dims(&mut rng);
            let mut spec = base(&mut rng, n, m, q, w);
            let (mut f, mut g) = spec.x.fg();
            let Set::Box { lo, hi } = spec.x.clone() else {
                unreachable!()
            };
            // A slanted row cutting the box, then near-copies of random rows.
            if rng.uniform() < 0.6 {
                let d = rng.unit_vector(n);
                let support: f64 = (0..n).map(|i| (d[i] * hi[i]).max(d[i] * lo[i])).sum();
                let gi = 0.7 * support;
                let rows = f.nrows();
                f = f.insert_row(rows, 0.0);
                let last = f.nrows() - 1;
                f.set_row(last, &d.transpose());
                g = g.push(gi);
            }
            let copies = 1 + rng.below(3);
            for _ in 0..copies {
                let r = rng.below(f.nrows());
                let row = f.row(r).transpose() + rng.unit_vector(n) * 1e-6;
                let gr = g[r] * (1.0 + rng.range(-1e-6, 1e-6));
                let rows = f.nrows();
                f = f.insert_row(rows, 0.0);
                let last = f.nrows() - 1;
                f.set_row(last, &row.transpose());
                g = g.push(gr);
            }
            // And perturb the original rows themselves by 1e-6.
            if rng.uniform() < 0.5 {
                for r in 0..f.nrows() {
                    let p = rng.unit_vector(n) * 1e-6;
                    for j in 0..n {
                        f[(r, j)] += p[j];
                    }
                }
            }
            spec.notes.push(format!("parallel(X rows {})", f.nrows()));
            spec.x = Set::Poly { f, g };
            spec
        }
        Family::Thin => {
            let (n, m, q, w) = random_dims(&mut rng);
            let mut spec = base(&mut rng, n, m, q, w);
            let i = rng.below(n);
            for set in [Some(&mut spec.x), spec.w.as_mut()].into_iter().flatten() {
                if let Set::Box { lo, hi } = set {
                    lo[i] *= 1e-3;
                    hi[i] *= 1e-3;
                }
            }
            spec.notes.push(format!("thin(x{i} bounds ×1e-3)"));
            spec
        }
        Family::TinyU => {
            let (n, m, q, w) = random_dims(&mut rng);
            let mut spec = base(&mut rng, n, m, q, w);
            let s = log_uniform(&mut rng, -6.0, -3.0);
            spec.u.scale(s);
            if let Some(w) = &mut spec.w {
                w.scale(s);
            }
            spec.notes.push(format!("tiny-u(U, W ×{s:.2e})"));
            spec
        }
        Family::PolyU => {
            let (n, _, q, w) = random_dims(&mut rng);
            let m = if rng.uniform() < 0.7 { 2 } else { 1 };
            let mut spec = base(&mut rng, n, m, q, w);
            let (f, g) = if m == 1 {
                let Set::Box { lo, hi } = spec.u.clone() else {
                    unreachable!()
                };
                let c = rng.range(0.5, 3.0);
                (
                    DMatrix::from_row_slice(4, 1, &[1.0, -1.0, c, -c]),
                    DVector::from_row_slice(&[
                        hi[0],
                        -lo[0],
                        c * hi[0] * rng.range(1.0, 2.0),
                        -c * lo[0] * rng.range(1.0, 2.0),
                    ]),
                )
            } else {
                let k = 5 + rng.below(4);
                let mut f = DMatrix::zeros(k, 2);
                let mut g = DVector::zeros(k);
                let phase = rng.range(0.0, std::f64::consts::TAU);
                for j in 0..k {
                    let step = std::f64::consts::TAU / k as f64;
                    let ang = phase + step * j as f64 + rng.range(-0.3, 0.3) * step;
                    f[(j, 0)] = ang.cos();
                    f[(j, 1)] = ang.sin();
                    g[j] = rng.range(0.5, 2.0);
                }
                (f, g)
            };
            spec.notes.push(format!("poly-u(U rows {})", f.nrows()));
            spec.u = Set::Poly { f, g };
            spec
        }
        Family::Large => {
            commands = Commands::CheckAndSets;
            let n = [16, 20, 30][rng.below(3)];
            let a = DMatrix::from_diagonal(&DVector::from_fn(n, |_, _| rng.range(-0.9, 0.9)));
            let b = normal_matrix(&mut rng, n, 1);
            let eye = DMatrix::identity(n, n);
            let r = DMatrix::identity(1, 1);
            let k = dlqr(&a, &b, &eye, &r).expect("A is stable");
            let k_sat = dlqr(&a, &b, &eye, &(&r * 100.0)).expect("A is stable");
            let inner = if rng.uniform() < 0.5 {
                Inner::Gain(DMatrix::zeros(1, n))
            } else {
                Inner::Lqr { q: eye, r }
            };
            let outer = if rng.uniform() < 0.5 {
                Outer::Vertex { horizon: 1 }
            } else {
                Outer::Saturated {
                    gain: k_sat.clone(),
                    max_iterations: Some(5),
                }
            };
            let w = (rng.uniform() < 0.3).then(|| {
                Set::centred_box(
                    DVector::from_element(n, -0.01),
                    DVector::from_element(n, 0.01),
                )
            });
            Spec {
                a: vec![a],
                b: vec![b],
                x: Set::centred_box(
                    DVector::from_fn(n, |_, _| -rng.range(1.0, 5.0)),
                    DVector::from_fn(n, |_, _| rng.range(1.0, 5.0)),
                ),
                u: Set::centred_box(
                    DVector::from_element(1, -1.0),
                    DVector::from_element(1, 1.0),
                ),
                w,
                inner,
                outer,
                law: LawChoice::Lp,
                float: false,
                tolerances: Vec::new(),
                notes: vec!["large(diagonal stable A, box X)".into()],
                k_inner: k,
                k_outer: k_sat,
            }
        }
        Family::Absurd => {
            let n = 2 + rng.below(2);
            let q = 1 + rng.below(2);
            let w = rng.uniform() < 0.3;
            let mut spec = base(&mut rng, n, 1, q, w);
            match rng.below(7) {
                0 => {
                    let i = rng.below(n);
                    let v = [1e9, 3e8, 5e8][rng.below(3)];
                    if let Set::Box { lo, hi } = &mut spec.x {
                        if rng.uniform() < 0.5 {
                            lo[i] = -v;
                        } else {
                            hi[i] = v;
                        }
                    }
                    spec.notes.push(format!("absurd(X bound x{i} = ±{v:e})"));
                }
                1 => {
                    if let Set::Box { hi, .. } = &mut spec.u {
                        hi[0] = 1e9;
                    }
                    spec.notes.push("absurd(U upper = 1e9)".into());
                }
                2 => {
                    let g = spec.k_outer.map(|v| v.signum() * 1e155);
                    spec.outer = Outer::Saturated {
                        gain: g,
                        max_iterations: Some(20),
                    };
                    spec.law = LawChoice::Lp;
                    spec.notes.push("absurd(outer gain 1e155)".into());
                    expect_invalid =
                        Some("the saturated gain 1e155 cannot stabilise the plant".to_string());
                }
                3 => {
                    spec.inner = Inner::Gain(spec.k_inner.map(|v| v.signum() * 1e155));
                    spec.notes.push("absurd(inner gain 1e155)".into());
                    expect_invalid =
                        Some("the inner gain 1e155 cannot stabilise the plant".to_string());
                }
                4 => {
                    let containment = log_uniform(&mut rng, -16.0, -12.0);
                    let feasibility = containment * rng.range(0.1, 1.0);
                    spec.tolerances = vec![
                        ("feasibility", feasibility),
                        ("redundancy", log_uniform(&mut rng, -16.0, -12.0)),
                        ("containment", containment),
                        ("zero_pivot", log_uniform(&mut rng, -18.0, -14.0)),
                        ("solver", feasibility * 0.1),
                    ];
                    spec.notes.push("absurd(tiny tolerances)".into());
                }
                5 => {
                    let containment = log_uniform(&mut rng, -5.0, -3.0);
                    let feasibility = containment * rng.range(0.3, 1.0);
                    spec.tolerances = vec![
                        ("feasibility", feasibility),
                        ("redundancy", log_uniform(&mut rng, -6.0, -3.0)),
                        ("containment", containment),
                        ("zero_pivot", log_uniform(&mut rng, -8.0, -5.0)),
                        ("solver", feasibility * rng.range(0.01, 1.0)),
                    ];
                    spec.notes.push("absurd(loose tolerances)".into());
                }
                _ => {
                    let s = log_uniform(&mut rng, 6.0, 9.0);
                    match &mut spec.w {
                        Some(w) => w.scale(s),
                        None => {
                            spec.w = Some(Set::centred_box(
                                DVector::from_element(n, -s),
                                DVector::from_element(n, s),
                            ))
                        }
                    }
                    spec.notes.push(format!("absurd(W ×{s:.1e})"));
                }
            }
            spec
        }
    };
    let q_eff = spec.vertices().0.len();
    let description = spec.describe(q_eff);
    let toml = spec.toml(&name, &header_for(&spec, q_eff));
    Case {
        label: format!("case {index} ({})", family.as_str()),
        description,
        toml,
        commands,
        plant: Some(spec.plant_data(&name)),
        twin,
        expect_invalid,
    }
}

/// A law.toml file (an example or a saved reproducer) as a case; the closed-loop data
/// comes from icgen's own parser (`None` when it refuses or panics).
pub fn from_file(path: &std::path::Path) -> Case {
    let toml = std::fs::read_to_string(path).expect("readable law.toml");
    let text = toml.clone();
    let plant = std::panic::catch_unwind(move || plant_from_text(&text))
        .ok()
        .flatten();
    let expect_invalid = toml
        .lines()
        .any(|l| l.trim() == "# expect: invalid")
        .then(|| "the file says `# expect: invalid`".to_string());
    Case {
        label: path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default(),
        description: format!("{}", path.display()),
        toml,
        commands: Commands::Full,
        expect_invalid,
        plant,
        twin: None,
    }
}

fn plant_from_text(text: &str) -> Option<PlantData> {
    let p = icgen::spec::parse_problem(text).ok()?;
    let sys = &p.system;
    let (d, w_vertices) = match sys.model().disturbance() {
        Some(dist) => (dist.d().clone(), dist.w().vertices(&p.tol).ok()?),
        None => (DMatrix::zeros(sys.nx(), 1), Vec::new()),
    };
    Some(PlantData {
        nx: sys.nx(),
        nu: sys.nu(),
        a: sys.model().vertices().iter().map(|v| v.a.clone()).collect(),
        b: sys.model().vertices().iter().map(|v| v.b.clone()).collect(),
        xf: sys.x().a().clone(),
        xg: sys.x().b().clone(),
        uf: sys.u().a().clone(),
        ug: sys.u().b().clone(),
        d,
        w_vertices,
        prefix: p.codegen.prefix.clone(),
        float: p.codegen.real == icgen::spec::Real::Float,
    })
}
