//! Code generation in process: the certificate gate, the banner, and table errors.
//! (Compiling and running the emitted code is the `tests/` crate's job.)

use std::path::PathBuf;

use icgen::codegen::{generate, CodegenError, Target};
use icgen::control::ProblemLaw;
use icgen::pwa::Violation;
use icgen::sets::ProblemSets;
use icgen::spec::load_problem;
use icgen::Error;

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
}

#[test]
fn an_uncertified_law_is_refused_unless_allowed() {
    let path = example("ex4_1.toml");
    let p = load_problem(&path).unwrap();
    let s = ProblemSets::compute(&p).unwrap();
    let mut l = ProblemLaw::compute(&p, &s).unwrap();
    l.certificate.as_mut().unwrap().violations.push(Violation {
        region: 3,
        vertex: vec![1.0, 2.0],
        what: "successor outside the domain".into(),
        amount: 0.5,
    });
    let source = std::fs::read(&path).unwrap();
    match generate(&p, &source, &l, Target::C, false) {
        Err(Error::Codegen(CodegenError::Uncertified { violations: 1 })) => {}
        other => panic!("expected a refusal, got {:?}", other.map(|g| g.files.len())),
    }
    let g = generate(&p, &source, &l, Target::C, true).unwrap();
    assert!(!g.certified);
    assert!(g.files[0].contents.contains("NOT CERTIFIED"));
    assert!(!g.files[0].contents.contains("Certificate: HOLDS"));
}

#[test]
fn the_banner_states_the_plant_sets_figures_and_input_hash() {
    let path = example("cstr.toml");
    let p = load_problem(&path).unwrap();
    let s = ProblemSets::compute(&p).unwrap();
    let l = ProblemLaw::compute(&p, &s).unwrap();
    let source = std::fs::read(&path).unwrap();
    let g = generate(&p, &source, &l, Target::Rust, false).unwrap();
    let text = &g.files[0].contents;
    for part in [
        "4 model vertices",
        "A_4 = ",
        "X (state)",
        "U (input): box",
        "Domain (the set the law is certified on",
        "Law: 11 regions",
        "Tree: depth",
        "Certificate: HOLDS",
        "Status (return value):",
        "pub fn eval(x: &[Real; NX]) -> (Status, [Real; NU])",
    ] {
        assert!(text.contains(part), "{part:?} not in\n{text}");
    }
    // The banner changes with the input bytes, not with anything else.
    let mut other = source.clone();
    other.extend_from_slice(b"\n# a comment\n");
    let g2 = generate(&p, &other, &l, Target::Rust, false).unwrap();
    assert_ne!(g2.files[0].contents, *text);
    let g3 = generate(&p, &source, &l, Target::Rust, false).unwrap();
    assert_eq!(g3.files[0].contents, *text);
}
