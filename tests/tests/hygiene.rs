//! Build hygiene of the emitted code: which examples are generated, clang was used,
//! generation is deterministic, and the golden files of one law are unchanged.
//! (The warning-free builds themselves are done by build.rs: gcc and clang with its
//! strict flags, `C_FLAGS`, g++ as C++, rustc with #![no_std] and #![deny(warnings)]; a
//! warning fails the build.) Here: a unity build of every law, the Rust modules' panic
//! symbols and `clippy::pedantic`.

use std::path::PathBuf;

use icgen::codegen::{generate, generate_implicit, Target};
use icgen_equivalence::implicit::{LpReference, VertexReference};
use icgen_equivalence::implicit_qp::QpReference;
use icgen_equivalence::points::Reference;
use icgen_equivalence::{
    law, lp_law, qp_law, vertex_law, CLANG_CHECKED, C_FLAGS, ELLIPSOID_LAWS, LAWS, LP_LAWS,
    QP_LAWS, RUST_PANIC_SYMBOLS, SKIPPED, TWO_LEVEL_LAWS, UNDEFINED_SYMBOLS, VERTEX_LAWS,
};

#[test]
fn every_emittable_example_is_generated() {
    let skipped: Vec<&str> = SKIPPED.iter().map(|(n, _)| *n).collect();
    // Every example has an emitted form: explicit laws, implicit LP laws (the truck),
    // implicit QP laws (sect7_2_mpc) and the interpolations over ellipsoids (Ex. 4.6,
    // Ex. 5.6, the embedded barrier solver).
    assert!(skipped.is_empty(), "{SKIPPED:?}");
    let examples = std::fs::read_dir(root().join("examples"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "toml")
        })
        .count();
    let generated_examples = LAWS
        .iter()
        .map(|l| l.toml)
        .chain(LP_LAWS.iter().map(|l| l.toml))
        .chain(VERTEX_LAWS.iter().map(|l| l.toml))
        .chain(QP_LAWS.iter().map(|l| l.toml))
        .chain(ELLIPSOID_LAWS.iter().map(|l| l.toml))
        .filter(|t| t.contains("/examples/"))
        .count();
    assert_eq!(generated_examples + skipped.len(), examples);
}

#[test]
fn emitted_c_was_also_compiled_with_clang() {
    assert!(
        CLANG_CHECKED,
        "clang is not installed, so the emitted C was only checked with gcc; run \
         scripts/install-system-deps.sh (make test does) and rebuild"
    );
}

