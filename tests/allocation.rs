//! After the first cycle, a cycle with unchanged sizes allocates nothing: fill
//! through the index protocol plus a dense solve.

use vfc::alloc_counter::{CountingAllocator, allocations};
use vfc::cli::bench::scenarios;
use vfc::optimizer::{BackendKind, ControlOptimizer};

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

#[test]
fn dense_cycles_allocate_nothing_after_the_first() {
    for scenario in scenarios::suite(50) {
        let mut opt = ControlOptimizer::new(scenario.n, BackendKind::Dense);
        scenario.instances[0].fill(&mut opt);
        assert!(opt.solve().status.is_optimal());
        let before = allocations();
        let mut optimal = 0;
        for inst in &scenario.instances {
            inst.fill(&mut opt);
            optimal += usize::from(opt.solve().status.is_optimal());
        }
        assert_eq!(allocations() - before, 0, "{} allocated", scenario.name);
        assert_eq!(optimal, scenario.instances.len(), "{}", scenario.name);
    }
}

#[test]
fn the_counter_sees_allocations() {
    let before = allocations();
    let v: Vec<u64> = (0..100).collect();
    assert!(allocations() > before);
    drop(v);
}

#[test]
fn a_size_change_reallocates_once_then_settles() {
    let small = scenarios::cisst7("a", 3, false, false, 1);
    let bigger = scenarios::cisst7("b", 3, true, true, 2);
    let mut opt = ControlOptimizer::new(7, BackendKind::Dense);
    small.instances[0].fill(&mut opt);
    opt.solve();
    bigger.instances[0].fill(&mut opt);
    opt.solve();
    let before = allocations();
    for inst in &bigger.instances {
        inst.fill(&mut opt);
        assert!(opt.solve().status.is_optimal());
    }
    assert_eq!(allocations() - before, 0);
}

#[test]
fn controller_cycles_allocate_nothing_after_the_first() {
    use vfc::cli::bench::{Workload, teleop::Teleop};
    let teleop = Teleop::new(50, 3);
    let mut runner = teleop.runner(BackendKind::Dense);
    assert!(runner.cycle(0).optimal);
    let before = allocations();
    for i in 0..50 {
        assert!(runner.cycle(i).optimal);
    }
    assert_eq!(
        allocations() - before,
        0,
        "registry update + controller cycle allocated"
    );
}
