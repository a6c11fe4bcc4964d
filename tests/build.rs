//! Generates the code of every example with an explicit law (and of a few variants that
//! exercise `float`, c*, a polytopic U and the "safe" fallback), and of every implicit
//! law the embedded LP and QP solvers handle (the truck, implicit MPC and QP-interpolation
//! laws, implicit variants of shipped examples, seeded random plants), then proves it
//! builds cleanly:
//!
//! - C: compiled with `cc` under `-std=c99 -Wall -Wextra -Wpedantic -Wconversion
//!   -Wshadow -Wdouble-promotion -Wcast-qual -Wstrict-prototypes -Wmissing-prototypes
//!   -Wundef -Werror` into one library (two laws link into one program), checked as C++
//!   and with clang under the same flags, bound with `bindgen`;
//! - drivers per law for the memory checkers (plain, and with ASan + UBSan);
//! - for some implicit laws a second build with an iteration cap of 1 (the `ICGEN_LP_
//!   ITERATION_CAP` / `ICGEN_QP_ITERATION_CAP` override in C, prefixed with the law's
//!   `<PREFIX>_` like every internal name of the emitted C, the `ITERATION_CAP`
//!   constant rewritten in Rust), so that the tests meet the solver fallback on real
//!   tables;
//! - Rust: each module compiled on its own as a `#![no_std]`, `#![deny(warnings)]` crate,
//!   and included into this crate;
//! - Structured Text: `<prefix>.st` of every explicit law the ST target emits, next to
//!   its C (parsed and executed by `tests/tests/st.rs`), and the reasons for the others.
//!
//! `registry.rs` in OUT_DIR lists what was generated; the tests iterate over it.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::Command;

use icgen::bst::Tree;
use icgen::codegen::{
    check_emittable, check_implicit_emittable, generate, generate_implicit, ImplicitSolver, Target,
};
use icgen::control::ProblemLaw;
use icgen::sets::{ProblemSets, Silent};
use icgen::spec::{load_problem, Real};

const C_FLAGS: &[&str] = &[
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Wconversion",
    "-Wshadow",
    "-Wdouble-promotion",
    "-Wcast-qual",
    "-Wstrict-prototypes",
    "-Wmissing-prototypes",
    "-Wundef",
    "-Werror",
    "-ffp-contract=off",
];

const CXX_FLAGS: &[&str] = &[
    "-x",
    "c++",
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Wconversion",
    "-Wshadow",
    "-Werror",
    "-fsyntax-only",
];

/// One generated law.
struct Generated {
    /// Variant name (the example's file stem, or stem_variant).
    name: String,
    prefix: String,
    toml: PathBuf,
    nx: usize,
    nu: usize,
    float: bool,
    coefficient: bool,
    dir: PathBuf,
}

/// One generated implicit (LP) law.
struct GeneratedLp {
    name: String,
    prefix: String,
    toml: PathBuf,
    nx: usize,
    nu: usize,
    dir: PathBuf,
    /// Also built with an iteration cap of 1 (prefix `<prefix>_cap1`).
    capped: bool,
    /// Solved by the QP kernel (else the LP kernel).
    qp: bool,
    /// LP law with a vertex outer controller (its workspace has vertex control's basis).
    vertex_outer: bool,
    /// The implicit vertex control law (law.kind = "vertex"): its workspace holds vertex
    /// control's basis as `basis`; registered in `VERTEX_LAWS`, not `LP_LAWS`.
    vertex_law: bool,
}

/// Implicit laws also built with an iteration cap of 1.
const CAPPED: &[&str] = &[
    "truck",
    "random3",
    "ex4_1_implicit",
    "ex4_1_mpc_implicit",
    "ex4_4_implicit",
    "ex5_4_implicit",
    "sect7_2_mpc",
    "ex3_4_implicit",
    "random3_vertex_law",
    "vertex_diamond",
    "interp_diamond",
];

/// Seeded random plants with an implicit MPC (`law.horizon` N) or QP interpolation law,
/// made from `icgen::testing::random_saturated_law`'s plant: (name, seed, states,
/// inputs, kind). MPC keeps its LQR stage cost; the interpolation interpolates between
/// the LQR gain and the outer gain (linear).
const RANDOM_QP_PLANTS: &[(&str, u64, usize, usize, RandomQp)] = &[
    ("random3_mpc", 2, 3, 1, RandomQp::Mpc(6)),
    ("random4_mpc", 3, 4, 2, RandomQp::Mpc(4)),
    ("random3_qpi", 2, 3, 1, RandomQp::Interpolation),
];

/// The QP law of a random plant.
#[derive(Clone, Copy)]
enum RandomQp {
    Mpc(usize),
    Interpolation,
}

/// The law.toml of a random QP law (see [`RANDOM_QP_PLANTS`]).
fn random_qp_law(name: &str, seed: u64, n: usize, m: usize, kind: RandomQp) -> String {
    let text = icgen::testing::random_saturated_law(name, seed, n, m, 4)
        .unwrap_or_else(|| panic!("{name}: the random plant of seed {seed} has no LQR gain"));
    let mut doc: toml::Table = text.parse().unwrap();
    let outer = doc.remove("outer").expect("a saturated [outer]");
    let law = doc
        .get_mut("law")
        .and_then(|l| l.as_table_mut())
        .expect("a [law] table");
    match kind {
        RandomQp::Mpc(horizon) => {
            law.insert("kind".into(), toml::Value::String("mpc".into()));
            law.insert("horizon".into(), toml::Value::Integer(horizon as i64));
        }
        RandomQp::Interpolation => {
            law.insert(
                "kind".into(),
                toml::Value::String("interpolating-qp".into()),
            );
            let mut controller = toml::Table::new();
            controller.insert(
                "gain".into(),
                outer.get("gain").expect("an outer gain").clone(),
            );
            doc.insert(
                "controller".into(),
                toml::Value::Array(vec![toml::Value::Table(controller)]),
            );
        }
    }
    toml::to_string(&doc).unwrap()
}

/// Seeded random plants with a saturated outer controller and an implicit law
/// (`icgen::testing::random_saturated_law`): (name, seed, states, inputs, Procedure 2.4
/// iterations). The seeds are ones whose Ω_max lies inside Ω_s (so the domain is
/// invariant), found by trying 1, 2, ...
const RANDOM_PLANTS: &[(&str, u64, usize, usize, usize)] =
    &[("random3", 2, 3, 1, 4), ("random4", 3, 4, 2, 4)];

/// The plants of `RANDOM_PLANTS`' generator with a vertex outer controller over C_N
/// instead and a disturbance |w_i| <= 0.005 (54 of the 56 facets of its C_3 have 4 to 11
/// vertices: vertex control's β is rarely unique): (name, seed, states, inputs, N).
const RANDOM_VERTEX_PLANTS: &[(&str, u64, usize, usize, usize)] = &[("random3_vertex", 2, 3, 1, 3)];

/// The same plants with the implicit vertex control law itself (law.kind = "vertex"):
/// (name, seed, states, inputs, N).
const RANDOM_VERTEX_LAW_PLANTS: &[(&str, u64, usize, usize, usize)] =
    &[("random3_vertex_law", 2, 3, 1, 3)];

/// The same plants with the implicit two-level law (C_1 as C_s): (name, seed, states,
/// inputs, N).
const RANDOM_TWO_LEVEL_PLANTS: &[(&str, u64, usize, usize, usize)] =
    &[("random3_two_level", 2, 3, 1, 3)];

/// Input-output plants beyond the book's two (order 3, whose history shifts; an
/// implicit MPC, through the QP solver; two outputs with s = 1, whose history is
/// empty; an interpolation over ellipsoids, through the barrier kernel): (name,
/// law.toml).
const IO_PLANTS: &[(&str, &str)] = &[
    (
        "io_order3",
        r#"name = "io_order3"
[plant]
realisation = "nominal"
[[plant.io]]
E = [-1.5, 0.7, -0.1]
N = [0.4, 0.3, 0.2]
[constraints]
y = { lower = [-5], upper = [5] }
u = { lower = [-2], upper = [2] }
w = { lower = [-0.05], upper = [0.05] }
[inner]
lqr = { Q = [[1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]], R = [[1]] }
[outer]
kind = "vertex"
horizon = 4
[law]
kind = "interpolating-lp""#,
    ),
    (
        "io_mpc",
        r#"name = "io_mpc"
[plant]
[[plant.io]]
E = [-1.6, 0.7]
N = [0.3, 0.2]
[constraints]
y = { lower = [-3], upper = [3] }
u = { lower = [-1], upper = [1] }
[inner]
lqr = { Q = [[1, 0], [0, 0.1]], R = [[1]] }
[law]
kind = "mpc"
horizon = 6
explicit = false"#,
    ),
    (
        "io_mimo",
        r#"name = "io_mimo"
[plant]
realisation = "robust"
[[plant.io]]
E = [[[-1.1, -0.2], [0.0, -0.9]]]
N = [[[0.5], [1.0]]]
[[plant.io]]
E = [[[-1.0, -0.2], [0.0, -0.95]]]
N = [[[0.5], [1.0]]]
[constraints]
y = { lower = [-4, -4], upper = [4, 4] }
u = { lower = [-1], upper = [1] }
w = { lower = [-0.02, -0.02], upper = [0.02, 0.02] }
[inner]
lqr = { Q = [[1, 0], [0, 1]], R = [[1]] }
[outer]
kind = "vertex"
horizon = 6
[law]
kind = "interpolating-lp""#,
    ),
    (
        "io_ellipsoids",
        r#"name = "io_ellipsoids"
[plant]
realisation = "nominal"
[[plant.io]]
E = [-1.6, 0.7]
N = [0.3, 0.2]
[constraints]
y = { lower = [-3], upper = [3] }
u = { lower = [-1], upper = [1] }
[inner]
lqr = { Q = [[1, 0], [0, 0.1]], R = [[1]] }
[[controller]]
lqr = { Q = [[1, 0], [0, 0.1]], R = [[30]] }
saturated = true
[law]
kind = "interpolating-ellipsoids"
[codegen]
prefix = "io_ellipsoids""#,
    ),
    (
        "io_two_level",
        r#"name = "io_two_level"
[plant]
realisation = "robust"
[[plant.io]]
E = [-1.99, 0.99]
N = [0.0787, -0.0687]
[[plant.io]]
E = [-1.7, 0.7]
N = [0.0787, -0.0687]
[constraints]
y = { lower = [-10], upper = [10] }
u = { lower = [-5], upper = [5] }
w = { lower = [-0.01], upper = [0.01] }
[inner]
gain = [[-22.7252, 10.7369, 0.8729]]
[outer]
kind = "vertex"
horizon = 4
[law]
kind = "interpolating-two-level"
intermediate_horizon = 2
explicit = false"#,
    ),
];

