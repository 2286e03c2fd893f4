//! After the first cycle, a cycle with unchanged sizes allocates nothing: fill
//! through the index protocol plus a dense solve.

use vfc::alloc_counter::allocations;
use vfc::optimizer::{BackendKind, ControlOptimizer};
use vfc_cli::bench::scenarios;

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
    let small = scenarios::cisst7("a", 3, (false, false, true), 1);
    let bigger = scenarios::cisst7("b", 3, (true, true, false), 2);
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
    use vfc_cli::bench::{Workload, teleop::Teleop};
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

use crate::common;

#[test]
fn cycles_of_fixtures_loaded_from_vf_files_allocate_nothing() {
    use common::chain;
    use vfc::runtime::Controller;
    let dir = std::path::Path::new(crate::ROOT).join("fixtures/vf");
    for file in [
        "teleop.vf",
        "cooperative.vf",
        "rcm.vf",
        "workspace.vf",
        "shared_slack.vf",
    ] {
        let (mut reg, arm, tip, mut q) = chain::examples_registry();
        let mut ctl = Controller::new(chain::N, BackendKind::Dense);
        ctl.load_file(dir.join(file), &reg)
            .unwrap_or_else(|e| panic!("{e}"));
        // The test's own kinematics allocate; only the cycle is counted.
        let mut in_cycles = 0;
        for k in 0..53 {
            let before = allocations();
            let sol = ctl
                .cycle(&reg)
                .unwrap_or_else(|e| panic!("{file}, cycle {k}: {e}"));
            let after = allocations();
            if k >= 3 {
                in_cycles += after - before;
            }
            for (qi, dq) in q.iter_mut().zip(sol.x.iter()) {
                *qi += dq;
            }
            chain::set_q(&mut reg, arm, tip, &q);
        }
        assert_eq!(in_cycles, 0, "{file}: a cycle allocated");

        // A refused cycle (NaN in the Jacobian) holds still without allocating.
        reg.frame_mut(tip).jacobian[(2, 3)] = f64::NAN;
        let before = allocations();
        let refused = ctl.cycle(&reg).is_err();
        assert_eq!(
            allocations() - before,
            0,
            "{file}: a refused cycle allocated"
        );
        assert!(refused, "{file}: the NaN state was accepted");
        let sol = ctl.optimizer().solution();
        assert_eq!(sol.status, vfc::optimizer::Status::Refused, "{file}");
        assert!(sol.x.iter().all(|v| *v == 0.0), "{file}: not holding still");
    }
}

/// A one-row objective that counts its drops.
#[derive(Debug)]
struct Counted(std::sync::Arc<std::sync::atomic::AtomicUsize>);

impl Drop for Counted {
    fn drop(&mut self) {
        self.0.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    }
}

impl vfc::fixture::Fixture for Counted {
    fn reservation(&self, _: &vfc::fixture::Context<'_>) -> vfc::optimizer::Reservation {
        vfc::optimizer::Reservation::new(1, 0, 0, 0)
    }
    fn fill(&self, _: &vfc::fixture::Context<'_>, piece: &mut vfc::optimizer::Piece<'_>) {
        piece.cx()[(0, 0)] = 1.0;
        piece.d()[0] = 0.01;
    }
}

