use std::time::Instant;
use vfc::cli::bench::scenarios;
use vfc::optimizer::dense::{DenseSettings, DenseSolver};
use vfc::optimizer::ControlOptimizer;
fn main() {
    let only = std::env::args().nth(1).unwrap_or_default();
    for s in scenarios::suite(200).into_iter().filter(|s| s.name == only || only.is_empty()) {
        for cap in [None] {
            let mut opt = ControlOptimizer::with_backend(s.n, Box::new(DenseSolver::new(DenseSettings { max_iterations: cap, ..Default::default() })));
            let mut it = 0;
            for inst in &s.instances { inst.fill(&mut opt); opt.solve(); }
            let t0 = Instant::now();
            for _ in 0..(if only.is_empty() {5} else {500}) { for inst in &s.instances { inst.fill(&mut opt); it += opt.solve().iterations; } }
            let us = t0.elapsed().as_secs_f64() * 1e6 / 1000.0 / (if only.is_empty() {1.0} else {100.0});
            let t1 = Instant::now();
            for _ in 0..100 { for inst in &s.instances { inst.fill(&mut opt); } }
            let fill = t1.elapsed().as_secs_f64() * 1e6 / 100.0 / s.instances.len() as f64;
            println!("fill {fill:.3} us");
            println!("{:14} cap {:?} mean {:.2} us iters {:.1}", s.name, cap, us, it as f64 / 1000.0 / (if only.is_empty() {1.0} else {100.0}));
        }
    }
}
#[allow(dead_code)]
fn fill_only() {}