/// The two-input plant of the polytope-U laws: U is the diamond |u_1| + |u_2| <= 1.
const DIAMOND_PLANT: &str = r#"[plant]
A = [[1.0, 1.0], [0.0, 1.0]]
B = [[1.0, 0.2], [0.3, 1.0]]
[constraints]
x = { lower = [-5, -5], upper = [5, 5] }
u = { F = [[1, 1], [1, -1], [-1, 1], [-1, -1]], g = [1, 1, 1, 1] }
"#;

/// The laws on [`DIAMOND_PLANT`]: (name, whether it has the disturbance |w_i| <= 0.02,
/// the law.toml's controller and law sections). The LQR inner gain is shared.
const DIAMOND_LAWS: &[(&str, bool, &str)] = &[
    (
        "vertex_diamond",
        true,
        "[outer]\nkind = \"vertex\"\nhorizon = 4\n[law]\nkind = \"vertex\"\nexplicit = false\n",
    ),
    (
        "interp_diamond",
        true,
        "[outer]\nkind = \"vertex\"\nhorizon = 4\n[law]\nkind = \"interpolating-lp\"\nexplicit = false\n",
    ),
    (
        "mpc_diamond",
        false,
        "[law]\nkind = \"mpc\"\nhorizon = 4\nexplicit = false\n",
    ),
    (
        "qpi_diamond",
        true,
        "[[controller]]\nlqr = { Q = [[1, 0], [0, 1]], R = [[30, 0], [0, 30]] }\n\
         weights = { Q = [[1, 0], [0, 1]], R = [[1, 0], [0, 1]] }\n\
         [law]\nkind = \"interpolating-qp\"\nexplicit = false\n",
    ),
];

