//! Valid law.toml files: what validation builds.

use icgen::spec::{parse_problem, InnerController, LawKind, OutOfDomain, OuterController, Real};
use nalgebra::DVector;

const HEAD: &str = r#"
name = "t"
[plant]
A = [[[1.1, 1.0], [0.0, 1.0]], [[0.6, 1.0], [0.0, 1.0]]]
B = [[0.0], [1.0]]
"#;

const REST: &str = r#"
[inner]
gain = [[-0.3856, -1.0024]]
[outer]
kind = "vertex"
horizon = 7
[law]
kind = "interpolating-lp"
"#;

fn problem(constraints: &str) -> icgen::Problem {
    let text = format!("{HEAD}\n[constraints]\n{constraints}\n{REST}");
    parse_problem(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

#[test]
fn shared_b_is_expanded() {
    let p = problem("x = { lower = [-3, -3], upper = [3, 3] }\nu = { lower = [-1], upper = [1] }");
    assert_eq!(p.system.model().vertices().len(), 2);
    assert_eq!(
        &p.system.model().vertices()[0].b,
        &p.system.model().vertices()[1].b
    );
    assert_eq!(p.system.model().vertices()[1].a[(0, 0)], 0.6);
    assert_eq!(
        (p.nw(), p.system.model().disturbance().is_none()),
        (0, true)
    );
    // Defaults.
    assert_eq!(p.codegen.prefix, "t");
    assert_eq!(p.codegen.real, Real::Double);
    assert_eq!(p.codegen.out_of_domain, OutOfDomain::Clamp);
    assert_eq!(p.codegen.safe_input, DVector::zeros(1));
    assert!(!p.codegen.emit_coefficient);
    assert!(p.law.explicit && p.law.merge);
    assert_eq!(p.tol, icgen::Tol::default());
}

#[test]
fn w_without_d_defaults_to_identity() {
    let p = problem(
        "x = { lower = [-3, -3], upper = [3, 3] }\nu = { lower = [-1], upper = [1] }\n\
         w = { lower = [-0.2, -0.2], upper = [0.2, 0.2] }",
    );
    assert_eq!(p.nw(), 2);
    let d = p.system.model().disturbance().unwrap();
    assert_eq!(d.d(), &nalgebra::DMatrix::identity(2, 2));
    assert_eq!(d.w().n_rows(), 4);
}

#[test]
fn output_constraints_become_state_rows() {
    let text = format!(
        "{}C = [[1.0, 1.0]]\n[constraints]\nx = {{ lower = [-3, -3], upper = [3, 3] }}\n\
         u = {{ lower = [-1], upper = [1] }}\ny = {{ lower = [-2], upper = [1] }}\n{REST}",
        HEAD
    );
    let p = parse_problem(&text).unwrap();
    assert_eq!(p.system.x().n_rows(), 6);
    let s = std::f64::consts::FRAC_1_SQRT_2;
    // x1 + x2 <= 1 normalised: [s, s] x <= s.
    assert!(p
        .system
        .x()
        .contains_point(&DVector::from_vec(vec![0.5, 0.5]), &p.tol));
    assert!(!p
        .system
        .x()
        .contains_point(&DVector::from_vec(vec![0.6, 0.6]), &p.tol));
    assert!(p
        .system
        .x()
        .contains_point(&DVector::from_vec(vec![-1.0, -1.0]), &p.tol));
    assert!(!p
        .system
        .x()
        .contains_point(&DVector::from_vec(vec![-1.1, -1.0]), &p.tol));
    assert!(
        (p.system
            .x()
            .b()
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min)
            - s)
            .abs()
            < 1e-12
    );
}

#[test]
fn polytope_form_and_all_options() {
    let text = r#"
version = 1
name = "full"
[plant]
A = [[1.0, 1.0], [0.0, 1.0]]
B = [[[1.0], [0.3]], [[1.0], [0.5]]]
D = [[1.0], [0.0]]
[constraints]
x = { F = [[1, 0], [0, 1], [-1, 0], [0, -1], [1, 1]], g = [10, 5, 10, 5, 12] }
u = { F = [[1], [-1]], g = [1, 2] }
w = { lower = [-0.1], upper = [0.1] }
[inner]
lqr = { Q = [[1, 0], [0, 0]], R = [[0.1]] }
[outer]
kind = "saturated"
gain = [[-0.4, -1.0]]
[law]
kind = "interpolating-lp"
explicit = false
merge = false
[codegen]
prefix = "my_law"
real = "float"
out_of_domain = "safe"
safe_input = [-0.5]
emit_coefficient = true
[tolerances]
feasibility = 1e-7
containment = 1e-6
"#;
    let p = parse_problem(text).unwrap();
    assert_eq!(
        (p.nx(), p.nu(), p.nw(), p.system.model().vertices().len()),
        (2, 1, 1, 2)
    );
    assert_eq!(
        &p.system.model().vertices()[0].a,
        &p.system.model().vertices()[1].a
    );
    assert_eq!(p.system.x().n_rows(), 5);
    assert!(p.system.u_box().is_none());
    assert!(matches!(p.inner, InnerController::Lqr { .. }));
    assert!(matches!(p.outer, Some(OuterController::Saturated { .. })));
    assert_eq!(p.law.kind, LawKind::InterpolatingLp);
    assert!(!p.law.explicit && !p.law.merge);
    // The same file as a QP interpolation: its saturated [outer] is controller 2, which
    // needs U as a box, and the law has no c* to emit.
    let qp = text.replace("kind = \"interpolating-lp\"", "kind = \"interpolating-qp\"");
    let e = parse_problem(&qp).unwrap_err().to_string();
    assert!(e.contains("outer.kind") && e.contains("box"), "{e}");
    let qp_box = qp.replace(
        "u = { F = [[1], [-1]], g = [1, 2] }",
        "u = { lower = [-2], upper = [1] }",
    );
    let e = parse_problem(&qp_box).unwrap_err().to_string();
    assert!(e.contains("codegen.emit_coefficient"), "{e}");
    let as_qp =
        parse_problem(&qp_box.replace("emit_coefficient = true", "emit_coefficient = false"))
            .unwrap();
    assert!(as_qp.outer.is_none());
    assert_eq!(as_qp.controllers.len(), 1);
    assert!(as_qp.controllers[0].saturated && as_qp.controllers[0].auxiliary_gain.is_none());
    assert_eq!(p.codegen.prefix, "my_law");
    assert_eq!(p.codegen.real, Real::Float);
    assert_eq!(p.codegen.out_of_domain, OutOfDomain::Safe);
    assert!(p.codegen.emit_coefficient);
    assert_eq!(p.tol.feasibility(), 1e-7);
    assert_eq!(p.tol.containment(), 1e-6);
    assert_eq!(p.tol.redundancy(), icgen::Tol::default().redundancy());
    // The validated problem serialises (every stage's output is plain data).
    let json = serde_json::to_string(&p).unwrap();
    assert!(json.contains("\"my_law\""));
}

#[test]
fn two_level_and_mpc() {
    let c = "x = { lower = [-3, -3], upper = [3, 3] }\nu = { lower = [-1], upper = [1] }";
    let text = format!("{HEAD}\n[constraints]\n{c}\n{REST}").replace(
        "kind = \"interpolating-lp\"",
        "kind = \"interpolating-two-level\"\nintermediate_horizon = 3",
    );
    let p = parse_problem(&text).unwrap();
    assert_eq!(
        p.law.kind,
        LawKind::InterpolatingTwoLevel {
            intermediate_horizon: 3
        }
    );
    assert_eq!(p.outer, Some(OuterController::Vertex { horizon: 7 }));

    let text = format!("{HEAD}\n[constraints]\n{c}\n{REST}")
        .replace("kind = \"interpolating-lp\"", "kind = \"mpc\"\nhorizon = 5")
        .replace(
            "gain = [[-0.3856, -1.0024]]",
            "lqr = { Q = [[1, 0], [0, 1]], R = [[1]] }",
        );
    // MPC takes no [outer]: its domain is the feasible set of its QP.
    assert!(parse_problem(&text).is_err());
    let text = text.replace("[outer]\nkind = \"vertex\"\nhorizon = 7\n", "");
    let p = parse_problem(&text).unwrap();
    assert_eq!(
        p.law.kind,
        LawKind::Mpc {
            horizon: 5,
            terminal: true
        }
    );
    assert_eq!(p.outer, None);
    let p = parse_problem(&text.replace("horizon = 5", "horizon = 5\nterminal = false")).unwrap();
    assert_eq!(
        p.law.kind,
        LawKind::Mpc {
            horizon: 5,
            terminal: false
        }
    );
}

/// A constraint written twice with rounding (normals 1e-6 apart) is one row of X, moved
/// inwards so that the new X lies inside the given one, with a note saying so (issue 19:
/// such slivers gave "the set is not full-dimensional" and laws with Lipschitz constants
/// of 1e15). Rows 1e-3 apart are two constraints and stay.
#[test]
fn nearly_parallel_rows_are_merged_into_a_subset() {
    let tol = icgen::Tol::default();
    let p = problem(
        "x = { F = [[1, 0], [-1, 0], [0, 1], [0, -1], [1, 1e-6], [0.5, 0.5]], \
         g = [3, 3, 3, 3, 3.000001, 2] }\nu = { lower = [-1], upper = [1] }",
    );
    assert_eq!(p.system.x().n_rows(), 5, "{:?}", p.system.x());
    assert_eq!(p.notes.len(), 1, "{:?}", p.notes);
    assert!(p.notes[0].contains("rows 0, 4 of X"), "{}", p.notes[0]);
    let given = [
        ([1.0, 0.0], 3.0),
        ([-1.0, 0.0], 3.0),
        ([0.0, 1.0], 3.0),
        ([0.0, -1.0], 3.0),
        ([1.0, 1e-6], 3.000001),
        ([0.5, 0.5], 2.0),
    ];
    for (a, b) in given {
        let (h, _) = p
            .system
            .x()
            .support(&DVector::from_row_slice(&a), &tol)
            .unwrap();
        assert!(h <= b + 1e-12, "row {a:?} <= {b}: max {h}");
    }
    // It loses only the corner that the rotated copy cut, about 3e-6.
    let (h, _) = p
        .system
        .x()
        .support(&DVector::from_row_slice(&[1.0, 0.0]), &tol)
        .unwrap();
    assert!(h > 3.0 - 1e-5, "{h}");

    let p = problem(
        "x = { F = [[1, 0], [-1, 0], [0, 1], [0, -1], [1, 1e-3]], g = [3, 3, 3, 3, 3.001] }\n\
         u = { lower = [-1], upper = [1] }",
    );
    assert_eq!(p.system.x().n_rows(), 5);
    assert!(p.notes.is_empty());
}

/// `plant.vertices = "product"` (Theorem 2.1): two A's and two B's that vary
/// independently give the four model vertices (A_i, B_j), and the same Ω_max as the
/// four pairs listed by hand; a bad value and the key on an input–output plant are
/// refused with the key named.
#[test]
fn product_vertices_are_every_pair() {
    use icgen::sets::{ProblemSets, Silent};
    let common = r#"
[constraints]
x = { lower = [-10, -10], upper = [10, 10] }
u = { lower = [-1], upper = [1] }
[inner]
gain = [[-0.5, -1.0]]
[outer]
kind = "vertex"
horizon = 2
[law]
kind = "interpolating-lp"
"#;
    let product = format!(
        "name = \"p\"\n[plant]\nvertices = \"product\"\nA = [ [[1.0, 0.1], [0.0, 1.0]], [[1.0, 0.2], [0.0, 1.0]] ]\nB = [ [[0.0], [1.0]], [[0.0], [1.5]] ]\n{common}"
    );
    let listed = format!(
        "name = \"p\"\n[plant]\nA = [ [[1.0, 0.1], [0.0, 1.0]], [[1.0, 0.1], [0.0, 1.0]], [[1.0, 0.2], [0.0, 1.0]], [[1.0, 0.2], [0.0, 1.0]] ]\nB = [ [[0.0], [1.0]], [[0.0], [1.5]], [[0.0], [1.0]], [[0.0], [1.5]] ]\n{common}"
    );
    let p = parse_problem(&product).unwrap();
    let q = parse_problem(&listed).unwrap();
    assert_eq!(p.system.model().vertices(), q.system.model().vertices());
    assert_eq!(p.system.model().vertices().len(), 4);
    let paired = parse_problem(&product.replace("vertices = \"product\"\n", "")).unwrap();
    assert_eq!(paired.system.model().vertices().len(), 2);
    let (sp, sq) = (
        ProblemSets::compute(&p, &Silent).unwrap(),
        ProblemSets::compute(&q, &Silent).unwrap(),
    );
    let tol = icgen::Tol::default();
    assert!(sp
        .omega_max
        .set
        .is_subset_of(&sq.omega_max.set, &tol)
        .unwrap());
    assert!(sq
        .omega_max
        .set
        .is_subset_of(&sp.omega_max.set, &tol)
        .unwrap());

    let e = parse_problem(&product.replace("\"product\"", "\"cross\"")).unwrap_err();
    assert!(e.to_string().contains("plant.vertices"), "{e}");
    let io = std::fs::read_to_string(icgen::testing::example("ex6_1.toml")).unwrap();
    let e =
        parse_problem(&io.replace("[plant]\n", "[plant]\nvertices = \"product\"\n")).unwrap_err();
    assert!(e.to_string().contains("plant.vertices"), "{e}");
}
