//! The emission model: everything a target renders, as typed data — dimensions, the
//! tables as numbers and indices, the policies, and the banner. It is target-neutral
//! (each target supplies only its syntax, as askama filters) and plain data, so it can
//! be snapshot-tested on its own. Every number is checked here: finite, and
//! representable in the chosen real type.

use nalgebra::DVector;
use serde::Serialize;

use super::banner::banner;
use super::output_feedback::OutputFeedback;
use super::CodegenError;
use crate::bst::Tree;
use crate::control::ProblemLaw;
use crate::model::ConstrainedSystem;
use crate::pwa::PwaLaw;
use crate::spec::{OutOfDomain, Problem, Real};
use crate::tol::FLOAT_SLACK_FACTOR;

/// The input set as the kernels test it.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum InputSet {
    /// `lower <= u <= upper`: clamped per channel.
    Box {
        /// Lower bounds.
        lower: Vec<f64>,
        /// Upper bounds.
        upper: Vec<f64>,
    },
    /// `a u <= b` with `b > 0`: scaled radially towards the origin.
    Polytope {
        /// Rows.
        a: Vec<Vec<f64>>,
        /// Right-hand sides.
        b: Vec<f64>,
    },
}

impl InputSet {
    /// The input set of `sys` as the kernels test it: its box when U was given as one.
    pub fn of(sys: &ConstrainedSystem) -> InputSet {
        let list = |v: &nalgebra::DVector<f64>| v.iter().copied().collect::<Vec<f64>>();
        match sys.u_box() {
            Some(bx) => InputSet::Box {
                lower: list(&bx.lower),
                upper: list(&bx.upper),
            },
            None => {
                let rows = sys.u().rows();
                InputSet::Polytope {
                    a: rows.iter().map(|(a, _)| list(a)).collect(),
                    b: rows.iter().map(|(_, b)| *b).collect(),
                }
            }
        }
    }

    /// Brings `u` into the set exactly as both emitted kernels do: a box is clamped per
    /// channel (`u < lower` gives `lower`, `u > upper` gives `upper`); a polytope scales
    /// u by the smallest `b_r / (a_r·u)` over the rows it violates (never by more than
    /// 1), the dot products summed from the first term. This is the specification the C
    /// and Rust kernels are tested against.
    pub fn bring_into(&self, u: &[f64]) -> Vec<f64> {
        match self {
            InputSet::Box { lower, upper } => u
                .iter()
                .zip(lower.iter().zip(upper))
                .map(|(&v, (&lo, &hi))| {
                    if v < lo {
                        lo
                    } else if v > hi {
                        hi
                    } else {
                        v
                    }
                })
                .collect(),
            InputSet::Polytope { a, b } => {
                let mut scale = 1.0;
                for (row, &bound) in a.iter().zip(b) {
                    let mut s = 0.0;
                    for (ai, ui) in row.iter().zip(u) {
                        s += ai * ui;
                    }
                    if s > bound {
                        let q = bound / s;
                        if q < scale {
                            scale = q;
                        }
                    }
                }
                if scale < 1.0 {
                    u.iter().map(|v| v * scale).collect()
                } else {
                    u.to_vec()
                }
            }
        }
    }
}

