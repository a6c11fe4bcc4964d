//! Point-location trees: on every example with an explicit law, the tree reaches the law
//! of the region containing the point (random points, region vertices, facet midpoints);
//! depth bounds; determinism; hand-made laws with known optimal trees; the error cases.

use std::collections::BTreeSet;

use icgen::bst::{BstError, Limits, Node, Tree};
use icgen::control::ProblemLaw;
use icgen::geometry::Polytope;
use icgen::pwa::{AffineLaw, PwaLaw, RegionParts};
use icgen::testing::{example, Pipeline, SplitMix64};
use icgen::Tol;
use nalgebra::{DMatrix, DVector};

/// A point belongs to a region for these tests when it violates no row by more than this
/// (the containment tolerance of the default `Tol`: looser than the tree's feasibility
/// decisions, so points on shared facets accept either neighbour's law).
const MEMBER_EPS: f64 = 1e-7;

/// Margin of a point strictly inside a region.
const MARGIN: f64 = 1e-6;

fn laws_of(file: &str) -> (PwaLaw, PwaLaw, Tol) {
    let run = Pipeline::run(&example(file));
    let l: ProblemLaw = run.law;
    (
        l.explicit.expect("example has an explicit law"),
        l.unmerged.expect("example has an unmerged law"),
        run.problem.tol,
    )
}

/// Laws of every region containing `x` up to `MEMBER_EPS`.
fn laws_at(law: &PwaLaw, x: &DVector<f64>) -> BTreeSet<usize> {
    law.regions
        .iter()
        .filter(|r| r.set.max_violation(x) <= MEMBER_EPS)
        .map(|r| r.law)
        .collect()
}

fn check_point(law: &PwaLaw, tree: &Tree, x: &DVector<f64>, what: &str) -> bool {
    let expected = laws_at(law, x);
    if expected.is_empty() {
        return false;
    }
    let got = tree.eval(x.as_slice());
    assert!(
        expected.contains(&got),
        "{what} {x:?}: tree gives law {got}, regions containing it have laws {expected:?}"
    );
    true
}

/// Every property of a tree built for `law`.
fn check_tree(name: &str, law: &PwaLaw, tol: &Tol, n_random: usize) -> Tree {
    let tree = Tree::build(law, tol).unwrap_or_else(|e| panic!("{name}: {e}"));
    let report = tree.report();

    // Depth bounds.
    let n_used_laws = law
        .regions
        .iter()
        .map(|r| r.law)
        .collect::<BTreeSet<_>>()
        .len();
    let lower = (n_used_laws as f64).log2().ceil() as usize;
    assert!(
        tree.depth <= law.regions.len() && tree.depth >= lower,
        "{name}: depth {} outside [{lower}, {}]",
        tree.depth,
        law.regions.len()
    );
    assert_eq!(report.n_used_laws, n_used_laws);

    // Leaves name laws; every used law has a leaf; children point forward (a tree).
    let mut leaf_laws = BTreeSet::new();
    for (i, n) in tree.nodes.iter().enumerate() {
        match n {
            Node::Leaf { law: l } => {
                assert!(*l < law.laws.len(), "{name}: leaf {i} names law {l}");
                leaf_laws.insert(*l);
            }
            Node::Split {
                hyperplane,
                left,
                right,
            } => {
                assert!(*hyperplane < tree.hyperplanes.len());
                assert!(*left > i && *right > i && left != right);
            }
        }
    }
    let used: BTreeSet<usize> = law.regions.iter().map(|r| r.law).collect();
    assert_eq!(leaf_laws, used, "{name}: leaves do not cover the used laws");

    // Random points of the domain, by rejection from its bounding box.
    let verts = law.domain.vertices(tol).unwrap();
    let lo: Vec<f64> = (0..law.nx)
        .map(|i| verts.iter().map(|v| v[i]).fold(f64::INFINITY, f64::min))
        .collect();
    let hi: Vec<f64> = (0..law.nx)
        .map(|i| verts.iter().map(|v| v[i]).fold(f64::NEG_INFINITY, f64::max))
        .collect();
    let mut rng = SplitMix64::new(0xB57);
    let (mut checked, mut tries, mut by_margin) = (0, 0, 0);
    while checked < n_random {
        tries += 1;
        assert!(tries < 100 * n_random, "{name}: rejection sampling stalled");
        let x = DVector::from_fn(law.nx, |i, _| rng.range(lo[i], hi[i]));
        if !law.domain.contains_point(&x, tol) {
            continue;
        }
        assert_eq!(tree.eval(x.as_slice()), tree.eval_nodes(x.as_slice()));
        if check_point(law, &tree, &x, "random point") {
            checked += 1;
        }
        // Inside exactly one region by a margin: the tree must give that region's law.
        let inside: Vec<usize> = law
            .regions
            .iter()
            .filter(|r| r.set.max_violation(&x) < -MARGIN)
            .map(|r| r.law)
            .collect();
        if let [l] = inside[..] {
            assert_eq!(tree.eval(x.as_slice()), l, "{name}: point {x:?}");
            by_margin += 1;
        }
    }
    assert!(
        by_margin * 10 >= n_random * 9,
        "{name}: only {by_margin} of {n_random} random points are inside a region by a margin"
    );

    // Region vertices and facet midpoints.
    for (ri, r) in law.regions.iter().enumerate() {
        for v in &r.vertices {
            assert!(
                check_point(law, &tree, v, &format!("vertex of region {ri}")),
                "{name}: vertex of region {ri} in no region"
            );
        }
        for (a, b) in r.set.rows() {
            let on: Vec<&DVector<f64>> = r
                .vertices
                .iter()
                .filter(|v| (a.dot(v) - b).abs() <= MEMBER_EPS)
                .collect();
            if on.is_empty() {
                continue;
            }
            let mid = on.iter().fold(DVector::zeros(law.nx), |s, v| s + *v) / on.len() as f64;
            assert!(check_point(
                law,
                &tree,
                &mid,
                &format!("facet midpoint of region {ri}")
            ));
        }
    }

    // Determinism.
    let again = Tree::build(law, tol).unwrap();
    assert_eq!(tree, again, "{name}: two builds differ");
    assert_eq!(
        serde_json::to_string(&tree).unwrap(),
        serde_json::to_string(&again).unwrap()
    );
    tree
}

