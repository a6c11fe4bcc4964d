//! Code generation in process: the certificate gate, the banner, and table errors.
//! (Compiling and running the emitted code is the `tests/` crate's job.)

use icgen::codegen::{CodegenError, Target};
use icgen::pwa::Violation;
use icgen::testing::{example, Pipeline};

#[test]
fn an_uncertified_law_is_refused_unless_allowed() {
    let mut run = Pipeline::run(&example("ex4_1.toml"));
    run.law
        .certificate
        .as_mut()
        .unwrap()
        .violations
        .push(Violation {
            region: 3,
            vertex: vec![1.0, 2.0],
            what: "successor outside the domain".into(),
            amount: 0.5,
        });
    match run.generate(Target::C, false) {
        Err(CodegenError::Uncertified { violations: 1 }) => {}
        other => panic!("expected a refusal, got {:?}", other.map(|g| g.files.len())),
    }
    let g = run.generate(Target::C, true).unwrap();
    assert!(!g.certified);
    assert!(g.files[0].contents.contains("NOT CERTIFIED"));
    assert!(!g.files[0].contents.contains("Certificate: HOLDS"));
}

#[test]
fn the_banner_states_the_plant_sets_figures_and_input_hash() {
    let mut run = Pipeline::run(&example("cstr.toml"));
    let g = run.generate(Target::Rust, false).unwrap();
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
    let source = run.source.clone();
    run.source.extend_from_slice(b"\n# a comment\n");
    let g2 = run.generate(Target::Rust, false).unwrap();
    assert_ne!(g2.files[0].contents, *text);
    run.source = source;
    let g3 = run.generate(Target::Rust, false).unwrap();
    assert_eq!(g3.files[0].contents, *text);
}