/// Everything a template needs. Names and dimensions follow the kernels' documentation
/// (`runtime-c/icgen_kernel.c`, `runtime-rust/icgen_kernel.rs`).
#[derive(Clone, Debug, Serialize)]
pub struct Emission {
    /// Prefix of the public symbols (`<prefix>_eval`) and of the file names.
    pub prefix: String,
    /// Prefix of the public macros (`<PREFIX>_NX`).
    pub macro_prefix: String,
    /// The arithmetic type.
    pub real: Real,
    /// Bytes of the smallest unsigned integer type holding every index (1, 2 or 4).
    pub index_bytes: usize,
    /// State dimension.
    pub nx: usize,
    /// Input dimension.
    pub nu: usize,
    /// Rows of every affine law: `nu`, or `nu + 1` with c*.
    pub n_out: usize,
    /// Tests on the longest root-to-leaf path.
    pub depth: usize,
    /// Internal tree nodes.
    pub n_internal: usize,
    /// Code of the root.
    pub root: usize,
    /// Regions of the partition.
    pub n_regions: usize,
    /// Rows of the domain.
    pub n_domain: usize,
    /// The most domain rows one leaf tests (0: the bounding box decides alone).
    pub max_leaf_rows: usize,
    /// Tested hyperplanes `a·x <= b` (left).
    pub hyperplane_a: Vec<Vec<f64>>,
    /// Their offsets.
    pub hyperplane_b: Vec<f64>,
    /// Per internal node: its hyperplane.
    pub node_hyperplane: Vec<usize>,
    /// Per internal node: the child code for `a·x <= b`.
    pub node_left: Vec<usize>,
    /// Per internal node: the child code for `a·x > b`.
    pub node_right: Vec<usize>,
    /// Per leaf: its law.
    pub leaf_law: Vec<usize>,
    /// Per leaf l: its domain rows are `leaf_rows[begin[l]..begin[l + 1]]` (empty when
    /// `max_leaf_rows = 0`).
    pub leaf_rows_begin: Vec<usize>,
    /// The concatenated domain rows of the leaves.
    pub leaf_rows: Vec<usize>,
    /// Per law, per output row: the row of F.
    pub law_f: Vec<Vec<Vec<f64>>>,
    /// Per law: its value `g = law(x0)` at the point `x0` it is written around
    /// (`out = g + F (x - x0)`).
    pub law_g: Vec<Vec<f64>>,
    /// Per law: the point `x0` (the mean of its regions' vertices, rounded to the real
    /// type so that the table holds it exactly). Written around a point of its own
    /// regions, a law adds terms of the size of u instead of cancelling a large offset
    /// against a large `F x`.
    pub law_x0: Vec<Vec<f64>>,
    /// Per output row: a bound on `|out - law(x)|` from rounding in the emitted real
    /// type, over every domain state (every region vertex, hence every point of the
    /// regions, the bound being convex in x): `γ·(|g| + max_v Σ_j |F_j|·|v_j - x0_j|)`
    /// with `γ = (nx + 3)·u / (1 - (nx + 3)·u)` for the unit roundoff u (the rounding of
    /// the tables, of `x - x0`, and of the dot product and the offset in the kernel's
    /// order).
    pub rounding: Vec<f64>,
    /// The largest effect of that rounding on a successor, relative to each domain row's
    /// scale: `max_rows max_i Σ_k |(a·B_i)_k|·rounding_k / Σ_j |a_j|·M_j`. The domain
    /// check's slack is at least twice this, so the successor of a domain state passes
    /// the check despite the rounding of its input.
    pub successor_rounding_rel: f64,
    /// The domain's bounding box.
    pub box_lower: Vec<f64>,
    /// Upper corner of the bounding box.
    pub box_upper: Vec<f64>,
    /// Domain rows (empty when `max_leaf_rows = 0`).
    pub domain_a: Vec<Vec<f64>>,
    /// Their right-hand sides.
    pub domain_b: Vec<f64>,
    /// The domain check's relative slack τ: a state is in the domain when
    /// `a·x <= b + τ·Σ_j |a_j|·M_j` on every domain row and `|x_j - box_j| <= τ·M_j`,
    /// with `M_j` the largest |x_j| on the domain — so each row's slack is relative to
    /// that row's own scale. The slack is folded into `box_lower`, `box_upper` and
    /// `domain_b`, which the kernels compare against directly.
    pub slack_rel: f64,
    /// The input set.
    pub input_set: InputSet,
    /// The input for non-finite states (and outside the domain with `safe`).
    pub safe_input: Vec<f64>,
    /// What a state outside the domain gets.
    pub out_of_domain: OutOfDomain,
    /// Whether the last law row is c* (and the entry point that returns it exists).
    pub emit_coefficient: bool,
    /// The coefficient of the outer controller alone: 1, or 2 for a two-level law (whose
    /// coefficient is `1 + c_1*` on the outer level and `c_2*` on the inner one).
    pub coefficient_max: f64,
    /// For an input–output plant: the step function's history and T.
    pub output_feedback: Option<OutputFeedback>,
    /// Comment lines (without comment markers) at the top of every file.
    pub banner: Vec<String>,
    /// The index constants of the named signals (empty without `[signals]`).
    pub signal_indices: Vec<super::SignalIndex>,
    /// The entry point in absolute signals, with `[operating_point]`.
    pub operating_point: Option<super::OperatingPointEmission>,
    /// Bytes of all emitted tables in the chosen real and index types.
    pub table_bytes: usize,
}