/// Plants whose U is a polytope, not a box (the emitted safety net checks U's rows, or
/// scales the input radially into U): implicit vertex control, interpolation via LP with
/// a vertex outer controller, MPC and interpolation via QP on [`DIAMOND_PLANT`], and an
/// interpolation over ellipsoids: (name, law.toml).
fn polytope_u_plants() -> Vec<(&'static str, String)> {
    let mut plants: Vec<(&'static str, String)> = DIAMOND_LAWS
        .iter()
        .map(|&(name, disturbed, law)| {
            let w = if disturbed {
                "w = { lower = [-0.02, -0.02], upper = [0.02, 0.02] }\n"
            } else {
                ""
            };
            (
                name,
                format!(
                    "name = \"{name}\"\n{DIAMOND_PLANT}{w}[inner]\n\
                     lqr = {{ Q = [[1, 0], [0, 1]], R = [[1, 0], [0, 1]] }}\n\
                     {law}[codegen]\nprefix = \"{name}\""
                ),
            )
        })
        .collect();
    plants.push(("ellipsoid_interval", ELLIPSOID_INTERVAL.to_string()));
    plants
}

/// The interpolation over ellipsoids with U given by rows: Ex. 5.6's plant with its
/// gains linear and ellipsoids given, shrunk until K_i E(P_i) lies in U (checked by
/// icgen: admissible and invariant).
const ELLIPSOID_INTERVAL: &str = r#"name = "ellipsoid_interval"
[plant]
A = [
  [[1.0, 0.1], [0.0, 1.0]],
  [[1.0, 0.2], [0.0, 1.0]],
]
B = [
  [[0.0], [1.0]],
  [[0.0], [1.5]],
]
[constraints]
x = { lower = [-10, -10], upper = [10, 10] }
u = { F = [[1.0], [-1.0]], g = [1.0, 1.0] }
[inner]
gain = [[-0.6451, -0.7740]]
ellipsoid = [[2.5, -1.61], [-1.61, 2.5]]
[[controller]]
gain = [[-0.2416, -0.7824]]
ellipsoid = [[1.6, -0.52], [-0.52, 1.6]]
[law]
kind = "interpolating-ellipsoids"
[codegen]
prefix = "ellipsoid_interval""#;

/// `(key path, value)` edits of a law.toml.
type Edits = Vec<(&'static str, toml::Value)>;

/// Variants of shipped examples: (example, name, TOML edits). Each sets its own prefix.
fn variants() -> Vec<(&'static str, &'static str, Edits)> {
    use toml::Value;
    let arr = |v: Vec<Value>| Value::Array(v);
    let f = Value::Float;
    vec![
        (
            "ex4_1",
            "ex4_1_float",
            vec![
                ("codegen.real", Value::String("float".into())),
                ("codegen.emit_coefficient", Value::Boolean(true)),
            ],
        ),
        (
            "ex4_1",
            "ex4_1_polytope",
            vec![
                (
                    "constraints.u",
                    Value::Table(
                        [
                            (
                                "F".to_string(),
                                arr(vec![arr(vec![f(1.0)]), arr(vec![f(-1.0)])]),
                            ),
                            ("g".to_string(), arr(vec![f(1.0), f(1.0)])),
                        ]
                        .into_iter()
                        .collect(),
                    ),
                ),
                ("codegen.out_of_domain", Value::String("safe".into())),
                ("codegen.safe_input", arr(vec![f(0.25)])),
                ("codegen.emit_coefficient", Value::Boolean(true)),
            ],
        ),
        (
            "cstr",
            "cstr_coefficient",
            vec![("codegen.emit_coefficient", Value::Boolean(true))],
        ),
        // Implicit laws of saturated examples: a disturbance (ex5_2), two model vertices
        // and the "safe" policy (ex2_5).
        (
            "ex5_2",
            "ex5_2_implicit",
            vec![("law.explicit", Value::Boolean(false))],
        ),
        (
            "ex2_5",
            "ex2_5_implicit",
            vec![
                ("law.explicit", Value::Boolean(false)),
                ("codegen.out_of_domain", Value::String("safe".into())),
                ("codegen.safe_input", arr(vec![f(0.25)])),
            ],
        ),
        // Implicit laws with a vertex outer controller (vertex control's LP (3.46) in the
        // emitted code): nominal (ex4_1), two model vertices and the "safe" policy (ex5_1).
        (
            "ex4_1",
            "ex4_1_implicit",
            vec![("law.explicit", Value::Boolean(false))],
        ),
        (
            "ex5_1",
            "ex5_1_implicit",
            vec![
                ("law.explicit", Value::Boolean(false)),
                ("codegen.out_of_domain", Value::String("safe".into())),
                ("codegen.safe_input", arr(vec![f(-0.5)])),
            ],
        ),
        // The implicit two-level law (LP (4.39) and LP (4.40)): Example 4.3.
        (
            "ex4_3",
            "ex4_3_implicit",
            vec![("law.explicit", Value::Boolean(false))],
        ),
        // And robust, on Example 5.1's plant (two model vertices), with C_3 as C_s.
        (
            "ex5_1",
            "ex5_1_two_level",
            vec![
                ("law.explicit", Value::Boolean(false)),
                ("law.kind", Value::String("interpolating-two-level".into())),
                ("law.intermediate_horizon", Value::Integer(3)),
            ],
        ),
        // The implicit vertex control law (vertex control's LP (3.46) at x): Example 3.4.
        (
            "ex3_4",
            "ex3_4_implicit",
            vec![("law.explicit", Value::Boolean(false))],
        ),
        // Output feedback through the embedded LP solver (a robust realisation with two
        // coefficient sets and a disturbance).
        (
            "ex6_2",
            "ex6_2_implicit",
            vec![("law.explicit", Value::Boolean(false))],
        ),
        // Implicit QP laws of shipped examples: MPC with terminal ingredients (ex4_1_mpc),
        // linear (ex4_4), robust with the "safe" policy (ex5_3) and robust saturated
        // (ex5_4) interpolation; sect7_2_mpc and ex5_5 (ISS) are implicit as shipped.
        (
            "ex4_1_mpc",
            "ex4_1_mpc_implicit",
            vec![("law.explicit", Value::Boolean(false))],
        ),
        (
            "ex4_4",
            "ex4_4_implicit",
            vec![("law.explicit", Value::Boolean(false))],
        ),
        (
            "ex5_3",
            "ex5_3_implicit",
            vec![
                ("law.explicit", Value::Boolean(false)),
                ("codegen.out_of_domain", Value::String("safe".into())),
                ("codegen.safe_input", arr(vec![f(0.25)])),
            ],
        ),
        (
            "ex5_4",
            "ex5_4_implicit",
            vec![("law.explicit", Value::Boolean(false))],
        ),
        // The ISS cost (Sect. 5.5) with a full P couples x with the shares: the QP gets
        // a linear term f = F x (ex5_5 as shipped has the block-diagonal P of (5.78)).
        (
            "ex5_5",
            "ex5_5_full",
            vec![("law.iss.structure", Value::String("full".into()))],
        ),
        // An operating point: the entry point in absolute signals of an implicit law
        // (with a workspace); two_tanks itself is explicit.
        (
            "two_tanks",
            "two_tanks_implicit",
            vec![("law.explicit", Value::Boolean(false))],
        ),
        // The two-level coefficient lies in [0, 2] (1 + c_1* on the outer level) and is
        // emitted as it is.
        (
            "ex4_3",
            "ex4_3_coefficient",
            vec![("codegen.emit_coefficient", Value::Boolean(true))],
        ),
    ]
}

/// Sets `section.key` (or `section.table.key`, and so on) of a law.toml document.
fn set_path(doc: &mut toml::Table, path: &str, value: toml::Value) {
    let (section, key) = path.split_once('.').expect("variant keys are section.key");
    let entry = doc
        .entry(section.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let table = entry.as_table_mut().expect("a law.toml section is a table");
    if key.contains('.') {
        set_path(table, key, value);
    } else {
        table.insert(key.to_string(), value);
    }
}

/// The `#define`s that rename the entry points a capped build may also have (the step
/// function of an input-output plant and its history, the entry point in absolute
/// signals), so that it links next to the uncapped build.
fn renamed_entry_points(p: &str) -> String {
    ["step", "history_init", "history_set_input", "eval_absolute"]
        .iter()
        .map(|f| format!("#define {p}_{f} {p}_cap1_{f}\n"))
        .collect()
}

fn run(cmd: &mut Command, what: &str) {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {what}: {e}"));
    if !out.status.success() {
        panic!(
            "{what} failed:\n{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

fn which(program: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join(program))
            .find(|p| p.is_file())
    })
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let root = manifest.parent().unwrap().to_path_buf();
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    for watched in [
        "examples",
        "runtime-c",
        "runtime-rust",
        "runtime-st",
        "templates",
    ] {
        println!("cargo:rerun-if-changed={}", root.join(watched).display());
    }
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=PATH");

    // Every example in sorted order, then the variants.
    let mut inputs: Vec<(String, PathBuf)> = std::fs::read_dir(root.join("examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| (p.file_stem().unwrap().to_string_lossy().into_owned(), p))
        .collect();
    inputs.sort();
    let variant_dir = out.join("variants");
    std::fs::create_dir_all(&variant_dir).unwrap();
    for (example, name, edits) in variants() {
        let text = std::fs::read_to_string(root.join(format!("examples/{example}.toml"))).unwrap();
        let mut doc: toml::Table = text.parse().unwrap();
        doc.insert("name".into(), toml::Value::String(name.into()));
        set_path(&mut doc, "codegen.prefix", toml::Value::String(name.into()));
        for (path, value) in edits {
            set_path(&mut doc, path, value);
        }
        let path = variant_dir.join(format!("{name}.toml"));
        std::fs::write(&path, toml::to_string(&doc).unwrap()).unwrap();
        inputs.push((name.to_string(), path));
    }
    let polytope_u = polytope_u_plants();
    for (name, text) in IO_PLANTS
        .iter()
        .copied()
        .chain(polytope_u.iter().map(|(n, t)| (*n, t.as_str())))
    {
        let path = variant_dir.join(format!("{name}.toml"));
        std::fs::write(&path, text).unwrap();
        inputs.push((name.to_string(), path));
    }
    for &(name, seed, n, m, iterations) in RANDOM_PLANTS {
        let text = icgen::testing::random_saturated_law(name, seed, n, m, iterations)
            .unwrap_or_else(|| panic!("{name}: the random plant of seed {seed} has no LQR gain"));
        let path = variant_dir.join(format!("{name}.toml"));
        std::fs::write(&path, text).unwrap();
        inputs.push((name.to_string(), path));
    }
    for (name, seed, n, m, horizon, law_kind) in RANDOM_VERTEX_PLANTS
        .iter()
        .map(|&(a, b, c, d, e)| (a, b, c, d, e, "interpolating-lp"))
        .chain(
            RANDOM_VERTEX_LAW_PLANTS
                .iter()
                .map(|&(a, b, c, d, e)| (a, b, c, d, e, "vertex")),
        )
        .chain(
            RANDOM_TWO_LEVEL_PLANTS
                .iter()
                .map(|&(a, b, c, d, e)| (a, b, c, d, e, "interpolating-two-level")),
        )
    {
        let text = icgen::testing::random_saturated_law(name, seed, n, m, 1)
            .unwrap_or_else(|| panic!("{name}: the random plant of seed {seed} has no LQR gain"));
        let mut doc: toml::Table = text.parse().unwrap();
        let mut outer = toml::Table::new();
        outer.insert("kind".into(), toml::Value::String("vertex".into()));
        outer.insert("horizon".into(), toml::Value::Integer(horizon as i64));
        doc.insert("outer".into(), toml::Value::Table(outer));
        let bound = |v: f64| toml::Value::Array(vec![toml::Value::Float(v); n]);
        let mut w = toml::Table::new();
        w.insert("lower".into(), bound(-0.005));
        w.insert("upper".into(), bound(0.005));
        set_path(&mut doc, "constraints.w", toml::Value::Table(w));
        set_path(&mut doc, "law.kind", toml::Value::String(law_kind.into()));
        if law_kind == "interpolating-two-level" {
            set_path(
                &mut doc,
                "law.intermediate_horizon",
                toml::Value::Integer(1),
            );
        }
        let path = variant_dir.join(format!("{name}.toml"));
        std::fs::write(&path, toml::to_string(&doc).unwrap()).unwrap();
        inputs.push((name.to_string(), path));
    }
    for &(name, seed, n, m, kind) in RANDOM_QP_PLANTS {
        let path = variant_dir.join(format!("{name}.toml"));
        std::fs::write(&path, random_qp_law(name, seed, n, m, kind)).unwrap();
        inputs.push((name.to_string(), path));
    }

    let emitted = out.join("emitted");
    let mut laws: Vec<Generated> = Vec::new();
    let mut lp_laws: Vec<GeneratedLp> = Vec::new();
    let mut qp_laws: Vec<GeneratedLp> = Vec::new();
    // Interpolations over ellipsoids and their controller counts.
    let mut ellipsoid_laws: Vec<GeneratedLp> = Vec::new();
    let mut ellipsoid_counts: Vec<usize> = Vec::new();
    // Implicit two-level laws (Sect. 4.4): two LP levels in one file.
    let mut two_level_laws: Vec<GeneratedLp> = Vec::new();
    let mut skipped: Vec<(String, String)> = Vec::new();
    // Laws the Structured Text target refuses, with the reason (tests/tests/st.rs).
    let mut st_skipped: Vec<(String, String)> = Vec::new();
    // Laws of input-output plants (double only): (name, prefix, toml, ny, nu, past,
    // form: "explicit", "lp", "qp" or "ellipsoid").
    let mut output_feedback: Vec<(String, String, PathBuf, usize, usize, usize, &str)> = Vec::new();
    for (name, path) in &inputs {
        let p = load_problem(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        // The registry entry of an input-output law, once it is generated.
        let of = |form: &'static str| {
            p.realisation
                .as_ref()
                .filter(|_| p.codegen.real == Real::Double)
                .map(|r| {
                    (
                        name.clone(),
                        p.codegen.prefix.clone(),
                        path.clone(),
                        r.io.ny(),
                        p.nu(),
                        r.io.order() - 1,
                        form,
                    )
                })
        };
        if !p.law.explicit {
            // An implicit law this version has no embedded solver for is a skip with its
            // reason; any failure after that is a bug and fails the build.
            if let Err(e) = check_implicit_emittable(&p) {
                skipped.push((name.clone(), e.to_string()));
                continue;
            }
            let sets =
                ProblemSets::compute(&p, &Silent).unwrap_or_else(|e| panic!("{name}: sets: {e}"));
            let law = ProblemLaw::compute(&p, &sets).unwrap_or_else(|e| panic!("{name}: law: {e}"));
            let source = std::fs::read(path).unwrap();
            let dir = emitted.join(name);
            std::fs::create_dir_all(&dir).unwrap();
            if p.law.kind == icgen::spec::LawKind::InterpolatingEllipsoids {
                // C and Rust (tests/tests/ellipsoid.rs) and Structured Text
                // (tests/tests/st.rs).
                for target in [Target::C, Target::Rust, Target::St] {
                    let g = generate_implicit(&p, &source, &law, &sets, target)
                        .unwrap_or_else(|e| panic!("{name}: generate {}: {e}", target.as_str()));
                    let again = generate_implicit(&p, &source, &law, &sets, target).unwrap();
                    assert_eq!(g.files, again.files, "{name}: two renderings differ");
                    assert_eq!(g.solver, ImplicitSolver::Ellipsoid, "{name}");
                    for f in g.files {
                        std::fs::write(dir.join(&f.name), f.contents).unwrap();
                    }
                }
                ellipsoid_laws.push(GeneratedLp {
                    name: name.clone(),
                    prefix: p.codegen.prefix.clone(),
                    toml: path.clone(),
                    nx: p.nx(),
                    nu: p.nu(),
                    dir,
                    capped: true,
                    qp: false,
                    vertex_outer: false,
                    vertex_law: false,
                });
                output_feedback.extend(of("ellipsoid"));
                ellipsoid_counts.push(
                    law.ellipsoid_interpolation
                        .as_ref()
                        .map_or(0, |e| e.controllers.len()),
                );
                continue;
            }
            if let icgen::spec::LawKind::InterpolatingTwoLevel { .. } = p.law.kind {
                // C, Rust and Structured Text (tests/tests/two_level.rs).
                for target in [Target::C, Target::Rust, Target::St] {
                    let g = generate_implicit(&p, &source, &law, &sets, target)
                        .unwrap_or_else(|e| panic!("{name}: generate {}: {e}", target.as_str()));
                    let again = generate_implicit(&p, &source, &law, &sets, target).unwrap();
                    assert_eq!(g.files, again.files, "{name}: two renderings differ");
                    for f in g.files {
                        std::fs::write(dir.join(&f.name), f.contents).unwrap();
                    }
                }
                output_feedback.extend(of("two-level"));
                two_level_laws.push(GeneratedLp {
                    name: name.clone(),
                    prefix: p.codegen.prefix.clone(),
                    toml: path.clone(),
                    nx: p.nx(),
                    nu: p.nu(),
                    dir,
                    capped: true,
                    qp: false,
                    vertex_outer: true,
                    vertex_law: false,
                });
                continue;
            }
            let mut solver = ImplicitSolver::Lp;
            for target in [Target::C, Target::Rust] {
                let g = generate_implicit(&p, &source, &law, &sets, target)
                    .unwrap_or_else(|e| panic!("{name}: generate {}: {e}", target.as_str()));
                let again = generate_implicit(&p, &source, &law, &sets, target).unwrap();
                assert_eq!(g.files, again.files, "{name}: two renderings differ");
                solver = g.solver;
                for f in g.files {
                    std::fs::write(dir.join(&f.name), f.contents).unwrap();
                }
            }
            // Structured Text (tests/tests/st.rs): <prefix>.st of the laws it has a solver
            // for, or the reason.
            match check_emittable(&p, Target::St) {
                Ok(()) => {
                    let g = generate_implicit(&p, &source, &law, &sets, Target::St)
                        .unwrap_or_else(|e| panic!("{name}: generate st: {e}"));
                    let again = generate_implicit(&p, &source, &law, &sets, Target::St).unwrap();
                    assert_eq!(g.files, again.files, "{name}: two ST renderings differ");
                    for f in g.files {
                        std::fs::write(dir.join(&f.name), f.contents).unwrap();
                    }
                }
                Err(e) => st_skipped.push((name.clone(), e.to_string())),
            }
            output_feedback.extend(of(if solver == ImplicitSolver::Qp {
                "qp"
            } else {
                "lp"
            }));
            let target_list = if solver == ImplicitSolver::Qp {
                &mut qp_laws
            } else {
                &mut lp_laws
            };
            target_list.push(GeneratedLp {
                name: name.clone(),
                prefix: p.codegen.prefix.clone(),
                toml: path.clone(),
                nx: p.nx(),
                nu: p.nu(),
                dir,
                capped: CAPPED.contains(&name.as_str()),
                qp: solver == ImplicitSolver::Qp,
                vertex_outer: solver == ImplicitSolver::Lp
                    && p.law.kind == icgen::spec::LawKind::InterpolatingLp
                    && matches!(p.outer, Some(icgen::spec::OuterController::Vertex { .. })),
                vertex_law: p.law.kind == icgen::spec::LawKind::Vertex,
            });
            continue;
        }
        let sets =
            ProblemSets::compute(&p, &Silent).unwrap_or_else(|e| panic!("{name}: sets: {e}"));
        let law = match ProblemLaw::compute(&p, &sets) {
            Ok(l) => l,
            // Input that asks for a law this version does not build is a skip with its
            // reason; any other failure is a bug and fails the build.
            Err(e) if e.is_input_error() => {
                skipped.push((name.clone(), e.to_string()));
                continue;
            }
            Err(e) => panic!("{name}: law: {e}"),
        };
        let source = std::fs::read(path).unwrap();
        let dir = emitted.join(name);
        std::fs::create_dir_all(&dir).unwrap();
        let explicit = law.explicit.as_ref().expect("an explicit law");
        let tree = Tree::build(explicit, &p.tol).unwrap_or_else(|e| panic!("{name}: tree: {e}"));
        for target in [Target::C, Target::Rust] {
            let g = generate(&p, &source, &law, &tree, target, false)
                .unwrap_or_else(|e| panic!("{name}: generate {}: {e}", target.as_str()));
            // Rendering twice from the same stages gives the same bytes (the stages'
            // own determinism is checked by tests/hygiene.rs on a second computation).
            let again = generate(&p, &source, &law, &tree, target, false).unwrap();
            assert_eq!(g.files, again.files, "{name}: two renderings differ");
            for f in g.files {
                std::fs::write(dir.join(&f.name), f.contents).unwrap();
            }
        }
        // Structured Text (tests/tests/st.rs): <prefix>.st next to the C, or the reason.
        match generate(&p, &source, &law, &tree, Target::St, false) {
            Ok(g) => {
                let again = generate(&p, &source, &law, &tree, Target::St, false).unwrap();
                assert_eq!(g.files, again.files, "{name}: two ST renderings differ");
                for f in g.files {
                    std::fs::write(dir.join(&f.name), f.contents).unwrap();
                }
            }
            Err(e) if e.is_input_error() => st_skipped.push((name.clone(), e.to_string())),
            Err(e) => panic!("{name}: generate st: {e}"),
        }
        output_feedback.extend(of("explicit"));
        laws.push(Generated {
            name: name.clone(),
            prefix: p.codegen.prefix.clone(),
            toml: path.clone(),
            nx: p.nx(),
            nu: p.nu(),
            float: p.codegen.real == Real::Float,
            coefficient: p.codegen.emit_coefficient,
            dir,
        });
    }

    // C: one library with every law and the kernel's unit tests.
    let kernel_tests = root.join("runtime-c/test");
    let mut build = cc::Build::new();
    build.opt_level(2).warnings(false).extra_warnings(false);
    for f in C_FLAGS {
        build.flag(f);
    }
    build.include(&kernel_tests);
    for l in &laws {
        build.file(l.dir.join(format!("{}.c", l.prefix)));
        build.include(&l.dir);
    }
    // The capped builds: the emitted .c under another cap and other public names.
    let capped_dir = out.join("capped");
    std::fs::create_dir_all(&capped_dir).unwrap();
    let mut capped_sources: Vec<PathBuf> = Vec::new();
    let mut capped_header = String::new();
    for l in lp_laws.iter().chain(&qp_laws) {
        build.file(l.dir.join(format!("{}.c", l.prefix)));
        build.include(&l.dir);
        if !l.capped {
            continue;
        }
        let (p, up) = (&l.prefix, l.prefix.to_ascii_uppercase());
        let src = capped_dir.join(format!("{p}_cap1.c"));
        // The emitted C's internal macros carry the law's prefix.
        let (cap, entry) = if l.qp {
            (format!("{up}_ICGEN_QP_ITERATION_CAP"), "eval")
        } else if l.vertex_law {
            (format!("{up}_ICGEN_VX_ITERATION_CAP"), "eval_coefficient")
        } else {
            (format!("{up}_ICGEN_LP_ITERATION_CAP"), "eval_coefficient")
        };
        std::fs::write(
            &src,
            format!(
                "/* {p}.c with an iteration cap of 1 and its public names renamed (a test build). */\n\
                 #define {cap} 1u\n\
                 #define {p}_eval {p}_cap1_eval\n\
                 #define {p}_eval_coefficient {p}_cap1_eval_coefficient\n\
                 #define {p}_workspace_init {p}_cap1_workspace_init\n\
                 {RENAMED_ENTRY_POINTS}\
                 #include \"{p}.c\"\n",
                RENAMED_ENTRY_POINTS = renamed_entry_points(p)
            ),
        )
        .unwrap();
        build.file(&src);
        capped_sources.push(src);
        let coefficient = if l.qp { "" } else { ", {p}_real *c" };
        writeln!(
            capped_header,
            "#include \"{}\"\n\
             int {p}_cap1_{entry}(const {p}_real x[{up}_NX], {p}_real u[{up}_NU]{}, {p}_workspace *ws);\n\
             void {p}_cap1_workspace_init({p}_workspace *ws);",
            l.dir.join(format!("{p}.h")).display(),
            coefficient.replace("{p}", p)
        )
        .unwrap();
    }
    // The two-level laws, and each also with no pivot allowed on either level (every LP
    // that needs a pivot falls back, status 3).
    for l in &two_level_laws {
        let (p, up) = (&l.prefix, l.prefix.to_ascii_uppercase());
        build.file(l.dir.join(format!("{p}.c")));
        build.include(&l.dir);
        let src = capped_dir.join(format!("{p}_cap1.c"));
        std::fs::write(
            &src,
            format!(
                "/* {p}.c with an iteration cap of 0 on both levels and its public names renamed (a test build). */\n\
                 #define {up}_ICGEN_LO_ICGEN_LP_ITERATION_CAP 0u\n\
                 #define {up}_ICGEN_HI_ICGEN_LP_ITERATION_CAP 0u\n\
                 #define {p}_eval {p}_cap1_eval\n\
                 #define {p}_eval_coefficient {p}_cap1_eval_coefficient\n\
                 #define {p}_workspace_init {p}_cap1_workspace_init\n\
                 {RENAMED_ENTRY_POINTS}\
                 #include \"{p}.c\"\n",
                RENAMED_ENTRY_POINTS = renamed_entry_points(p)
            ),
        )
        .unwrap();
        build.file(&src);
        capped_sources.push(src);
        writeln!(
            capped_header,
            "#include \"{}\"\n\
             int {p}_cap1_eval_coefficient(const {p}_real x[{up}_NX], {p}_real u[{up}_NU], {p}_real *c, {p}_workspace *ws);\n\
             void {p}_cap1_workspace_init({p}_workspace *ws);",
            l.dir.join(format!("{p}.h")).display(),
        )
        .unwrap();
    }
    for l in &ellipsoid_laws {
        let (p, up) = (&l.prefix, l.prefix.to_ascii_uppercase());
        build.file(l.dir.join(format!("{p}.c")));
        build.include(&l.dir);
        let src = capped_dir.join(format!("{p}_cap1.c"));
        std::fs::write(
            &src,
            format!(
                "/* {p}.c with a cap of one Newton step and its public names renamed (a test build). */\n\
                 #define {up}_ICGEN_EL_MAX_STEPS 1u\n\
                 #define {p}_eval {p}_cap1_eval\n\
                 #define {p}_eval_detail {p}_cap1_eval_detail\n\
                 {RENAMED_ENTRY_POINTS}\
                 #include \"{p}.c\"\n",
                RENAMED_ENTRY_POINTS = renamed_entry_points(p)
            ),
        )
        .unwrap();
        build.file(&src);
        capped_sources.push(src);
        writeln!(
            capped_header,
            "#include \"{}\"\n\
             int {p}_cap1_eval_detail(const {p}_real x[{up}_NX], {p}_real u[{up}_NU], {p}_real *lambda, unsigned *steps);",
            l.dir.join(format!("{p}.h")).display(),
        )
        .unwrap();
    }
    let lp_tests = [
        "lp_test_1d.c",
        "lp_test_1d_cap.c",
        "lp_test_2d.c",
        "lp_test_vertex.c",
        "lp_test_vertex_law.c",
        "qp_test_mpc.c",
        "qp_test_mpc_cap.c",
    ];
    for f in ["kernel_test_box.c", "kernel_test_polytope.c"]
        .iter()
        .chain(lp_tests.iter())
    {
        build.file(kernel_tests.join(f));
    }
    let compiler = build.get_compiler();
    build.compile("icgen_laws");

    // The same sources as C++ and with clang, syntax and warnings only.
    let cxx = cc::Build::new().cpp(true).get_compiler();
    let clang = which("clang");
    let mut c_sources: Vec<PathBuf> = laws
        .iter()
        .map(|l| l.dir.join(format!("{}.c", l.prefix)))
        .chain(
            lp_laws
                .iter()
                .chain(&qp_laws)
                .chain(&ellipsoid_laws)
                .chain(&two_level_laws)
                .map(|l| l.dir.join(format!("{}.c", l.prefix))),
        )
        .collect();
    for f in ["kernel_test_box.c", "kernel_test_polytope.c"]
        .iter()
        .chain(lp_tests.iter())
    {
        c_sources.push(kernel_tests.join(f));
    }
    for src in &c_sources {
        let dir = src.parent().unwrap();
        run(
            Command::new(cxx.path())
                .args(CXX_FLAGS)
                .arg("-I")
                .arg(dir)
                .arg(src),
            &format!("C++ compile of {}", src.display()),
        );
        if let Some(clang) = &clang {
            run(
                Command::new(clang)
                    .args(C_FLAGS)
                    .arg("-fsyntax-only")
                    .arg("-I")
                    .arg(dir)
                    .arg(src),
                &format!("clang compile of {}", src.display()),
            );
        }
    }

    // Each law alone as an object: the symbols it needs from outside (none expected: no
    // libc, no libm, not even memcpy).
    let objects = out.join("objects");
    std::fs::create_dir_all(&objects).unwrap();
    let mut undefined_rows = String::new();
    let every_law: Vec<(&String, &String, &PathBuf)> = laws
        .iter()
        .map(|l| (&l.name, &l.prefix, &l.dir))
        .chain(
            lp_laws
                .iter()
                .chain(&qp_laws)
                .chain(&ellipsoid_laws)
                .chain(&two_level_laws)
                .map(|l| (&l.name, &l.prefix, &l.dir)),
        )
        .collect();
    for &(name, prefix, dir) in &every_law {
        let object = objects.join(format!("{prefix}.o"));
        run(
            Command::new(compiler.path())
                .args(C_FLAGS)
                .args(["-O2", "-c"])
                .arg("-I")
                .arg(dir)
                .arg(dir.join(format!("{prefix}.c")))
                .arg("-o")
                .arg(&object),
            &format!("object of {name}"),
        );
        let nm = Command::new("nm")
            .arg("-u")
            .arg(&object)
            .output()
            .expect("nm (binutils) is needed to list the symbols of the emitted code");
        assert!(nm.status.success(), "nm failed on {}", object.display());
        let symbols: Vec<String> = String::from_utf8_lossy(&nm.stdout)
            .split_whitespace()
            .filter(|w| *w != "U")
            .map(String::from)
            .collect();
        writeln!(undefined_rows, "    ({name:?}, &{symbols:?}),").unwrap();
    }

    // Drivers for valgrind/callgrind (plain) and ASan + UBSan: explicit laws
    // (runtime-c/test/driver.c), implicit LP laws (lp_driver.c), implicit QP laws
    // (qp_driver.c).
    let drivers = out.join("drivers");
    std::fs::create_dir_all(&drivers).unwrap();
    let build_drivers =
        |driver: &str, name: &str, prefix: &str, dir: &PathBuf, eval: &str, init: bool| {
            let up = prefix.to_ascii_uppercase();
            let mut defines = vec![
                format!("-DDRIVER_HEADER=\"{prefix}.h\""),
                format!("-DDRIVER_EVAL={prefix}_{eval}"),
                format!("-DDRIVER_REAL={prefix}_real"),
                format!("-DDRIVER_NX={up}_NX"),
                format!("-DDRIVER_NU={up}_NU"),
            ];
            if init {
                defines.push(format!("-DDRIVER_INIT={prefix}_workspace_init"));
                defines.push(format!("-DDRIVER_WORKSPACE={prefix}_workspace"));
            }
            let driver = root.join("runtime-c/test").join(driver);
            let src = dir.join(format!("{prefix}.c"));
            let plain = drivers.join(prefix);
            let asan = drivers.join(format!("{prefix}_asan"));
            run(
                Command::new(compiler.path())
                    .args(["-std=c99", "-O2", "-g"])
                    .args(&defines)
                    .arg("-I")
                    .arg(dir)
                    .arg(&driver)
                    .arg(&src)
                    .arg("-o")
                    .arg(&plain),
                &format!("driver of {name}"),
            );
            run(
                Command::new(compiler.path())
                    .args([
                        "-std=c99",
                        "-O1",
                        "-g",
                        "-fsanitize=address,undefined",
                        "-fno-sanitize-recover=all",
                        "-fno-omit-frame-pointer",
                    ])
                    .args(&defines)
                    .arg("-I")
                    .arg(dir)
                    .arg(&driver)
                    .arg(&src)
                    .arg("-o")
                    .arg(&asan),
                &format!("ASan/UBSan driver of {name}"),
            );
            format!(
                "    Driver {{ name: {:?}, plain: {:?}, sanitized: {:?} }},\n",
                name,
                plain.display().to_string(),
                asan.display().to_string()
            )
        };
    let driver_rows: String = laws
        .iter()
        .map(|l| build_drivers("driver.c", &l.name, &l.prefix, &l.dir, "eval", false))
        .collect();
    let lp_driver_rows: String = lp_laws
        .iter()
        .filter(|l| !l.vertex_law)
        .map(|l| {
            build_drivers(
                "lp_driver.c",
                &l.name,
                &l.prefix,
                &l.dir,
                "eval_coefficient",
                true,
            )
        })
        .collect();
    let vertex_driver_rows: String = lp_laws
        .iter()
        .filter(|l| l.vertex_law)
        .map(|l| {
            build_drivers(
                "lp_driver.c",
                &l.name,
                &l.prefix,
                &l.dir,
                "eval_coefficient",
                true,
            )
        })
        .collect();
    let two_level_driver_rows: String = two_level_laws
        .iter()
        .map(|l| {
            build_drivers(
                "lp_driver.c",
                &l.name,
                &l.prefix,
                &l.dir,
                "eval_coefficient",
                true,
            )
        })
        .collect();
    let qp_driver_rows: String = qp_laws
        .iter()
        .map(|l| build_drivers("qp_driver.c", &l.name, &l.prefix, &l.dir, "eval", true))
        .collect();

    // bindgen over every header.
    let mut wrapper = String::from(
        "#include \"kernel_test.h\"\n#include \"lp_test.h\"\n#include \"qp_test.h\"\n",
    );
    for &(_, prefix, dir) in &every_law {
        writeln!(
            wrapper,
            "#include \"{}\"",
            dir.join(format!("{prefix}.h")).display()
        )
        .unwrap();
    }
    wrapper += &capped_header;
    let wrapper_path = out.join("wrapper.h");
    std::fs::write(&wrapper_path, wrapper).unwrap();
    let bindings = bindgen::Builder::default()
        .header(wrapper_path.display().to_string())
        .clang_arg(format!("-I{}", kernel_tests.display()))
        .allowlist_function(
            ".*_eval(_coefficient|_detail|_absolute)?|.*_workspace_init|.*_step|.*_history_(init|set_input)|icgen_kernel_test_.*|icgen_lp_test_.*|icgen_qp_test_.*",
        )
        .allowlist_type(".*_real|.*_workspace|.*_history")
        .derive_default(true)
        .allowlist_var(
            ".*_(NX|NU|NY|PAST|HISTORY_LEN|TREE_DEPTH|N_REGIONS|LP_NZ|LP_ROWS|LP_ITERATION_CAP|QP_NZ|QP_ROWS|QP_ITERATION_CAP|EL_S|EL_MAX_STEPS|STATUS_[A-Z_]+|[XUY]_[A-Z0-9_]+)",
        )
        .generate()
        .expect("bindgen failed on the emitted headers");
    bindings
        .write_to_file(out.join("bindings.rs"))
        .expect("cannot write bindings.rs");

    // Rust: each module alone as a no_std crate under deny(warnings), then all of them
    // as modules of this crate.
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let nostd = out.join("nostd");
    std::fs::create_dir_all(&nostd).unwrap();
    let mut modules = String::new();
    // The capped Rust modules: ITERATION_CAP rewritten to 1.
    let mut rust_modules: Vec<(String, String, PathBuf)> = every_law
        .iter()
        .map(|&(name, prefix, dir)| {
            (
                name.clone(),
                prefix.clone(),
                dir.join(format!("{prefix}.rs")),
            )
        })
        .collect();
    for l in lp_laws.iter().chain(&qp_laws).filter(|l| l.capped) {
        let p = &l.prefix;
        let text = std::fs::read_to_string(l.dir.join(format!("{p}.rs"))).unwrap();
        let line = text
            .lines()
            .find(|line| line.starts_with("pub const ITERATION_CAP: usize = "))
            .unwrap_or_else(|| panic!("{p}.rs has no ITERATION_CAP line"))
            .to_string();
        let capped = text.replacen(&line, "pub const ITERATION_CAP: usize = 1;", 1);
        let path = capped_dir.join(format!("{p}_cap1.rs"));
        std::fs::write(&path, capped).unwrap();
        rust_modules.push((format!("{}_cap1", l.name), format!("{p}_cap1"), path));
    }
    for l in &ellipsoid_laws {
        let p = &l.prefix;
        let text = std::fs::read_to_string(l.dir.join(format!("{p}.rs"))).unwrap();
        let line = text
            .lines()
            .find(|line| line.starts_with("pub const MAX_STEPS: usize = "))
            .unwrap_or_else(|| panic!("{p}.rs has no MAX_STEPS line"))
            .to_string();
        let capped = text.replacen(&line, "pub const MAX_STEPS: usize = 1;", 1);
        let path = capped_dir.join(format!("{p}_cap1.rs"));
        std::fs::write(&path, capped).unwrap();
        rust_modules.push((format!("{}_cap1", l.name), format!("{p}_cap1"), path));
    }
    // Per module: the panic symbols its release object references (none: see the hygiene
    // test; `nm -u` of an opt-level 2, panic = abort build).
    let mut panic_rows = String::new();
    for (name, prefix, module) in &rust_modules {
        let lib = nostd.join(format!("{prefix}.rs"));
        std::fs::write(
            &lib,
            format!(
                "#![no_std]\n#![deny(warnings)]\n#[path = {:?}]\npub mod law;\n",
                module.display().to_string()
            ),
        )
        .unwrap();
        run(
            Command::new(&rustc)
                .args([
                    "--edition",
                    "2021",
                    "--crate-type",
                    "rlib",
                    "--emit",
                    "metadata,obj",
                    "-C",
                    "opt-level=2",
                    "-C",
                    "panic=abort",
                ])
                .arg("--crate-name")
                .arg(format!("law_{prefix}"))
                .arg("--out-dir")
                .arg(&nostd)
                .arg(&lib),
            &format!("no_std compile of the Rust module of {name}"),
        );
        let object = nostd.join(format!("law_{prefix}.o"));
        let nm = Command::new("nm")
            .arg("-u")
            .arg(&object)
            .output()
            .expect("nm (binutils) is needed to list the symbols of the emitted code");
        assert!(nm.status.success(), "nm failed on {}", object.display());
        let panics: Vec<String> = String::from_utf8_lossy(&nm.stdout)
            .split_whitespace()
            .filter(|w| *w != "U" && (w.contains("panic") || w.contains("slice_index")))
            .map(String::from)
            .collect();
        writeln!(panic_rows, "    ({name:?}, &{panics:?}),").unwrap();
        writeln!(
            modules,
            "#[path = {:?}]\npub mod {prefix};",
            module.display().to_string()
        )
        .unwrap();
    }
    std::fs::write(out.join("rust_laws.rs"), modules).unwrap();

    // The registry.
    let mut reg = String::new();
    reg += "/// Every generated law, in the order of `examples/` then the variants.\n";
    reg += "pub static LAWS: &[EmittedLaw] = &[\n";
    for l in &laws {
        writeln!(
            reg,
            "    EmittedLaw {{ name: {:?}, prefix: {:?}, toml: {:?}, dir: {:?}, nx: {}, nu: {}, float: {}, coefficient: {}, c_eval: c_eval_{p}, rust_eval: rust_eval_{p}, c_raw: {} }},",
            l.name,
            l.prefix,
            l.toml.display().to_string(),
            l.dir.display().to_string(),
            l.nx,
            l.nu,
            l.float,
            l.coefficient,
            if l.float {
                "None".to_string()
            } else {
                format!("Some(crate::bindings::{}_eval)", l.prefix)
            },
            p = l.prefix
        )
        .unwrap();
    }
    reg += "];\n\n/// Examples that have no generated law, with the reason.\npub static SKIPPED: &[(&str, &str)] = &[\n";
    for (n, why) in &skipped {
        writeln!(reg, "    ({n:?}, {why:?}),").unwrap();
    }
    reg += "];\n\n/// Laws (explicit and implicit) that the Structured Text target does not emit, with the reason.\npub static ST_SKIPPED: &[(&str, &str)] = &[\n";
    for (n, why) in &st_skipped {
        writeln!(reg, "    ({n:?}, {why:?}),").unwrap();
    }
    reg += "];\n\n/// Per law: the external symbols its object file needs (`nm -u`, gcc -O2).\npub static UNDEFINED_SYMBOLS: &[(&str, &[&str])] = &[\n";
    reg += &undefined_rows;
    reg += "];\n\n/// Per Rust module (capped builds too): the panic symbols its object references (`nm -u`, rustc opt-level 2, panic = abort).\npub static RUST_PANIC_SYMBOLS: &[(&str, &[&str])] = &[\n";
    reg += &panic_rows;
    reg += "];\n\n/// Per law: the driver executables for the memory checkers.\npub static DRIVERS: &[Driver] = &[\n";
    reg += &driver_rows;
    reg += "];\n\n";
    writeln!(
        reg,
        "/// The strict flags every emitted .c is compiled with.\npub static C_FLAGS: &[&str] = &{C_FLAGS:?};\n"
    )
    .unwrap();
    writeln!(
        reg,
        "/// Whether the emitted C was also compiled with clang (it is not installed otherwise).\npub static CLANG_CHECKED: bool = {};\n",
        clang.is_some()
    )
    .unwrap();
    for l in &laws {
        let p = &l.prefix;
        let real = if l.float { "f32" } else { "f64" };
        let (c_call, rust_call) = if l.coefficient {
            (
                format!("let mut c: {real} = 0.0; let status = unsafe {{ crate::bindings::{p}_eval_coefficient(x.as_ptr(), u.as_mut_ptr(), &mut c) }}; let c = Some(c as f64);"),
                format!("let (status, u, c) = crate::rust_laws::{p}::eval_with_coefficient(&x); let c = Some(c as f64);"),
            )
        } else {
            (
                format!("let status = unsafe {{ crate::bindings::{p}_eval(x.as_ptr(), u.as_mut_ptr()) }}; let c = None;"),
                format!("let (status, u) = crate::rust_laws::{p}::eval(&x); let c = None;"),
            )
        };
        writeln!(
            reg,
            "fn c_eval_{p}(state: &[f64]) -> Output {{\n    let x: Vec<{real}> = state.iter().map(|v| *v as {real}).collect();\n    let mut u = vec![0.0 as {real}; {nu}];\n    {c_call}\n    Output {{ status, u: u.iter().map(|v| *v as f64).collect(), c }}\n}}\n",
            nu = l.nu
        )
        .unwrap();
        writeln!(
            reg,
            "fn rust_eval_{p}(state: &[f64]) -> Output {{\n    let mut x = [0.0 as {real}; {nx}];\n    for (xi, v) in x.iter_mut().zip(state) {{\n        *xi = *v as {real};\n    }}\n    {rust_call}\n    Output {{ status: status as i32, u: u.iter().map(|v| *v as f64).collect(), c }}\n}}\n",
            nx = l.nx
        )
        .unwrap();
    }
    // The implicit laws: adaptors with a warm start carried by the caller (`LpWarm`),
    // the capped builds, and a loop over a state sequence for the benchmarks.
    for (list, what, laws_of_list) in [
        (
            "LP_LAWS",
            "Every generated implicit interpolating LP law",
            lp_laws.iter().filter(|l| !l.vertex_law).collect::<Vec<_>>(),
        ),
        (
            "VERTEX_LAWS",
            "Every generated implicit vertex control law (law.kind = \"vertex\"; `LpWarm::basis` is vertex control's basis, `c` the gauge)",
            lp_laws.iter().filter(|l| l.vertex_law).collect::<Vec<_>>(),
        ),
    ] {
        writeln!(
            reg,
            "/// {what}, in the order of `examples/` then the variants.\npub static {list}: &[LpLaw] = &["
        )
        .unwrap();
        for l in laws_of_list {
            let p = &l.prefix;
        let capped = |side: &str| {
            if l.capped {
                format!("Some({side}_lp_eval_{p}_cap1)")
            } else {
                "None".to_string()
            }
        };
        writeln!(
            reg,
            "    LpLaw {{ name: {:?}, prefix: {p:?}, toml: {:?}, dir: {:?}, nx: {}, nu: {}, c_eval: c_lp_eval_{p}, rust_eval: rust_lp_eval_{p}, c_capped: {}, rust_capped: {}, c_run: c_lp_run_{p} }},",
            l.name,
            l.toml.display().to_string(),
            l.dir.display().to_string(),
            l.nx,
            l.nu,
            capped("c"),
            capped("rust"),
        )
        .unwrap();
    }
        reg += "];\n\n";
    }
    reg += "/// Per implicit two-level law: the driver executables for the memory checkers.\npub static TWO_LEVEL_DRIVERS: &[Driver] = &[\n";
    reg += &two_level_driver_rows;
    reg += "];\n\n";
    reg += "/// Per implicit interpolating LP law: the driver executables for the memory checkers.\npub static LP_DRIVERS: &[Driver] = &[\n";
    reg += &lp_driver_rows;
    reg += "];\n\n/// Per implicit vertex control law: the driver executables for the memory checkers.\npub static VERTEX_DRIVERS: &[Driver] = &[\n";
    reg += &vertex_driver_rows;
    reg += "];\n\n";
    for l in &lp_laws {
        let (p, nx, nu) = (&l.prefix, l.nx, l.nu);
        let mut names = vec![(p.clone(), p.clone())];
        if l.capped {
            names.push((format!("{p}_cap1"), format!("{p}_cap1")));
        }
        // The vertex control part of the workspace, for a vertex outer controller.
        let (c_vertex_in, c_vertex_out, c_vertex_pivots) = if l.vertex_outer {
            (
                "for (b, w) in ws.vertex_basis.iter_mut().zip(&warm.vertex_basis) { *b = *w as _; }",
                "warm.vertex_basis = ws.vertex_basis.iter().map(|&b| b as u32).collect();",
                "ws.vertex_pivots",
            )
        } else {
            ("", "", "0")
        };
        // The vertex control law's basis has NX vertex indices.
        let (rust_index, rust_basis_len) = if l.vertex_law {
            ("VIndex", "NX")
        } else {
            ("Index", "NZ")
        };
        let (rust_from, rust_vertex_out, rust_vertex_pivots) = if l.vertex_outer {
            (
                "let mut vb = [0 as law::VIndex; law::NX]; for (bi, w) in vb.iter_mut().zip(&warm.vertex_basis) { *bi = *w as law::VIndex; } law::Workspace::from_bases(b, vb)",
                "warm.vertex_basis = ws.vertex_basis().iter().map(|&b| b as u32).collect();",
                "ws.vertex_pivots()",
            )
        } else {
            ("law::Workspace::from_basis(b)", "", "0")
        };
        for (c_name, rust_name) in names {
            writeln!(
                reg,
                "fn c_lp_eval_{c_name}(state: &[f64], warm: &mut LpWarm) -> LpOutput {{\n\
                 \x20   let mut ws = crate::bindings::{p}_workspace::default();\n\
                 \x20   if warm.basis.is_empty() {{\n\
                 \x20       unsafe {{ crate::bindings::{c_name}_workspace_init(&mut ws) }};\n\
                 \x20   }} else {{\n\
                 \x20       for (b, w) in ws.basis.iter_mut().zip(&warm.basis) {{\n\
                 \x20           *b = *w as _;\n\
                 \x20       }}\n\
                 \x20       {c_vertex_in}\n\
                 \x20   }}\n\
                 \x20   let mut u = vec![0.0; {nu}];\n\
                 \x20   let mut c = 0.0;\n\
                 \x20   let status = unsafe {{ crate::bindings::{c_name}_eval_coefficient(state.as_ptr(), u.as_mut_ptr(), &mut c, &mut ws) }};\n\
                 \x20   warm.basis = ws.basis.iter().map(|&b| b as u32).collect();\n\
                 \x20   {c_vertex_out}\n\
                 \x20   LpOutput {{ status, u, c, pivots: ws.pivots, vertex_pivots: {c_vertex_pivots} }}\n\
                 }}\n"
            )
            .unwrap();
            writeln!(
                reg,
                "fn rust_lp_eval_{rust_name}(state: &[f64], warm: &mut LpWarm) -> LpOutput {{\n\
                 \x20   use crate::rust_laws::{rust_name} as law;\n\
                 \x20   let mut x = [0.0; {nx}];\n\
                 \x20   x.copy_from_slice(&state[..{nx}]);\n\
                 \x20   let mut ws = if warm.basis.is_empty() {{\n\
                 \x20       law::Workspace::new()\n\
                 \x20   }} else {{\n\
                 \x20       let mut b = [0 as law::{rust_index}; law::{rust_basis_len}];\n\
                 \x20       for (bi, w) in b.iter_mut().zip(&warm.basis) {{\n\
                 \x20           *bi = *w as law::{rust_index};\n\
                 \x20       }}\n\
                 \x20       {rust_from}\n\
                 \x20   }};\n\
                 \x20   let (status, u, c) = law::eval_with_coefficient(&x, &mut ws);\n\
                 \x20   warm.basis = ws.basis().iter().map(|&b| b as u32).collect();\n\
                 \x20   {rust_vertex_out}\n\
                 \x20   LpOutput {{ status: status as i32, u: u.to_vec(), c, pivots: ws.pivots(), vertex_pivots: {rust_vertex_pivots} }}\n\
                 }}\n"
            )
            .unwrap();
        }
        writeln!(
            reg,
            "fn c_lp_run_{p}(states: &[f64], starts: &[bool], cold: bool) -> f64 {{\n\
             \x20   let mut ws = crate::bindings::{p}_workspace::default();\n\
             \x20   let mut u = [0.0; {nu}];\n\
             \x20   let mut c = 0.0;\n\
             \x20   let mut sum = 0.0;\n\
             \x20   for (x, &start) in states.chunks_exact({nx}).zip(starts) {{\n\
             \x20       if cold || start {{\n\
             \x20           unsafe {{ crate::bindings::{p}_workspace_init(&mut ws) }};\n\
             \x20       }}\n\
             \x20       let s = unsafe {{ crate::bindings::{p}_eval_coefficient(std::hint::black_box(x.as_ptr()), u.as_mut_ptr(), &mut c, &mut ws) }};\n\
             \x20       sum += s as f64 + u[0] + c;\n\
             \x20   }}\n\
             \x20   sum\n\
             }}\n"
        )
        .unwrap();
    }
    // The output-feedback loops: a C and a Rust loop object per law, each keeping the
    // emitted history (and workspace) across steps.
    reg += "/// Every generated law of an input-output plant (double laws).\npub static OUTPUT_FEEDBACK: &[OutputFeedbackLaw] = &[\n";
    for (name, p, toml, ny, nu, past, form) in &output_feedback {
        writeln!(
            reg,
            "    OutputFeedbackLaw {{ name: {name:?}, prefix: {p:?}, toml: {:?}, ny: {ny}, nu: {nu}, past: {past}, form: {form:?}, c_loop: c_of_loop_{p}, rust_loop: rust_of_loop_{p} }},",
            toml.display().to_string()
        )
        .unwrap();
    }
    reg += "];\n\n";
    for (_, p, _, ny, nu, _, form) in &output_feedback {
        let (c_ws_field, c_ws_init, c_ws_arg, r_ws_field, r_ws_init, r_ws_arg) =
            // Only the LP and QP laws keep a workspace (explicit laws and the
            // interpolation over ellipsoids are stateless).
            if *form == "lp" || *form == "qp" || *form == "two-level" {
                (
                    format!(" ws: crate::bindings::{p}_workspace,"),
                    format!(" unsafe {{ crate::bindings::{p}_workspace_init(&mut l.ws) }};"),
                    ", &mut self.ws",
                    format!(" ws: crate::rust_laws::{p}::Workspace,"),
                    format!(", ws: crate::rust_laws::{p}::Workspace::new()"),
                    ", &mut self.ws",
                )
            } else {
                (
                    String::new(),
                    String::new(),
                    "",
                    String::new(),
                    String::new(),
                    "",
                )
            };
        writeln!(
            reg,
            "#[derive(Default)]\nstruct COfLoop_{p} {{ h: crate::bindings::{p}_history,{c_ws_field} }}\n\
             impl OutputFeedbackLoop for COfLoop_{p} {{\n\
             \x20   fn step(&mut self, y: &[f64]) -> Output {{\n\
             \x20       let mut u = [0.0; {nu}];\n\
             \x20       let status = unsafe {{ crate::bindings::{p}_step(&mut self.h, y[..{ny}].as_ptr(), u.as_mut_ptr(){c_ws_arg}) }};\n\
             \x20       Output {{ status, u: u.to_vec(), c: None }}\n\
             \x20   }}\n\
             \x20   fn set_input(&mut self, u: &[f64]) {{ unsafe {{ crate::bindings::{p}_history_set_input(&mut self.h, u[..{nu}].as_ptr()) }} }}\n\
             \x20   fn last_status(&self) -> i32 {{ self.h.last_status }}\n\
             }}\n\
             fn c_of_loop_{p}(y_past: Option<&[f64]>, u_past: Option<&[f64]>) -> Box<dyn OutputFeedbackLoop> {{\n\
             \x20   let mut l = COfLoop_{p}::default();\n\
             \x20   let ptr = |v: Option<&[f64]>| v.map_or(std::ptr::null(), |v| v.as_ptr());\n\
             \x20   unsafe {{ crate::bindings::{p}_history_init(&mut l.h, ptr(y_past), ptr(u_past)) }};{c_ws_init}\n\
             \x20   Box::new(l)\n\
             }}\n\
             struct RustOfLoop_{p} {{ h: crate::rust_laws::{p}::History, last: i32,{r_ws_field} }}\n\
             impl OutputFeedbackLoop for RustOfLoop_{p} {{\n\
             \x20   fn step(&mut self, y: &[f64]) -> Output {{\n\
             \x20       let mut yy = [0.0; {ny}];\n\
             \x20       yy.copy_from_slice(&y[..{ny}]);\n\
             \x20       let (status, u) = crate::rust_laws::{p}::step(&mut self.h, &yy{r_ws_arg});\n\
             \x20       self.last = status as i32;\n\
             \x20       Output {{ status: status as i32, u: u.to_vec(), c: None }}\n\
             \x20   }}\n\
             \x20   fn set_input(&mut self, u: &[f64]) {{ let mut uu = [0.0; {nu}]; uu.copy_from_slice(&u[..{nu}]); self.h.set_input(&uu) }}\n\
             \x20   fn last_status(&self) -> i32 {{ self.last }}\n\
             }}\n\
             fn rust_of_loop_{p}(y_past: Option<&[f64]>, u_past: Option<&[f64]>) -> Box<dyn OutputFeedbackLoop> {{\n\
             \x20   use crate::rust_laws::{p} as law;\n\
             \x20   let mut h = law::History::zero();\n\
             \x20   if let Some(v) = y_past {{ for (d, s) in h.y_past.iter_mut().flatten().zip(v) {{ *d = *s; }} }}\n\
             \x20   if let Some(v) = u_past {{ for (d, s) in h.u_past.iter_mut().flatten().zip(v) {{ *d = *s; }} }}\n\
             \x20   Box::new(RustOfLoop_{p} {{ h, last: -1{r_ws_init} }})\n\
             }}\n"
        )
        .unwrap();
    }
    // The implicit QP laws: adaptors with the workspace carried by the caller (`QpWarm`),
    // a null-workspace call, the capped builds, and a loop for the benchmarks.
    reg += "/// Every generated implicit QP law, in the order of `examples/` then the variants.\npub static QP_LAWS: &[QpLaw] = &[\n";
    for l in &qp_laws {
        let p = &l.prefix;
        let capped = |side: &str| {
            if l.capped {
                format!("Some({side}_qp_eval_{p}_cap1)")
            } else {
                "None".to_string()
            }
        };
        writeln!(
            reg,
            "    QpLaw {{ name: {:?}, prefix: {p:?}, toml: {:?}, dir: {:?}, nx: {}, nu: {}, c_eval: c_qp_eval_{p}, c_null: c_qp_null_{p}, rust_eval: rust_qp_eval_{p}, c_capped: {}, rust_capped: {}, c_run: c_qp_run_{p} }},",
            l.name,
            l.toml.display().to_string(),
            l.dir.display().to_string(),
            l.nx,
            l.nu,
            capped("c"),
            capped("rust"),
        )
        .unwrap();
    }
    reg += "];\n\n/// Per implicit QP law: the driver executables for the memory checkers.\npub static QP_DRIVERS: &[Driver] = &[\n";
    reg += &qp_driver_rows;
    reg += "];\n\n";
    for l in &qp_laws {
        let (p, nx, nu) = (&l.prefix, l.nx, l.nu);
        let mut names = vec![p.clone()];
        if l.capped {
            names.push(format!("{p}_cap1"));
        }
        for name in names {
            writeln!(
                reg,
                "fn c_qp_eval_{name}(state: &[f64], warm: &mut QpWarm) -> QpOutput {{\n\
                 \x20   type Ws = crate::bindings::{p}_workspace;\n\
                 \x20   if !warm.c.as_ref().is_some_and(|w| w.is::<Ws>()) {{\n\
                 \x20       let mut ws: Box<Ws> = Box::default();\n\
                 \x20       unsafe {{ crate::bindings::{name}_workspace_init(&mut *ws) }};\n\
                 \x20       warm.c = Some(ws);\n\
                 \x20   }}\n\
                 \x20   let ws = warm.c.as_mut().and_then(|w| w.downcast_mut::<Ws>()).expect(\"a C workspace\");\n\
                 \x20   let mut u = vec![0.0; {nu}];\n\
                 \x20   let status = unsafe {{ crate::bindings::{name}_eval(state.as_ptr(), u.as_mut_ptr(), &mut *ws) }};\n\
                 \x20   QpOutput {{ status, u, iterations: ws.iterations }}\n\
                 }}\n"
            )
            .unwrap();
            writeln!(
                reg,
                "fn rust_qp_eval_{name}(state: &[f64], warm: &mut QpWarm) -> QpOutput {{\n\
                 \x20   use crate::rust_laws::{name} as law;\n\
                 \x20   if !warm.rust.as_ref().is_some_and(|w| w.is::<law::Workspace>()) {{\n\
                 \x20       warm.rust = Some(Box::new(law::Workspace::new()));\n\
                 \x20   }}\n\
                 \x20   let ws = warm.rust.as_mut().and_then(|w| w.downcast_mut::<law::Workspace>()).expect(\"a Rust workspace\");\n\
                 \x20   let mut x = [0.0; {nx}];\n\
                 \x20   x.copy_from_slice(&state[..{nx}]);\n\
                 \x20   let (status, u) = law::eval(&x, ws);\n\
                 \x20   QpOutput {{ status: status as i32, u: u.to_vec(), iterations: ws.iterations() }}\n\
                 }}\n"
            )
            .unwrap();
        }
        writeln!(
            reg,
            "fn c_qp_null_{p}(state: &[f64]) -> QpOutput {{\n\
             \x20   let mut u = vec![0.0; {nu}];\n\
             \x20   let status = unsafe {{ crate::bindings::{p}_eval(state.as_ptr(), u.as_mut_ptr(), std::ptr::null_mut()) }};\n\
             \x20   QpOutput {{ status, u, iterations: 0 }}\n\
             }}\n"
        )
        .unwrap();
        writeln!(
            reg,
            "fn c_qp_run_{p}(states: &[f64], starts: &[bool], cold: bool) -> f64 {{\n\
             \x20   let mut ws: Box<crate::bindings::{p}_workspace> = Box::default();\n\
             \x20   let mut u = [0.0; {nu}];\n\
             \x20   let mut sum = 0.0;\n\
             \x20   for (x, &start) in states.chunks_exact({nx}).zip(starts) {{\n\
             \x20       if cold || start {{\n\
             \x20           unsafe {{ crate::bindings::{p}_workspace_init(&mut *ws) }};\n\
             \x20       }}\n\
             \x20       let s = unsafe {{ crate::bindings::{p}_eval(std::hint::black_box(x.as_ptr()), u.as_mut_ptr(), &mut *ws) }};\n\
             \x20       sum += s as f64 + u[0];\n\
             \x20   }}\n\
             \x20   sum\n\
             }}\n"
        )
        .unwrap();
    }
    // The interpolations over ellipsoids: adaptors of `<prefix>_eval_detail` and
    // `eval_detail`, plain and capped.
    reg += "/// Per implicit two-level law: its emitted C at a state, from the cold bases.\npub static TWO_LEVEL_EVALS: &[(&str, Evaluator)] = &[\n";
    for l in &two_level_laws {
        writeln!(reg, "    ({:?}, c_two_level_eval_{}),", l.name, l.prefix).unwrap();
    }
    reg += "];\n\n";
    for l in &two_level_laws {
        let (p, nu) = (&l.prefix, l.nu);
        writeln!(
            reg,
            "fn c_two_level_eval_{p}(state: &[f64]) -> Output {{\n\
             \x20   let mut u = vec![0.0; {nu}];\n\
             \x20   let mut c = 0.0;\n\
             \x20   let status = unsafe {{ crate::bindings::{p}_eval_coefficient(state.as_ptr(), u.as_mut_ptr(), &mut c, std::ptr::null_mut()) }};\n\
             \x20   let _ = c;\n\
             \x20   Output {{ status, u, c: None }}\n\
             }}\n"
        )
        .unwrap();
    }
    reg += "/// Every generated implicit two-level law: (name, prefix, law.toml, emitted folder).\npub static TWO_LEVEL_LAWS: &[(&str, &str, &str, &str)] = &[\n";
    for l in &two_level_laws {
        writeln!(
            reg,
            "    ({:?}, {:?}, {:?}, {:?}),",
            l.name,
            l.prefix,
            l.toml.display().to_string(),
            l.dir.display().to_string()
        )
        .unwrap();
    }
    reg += "];\n\n";
    reg += "/// Every generated interpolation over ellipsoids, in the order of `examples/`.\npub static ELLIPSOID_LAWS: &[EllipsoidLaw] = &[\n";
    for (l, s) in ellipsoid_laws.iter().zip(&ellipsoid_counts) {
        let p = &l.prefix;
        writeln!(
            reg,
            "    EllipsoidLaw {{ name: {:?}, prefix: {p:?}, toml: {:?}, dir: {:?}, nx: {}, nu: {}, s: {s}, c_eval: c_el_eval_{p}, rust_eval: rust_el_eval_{p}, c_capped: c_el_eval_{p}_cap1, rust_capped: rust_el_eval_{p}_cap1, c_raw: crate::bindings::{p}_eval }},",
            l.name,
            l.toml.display().to_string(),
            l.dir.display().to_string(),
            l.nx,
            l.nu,
        )
        .unwrap();
    }
    reg += "];\n\n";
    for (l, s) in ellipsoid_laws.iter().zip(&ellipsoid_counts) {
        let (p, nx, nu) = (&l.prefix, l.nx, l.nu);
        for name in [p.clone(), format!("{p}_cap1")] {
            writeln!(
                reg,
                "fn c_el_eval_{name}(state: &[f64]) -> EllipsoidOutput {{\n\
                 \x20   let mut u = vec![0.0; {nu}];\n\
                 \x20   let mut lambda = vec![0.0; {s}];\n\
                 \x20   let mut steps: u32 = 0;\n\
                 \x20   let status = unsafe {{ crate::bindings::{name}_eval_detail(state.as_ptr(), u.as_mut_ptr(), lambda.as_mut_ptr(), &mut steps) }};\n\
                 \x20   EllipsoidOutput {{ status, u, lambda, steps }}\n\
                 }}\n\
                 fn rust_el_eval_{name}(state: &[f64]) -> EllipsoidOutput {{\n\
                 \x20   let mut x = [0.0; {nx}];\n\
                 \x20   x.copy_from_slice(&state[..{nx}]);\n\
                 \x20   let e = crate::rust_laws::{name}::eval_detail(&x);\n\
                 \x20   EllipsoidOutput {{ status: e.status as i32, u: e.u.to_vec(), lambda: e.lambda.to_vec(), steps: e.steps }}\n\
                 }}\n"
            )
            .unwrap();
        }
    }
    std::fs::write(out.join("registry.rs"), reg).unwrap();

    // One #[test] per law, so that a failure names its law: `per_law_tests!(check)`
    // defines `fn <law>() { check(law("<law>")) }` for every generated law.
    let mut per_law = String::from(
        "/// One `#[test]` per generated law: `per_law_tests!(check)` calls\n\
         /// `check(icgen_equivalence::law(name))` in a test named after the law.\n\
         #[allow(unused_macros)]\n\
         macro_rules! per_law_tests {\n    ($check:ident) => {\n",
    );
    for l in &laws {
        writeln!(
            per_law,
            "        #[test]\n        fn {}() {{\n            $check(icgen_equivalence::law({:?}));\n        }}",
            l.name, l.name
        )
        .unwrap();
    }
    per_law += "    };\n}\n";
    per_law += "/// One `#[test]` per generated implicit law: `per_lp_law_tests!(check)` calls\n\
                /// `check(icgen_equivalence::lp_law(name))` in a test named after the law.\n\
                #[allow(unused_macros)]\n\
                macro_rules! per_lp_law_tests {\n    ($check:ident) => {\n";
    for l in lp_laws.iter().filter(|l| !l.vertex_law) {
        writeln!(
            per_law,
            "        #[test]\n        fn {}() {{\n            $check(icgen_equivalence::lp_law({:?}));\n        }}",
            l.name, l.name
        )
        .unwrap();
    }
    per_law += "    };\n}\n";
    per_law += "/// One `#[test]` per generated implicit vertex control law: `per_vertex_law_tests!(check)`\n\
                /// calls `check(icgen_equivalence::vertex_law(name))` in a test named after the law.\n\
                #[allow(unused_macros)]\n\
                macro_rules! per_vertex_law_tests {\n    ($check:ident) => {\n";
    for l in lp_laws.iter().filter(|l| l.vertex_law) {
        writeln!(
            per_law,
            "        #[test]\n        fn {}() {{\n            $check(icgen_equivalence::vertex_law({:?}));\n        }}",
            l.name, l.name
        )
        .unwrap();
    }
    per_law += "    };\n}\n";
    per_law +=
        "/// One `#[test]` per generated implicit QP law: `per_qp_law_tests!(check)` calls\n\
                /// `check(icgen_equivalence::qp_law(name))` in a test named after the law.\n\
                #[allow(unused_macros)]\n\
                macro_rules! per_qp_law_tests {\n    ($check:ident) => {\n";
    for l in &qp_laws {
        writeln!(
            per_law,
            "        #[test]\n        fn {}() {{\n            $check(icgen_equivalence::qp_law({:?}));\n        }}",
            l.name, l.name
        )
        .unwrap();
    }
    per_law += "    };\n}\n";
    std::fs::write(out.join("per_law_tests.rs"), per_law).unwrap();
}
