#![allow(clippy::unwrap_used, clippy::print_stdout, missing_docs)]
use skyfront_trajectory::{Scenario, TrajectoryProblem};
use nalgebra::Point3;
fn main() {
    let s = Scenario::paper();
    let t = s.to_toml_string().unwrap();
    println!("{}", &t[..t.len().min(5000)]);
    let p = TrajectoryProblem::new(s).unwrap();
    let n = 15;
    let path: Vec<_> = (0..=n+1).map(|i| { let t = i as f64 / (n+1) as f64; Point3::new(100.0*t, 100.0*t, if i==0||i==n+1 {0.5} else {3.0}) }).collect();
    let e = p.evaluate_path(&path).unwrap();
    println!("{:?}\n{:?} feasible {} len {}", e.moments, e.aggregated_constraints, e.feasible, e.length);
    for c in e.constraints.violated() { println!("{:?}", c); }
}
