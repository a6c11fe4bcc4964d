//! The pictures (`sets --svg`, `law --svg`, `simulate --svg`): what they must show,
//! asserted on the SVG text — legends, limit lines, region numbers, outlines, fills.

use std::path::PathBuf;
use std::process::Command;

use icgen::testing::example;

fn icgen() -> Command {
    Command::new(env!("CARGO_BIN_EXE_icgen"))
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("icgen-pictures-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn run_ok(args: &[&str]) -> String {
    let out = icgen().args(args).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "icgen {args:?}\nstdout: {}\nstderr: {}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs icgen, expecting exit 2; returns stderr.
fn run_bad(args: &[&str]) -> String {
    let out = icgen().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "icgen {args:?}: {err}");
    err
}

/// `example` with `from` replaced by `to` (which must occur), written to a temporary file.
fn variant(example_file: &str, name: &str, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(example(example_file)).unwrap();
    assert!(text.contains(from), "{example_file} has no {from:?}");
    let path = tmp(name);
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

/// `<text …>\ns\n</text>`: a text element whose content is exactly `s`.
fn has_text(svg: &str, s: &str) -> bool {
    svg.contains(&format!(">\n{s}\n</text>"))
}

/// A 3-state plant with an explicit interpolating law (the test plant of
/// tests/simulation.rs with the explicit law).
const THREE_STATES: &str = r#"name = "three"
[plant]
A = [[0.9, 0.2, 0.0], [0.0, 0.8, 0.1], [0.0, 0.0, 0.7]]
B = [[0.0], [0.0], [1.0]]
[constraints]
x = { lower = [-1, -2, -3], upper = [1, 2, 3] }
u = { lower = [-1], upper = [1] }
[inner]
gain = [[0.0, 0.0, -0.2]]
[outer]
kind = "vertex"
horizon = 2
[law]
kind = "interpolating-lp"
explicit = true
"#;

/// Ex. 2.3 asked for C_30: Procedure 2.3 converges long before (at the `converged_at`
/// of `sets --json`), and the legend names the set the picture shows.
#[test]
fn c_n_legend_names_the_horizon_the_set_has() {
    let law = variant(
        "ex2_3.toml",
        "ex2_3_n30.toml",
        "horizon = 7",
        "horizon = 30",
    );
    let law = law.to_str().unwrap();
    let doc: serde_json::Value =
        serde_json::from_str(&run_ok(&["sets", law, "--json", "-"])).unwrap();
    let converged = doc["sets"]["c_n"]["converged_at"]
        .as_u64()
        .expect("C_N converged");
    assert!(converged < 30);
    let svg = tmp("ex2_3_n30_sets.svg");
    run_ok(&["sets", law, "--svg", svg.to_str().unwrap()]);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(
        has_text(&s, &format!("C_{converged} (= C_∞)")),
        "legend of the converged C_N"
    );
    assert!(!s.contains("C_30"), "the N asked for is not the set drawn");
}

/// The sets are translucent and outlined, the largest drawn first, so a smaller set
/// is never hidden behind a larger one.
#[test]
fn nested_sets_are_translucent_and_outer_first() {
    let svg = tmp("ex4_1_sets.svg");
    run_ok(&[
        "sets",
        example("ex4_1.toml").to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let s = std::fs::read_to_string(&svg).unwrap();
    let polygons: Vec<&str> = s.lines().filter(|l| l.contains("<polygon")).collect();
    assert_eq!(polygons.len(), 3, "X, C_14 and Ω_max");
    for p in &polygons {
        assert!(p.contains(r#"opacity="0.22""#), "translucent fill: {p}");
    }
    // X (|x1| <= 10) is the largest: drawn first, under the others.
    let first = polygons[0];
    assert!(
        first.contains("fill=\"#1F77B4\""),
        "X, in the first colour: {first}"
    );
}

/// `simulate --svg`: the x(k) and u(k) panels draw the bounds of X and U, dashed, with a
/// legend entry; a polytopic X is drawn by its extent and says so.
#[test]
fn time_panels_draw_the_bounds_of_x_and_u() {
    let svg = tmp("ex4_1_run.svg");
    run_ok(&[
        "simulate",
        example("ex4_1.toml").to_str().unwrap(),
        "--x0",
        "-2,3.3284",
        "--steps",
        "20",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(has_text(&s, "bounds of X (dashed)"), "X legend");
    assert!(has_text(&s, "bounds of U (dashed)"), "U legend");
    // The dashes: many short two-point polylines (7 px on, 5 off) in each colour.
    let dashes = s
        .lines()
        .filter(|l| l.contains("<polyline") && l.matches(',').count() == 2)
        .count();
    assert!(dashes > 100, "{dashes} dashes");

    // X with a slanted facet (x1 + x2 <= 14): its extent, not a box.
    let law = variant(
        "ex4_1.toml",
        "ex4_1_polytopic_x.toml",
        "x = { lower = [-10, -5], upper = [10, 5] }",
        "x = { F = [[1, 0], [-1, 0], [0, 1], [0, -1], [1, 1]], g = [10, 10, 5, 5, 14] }",
    );
    let svg = tmp("ex4_1_polytopic_x_run.svg");
    run_ok(&[
        "simulate",
        law.to_str().unwrap(),
        "--x0",
        "-2,3.3284",
        "--steps",
        "20",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(has_text(&s, "extent of X (polytopic) (dashed)"), "X legend");
    assert!(has_text(&s, "bounds of U (dashed)"), "U legend");
}

/// Several laws' comparison panels draw the bounds too.
#[test]
fn comparison_panels_draw_the_bounds() {
    let svg = tmp("ex4_1_vs_mpc.svg");
    run_ok(&[
        "simulate",
        example("ex4_1.toml").to_str().unwrap(),
        example("ex4_1_mpc.toml").to_str().unwrap(),
        "--x0",
        "-2,3.3284",
        "--steps",
        "20",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(
        s.matches(">\nbounds of X (dashed)\n</text>").count(),
        2,
        "one per state panel"
    );
    assert!(has_text(&s, "bounds of U (dashed)"));
}

/// `law --svg`: every region numbered with its index, outlined, one legend entry per law.
#[test]
fn partition_regions_are_numbered_and_outlined() {
    let svg = tmp("ex4_1_law.svg");
    run_ok(&[
        "law",
        example("ex4_1.toml").to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(s.matches("<polygon").count(), 11, "one polygon per region");
    for i in 0..11 {
        assert!(has_text(&s, &i.to_string()), "region {i} is numbered");
    }
    assert!(!has_text(&s, "11"), "no region 11");
    // Thin dark outlines, one per region.
    let outlines = s
        .lines()
        .filter(|l| l.contains("<polyline") && l.contains("stroke=\"#1E1E1E\""))
        .count();
    assert_eq!(outlines, 11);
    // Ex. 4.1's law has 11 regions and a legend entry for every affine law.
    assert!(has_text(&s, "law 0") && has_text(&s, "affine laws"));
    assert!(
        s.contains("from 0"),
        "the caption says how regions are numbered"
    );
}

/// Ex. 4.1's explicit MPC has more affine laws than the palette has colours: no legend,
/// and a caption saying that colours repeat.
#[test]
fn many_laws_and_small_regions_are_said_in_the_caption() {
    let svg = tmp("ex4_1_mpc_law.svg");
    run_ok(&[
        "law",
        example("ex4_1_mpc.toml").to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let s = std::fs::read_to_string(&svg).unwrap();
    let regions = s.matches("<polygon").count();
    assert!(regions > 20, "{regions} regions");
    assert!(s.contains("a colour stands for several laws"), "caption");
    assert!(!has_text(&s, "law 0"), "no legend when colours repeat");
}

/// For 3 states: the slice of the partition through x3 = 0.5, and the errors of
/// `--slice-at`.
#[test]
fn slice_of_a_three_state_partition() {
    let law = tmp("three.toml");
    std::fs::write(&law, THREE_STATES).unwrap();
    let law = law.to_str().unwrap();
    let svg = tmp("three_slice.svg");
    let svg = svg.to_str().unwrap();
    run_ok(&["law", law, "--svg", svg, "--slice-at", "x3=0.5"]);
    let s = std::fs::read_to_string(svg).unwrap();
    assert!(s.contains("slice of the partition at x3 = 0.5"), "title");
    let polygons = s.matches("<polygon").count();
    assert!(polygons >= 2, "{polygons} regions in the slice");
    assert!(has_text(&s, "x1") && has_text(&s, "x2"), "axes x1, x2");
    // Fixing x1 instead draws x2 against x3; the default is x3 = 0.
    run_ok(&["law", law, "--svg", svg, "--slice-at", "x1=-0.2"]);
    let s = std::fs::read_to_string(svg).unwrap();
    assert!(has_text(&s, "x2") && has_text(&s, "x3"), "axes x2, x3");
    run_ok(&["law", law, "--svg", svg]);
    let s = std::fs::read_to_string(svg).unwrap();
    assert!(s.contains("slice of the partition at x3 = 0"), "default");

    for (at, expect) in [
        ("x3", "STATE=VALUE"),
        ("x4=0", "not a state"),
        ("x0=0", "not a state"),
        ("x3=abc", "not a finite number"),
        ("x3=inf", "not a finite number"),
        ("x1=0,x3=0", "two are left"),
        ("x3=0,x3=1", "fixed twice"),
    ] {
        let err = run_bad(&["law", law, "--svg", svg, "--slice-at", at]);
        assert!(err.contains("--slice-at"), "{at}: {err}");
        assert!(err.contains(expect), "{at}: {err}");
    }
    // Outside the domain (|x3| <= 3): nothing to draw.
    let out = icgen()
        .args(["law", law, "--svg", svg, "--slice-at", "x3=7"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("misses the domain"), "{err}");
    // A 2-state partition is not sliced.
    let err = run_bad(&[
        "law",
        example("ex4_1.toml").to_str().unwrap(),
        "--svg",
        svg,
        "--slice-at",
        "x2=0",
    ]);
    assert!(err.contains("--slice-at") && err.contains("more than 2 states"));
}

/// The sets of a 3-state plant projected: C_N and Ω_max both visible (translucent).
#[test]
fn projection_of_three_state_sets_shows_every_set() {
    let law = tmp("three_sets.toml");
    std::fs::write(&law, THREE_STATES).unwrap();
    let svg = tmp("three_sets.svg");
    run_ok(&[
        "sets",
        law.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--plot-axes",
        "3,1",
    ]);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.contains("projected onto (x3, x1)"));
    assert!(has_text(&s, "C_2") && has_text(&s, "Ω_max"));
    for p in s.lines().filter(|l| l.contains("<polygon")) {
        assert!(p.contains(r#"opacity="0.22""#), "translucent: {p}");
    }
}
