//! Generates the code of every example with an explicit law (and of a few variants that
//! exercise `float`, c*, a polytopic U and the "safe" fallback), then proves it builds
//! cleanly:
//!
//! - C: compiled with `cc` under `-std=c99 -Wall -Wextra -Wpedantic -Wconversion
//!   -Wshadow -Werror` into one library (two laws link into one program), checked as C++
//!   and with clang under the same flags, bound with `bindgen`;
//! - drivers per law for the memory checkers (plain, and with ASan + UBSan);
//! - Rust: each module compiled on its own as a `#![no_std]`, `#![deny(warnings)]` crate,
//!   and included into this crate.
//!
//! `registry.rs` in OUT_DIR lists what was generated; the tests iterate over it.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::Command;

use icgen::bst::Tree;
use icgen::codegen::{generate, Target};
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
        // The two-level coefficient lies in [0, 2] (1 + c_1* on the outer level) and is
        // emitted as it is.
        (
            "ex4_3",
            "ex4_3_coefficient",
            vec![("codegen.emit_coefficient", Value::Boolean(true))],
        ),
    ]
}

fn set_path(doc: &mut toml::Table, path: &str, value: toml::Value) {
    let (section, key) = path.split_once('.').expect("variant keys are section.key");
    let entry = doc
        .entry(section.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    entry
        .as_table_mut()
        .expect("a law.toml section is a table")
        .insert(key.to_string(), value);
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
    for watched in ["examples", "runtime-c", "runtime-rust", "templates"] {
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

    let emitted = out.join("emitted");
    let mut laws: Vec<Generated> = Vec::new();
    let mut skipped: Vec<(String, String)> = Vec::new();
    for (name, path) in &inputs {
        let p = load_problem(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if !p.law.explicit {
            skipped.push((name.clone(), "law.explicit = false".into()));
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
    build.file(kernel_tests.join("kernel_test_box.c"));
    build.file(kernel_tests.join("kernel_test_polytope.c"));
    let compiler = build.get_compiler();
    build.compile("icgen_laws");

    // The same sources as C++ and with clang, syntax and warnings only.
    let cxx = cc::Build::new().cpp(true).get_compiler();
    let clang = which("clang");
    let mut c_sources: Vec<PathBuf> = laws
        .iter()
        .map(|l| l.dir.join(format!("{}.c", l.prefix)))
        .collect();
    c_sources.push(kernel_tests.join("kernel_test_box.c"));
    c_sources.push(kernel_tests.join("kernel_test_polytope.c"));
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
    for l in &laws {
        let object = objects.join(format!("{}.o", l.prefix));
        run(
            Command::new(compiler.path())
                .args(C_FLAGS)
                .args(["-O2", "-c"])
                .arg("-I")
                .arg(&l.dir)
                .arg(l.dir.join(format!("{}.c", l.prefix)))
                .arg("-o")
                .arg(&object),
            &format!("object of {}", l.name),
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
        writeln!(undefined_rows, "    ({:?}, &{:?}),", l.name, symbols).unwrap();
    }

    // Drivers for valgrind/callgrind (plain) and ASan + UBSan.
    let driver = root.join("runtime-c/test/driver.c");
    let drivers = out.join("drivers");
    std::fs::create_dir_all(&drivers).unwrap();
    let mut driver_rows = String::new();
    for l in &laws {
        let up = l.prefix.to_ascii_uppercase();
        let defines = [
            format!("-DDRIVER_HEADER=\"{}.h\"", l.prefix),
            format!("-DDRIVER_EVAL={}_eval", l.prefix),
            format!("-DDRIVER_REAL={}_real", l.prefix),
            format!("-DDRIVER_NX={up}_NX"),
            format!("-DDRIVER_NU={up}_NU"),
        ];
        let src = l.dir.join(format!("{}.c", l.prefix));
        let plain = drivers.join(&l.prefix);
        let asan = drivers.join(format!("{}_asan", l.prefix));
        run(
            Command::new(compiler.path())
                .args(["-std=c99", "-O2", "-g"])
                .args(&defines)
                .arg("-I")
                .arg(&l.dir)
                .arg(&driver)
                .arg(&src)
                .arg("-o")
                .arg(&plain),
            &format!("driver of {}", l.name),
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
                .arg(&l.dir)
                .arg(&driver)
                .arg(&src)
                .arg("-o")
                .arg(&asan),
            &format!("ASan/UBSan driver of {}", l.name),
        );
        writeln!(
            driver_rows,
            "    Driver {{ name: {:?}, plain: {:?}, sanitized: {:?} }},",
            l.name,
            plain.display().to_string(),
            asan.display().to_string()
        )
        .unwrap();
    }

    // bindgen over every header.
    let mut wrapper = String::from("#include \"kernel_test.h\"\n");
    for l in &laws {
        writeln!(
            wrapper,
            "#include \"{}\"",
            l.dir.join(format!("{}.h", l.prefix)).display()
        )
        .unwrap();
    }
    let wrapper_path = out.join("wrapper.h");
    std::fs::write(&wrapper_path, wrapper).unwrap();
    let bindings = bindgen::Builder::default()
        .header(wrapper_path.display().to_string())
        .clang_arg(format!("-I{}", kernel_tests.display()))
        .allowlist_function(".*_eval(_coefficient)?|icgen_kernel_test_.*")
        .allowlist_type(".*_real")
        .allowlist_var(".*_(NX|NU|TREE_DEPTH|N_REGIONS|STATUS_[A-Z_]+)")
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
    for l in &laws {
        let module = l.dir.join(format!("{}.rs", l.prefix));
        let lib = nostd.join(format!("{}.rs", l.prefix));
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
                    "metadata",
                ])
                .arg("--crate-name")
                .arg(format!("law_{}", l.prefix))
                .arg("--out-dir")
                .arg(&nostd)
                .arg(&lib),
            &format!("no_std compile of the Rust module of {}", l.name),
        );
        writeln!(
            modules,
            "#[path = {:?}]\npub mod {};",
            module.display().to_string(),
            l.prefix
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
    reg += "];\n\n/// Per law: the external symbols its object file needs (`nm -u`, gcc -O2).\npub static UNDEFINED_SYMBOLS: &[(&str, &[&str])] = &[\n";
    reg += &undefined_rows;
    reg += "];\n\n/// Per law: the driver executables for the memory checkers.\npub static DRIVERS: &[Driver] = &[\n";
    reg += &driver_rows;
    reg += "];\n\n";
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
    std::fs::write(out.join("registry.rs"), reg).unwrap();

    // One #[test] per law, so that a failure names its law: `per_law_tests!(check)`
    // defines `fn <law>() { check(law("<law>")) }` for every generated law.
    let mut per_law = String::from(
        "/// One `#[test]` per generated law: `per_law_tests!(check)` calls\n\
         /// `check(icgen_equivalence::law(name))` in a test named after the law.\n\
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
    std::fs::write(out.join("per_law_tests.rs"), per_law).unwrap();
}
