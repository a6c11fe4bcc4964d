//! A plant and its diagonally rescaled copy (x' = T x, T not a power of two) get the same
//! law up to the scaling (issue 19): same region count, u'(T x) = u(x), and T x in the
//! copy's domain exactly when x is in the original's. Before icgen computed in normalised
//! units, Ex. 4.1 in units (1e3, 1e-4) failed with "vertex 4 of the controlled invariant
//! set … has no admissible input" and with (1e4, 1e-4) Ω_max "did not converge".

use icgen::control::ProblemLaw;
use icgen::sets::{ProblemSets, Silent};
use icgen::spec::parse_problem;
use icgen::testing::{example, SplitMix64};
use nalgebra::{DMatrix, DVector};
use toml::Value;

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().expect("a matrix is a list of rows");
    let r: Vec<Vec<f64>> = rows
        .iter()
        .map(|row| {
            row.as_array()
                .expect("a row is a list")
                .iter()
                .map(|x| x.as_float().or(x.as_integer().map(|i| i as f64)).unwrap())
                .collect()
        })
        .collect();
    DMatrix::from_fn(r.len(), r[0].len(), |i, j| r[i][j])
}

fn value(m: &DMatrix<f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| Value::Array((0..m.ncols()).map(|j| Value::Float(m[(i, j)])).collect()))
            .collect(),
    )
}

/// One matrix or a list of matrices (the model vertices), each mapped by `f`.
fn map_matrices(v: &Value, f: &dyn Fn(&DMatrix<f64>) -> DMatrix<f64>) -> Value {
    let is_list_of_matrices = v.as_array().unwrap()[0].as_array().unwrap()[0].is_array();
    if is_list_of_matrices {
        Value::Array(
            v.as_array()
                .unwrap()
                .iter()
                .map(|m| value(&f(&matrix(m))))
                .collect(),
        )
    } else {
        value(&f(&matrix(v)))
    }
}

fn scale_box(v: &mut Value, t: &[f64]) {
    for key in ["lower", "upper"] {
        let b = v
            .get_mut(key)
            .expect("box constraints")
            .as_array_mut()
            .unwrap();
        for (x, ti) in b.iter_mut().zip(t) {
            let f = x.as_float().or(x.as_integer().map(|i| i as f64)).unwrap();
            *x = Value::Float(f * ti);
        }
    }
}

/// The law.toml of `text` in the state units `x' = diag(t) x`.
fn rescaled(text: &str, t: &[f64]) -> String {
    let mut v: Value = toml::from_str(text).unwrap();
    let n = t.len();
    let tm = DMatrix::from_diagonal(&DVector::from_column_slice(t));
    let ti = DMatrix::from_diagonal(&DVector::from_iterator(n, t.iter().map(|x| 1.0 / x)));
    let plant = v.get_mut("plant").unwrap();
    let a = map_matrices(&plant["A"], &|a| &tm * a * &ti);
    let b = map_matrices(&plant["B"], &|b| &tm * b);
    plant["A"] = a;
    plant["B"] = b;
    let has_w = v["constraints"].get("w").is_some();
    if has_w {
        let d = match v["plant"].get("D") {
            Some(d) => &tm * matrix(d),
            None => tm.clone(),
        };
        v["plant"]
            .as_table_mut()
            .unwrap()
            .insert("D".into(), value(&d));
    }
    scale_box(&mut v["constraints"]["x"], t);
    let inner = v.get_mut("inner").unwrap();
    if let Some(g) = inner.get("gain") {
        inner["gain"] = value(&(matrix(g) * &ti));
    }
    if let Some(lqr) = inner.get_mut("lqr") {
        lqr["Q"] = value(&(&ti * matrix(&lqr["Q"]) * &ti));
    }
    if let Some(outer) = v.get_mut("outer") {
        if let Some(g) = outer.get("gain") {
            outer["gain"] = value(&(matrix(g) * &ti));
        }
    }
    // The [[ellipsoid]] designs: gains K T⁻¹, shapes T P T.
    if let Some(tables) = v.get_mut("ellipsoid").and_then(Value::as_array_mut) {
        for d in tables {
            for key in ["gain", "auxiliary_gain"] {
                if let Some(g) = d.get(key) {
                    d[key] = value(&(matrix(g) * &ti));
                }
            }
            if let Some(p) = d.get("P") {
                d["P"] = value(&(&tm * matrix(p) * &tm));
            }
        }
    }
    toml::to_string(&v).unwrap()
}

fn same_law_in_other_units(name: &str, t: &[f64]) {
    let text = std::fs::read_to_string(example(&format!("{name}.toml"))).unwrap();
    let copy = rescaled(&text, t);
    let law_of = |text: &str| {
        let p = parse_problem(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        let sets = ProblemSets::compute(&p, &Silent).unwrap_or_else(|e| panic!("{name}: {e}"));
        let law = ProblemLaw::compute(&p, &sets).unwrap_or_else(|e| panic!("{name}: {e}"));
        (p, law)
    };
    let (p, law) = law_of(&text);
    let (q, law_q) = law_of(&copy);
    let (e, e_q) = (law.explicit.unwrap(), law_q.explicit.unwrap());
    assert!(law.certificate.unwrap().holds(), "{name}");
    assert!(
        law_q.certificate.unwrap().holds(),
        "{name} in units {t:?} is not certified"
    );
    assert_eq!(e.regions.len(), e_q.regions.len(), "{name}: region counts");
    let tv = DVector::from_column_slice(t);
    let mut rng = SplitMix64::new(19);
    let lo: Vec<f64> = (0..p.nx())
        .map(|j| {
            e.regions
                .iter()
                .flat_map(|r| &r.vertices)
                .map(|v| v[j])
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let hi: Vec<f64> = (0..p.nx())
        .map(|j| {
            e.regions
                .iter()
                .flat_map(|r| &r.vertices)
                .map(|v| v[j])
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .collect();
    let mut checked = 0;
    while checked < 2000 {
        let x = DVector::from_fn(p.nx(), |j, _| rng.range(lo[j], hi[j]));
        let Some(u) = e.eval(&x, &p.tol) else {
            continue;
        };
        let xq = x.component_mul(&tv);
        let uq = e_q
            .eval(&xq, &q.tol)
            .unwrap_or_else(|| panic!("{name}: T x = {xq} is outside the copy's domain"));
        let d = (&u.u - &uq.u).amax();
        assert!(
            d <= 1e-6 * (1.0 + u.u.amax()),
            "{name}: u(x) = {} but u'(T x) = {} at x = {x}",
            u.u,
            uq.u
        );
        checked += 1;
    }
}

#[test]
fn example_4_1_in_other_units() {
    same_law_in_other_units("ex4_1", &[1e3, 1e-4]);
    same_law_in_other_units("ex4_1", &[1e4, 1e-4]);
}

#[test]
fn saturated_laws_in_other_units() {
    same_law_in_other_units("ex5_2", &[3e-4, 7e3]);
    same_law_in_other_units("ex2_4", &[1e-3, 1e2]);
}

#[test]
fn cstr_in_other_units() {
    // The CSTR already mixes 0.5 against 20; make it 0.5e-3 against 2e5.
    same_law_in_other_units("cstr", &[1e-3, 1e4]);
}