fn check_example(file: &str, unmerged_too: bool) {
    let (merged, unmerged, tol) = laws_of(file);
    let t = check_tree(file, &merged, &tol, 10_000);
    println!("{file}: {:?}", t.report());
    if unmerged_too {
        let t = check_tree(&format!("{file} (unmerged)"), &unmerged, &tol, 2_000);
        println!("{file} unmerged: {:?}", t.report());
    }
}

/// Sect. 7.2: 967 regions in R^4 with 671 laws. The tree is built twice (determinism:
/// its levels are expanded in parallel), about 20 s in the test profile.
#[test]
fn sect7_2() {
    let (merged, _, tol) = laws_of("sect7_2.toml");
    let t = check_tree("sect7_2.toml", &merged, &tol, 5_000);
    println!("sect7_2.toml: {:?}", t.report());
    assert_eq!(t.n_regions, 967);
}

#[test]
fn ex4_1() {
    check_example("ex4_1.toml", true);
}

#[test]
fn ex4_3() {
    check_example("ex4_3.toml", true);
}

#[test]
fn ex5_1() {
    check_example("ex5_1.toml", true);
}

#[test]
fn ex5_2() {
    check_example("ex5_2.toml", false);
}

#[test]
fn ex2_4_saturated_outer() {
    check_example("ex2_4.toml", false);
}

#[test]
fn cstr_two_inputs() {
    check_example("cstr.toml", false);
}

#[test]
fn ex3_4_vertex_control() {
    check_example("ex3_4.toml", false);
}

#[test]
fn ex2_3_vertex_control() {
    check_example("ex2_3.toml", false);
}

// ---------- hand-made laws ----------

fn boxed(lo: &[f64], hi: &[f64], k: &[f64], tol: &Tol) -> RegionParts {
    let set = Polytope::from_box(lo, hi).unwrap();
    let vertices = set.vertices(tol).unwrap();
    let law = AffineLaw {
        f: DMatrix::from_row_slice(1, k.len(), k),
        g: DVector::zeros(1),
    };
    (set, vertices, law, None)
}

/// `[-4, 4]` cut at -2, 0, 2, with the given gains per interval.
fn intervals(gains: [f64; 4], tol: &Tol) -> PwaLaw {
    let cuts = [-4.0, -2.0, 0.0, 2.0, 4.0];
    let regions = (0..4)
        .map(|i| boxed(&[cuts[i]], &[cuts[i + 1]], &[gains[i]], tol))
        .collect();
    PwaLaw::from_regions(
        Polytope::from_box(&[-4.0], &[4.0]).unwrap(),
        regions,
        &Tol::default(),
    )
}

