//! The per-cycle report: for each active fixture, its rows, its rooms in
//! physical units, how close its constraints are to binding and the values of
//! its own slacks.

use crate::optimizer::{PieceOffsets, Row, Solution, Tableau};

/// One active fixture's share of the last cycle.
#[derive(Debug, Clone, Copy)]
pub struct FixtureReport<'a> {
    /// The fixture's name.
    pub name: &'a str,
    /// Where its rows and slacks sit in the tableau.
    pub offsets: PieceOffsets,
    /// The factor between its right-hand sides and its rooms
    /// ([`Fixture::room_scale`](crate::fixture::Fixture::room_scale)).
    pub scale: f64,
    /// The unit of its rooms (`"m"`, `"rad"`, `"1"`).
    pub unit: &'static str,
    /// The smallest room of the joint bounds it wrote, in joint increments.
    bound_room: f64,
    /// The factor from the tableau's joint bounds to joint increments: the
    /// cycle time in velocity mode, 1 in position mode.
    step: f64,
    tableau: &'a Tableau,
    solution: &'a Solution,
}

impl<'a> FixtureReport<'a> {
    pub(super) fn new(
        name: &'a str,
        offsets: PieceOffsets,
        (scale, unit): (f64, &'static str),
        (bound_room, step): (f64, f64),
        tableau: &'a Tableau,
        solution: &'a Solution,
    ) -> Self {
        Self {
            name,
            offsets,
            scale: if scale > 0.0 { scale } else { 1.0 },
            unit,
            bound_room,
            step,
            tableau,
            solution,
        }
    }

    /// Room of each inequality row at the start of the cycle, `b / k`, in the
    /// row's physical unit ([`FixtureReport::unit`]; negative: the robot is
    /// outside by that much). Not scaled by the approach gain. An equality
    /// row `e' dq = f` has no room to spare: its room is `-|f| / k`, 0 when it
    /// holds and minus the distance to it otherwise (the depth the
    /// violations report). When the fixture wrote joint bounds, the smallest
    /// of their rooms follows its rows (`Ux_i` of `x_i <= Ux_i`, `-Lx_i` of
    /// `x_i >= Lx_i`, as it asked, tighter bounds of other fixtures or not).
    pub fn rooms(&self) -> impl Iterator<Item = f64> + 'a {
        let (t, o, k) = (self.tableau, self.offsets, self.scale);
        let rows = (o.inequality..o.inequality + o.size.inequality).map(move |i| t.b[i] / k);
        let equalities = (o.equality..o.equality + o.size.equality).map(move |j| -t.f[j].abs() / k);
        let bounds = self.bound_room.is_finite().then_some(self.bound_room / k);
        rows.chain(equalities).chain(bounds)
    }

    /// Margin of each inequality row after the step, `b - Ax x - As s`, as the
    /// optimizer sees it: scaled by the approach gain (0 is binding, negative
    /// is violated); then those of the joint bounds it wrote that are the
    /// tightest on their joints, `Ux_i - x_i` and `x_i - Lx_i` in joint
    /// increments.
    pub fn margins(&self) -> impl Iterator<Item = f64> + 'a {
        let (t, sol, step) = (self.tableau, self.solution, self.step);
        let o = self.offsets;
        let rows = (o.inequality..o.inequality + o.size.inequality).map(move |i| {
            t.b[i] - t.ax.row(i).dot(&sol.x.transpose()) - t.as_.row(i).dot(&sol.s.transpose())
        });
        let bounds = t.bounds_of(o.piece).map(move |(row, b)| match row {
            Row::Lower(i) => (b + sol.x[i]) * step,
            Row::Upper(i) => (b - sol.x[i]) * step,
            _ => b * step,
        });
        rows.chain(bounds)
    }

    /// Residual of each objective row, `Cx x - d`.
    pub fn residuals(&self) -> impl Iterator<Item = f64> + 'a {
        let (t, sol) = (self.tableau, self.solution);
        let o = self.offsets;
        (o.objective..o.objective + o.size.objective)
            .map(move |i| t.cx.row(i).dot(&sol.x.transpose()) - t.d[i])
    }

    /// Values of the fixture's own slacks.
    pub fn slacks(&self) -> &'a [f64] {
        &self.solution.s.as_slice()[self.offsets.slacks()]
    }

    /// Whether some constraint row binds (margin within `tolerance`).
    pub fn binding(&self, tolerance: f64) -> bool {
        self.margins().any(|m| m <= tolerance)
    }
}
