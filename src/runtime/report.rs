//! The per-cycle report: for each active fixture, its rows, how close its
//! constraints are to binding and the values of its own slacks.

use crate::optimizer::{PieceOffsets, Solution, Tableau};

/// One active fixture's share of the last cycle.
#[derive(Debug, Clone, Copy)]
pub struct FixtureReport<'a> {
    /// The fixture's name.
    pub name: &'a str,
    /// Where its rows and slacks sit in the tableau.
    pub offsets: PieceOffsets,
    tableau: &'a Tableau,
    solution: &'a Solution,
}

impl<'a> FixtureReport<'a> {
    pub(super) fn new(
        name: &'a str,
        offsets: PieceOffsets,
        tableau: &'a Tableau,
        solution: &'a Solution,
    ) -> Self {
        Self {
            name,
            offsets,
            tableau,
            solution,
        }
    }

    /// Margin of each inequality row, `b - Ax x - As s` (in the row's units; 0 is
    /// binding, negative is violated).
    pub fn margins(&self) -> impl Iterator<Item = f64> + 'a {
        let (t, sol) = (self.tableau, self.solution);
        let o = self.offsets;
        (o.inequality..o.inequality + o.size.inequality).map(move |i| {
            t.b[i] - t.ax.row(i).dot(&sol.x.transpose()) - t.as_.row(i).dot(&sol.s.transpose())
        })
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