fn split_value(tree: &Tree, node: usize) -> (f64, f64) {
    match &tree.nodes[node] {
        Node::Split { hyperplane, .. } => {
            let (a, b) = &tree.hyperplanes[*hyperplane];
            (a[0], *b)
        }
        Node::Leaf { .. } => panic!("node {node} is a leaf"),
    }
}

/// Four intervals with four laws: the balanced tree (root x <= 0, then x <= -2 and
/// x <= 2), depth 2, three tests and four leaves, and the tie rule at the cuts.
#[test]
fn intervals_four_laws_balanced() {
    let tol = Tol::default();
    let law = intervals([1.0, 2.0, 3.0, 4.0], &tol);
    let tree = Tree::build(&law, &tol).unwrap();
    assert_eq!(tree.depth, 2);
    assert_eq!(tree.nodes.len(), 7);
    assert_eq!(tree.n_leaves, 4);
    assert_eq!(tree.hyperplanes.len(), 3);
    assert_eq!(split_value(&tree, 0), (1.0, 0.0));
    assert_eq!(split_value(&tree, 1), (1.0, -2.0));
    assert_eq!(split_value(&tree, 2), (1.0, 2.0));
    assert_eq!(tree.n_distinct_hyperplanes, 5);
    // `a·x <= b` goes left: the cut points belong to the interval on their left.
    assert_eq!(tree.eval(&[-3.0]), 0);
    assert_eq!(tree.eval(&[-2.0]), 0);
    assert_eq!(tree.eval(&[-1.0]), 1);
    assert_eq!(tree.eval(&[0.0]), 1);
    assert_eq!(tree.eval(&[1.0]), 2);
    assert_eq!(tree.eval(&[2.0]), 2);
    assert_eq!(tree.eval(&[3.0]), 3);
    let t = &tree.tables;
    assert_eq!(t.n_internal, 3);
    assert_eq!((t.root, t.hyperplane.clone()), (0, vec![0, 1, 2]));
    assert_eq!(
        (t.left.clone(), t.right.clone()),
        (vec![1, 3, 5], vec![2, 4, 6])
    );
    assert_eq!(t.leaf_law, vec![0, 1, 2, 3]);
    for x in [-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0] {
        assert_eq!(tree.eval_nodes(&[x]), tree.eval(&[x]));
    }
    // The domain [-4, 4] is its own bounding box: no leaf tests a domain row.
    assert_eq!(t.max_leaf_rows(), 0);
    let r = tree.report();
    assert_eq!(r.worst_case_multiply_adds, (2 + 1));
    check_tree("intervals", &law, &tol, 1_000);
}

/// Two laws on two intervals each: one test at x = 0, regions sharing a law share a leaf.
#[test]
fn intervals_two_laws_share_leaves() {
    let tol = Tol::default();
    let law = intervals([1.0, 1.0, 5.0, 5.0], &tol);
    assert_eq!(law.laws.len(), 2);
    let tree = Tree::build(&law, &tol).unwrap();
    assert_eq!(tree.depth, 1);
    assert_eq!(tree.nodes.len(), 3);
    assert_eq!(split_value(&tree, 0), (1.0, 0.0));
    assert_eq!(tree.tables.root, 0);
}

/// One law everywhere: a single leaf, no tests.
#[test]
fn single_law_is_a_leaf() {
    let tol = Tol::default();
    let law = intervals([2.0; 4], &tol);
    let tree = Tree::build(&law, &tol).unwrap();
    assert_eq!(tree.nodes, vec![Node::Leaf { law: 0 }]);
    assert_eq!(tree.depth, 0);
    let t = &tree.tables;
    assert_eq!((t.n_internal, t.root), (0, 0));
    assert_eq!(tree.eval(&[1.0]), 0);
    assert_eq!(tree.report().n_internal, 0);
}

