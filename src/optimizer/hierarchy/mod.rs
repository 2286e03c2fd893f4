//! The lexicographic solve over priority levels (see
//! [`priority`](super::priority) for the problem), as a sequence of
//! single-level stages solved by the tableau's backend kind.
//!
//! Level by level, most important first:
//!
//! 1. a level with costs is first optimised with its hard rows unrelaxed; when
//!    that is feasible it is the level's answer;
//! 2. otherwise its relax stage finds the least-squares violation `w*` of its
//!    hard rows that the levels above allow, and the rows are relaxed by it:
//!    `A z <= b + w*`; the relaxed set is exactly the set of minimal
//!    violation, so no later level can undo it;
//! 3. a level with costs is then optimised, and its cost rows are held at their
//!    optimum `C z = C z*` in every later stage.
//!
//! A level with hard rows only, followed by another level with hard rows, is
//! not solved on its own: the next level's stages hold its rows unrelaxed, and
//! only when one of them is infeasible is the skipped level relaxed first. In
//! the usual case (hardware limits that can hold) this saves a stage.
//!
//! Every stage is feasible by construction except through that skipped level.
//! A stage found infeasible anyway (rounding at a degenerate vertex) leaves
//! the last answer standing for its level; any other failure (iteration cap,
//! numerical trouble) ends in hold-still.

mod stage;

pub use stage::Pass;

use super::backend::Backend;
use super::status::{Infeasibility, Row, Solution, Status};
use super::tableau::Tableau;
use stage::{Kept, Stage, residual, row_dot, zeroed};

/// A relaxation below `ROUNDING * (1 + |b|)` is rounding: the row is kept
/// unrelaxed.
const ROUNDING: f64 = 1e-13;

/// A relaxation below `DAMPED * (1 + |b|)` is kept (later stages stay
/// feasible) but not reported as a conflict: the relax stage's damping
/// (`lambda ||z||^2`, see [`damping`](super::damping)) leaves violations of
/// about `1e-9 |z|` where none is needed.
const DAMPED: f64 = 1e-7;

/// The stages of every level and what they keep between levels.
#[derive(Debug, Default)]
pub(super) struct Hierarchy {
    /// The relax and optimise stages of each level, built when the tableau's
    /// structure changes; stages beyond `2 * levels` are spare, kept with
    /// their memory for a structure with more levels.
    stages: Vec<Stage>,
    kept: Kept,
    /// Structure generation of the tableau the stages were built for.
    generation: u64,
}

/// One stage of the last hierarchical solve: a single-level problem of the
/// form of the tableau, and its solution (see [`priority`](super::priority)).
#[derive(Debug, Clone, Copy)]
pub struct StageView<'a> {
    /// Relax (least-squares violation of the level's hard rows) or optimise
    /// (the level's costs).
    pub pass: Pass,
    /// The level.
    pub level: u8,
    /// The stage's problem: in a relax stage the violations are the slacks
    /// after the tableau's own; each kept cost row of a higher level is a
    /// band of two inequality rows, `|C_i z - v_i| <= e`, after the tableau's.
    pub tableau: &'a Tableau,
    /// Its solution.
    pub solution: &'a Solution,
}

/// How the hierarchy treats a level whose hard rows cannot hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Conflicts {
    /// Relax it by its least-squares violation and go on ([`Status::Recovering`]).
    Recover,
    /// Stop with [`Status::Infeasible`] and the hold-still command.
    HoldStill,
}

/// A stage outcome that ends the solve.
enum Stop {
    /// A stage that holds rows unrelaxed is infeasible.
    Infeasible(usize),
    /// Any other status of stage `usize`.
    Failed(usize),
}

impl Hierarchy {
    /// Builds the stages for `t`'s structure when it changed; the stages and
    /// their backends are reused, so a structure whose sizes were seen before
    /// allocates nothing.
    pub(super) fn prepare(&mut self, t: &Tableau, spawn: &dyn Fn() -> Box<dyn Backend>) {
        if self.generation == t.generation() && !self.stages.is_empty() {
            return;
        }
        let levels = t.levels();
        let mut index = 0;
        for &level in &levels.distinct {
            for pass in [Pass::Relax, Pass::Optimise] {
                if index == self.stages.len() {
                    self.stages.push(Stage::new(spawn()));
                }
                self.stages[index].build(pass, level, t, levels);
                index += 1;
            }
        }
        let r = t.dims().rows;
        zeroed(&mut self.kept.inequality, r.inequality);
        zeroed(&mut self.kept.equality, r.equality);
        zeroed(&mut self.kept.objective, r.objective);
        zeroed(&mut self.kept.slack_cost, r.slack_cost);
        self.generation = t.generation();
    }