/// No heap, no stdio, no libm: the object file of every law needs no symbol at all.
#[test]
fn emitted_c_calls_no_library_function() {
    assert_eq!(
        UNDEFINED_SYMBOLS.len(),
        LAWS.len()
            + LP_LAWS.len()
            + VERTEX_LAWS.len()
            + QP_LAWS.len()
            + ELLIPSOID_LAWS.len()
            + TWO_LEVEL_LAWS.len()
    );
    for (name, symbols) in UNDEFINED_SYMBOLS {
        assert!(symbols.is_empty(), "{name} needs {symbols:?}");
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The files of every generated law are in tests/golden (`ICGEN_BLESS=1` rewrites them
/// after an intended change): the header — banner and API, which state what the law
/// guarantees — of every shipped example, and every file of Ex. 4.1. A second
/// computation of every stage gives the same bytes (build.rs checks that rendering twice
/// does).
#[test]
fn emitted_files_match_the_golden_files_and_are_deterministic() {
    let golden_dir = root().join("tests/golden");
    let bless = std::env::var_os("ICGEN_BLESS").is_some();
    // Every shipped example's header, and every file of Ex. 4.1, of the implicit laws of
    // Ex. 5.2 and Ex. 4.1 (the LP kernels and templates, with a saturated and with a
    // vertex outer controller), of the implicit law of Ex. 4.4 (the QP kernels and
    // templates) and of the implicit two-level law of Ex. 4.3 (two LP levels in one file).
    let shipped = LAWS
        .iter()
        .map(|l| (l.name, l.prefix, l.toml, l.dir))
        .chain(LP_LAWS.iter().map(|l| (l.name, l.prefix, l.toml, l.dir)))
        .chain(
            VERTEX_LAWS
                .iter()
                .map(|l| (l.name, l.prefix, l.toml, l.dir)),
        )
        .chain(QP_LAWS.iter().map(|l| (l.name, l.prefix, l.toml, l.dir)))
        .chain(
            ELLIPSOID_LAWS
                .iter()
                .map(|l| (l.name, l.prefix, l.toml, l.dir)),
        )
        .chain(TWO_LEVEL_LAWS.iter().copied());
    for (name, prefix, toml, dir) in shipped {
        let whole = [
            "ex4_1",
            "ex5_2_implicit",
            "ex4_1_implicit",
            "ex4_4_implicit",
            "ex3_4_implicit",
            "ex4_3_implicit",
        ]
        .contains(&name);
        if !toml.contains("/examples/") && !whole {
            continue;
        }
        let dir = PathBuf::from(dir);
        let mut files = vec![format!("{prefix}.h")];
        if whole {
            files.extend([format!("{prefix}.c"), format!("{prefix}.rs")]);
        }
        for f in files {
            let emitted = std::fs::read_to_string(dir.join(&f)).unwrap();
            assert!(emitted.ends_with('\n') && !emitted.contains('\r'), "{f}");
            let golden = golden_dir.join(&f);
            if bless {
                std::fs::create_dir_all(&golden_dir).unwrap();
                std::fs::write(&golden, &emitted).unwrap();
                continue;
            }
            let expected = std::fs::read_to_string(&golden)
                .unwrap_or_else(|e| panic!("{}: {e} (ICGEN_BLESS=1 writes it)", golden.display()));
            if let Err(diff) = icgen_equivalence::golden::same_up_to_rounding(&expected, &emitted) {
                panic!(
                    "{} differs from the emitted file ({diff}); if the change is intended, rerun with ICGEN_BLESS=1",
                    golden.display()
                );
            }
        }
    }
    // The stages again, in this process: the same bytes as build.rs wrote.
    let same_as_built = |name: &str, dir: &str, files: &[icgen::codegen::EmittedFile]| {
        for f in files {
            let built = std::fs::read_to_string(PathBuf::from(dir).join(&f.name)).unwrap();
            assert_eq!(
                built, f.contents,
                "{name}: {} differs on a second run",
                f.name
            );
        }
    };
    for name in ["random3", "ex2_5_implicit"] {
        let l = lp_law(name);
        let r = LpReference::get(l.toml);
        for target in [Target::C, Target::Rust] {
            let g = generate_implicit(&r.problem, &r.source, &r.law, &r.sets, target).unwrap();
            same_as_built(name, l.dir, &g.files);
        }
    }
    for name in ["random3_vertex_law"] {
        let l = vertex_law(name);
        let r = VertexReference::get(l.toml);
        let law = icgen::control::ProblemLaw::compute(&r.problem, &r.sets).unwrap();
        let source = std::fs::read(l.toml).unwrap();
        for target in [Target::C, Target::Rust] {
            let g = generate_implicit(&r.problem, &source, &law, &r.sets, target).unwrap();
            same_as_built(name, l.dir, &g.files);
        }
    }
    for name in ["random3_mpc", "ex5_4_implicit"] {
        let l = qp_law(name);
        let r = QpReference::get(l.toml);
        for target in [Target::C, Target::Rust] {
            let g = generate_implicit(&r.problem, &r.source, &r.law, &r.sets, target).unwrap();
            same_as_built(name, l.dir, &g.files);
        }
    }
    for name in ["ex4_1", "ex4_1_polytope"] {
        let l = law(name);
        let r = Reference::compute(l.toml);
        for target in [Target::C, Target::Rust] {
            let g = generate(&r.problem, &r.source, &r.law, &r.tree, target, false).unwrap();
            same_as_built(name, l.dir, &g.files);
        }
    }
}

/// `-ffast-math` (and `-ffinite-math-only`) would let the compiler fold away the NaN
/// test, so a NaN state would get status 1 and the full actuator (issue 17): the
/// emitted C of explicit and implicit laws refuses to compile under them, and compiles
/// without them.
#[test]
fn emitted_c_refuses_fast_math() {
    let golden = root().join("tests/golden");
    for source in [
        "ex4_1.c",
        "ex5_2_implicit.c",
        "ex4_4_implicit.c",
        "ex3_4_implicit.c",
    ] {
        let compile = |flags: &[&str]| {
            std::process::Command::new("cc")
                .args(["-std=c99", "-fsyntax-only"])
                .args(flags)
                .arg("-I")
                .arg(&golden)
                .arg(golden.join(source))
                .output()
                .expect("cc runs")
        };
        let plain = compile(&[]);
        assert!(
            plain.status.success(),
            "{}",
            String::from_utf8_lossy(&plain.stderr)
        );
        for flag in ["-ffast-math", "-ffinite-math-only"] {
            let out = compile(&[flag]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(!out.status.success(), "{source}: {flag} compiled");
            assert!(
                err.contains("icgen: this law detects NaN"),
                "{source}: {flag}: {err}"
            );
        }
    }
}

/// Any number of laws compile into one translation unit (a unity build, as some
/// embedded build systems do): every internal name of the emitted C carries its law's
/// prefix. Every generated law's `.c` (explicit, implicit LP, implicit QP), and Ex. 2.3
/// generated again with the prefix `law` (whose public names are those of the internal
/// ones without `icgen_`, `law_real` next to `law_icgen_real`), are `#include`d into
/// one file and compiled with the strict flags of build.rs; a function naming each
/// law's entry point keeps them all in use.
#[test]
fn every_law_compiles_into_one_translation_unit() {
    let dir = std::env::temp_dir().join(format!("icgen-unity-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(root().join("examples/ex2_3.toml")).unwrap();
    let toml = dir.join("law.toml");
    std::fs::write(&toml, format!("{text}\n[codegen]\nprefix = \"law\"\n")).unwrap();
    let run = icgen::testing::Pipeline::run(&toml);
    let tree = run.tree.as_ref().expect("Ex. 2.3 is explicit");
    for f in generate(&run.problem, &run.source, &run.law, tree, Target::C, false)
        .unwrap()
        .files
    {
        std::fs::write(dir.join(&f.name), f.contents).unwrap();
    }
    let mut unity = String::from("/* A unity build of every generated law. */\n");
    let mut calls = String::new();
    let mut add = |source: PathBuf, prefix: &str| {
        unity += &format!("#include \"{}\"\n", source.display());
        calls += &format!("    (void){prefix}_eval;\n");
    };
    add(dir.join("law.c"), "law");
    let dirs = LAWS
        .iter()
        .map(|l| (l.dir, l.prefix))
        .chain(LP_LAWS.iter().map(|l| (l.dir, l.prefix)))
        .chain(VERTEX_LAWS.iter().map(|l| (l.dir, l.prefix)))
        .chain(QP_LAWS.iter().map(|l| (l.dir, l.prefix)))
        .chain(ELLIPSOID_LAWS.iter().map(|l| (l.dir, l.prefix)));
    let mut count = 1;
    for (law_dir, prefix) in dirs {
        add(PathBuf::from(law_dir).join(format!("{prefix}.c")), prefix);
        count += 1;
    }
    assert!(count > 40, "{count} laws");
    unity += "\nvoid unity_uses(void);\nvoid unity_uses(void)\n{\n";
    unity += &calls;
    unity += "}\n";
    let source = dir.join("unity.c");
    std::fs::write(&source, unity).unwrap();
    let out = std::process::Command::new("cc")
        .args(C_FLAGS)
        .args(["-c", "-o"])
        .arg(dir.join("unity.o"))
        .arg(&source)
        .output()
        .expect("cc runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{}",
        &stderr[..stderr.len().min(4000)]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// No emitted Rust module has a panic path in a release build: its object (rustc
/// opt-level 2, `panic = abort`, built by build.rs for every law, capped builds too)
/// references no `core::panicking` function and no slice-index failure, so firmware
/// rules that forbid panics hold (indices that come from data are read with `get`,
/// loop bounds are provably in range).
#[test]
fn emitted_rust_has_no_panic_path_in_release() {
    assert!(
        RUST_PANIC_SYMBOLS.len()
            >= LAWS.len()
                + LP_LAWS.len()
                + VERTEX_LAWS.len()
                + QP_LAWS.len()
                + ELLIPSOID_LAWS.len(),
        "{} modules checked",
        RUST_PANIC_SYMBOLS.len()
    );
    for (name, symbols) in RUST_PANIC_SYMBOLS {
        assert!(symbols.is_empty(), "{name}: {symbols:?}");
    }
}

/// The emitted Rust modules are clean under `clippy::pedantic` (the user's crate may
/// deny it): every generated module, as a module of one `#![no_std]` crate, checked by
/// `clippy-driver -D warnings -D clippy::pedantic`.
#[test]
fn emitted_rust_is_clean_under_clippy_pedantic() {
    let dir = std::env::temp_dir().join(format!("icgen-pedantic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut lib = String::from("#![no_std]\n");
    let modules = LAWS
        .iter()
        .map(|l| (l.dir, l.prefix))
        .chain(LP_LAWS.iter().map(|l| (l.dir, l.prefix)))
        .chain(VERTEX_LAWS.iter().map(|l| (l.dir, l.prefix)))
        .chain(QP_LAWS.iter().map(|l| (l.dir, l.prefix)))
        .chain(ELLIPSOID_LAWS.iter().map(|l| (l.dir, l.prefix)));
    for (law_dir, prefix) in modules {
        let path = PathBuf::from(law_dir).join(format!("{prefix}.rs"));
        lib += &format!(
            "#[path = {:?}]\npub mod {prefix};\n",
            path.display().to_string()
        );
    }
    let source = dir.join("lib.rs");
    std::fs::write(&source, lib).unwrap();
    let out = std::process::Command::new("clippy-driver")
        .args([
            "--edition",
            "2021",
            "--crate-type",
            "lib",
            "--emit",
            "metadata",
        ])
        .args(["-D", "warnings", "-D", "clippy::pedantic", "-o"])
        .arg(dir.join("lib.rmeta"))
        .arg(&source)
        .output()
        .expect("clippy-driver (rustup's clippy component) runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{}",
        &stderr[..stderr.len().min(4000)]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `[signals]` names become index constants: `#define CSTR_CONTINUOUS_X_TEMPERATURE 1`
/// in the header (read through bindgen) and `pub const X_TEMPERATURE: usize = 1;` in the
/// Rust module, for states and inputs, in the order of law.toml.
#[test]
fn named_signals_become_index_constants() {
    use icgen_equivalence::bindings as c;
    use icgen_equivalence::rust_laws::cstr_continuous as rust;
    assert_eq!(c::CSTR_CONTINUOUS_X_CONCENTRATION, 0);
    assert_eq!(c::CSTR_CONTINUOUS_X_TEMPERATURE, 1);
    assert_eq!(c::CSTR_CONTINUOUS_U_FEED_CONCENTRATION, 0);
    assert_eq!(c::CSTR_CONTINUOUS_U_COOLANT_FLOW, 1);
    assert_eq!(
        [
            rust::X_CONCENTRATION,
            rust::X_TEMPERATURE,
            rust::U_FEED_CONCENTRATION,
            rust::U_COOLANT_FLOW,
        ],
        [0, 1, 0, 1]
    );
    // A law without [signals] gets none (the default names would add nothing).
    let header = std::fs::read_to_string(PathBuf::from(law("cstr").dir).join("cstr.h")).unwrap();
    assert!(!header.contains("CSTR_X_"), "{header}");
}
