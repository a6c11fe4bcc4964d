use std::time::Instant;
use icgen::sets::*;
use icgen::spec::load_problem;
use nalgebra::DMatrix;
fn main() {
    for f in ["../examples/ex2_2.toml", "../examples/ex2_4.toml", "../examples/ex5_1.toml"] {
    let p = load_problem(std::path::Path::new(f)).unwrap();
    let t = &p.tol;
    let model = ProblemSets::model_pairs(&p);
    let dist = ProblemSets::disturbance(&p).unwrap();
    let k = DMatrix::from_row_slice(1, 2, &[-0.3856, -1.0024]);
    let t0 = Instant::now();
    let xc = admissible_set(&p.x, &p.u, &k, t).unwrap();
    let closed: Vec<DMatrix<f64>> = model.iter().map(|(a, b)| a + b * &k).collect();
    let om = omega_max(&closed, &xc, dist.as_ref(), 100, t);
    println!("{f} omega_max {:?}", t0.elapsed());
    if let (Some(d), Ok(_)) = (&dist, &om) {
        let t0 = Instant::now();
        let z = minimal_rpi_outer(&closed, d, 60, t).unwrap();
        println!("mrpi {:?} steps {}", t0.elapsed(), z.steps);
        let t0 = Instant::now();
        let c = controlled_invariant_set(&model, &p.x, &p.u, dist.as_ref(), &om.unwrap().set, 7, t).unwrap();
        println!("c7 {:?} {}", t0.elapsed(), c.set.n_rows());
    }
    let t0 = Instant::now();
    let s = ProblemSets::compute(&p).unwrap();
    println!("all {:?} {:?}", t0.elapsed(), s.omega_s.map(|o| o.iterations));
    }
}