    /// Solves the levels of `t` into `out`, which is sized for `t`.
    pub(super) fn solve(&mut self, t: &Tableau, conflicts: Conflicts, out: &mut Solution) {
        for v in [
            &mut self.kept.inequality,
            &mut self.kept.equality,
            &mut self.kept.objective,
            &mut self.kept.slack_cost,
        ] {
            v.fill(0.0);
        }
        out.iterations = 0;
        let levels = t.levels();
        let count = levels.distinct.len();
        let mut skipped: Option<usize> = None;
        // The stage whose solution answers the levels done so far.
        let mut last: Option<usize> = None;
        let mut k = 0;
        while k < count {
            let level = levels.distinct[k];
            let (hard, costs) = (levels.has_hard(level), levels.has_costs(level));
            let next_hard = levels
                .distinct
                .get(k + 1)
                .is_some_and(|&l| levels.has_hard(l));
            if hard && !costs && next_hard && skipped.is_none() {
                skipped = Some(k);
                k += 1;
                continue;
            }
            match self.level(t, k, hard, costs, conflicts, out) {
                Ok(stage) => {
                    last = Some(stage);
                    skipped = None;
                    k += 1;
                }
                Err(Stop::Infeasible(_)) if conflicts == Conflicts::HoldStill => {
                    return self.stop(Stop::Infeasible(2 * k + 1), t, out);
                }
                Err(Stop::Infeasible(_)) if skipped.is_some() => {
                    // The skipped level's rows, held unrelaxed, are what cannot
                    // hold: relax it, then retry this level.
                    let s = skipped.take().unwrap_or(k);
                    match self.relax(t, s, out) {
                        Ok(stage) => last = Some(stage),
                        Err(stop) => return self.stop(stop, t, out),
                    }
                    // This level's stages so far were tried with those rows
                    // unrelaxed; they are solved again.
                    self.stages[2 * k].ran = false;
                    self.stages[2 * k + 1].ran = false;
                }
                Err(Stop::Infeasible(index)) => {
                    // A stage that is feasible by construction (the last
                    // answer satisfies it) was found infeasible to rounding,
                    // at a degenerate vertex. The last answer stands for this
                    // level: its rows are relaxed by what it leaves, and its
                    // costs are kept where that answer has them.
                    let Some(good) = last else {
                        return self.stop(Stop::Infeasible(index), t, out);
                    };
                    self.relax_at(t, level, good);
                    self.keep(t, level, good);
                    k += 1;
                }
                Err(stop) => return self.stop(stop, t, out),
            }
        }
        let Some(last) = last else {
            out.hold_still(Status::Empty);
            return;
        };
        self.finish(t, last, out);
    }

    /// Marks every stage as not run (a new solve starts).
    pub(super) fn forget(&mut self) {
        self.stages.iter_mut().for_each(|s| s.ran = false);
    }

