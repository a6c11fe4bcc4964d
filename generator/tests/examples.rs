//! Every file in examples/ (sorted) parses and validates, so a new example is tested the
//! day it is added.

use std::path::PathBuf;

fn example_files() -> Vec<PathBuf> {
    icgen::testing::examples()
}

#[test]
fn every_example_validates() {
    let files = example_files();
    assert!(
        files.len() >= 6,
        "expected the book's examples, found {files:?}"
    );
    for f in &files {
        let p = icgen::spec::load_problem(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let stem = f.file_stem().unwrap().to_str().unwrap();
        assert_eq!(
            p.name,
            stem,
            "{}: name should match the file name",
            f.display()
        );
        assert!(p
            .system
            .x()
            .contains_point(&nalgebra::DVector::zeros(p.nx()), &p.tol));
    }
}

#[test]
fn every_example_names_its_book_reference() {
    for f in example_files() {
        let text = std::fs::read_to_string(&f).unwrap();
        let header: String = text.lines().take_while(|l| l.starts_with('#')).collect();
        // An example of a feature the book has no example for says so instead.
        let from_book = header.contains("Example") && header.contains("Sect.");
        assert!(
            from_book || header.contains("Not from the book"),
            "{}: the comment header must cite the book's example and section (or say \"Not from the book\")",
            f.display()
        );
    }
}

#[test]
fn book_examples_have_expected_structure() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let load = |n: &str| icgen::spec::load_problem(&dir.join(n)).unwrap();
    let p = load("ex2_1.toml");
    assert_eq!(
        (p.nx(), p.nu(), p.nw(), p.system.model().vertices().len()),
        (2, 1, 2, 2)
    );
    // B is shared by both A vertices.
    assert_eq!(
        &p.system.model().vertices()[0].b,
        &p.system.model().vertices()[1].b
    );
    assert!(p.system.model().disturbance().is_some());
    let p = load("ex5_1.toml");
    assert_eq!(p.system.model().vertices().len(), 2);
    assert_eq!(p.system.model().vertices()[1].b[(1, 0)], 1.5);
    assert_eq!(p.system.model().vertices()[1].a[(0, 1)], 0.2);
    let p = load("ex4_1.toml");
    assert_eq!(p.law.kind, icgen::spec::LawKind::InterpolatingLp);
    assert!(p.system.u_box().is_some());
    assert_eq!(p.codegen.prefix, "ex4_1");
}