impl Emission {
    /// The model of the explicit law of `l`, located by `tree` (built on that law), for
    /// the target called `target` (named in the banner); `source` is hashed into it.
    pub fn new(
        p: &Problem,
        source: &[u8],
        l: &ProblemLaw,
        tree: &Tree,
        target: &str,
    ) -> Result<Emission, CodegenError> {
        let (Some(law), Some(certificate)) = (&l.explicit, &l.certificate) else {
            return Err(CodegenError::NoExplicitLaw {
                kind: l.kind.as_str().to_string(),
            });
        };
        let real = p.codegen.real;
        let nx = p.nx();
        let tables = &tree.tables;
        let max_leaf_rows = tables.max_leaf_rows();
        let rows_of = |v: &nalgebra::DVector<f64>| v.iter().copied().collect::<Vec<f64>>();

        let domain_rows = law.domain.rows();
        let reach: Vec<f64> = (0..nx)
            .map(|j| tables.box_lower[j].abs().max(tables.box_upper[j].abs()))
            .collect();
        let row_scale = |a: &nalgebra::DVector<f64>| -> f64 {
            a.iter().zip(&reach).map(|(aj, mj)| aj.abs() * mj).sum()
        };
        let (law_x0, law_g, rounding) = centred_laws(law, real);
        // How far the rounding of u can push a successor across a domain row, relative
        // to the row's scale.
        let successor_rounding_rel = domain_rows
            .iter()
            .map(|(a, _)| {
                let worst = p
                    .system
                    .model()
                    .vertices()
                    .iter()
                    .map(|v| {
                        let ab = v.b.transpose() * a;
                        ab.iter()
                            .zip(&rounding)
                            .map(|(c, e)| c.abs() * e)
                            .sum::<f64>()
                    })
                    .fold(0.0, f64::max);
                worst / row_scale(a).max(f64::MIN_POSITIVE)
            })
            .fold(0.0, f64::max);
        // The slack of the domain check, relative to each row's scale (see slack_rel):
        // the rounding of a float dot product of nx terms is at most about
        // nx·ε·Σ|a_j x_j|, which FLOAT_SLACK_FACTOR·nx·ε·Σ|a_j|·M_j bounds with margin;
        // and twice the successor rounding, so that a successor stays accepted.
        let slack_rel = match real {
            Real::Double => p.tol.containment(),
            Real::Float => p
                .tol
                .containment()
                .max(FLOAT_SLACK_FACTOR * nx as f64 * f32::EPSILON as f64),
        }
        .max(2.0 * successor_rounding_rel);
        let domain_b: Vec<f64> = domain_rows
            .iter()
            .map(|(a, b)| b + slack_rel * row_scale(a))
            .collect();
        let box_lower: Vec<f64> = (0..nx)
            .map(|j| tables.box_lower[j] - slack_rel * reach[j])
            .collect();
        let box_upper: Vec<f64> = (0..nx)
            .map(|j| tables.box_upper[j] + slack_rel * reach[j])
            .collect();
        let (leaf_rows_begin, leaf_rows, domain_a, domain_b) = if max_leaf_rows > 0 {
            let mut begin = vec![0];
            let mut flat = Vec::new();
            for rows in &tables.leaf_rows {
                flat.extend_from_slice(rows);
                begin.push(flat.len());
            }
            let a = domain_rows.iter().map(|(a, _)| rows_of(a)).collect();
            (begin, flat, a, domain_b)
        } else {
            (Vec::new(), Vec::new(), Vec::new(), Vec::new())
        };
        let input_set = InputSet::of(&p.system);
        let n_out = law.n_out();
        let law_f = law
            .laws
            .iter()
            .map(|al| {
                (0..n_out)
                    .map(|r| al.f.row(r).iter().copied().collect())
                    .collect()
            })
            .collect();
        let n_leaves = tables.leaf_law.len();
        let index_bytes = crate::bst::index_bytes(
            (tables.n_internal + n_leaves)
                .max(tree.hyperplanes.len())
                .max(law.laws.len())
                .max(domain_rows.len())
                .max(tables.n_leaf_rows() + 1)
                .saturating_sub(1),
        )
        .min(4);

        let mut m = Emission {
            output_feedback: OutputFeedback::of(p, false)?,
            prefix: p.codegen.prefix.clone(),
            macro_prefix: p.codegen.prefix.to_ascii_uppercase(),
            real,
            index_bytes,
            nx,
            nu: p.nu(),
            n_out,
            depth: tree.depth,
            n_internal: tables.n_internal,
            root: tables.root,
            n_regions: law.regions.len(),
            n_domain: domain_rows.len(),
            max_leaf_rows,
            hyperplane_a: tree.hyperplanes.iter().map(|(a, _)| rows_of(a)).collect(),
            hyperplane_b: tree.hyperplanes.iter().map(|(_, b)| *b).collect(),
            node_hyperplane: tables.hyperplane.clone(),
            node_left: tables.left.clone(),
            node_right: tables.right.clone(),
            leaf_law: tables.leaf_law.clone(),
            leaf_rows_begin,
            leaf_rows,
            law_f,
            law_g,
            law_x0,
            rounding,
            successor_rounding_rel,
            box_lower,
            box_upper,
            domain_a,
            domain_b,
            slack_rel,
            input_set,
            safe_input: rows_of(&p.codegen.safe_input),
            out_of_domain: p.codegen.out_of_domain,
            emit_coefficient: law.coefficient_row,
            coefficient_max: l.kind.coefficient_max(),
            banner: Vec::new(),
            signal_indices: super::signal_indices(p),
            operating_point: super::OperatingPointEmission::of(p, false)?,
            table_bytes: 0,
        };
        m.check_representable()?;
        m.table_bytes = m.count_table_bytes()
            + m.output_feedback
                .as_ref()
                .map_or(0, |o| o.table_bytes(m.real));
        m.banner = banner(p, source, l, law, certificate, tree, target, &m);
        Ok(m)
    }