#[test]
fn applying_commands_frees_nothing_on_the_control_thread() {
    use std::sync::{Arc, atomic::AtomicUsize, atomic::Ordering::SeqCst};
    use vfc::alloc_counter::deallocations;
    use vfc::runtime::{Command, Controller};
    let (reg, ..) = common::chain::registry();
    let dropped = Arc::new(AtomicUsize::new(0));
    let fixture = || Box::new(Counted(dropped.clone()));
    let mut ctl = Controller::new(common::chain::N, BackendKind::Dense);
    let a = ctl.add("a", fixture(), true).unwrap();
    let b = ctl.add("b", fixture(), true).unwrap();
    ctl.cycle(&reg).unwrap();
    let sender = ctl.sender();

    // Prepared on the sending side; the sizes stay those of the last cycle.
    let (c, add) = sender.prepare_add("c", fixture(), true);
    let batch = vec![Command::Update(a, fixture()), Command::Remove(b), add];
    sender.send(Command::Batch(batch)).unwrap();
    let (allocated, freed) = (allocations(), deallocations());
    assert!(ctl.cycle(&reg).unwrap().status.is_optimal());
    assert_eq!((allocations() - allocated, deallocations() - freed), (0, 0));
    assert_eq!(
        dropped.load(SeqCst),
        0,
        "a fixture was dropped in the cycle"
    );
    assert!(ctl.id("b").is_none() && ctl.id("c") == Some(c));
    // The sender's next call drops what the cycle handed back: the old `a`, `b`.
    sender.reclaim();
    assert_eq!(dropped.load(SeqCst), 2);

    let entry = |name: &str| -> (Arc<str>, Box<dyn vfc::fixture::Fixture>, bool) {
        (name.into(), fixture(), true)
    };
    let set = vec![entry("d"), entry("e")];
    sender.send(Command::Replace(set)).unwrap();
    let (allocated, freed) = (allocations(), deallocations());
    ctl.cycle(&reg).unwrap();
    assert_eq!((allocations() - allocated, deallocations() - freed), (0, 0));
    assert_eq!(dropped.load(SeqCst), 2);
    sender.reclaim();
    assert_eq!(dropped.load(SeqCst), 4, "the replaced `a` and `c`");
    drop(ctl);
    assert_eq!(dropped.load(SeqCst), 6);
}

/// Recovering cycles (a floor far above the tip under step limits) and a set
/// in four priority levels allocate nothing once their stages are built.
#[test]
fn recovering_and_multi_level_cycles_allocate_nothing() {
    use common::chain;
    use vfc::optimizer::Status;
    use vfc::runtime::Controller;
    let sets = [
        "uses frame tip, goal;\n\
         objective follow_goal { follow tip -> goal; }\n\
         constraint floor { plane tip normal (0, 0, 1) through (0, 0, FLOOR); }\n\
         constraint limits { joint_limits all step lower -1 mrad upper 1 mrad; }\n",
        "uses frame tip, goal;\n\
         objective follow_goal { follow tip -> goal; rows translation; priority 3; }\n\
         objective home { posture all reference (0, 0, 0, 0, 0, 0, 0) deg; priority 4; }\n\
         constraint floor { plane tip normal (0, 0, 1) through (0, 0, FLOOR); soft cost 10 limit 1 mm; }\n\
         constraint limits { joint_limits all step lower -1 mrad upper 1 mrad; }\n",
    ];
    for (i, text) in sets.iter().enumerate() {
        let (mut reg, arm, tip, goal) = chain::registry();
        let mut q = vec![0.1, 0.5, -0.2, -1.2, 0.3, 1.0, 0.2];
        chain::set_q(&mut reg, arm, tip, &q);
        let z = reg.frame(tip).pose.translation.vector.z;
        let mut goal_pose = reg.frame(tip).pose;
        goal_pose.translation.vector += nalgebra::Vector3::new(0.03, 0.01, -0.02);
        reg.frame_mut(goal).pose = goal_pose;
        let text = text.replace("FLOOR", &format!("{}", z + 0.05));
        let mut ctl = Controller::new(chain::N, BackendKind::Dense);
        ctl.load_str("levels.vf", &text, &reg)
            .unwrap_or_else(|e| panic!("{e}"));
        let (mut in_cycles, mut recovering) = (0, 0);
        for k in 0..40 {
            let before = allocations();
            let sol = ctl.cycle(&reg).unwrap();
            let after = allocations();
            if k >= 1 {
                in_cycles += after - before;
            }
            recovering += usize::from(sol.status == Status::Recovering);
            assert!(
                sol.status.has_step(),
                "set {i}, cycle {k}: {:?}",
                sol.status
            );
            for (qi, dq) in q.iter_mut().zip(sol.x.iter()) {
                *qi += dq;
            }
            chain::set_q(&mut reg, arm, tip, &q);
        }
        assert!(
            recovering > 30 || i == 1,
            "set {i}: {recovering} recovering cycles"
        );
        assert_eq!(in_cycles, 0, "set {i}: a cycle allocated");
    }
}
