//! Runs one `vfc bench` scenario's dense cycles a fixed number of passes, for
//! instruction counts that do not depend on the clock:
//!
//! ```text
//! cargo build --release -p vfc-cli --example cycles
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/cycles large 3
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/cycles large 13
//! ```
//!
//! The difference of the two totals over 10 passes of the scenario's instances
//! is the cost of one cycle (fill + solve), set-up excluded.

use vfc::optimizer::BackendKind;
use vfc_cli::bench;

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(name), Some(passes)) = (args.next(), args.next()) else {
        eprintln!("usage: cycles SCENARIO PASSES");
        std::process::exit(2);
    };
    let passes: usize = passes.parse().unwrap_or(1);
    let suite = bench::suite(1000);
    let Some(workload) = suite.iter().find(|w| w.name() == name) else {
        let names: Vec<_> = suite.iter().map(|w| w.name()).collect();
        eprintln!("no scenario `{name}`; there are {}", names.join(", "));
        std::process::exit(2);
    };
    let mut runner = workload.runner(BackendKind::Dense);
    let mut optimal = 0;
    for _ in 0..passes {
        for i in 0..workload.instances() {
            optimal += usize::from(runner.cycle(i).optimal);
        }
    }
    println!(
        "{name}: {optimal} optimal of {}",
        passes * workload.instances()
    );
}