    /// Every real table as `(name, flattened index, value)`.
    fn real_entries(&self) -> Vec<(&'static str, String, f64)> {
        let mut out = Vec::new();
        let mut list = |name: &'static str, v: &[f64], prefix: &str| {
            for (j, x) in v.iter().enumerate() {
                out.push((name, format!("{prefix}{j}"), *x));
            }
        };
        for (i, r) in self.hyperplane_a.iter().enumerate() {
            list("hyperplane_a", r, &format!("{i}]["));
        }
        list("hyperplane_b", &self.hyperplane_b, "");
        for (k, rows) in self.law_f.iter().enumerate() {
            for (r, row) in rows.iter().enumerate() {
                list("law_f", row, &format!("{k}][{r}]["));
            }
        }
        for (k, g) in self.law_g.iter().enumerate() {
            list("law_g", g, &format!("{k}]["));
        }
        for (k, x0) in self.law_x0.iter().enumerate() {
            list("law_x0", x0, &format!("{k}]["));
        }
        list("box_lower", &self.box_lower, "");
        list("box_upper", &self.box_upper, "");
        for (i, r) in self.domain_a.iter().enumerate() {
            list("domain_a", r, &format!("{i}]["));
        }
        list("domain_b", &self.domain_b, "");
        match &self.input_set {
            InputSet::Box { lower, upper } => {
                list("u_lower", lower, "");
                list("u_upper", upper, "");
            }
            InputSet::Polytope { a, b } => {
                for (i, r) in a.iter().enumerate() {
                    list("u_a", r, &format!("{i}]["));
                }
                list("u_b", b, "");
            }
        }
        list("safe_input", &self.safe_input, "");
        out
    }

    /// Every real entry is finite and, for `float`, finite after rounding to f32.
    fn check_representable(&self) -> Result<(), CodegenError> {
        for (table, index, value) in self.real_entries() {
            let bad = |hint: &'static str| CodegenError::NotRepresentable {
                table: table.to_string(),
                index: index.clone(),
                value,
                real: self.real.as_str(),
                hint,
            };
            if !value.is_finite() {
                return Err(bad(
                    "the law has a non-finite coefficient; check the problem with `icgen law`",
                ));
            }
            if self.real == Real::Float && !(value as f32).is_finite() {
                return Err(bad(
                    "it overflows float; use codegen.real = \"double\" or rescale the plant",
                ));
            }
        }
        Ok(())
    }

    /// Bytes of every emitted table.
    fn count_table_bytes(&self) -> usize {
        let real_bytes = match self.real {
            Real::Double => 8,
            Real::Float => 4,
        };
        let reals = self.real_entries().len();
        let indices = self.node_hyperplane.len()
            + self.node_left.len()
            + self.node_right.len()
            + self.leaf_law.len()
            + self.leaf_rows_begin.len()
            + self.leaf_rows.len();
        real_bytes * reals + self.index_bytes * indices
    }

    /// Leaves of the tree.
    pub fn n_leaves(&self) -> usize {
        self.leaf_law.len()
    }

    /// Distinct affine laws.
    pub fn n_laws(&self) -> usize {
        self.law_g.len()
    }

    /// Whether U is a box.
    pub fn u_is_box(&self) -> bool {
        matches!(self.input_set, InputSet::Box { .. })
    }

    /// Whether a state outside the domain gets the safe input.
    pub fn out_of_domain_safe(&self) -> bool {
        self.out_of_domain == OutOfDomain::Safe
    }
}

