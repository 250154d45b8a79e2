//! A linked-cell list over the mechanics' [`CellGrid`], filled one particle
//! at a time (random sequential addition, clusters, the overlap check).

use grit_mechanical::Vec3;
use grit_mechanical::cells::CellGrid;

const EMPTY: u32 = u32::MAX;

/// Particles by cell: `head[c]` the last inserted in cell c, `next[id]` the one before it.
pub struct LinkedCells {
    grid: CellGrid,
    wrap: [bool; 3],
    head: Vec<u32>,
    next: Vec<u32>,
}

impl LinkedCells {
    /// A grid over [lower, upper] with cells no smaller than `min_cell` and at
    /// most about `max_cells` cells; axes of `wrap` wrap over their extent.
    pub fn new(
        lower: [f64; 3],
        upper: [f64; 3],
        wrap: [bool; 3],
        min_cell: f64,
        max_cells: usize,
    ) -> Self {
        let extent = [0, 1, 2].map(|a| (upper[a] - lower[a]).max(0.0));
        // A cell size that is not a finite positive number (radii near f64::MAX)
        // gives a single cell: slow but right.
        let mut c = if min_cell > 0.0 && min_cell.is_finite() {
            min_cell
        } else {
            f64::INFINITY
        };
        let counts = |c: f64| -> [usize; 3] {
            [0, 1, 2].map(|a| {
                let k = (extent[a] / c).floor();
                if k.is_finite() && k >= 1.0 {
                    (k as usize).min(1 << 20)
                } else {
                    1
                }
            })
        };
        let mut n = counts(c);
        while n[0].saturating_mul(n[1]).saturating_mul(n[2]) > max_cells.max(27) {
            c *= 1.25;
            n = counts(c);
        }
        // Non-periodic axes keep the cell size c (the last cell takes the rest);
        // periodic ones divide their period evenly.
        let size = [0, 1, 2].map(|a| {
            let c = if wrap[a] {
                (extent[a] / n[a] as f64).max(c)
            } else {
                c
            };
            if c.is_finite() { c } else { f64::MAX }
        });
        let grid = CellGrid {
            origin: Vec3::from(lower),
            size: Vec3::from(size),
            count: n,
        };
        LinkedCells {
            head: vec![EMPTY; grid.cells()],
            next: Vec::new(),
            grid,
            wrap,
        }
    }

    fn cell_of(&self, p: &[f64; 3]) -> [usize; 3] {
        self.grid.coord_wrapped(p, self.wrap)
    }

    pub fn insert(&mut self, id: u32, p: &[f64; 3]) {
        let cell = self.grid.linear(self.cell_of(p));
        if self.next.len() <= id as usize {
            self.next.resize(id as usize + 1, EMPTY);
        }
        self.next[id as usize] = self.head[cell];
        self.head[cell] = id;
    }

    /// The distinct cells around the cell of `p` (3 per axis, fewer where the grid is thin).
    pub fn neighbour_cells(&self, p: &[f64; 3], out: &mut Vec<usize>) {
        self.grid.neighbour_cells(self.cell_of(p), self.wrap, out);
    }

    /// Calls `f` with every particle of `cell`, the last inserted first;
    /// stops at the first `false` it returns.
    pub fn visit(&self, cell: usize, mut f: impl FnMut(u32) -> bool) -> bool {
        let mut id = self.head[cell];
        while id != EMPTY {
            if !f(id) {
                return false;
            }
            id = self.next[id as usize];
        }
        true
    }

    /// Calls `f` with every particle of `cell`, the last inserted first.
    pub fn for_each_in(&self, cell: usize, mut f: impl FnMut(u32)) {
        self.visit(cell, |id| {
            f(id);
            true
        });
    }
}