    /// The stages the last solve ran, most important level first, each
    /// relax stage before the optimise stage of its level.
    pub(super) fn ran(&self) -> impl Iterator<Item = StageView<'_>> {
        self.stages.iter().filter(|s| s.ran).map(|s| StageView {
            pass: s.pass,
            level: s.level,
            tableau: &s.tableau,
            solution: &s.solution,
        })
    }

    /// The stages of level `k`; the index of the stage whose solution is the
    /// level's answer. An infeasible optimise stage after the relax stage
    /// (rounding at a degenerate vertex: the relax answer satisfies it) leaves
    /// the relax answer as the level's, its costs unoptimised in this cycle.
    fn level(
        &mut self,
        t: &Tableau,
        k: usize,
        hard: bool,
        costs: bool,
        conflicts: Conflicts,
        out: &mut Solution,
    ) -> Result<usize, Stop> {
        let level = t.levels().distinct[k];
        let optimise = 2 * k + 1;
        if costs || conflicts == Conflicts::HoldStill {
            match self.run(t, optimise, out) {
                Ok(()) => {
                    self.keep(t, level, optimise);
                    return Ok(optimise);
                }
                Err(Stop::Infeasible(_)) if hard && conflicts == Conflicts::Recover => {}
                Err(stop) => return Err(stop),
            }
        }
        let relax = self.relax(t, k, out)?;
        if !costs {
            return Ok(relax);
        }
        let answer = match self.run(t, optimise, out) {
            Ok(()) => optimise,
            Err(Stop::Infeasible(_)) => relax,
            Err(stop) => return Err(stop),
        };
        self.keep(t, level, answer);
        Ok(answer)
    }

    /// The relax stage of level `k`: records the relaxations of its rows.
    fn relax(&mut self, t: &Tableau, k: usize, out: &mut Solution) -> Result<usize, Stop> {
        let index = 2 * k;
        self.run(t, index, out)?;
        self.relax_at(t, t.levels().distinct[k], index);
        Ok(index)
    }

    /// Relaxes the hard rows of `level` by what stage `index`'s solution
    /// leaves of them (the least-squares violation, for its relax stage).
    fn relax_at(&mut self, t: &Tableau, level: u8, index: usize) {
        let stage = &self.stages[index];
        let ns = t.dims().ns();
        let (x, s) = (
            stage.solution.x.as_slice(),
            &stage.solution.s.as_slice()[..ns],
        );
        let levels = t.levels();
        for (i, &l) in levels.inequality.iter().enumerate() {
            if l == level {
                let r = residual(t, x, s, Row::Inequality(i));
                self.kept.inequality[i] = if r > ROUNDING * (1.0 + t.b[i].abs()) {
                    r
                } else {
                    0.0
                };
            }
        }
        for (i, &l) in levels.equality.iter().enumerate() {
            if l == level {
                let r = residual(t, x, s, Row::Equality(i));
                self.kept.equality[i] = if r.abs() > ROUNDING * (1.0 + t.f[i].abs()) {
                    r
                } else {
                    0.0
                };
            }
        }
    }

    /// Solves stage `index`; its status when that is not optimal.
    fn run(&mut self, t: &Tableau, index: usize, out: &mut Solution) -> Result<(), Stop> {
        let stage = &mut self.stages[index];
        let status = stage.solve(t, t.levels(), &self.kept).status;
        out.iterations += stage.solution.iterations;
        match status {
            Status::Optimal => Ok(()),
            Status::Infeasible(_) => Err(Stop::Infeasible(index)),
            _ => Err(Stop::Failed(index)),
        }
    }

    /// Holds the costs of `level` at their values in stage `index`'s solution
    /// (its optimum, for its optimise stage).
    fn keep(&mut self, t: &Tableau, level: u8, index: usize) {
        let stage = &self.stages[index];
        let levels = t.levels();
        let ns = t.dims().ns();
        let (x, s) = (
            stage.solution.x.as_slice(),
            &stage.solution.s.as_slice()[..ns],
        );
        for (i, &l) in levels.objective.iter().enumerate() {
            if l == level {
                self.kept.objective[i] = row_dot(&t.cx, i, x);
            }
        }
        for (i, &l) in levels.slack_cost.iter().enumerate() {
            if l == level {
                self.kept.slack_cost[i] = row_dot(&t.cs, i, s);
            }
        }
    }

    /// The answer of stage `last`, with the relaxed rows as the conflict.
    fn finish(&mut self, t: &Tableau, last: usize, out: &mut Solution) {
        let stage = &self.stages[last];
        let ns = t.dims().ns();
        out.x.copy_from(&stage.solution.x);
        out.s.copy_from(&stage.solution.s.rows(0, ns));
        let m = &mut out.multipliers;
        m.inequality.fill(0.0);
        m.equality.fill(0.0);
        for (row, &i) in stage.inequality.iter().enumerate() {
            m.inequality[i] = stage.solution.multipliers.inequality[row];
        }
        for (row, &i) in stage.equality.iter().enumerate() {
            m.equality[i] = stage.solution.multipliers.equality[row];
        }
        m.slack_lower
            .copy_from(&stage.solution.multipliers.slack_lower.rows(0, ns));
        m.slack_upper
            .copy_from(&stage.solution.multipliers.slack_upper.rows(0, ns));
        m.lower.copy_from(&stage.solution.multipliers.lower);
        m.upper.copy_from(&stage.solution.multipliers.upper);
        out.conflict.clear();
        for (i, r) in self.kept.inequality.iter().enumerate() {
            if *r > DAMPED * (1.0 + t.b[i].abs()) {
                out.conflict.push(Row::Inequality(i));
            }
        }
        for (i, r) in self.kept.equality.iter().enumerate() {
            if r.abs() > DAMPED * (1.0 + t.f[i].abs()) {
                out.conflict.push(Row::Equality(i));
            }
        }
        out.status = if out.conflict.is_empty() {
            Status::Optimal
        } else {
            Status::Recovering
        };
    }

    /// Ends the solve on `stop` with the hold-still command; an infeasible
    /// stage's conflict is given in the tableau's rows.
    fn stop(&mut self, stop: Stop, t: &Tableau, out: &mut Solution) {
        let ns = t.dims().ns();
        match stop {
            Stop::Infeasible(index) => {
                let stage = &self.stages[index];
                out.conflict.clear();
                out.conflict.extend(
                    stage
                        .solution
                        .conflict
                        .iter()
                        .filter_map(|&r| stage.tableau_row(r, ns)),
                );
                let kind = Infeasibility::of_rows(&out.conflict);
                out.hold_still(Status::Infeasible(kind));
            }
            Stop::Failed(index) => {
                let status = self.stages[index].solution.status;
                out.conflict.clear();
                out.hold_still(status);
            }
        }
    }
}