/// The four quadrants of a square with four laws: depth 2; a depth cap of 1 is an error.
#[test]
fn quadrants() {
    let tol = Tol::default();
    let regions = vec![
        boxed(&[0.0, 0.0], &[1.0, 1.0], &[1.0, 0.0], &tol),
        boxed(&[-1.0, 0.0], &[0.0, 1.0], &[2.0, 0.0], &tol),
        boxed(&[-1.0, -1.0], &[0.0, 0.0], &[3.0, 0.0], &tol),
        boxed(&[0.0, -1.0], &[1.0, 0.0], &[4.0, 0.0], &tol),
    ];
    let law = PwaLaw::from_regions(
        Polytope::from_box(&[-1.0, -1.0], &[1.0, 1.0]).unwrap(),
        regions,
        &Tol::default(),
    );
    let tree = check_tree("quadrants", &law, &tol, 2_000);
    assert_eq!(tree.depth, 2);
    assert_eq!(tree.nodes.len(), 7);
    assert_eq!(tree.eval(&[0.5, 0.5]), 0);
    assert_eq!(tree.eval(&[-0.5, 0.5]), 1);
    assert_eq!(tree.eval(&[-0.5, -0.5]), 2);
    assert_eq!(tree.eval(&[0.5, -0.5]), 3);
    let err = Tree::build_with_limits(
        &law,
        &tol,
        &Limits {
            max_depth: 1,
            ..Limits::default()
        },
    )
    .unwrap_err();
    assert!(
        matches!(err, BstError::TooDeep { max_depth: 1, .. }),
        "{err}"
    );
    let err = Tree::build_with_limits(
        &law,
        &tol,
        &Limits {
            max_nodes: 5,
            ..Limits::default()
        },
    )
    .unwrap_err();
    assert!(matches!(err, BstError::TooManyNodes { .. }), "{err}");
}

/// Two overlapping regions with different laws cannot be told apart: a clear error,
/// never a leaf with two laws.
#[test]
fn overlapping_regions_are_an_error() {
    let tol = Tol::default();
    let law = PwaLaw::from_regions(
        Polytope::from_box(&[0.0], &[1.0]).unwrap(),
        vec![
            boxed(&[0.0], &[1.0], &[1.0], &tol),
            boxed(&[0.0], &[1.0], &[2.0], &tol),
        ],
        &Tol::default(),
    );
    let err = Tree::build(&law, &tol).unwrap_err();
    assert!(matches!(err, BstError::Inseparable { .. }), "{err}");
    assert!(err.to_string().contains("icgen verify"), "{err}");
}

#[test]
fn no_regions_is_an_error() {
    let tol = Tol::default();
    let law = PwaLaw::from_regions(
        Polytope::from_box(&[0.0], &[1.0]).unwrap(),
        vec![],
        &Tol::default(),
    );
    assert_eq!(Tree::build(&law, &tol).unwrap_err(), BstError::NoRegions);
}

/// Per-leaf domain rows (`Tree::tables`) against brute force: at random states of
/// an enlarged box, "inside the bounding box and every row of the reached leaf holds"
/// equals "every domain row holds", away from the boundary; and the leaf codes walk to
/// the same law as the tree.
#[test]
fn leaf_domain_rows_decide_domain_membership() {
    for file in ["ex4_1.toml", "ex4_3.toml", "cstr.toml", "ex5_2.toml"] {
        let (law, _, tol) = laws_of(file);
        let tree = Tree::build(&law, &tol).unwrap();
        let t = &tree.tables;
        assert_eq!(t.leaf_law.len(), tree.n_leaves);
        assert!(t.max_leaf_rows() <= law.domain.n_rows());
        let rows = law.domain.rows();
        let n = law.nx;
        let mut rng = SplitMix64::new(17);
        let (mut inside, mut outside) = (0, 0);
        for _ in 0..20_000 {
            let x = DVector::from_fn(n, |i, _| {
                let (lo, hi) = (t.box_lower[i], t.box_upper[i]);
                let w = hi - lo;
                rng.range(lo - 0.2 * w, hi + 0.2 * w)
            });
            let violation = law.domain.max_violation(&x);
            if violation.abs() < 1e-9 {
                continue;
            }
            let mut code = t.root;
            while code < t.n_internal {
                let (a, b) = &tree.hyperplanes[t.hyperplane[code]];
                code = if a.dot(&x) <= *b {
                    t.left[code]
                } else {
                    t.right[code]
                };
            }
            let leaf = code - t.n_internal;
            assert_eq!(
                t.leaf_law[leaf],
                tree.eval(x.as_slice()),
                "{file}: leaf law"
            );
            let in_box = (0..n).all(|i| x[i] >= t.box_lower[i] && x[i] <= t.box_upper[i]);
            let decided = in_box
                && t.leaf_rows[leaf]
                    .iter()
                    .all(|&r| rows[r].0.dot(&x) <= rows[r].1);
            assert_eq!(
                decided,
                violation < 0.0,
                "{file}: at {x} (violation {violation:e}) leaf {leaf} with rows {:?}",
                t.leaf_rows[leaf]
            );
            if decided {
                inside += 1;
            } else {
                outside += 1;
            }
        }
        assert!(
            inside > 1000 && outside > 1000,
            "{file}: {inside} / {outside}"
        );
    }
}