/// Each law written around the mean `x0` of its regions' vertices (rounded to `real`),
/// its value `g = F x0 + g_law` there, and the rounding bound per output row (see
/// [`Emission::rounding`]).
#[allow(clippy::type_complexity)]
fn centred_laws(law: &PwaLaw, real: Real) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>) {
    let nx = law.nx;
    let n_out = law.n_out();
    let unit = match real {
        Real::Double => f64::EPSILON / 2.0,
        Real::Float => f32::EPSILON as f64 / 2.0,
    };
    let k = (nx + 3) as f64 * unit;
    let gamma = k / (1.0 - k);
    let to_real = |v: f64| match real {
        Real::Double => v,
        Real::Float => v as f32 as f64,
    };
    let mut rounding: Vec<f64> = vec![0.0; n_out];
    let mut x0s = Vec::with_capacity(law.laws.len());
    let mut gs = Vec::with_capacity(law.laws.len());
    for (j, al) in law.laws.iter().enumerate() {
        let vertices: Vec<&DVector<f64>> = law
            .regions
            .iter()
            .filter(|r| r.law == j)
            .flat_map(|r| &r.vertices)
            .collect();
        let mut x0 = DVector::zeros(nx);
        if !vertices.is_empty() {
            for v in &vertices {
                x0 += *v;
            }
            x0 /= vertices.len() as f64;
        }
        let x0 = x0.map(to_real);
        let g = &al.f * &x0 + &al.g;
        for (r, bound) in rounding.iter_mut().enumerate() {
            let spread = vertices
                .iter()
                .map(|v| {
                    (0..nx)
                        .map(|c| al.f[(r, c)].abs() * (v[c] - x0[c]).abs())
                        .sum::<f64>()
                })
                .fold(0.0, f64::max);
            // Forming g = F x0 + g_law in double rounds too.
            let centring = (nx + 1) as f64 * f64::EPSILON / 2.0
                * (al.g[r].abs()
                    + (0..nx)
                        .map(|c| al.f[(r, c)].abs() * x0[c].abs())
                        .sum::<f64>());
            *bound = f64::max(*bound, gamma * (g[r].abs() + spread) + centring);
        }
        x0s.push(x0.iter().copied().collect());
        gs.push(g.iter().copied().collect());
    }
    (x0s, gs, rounding)
}
