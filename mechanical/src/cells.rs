//! Linked-cell grid (Allen & Tildesley §5.3): a box cut into `count[a]` cells
//! of width `size[a]` along each axis, from `origin`. The neighbour search
//! ([`crate::neighbour`]) and the scene generators (packings, clusters, the
//! overlap check) index particles by it.

use crate::Vec3;

/// Cells of one build: cell (i, j, k) covers origin + [i, i + 1) × size along x, …
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CellGrid {
    pub origin: Vec3,
    pub size: Vec3,
    pub count: [usize; 3],
}

impl CellGrid {
    /// Cell of `x`, each coordinate clamped into the grid.
    #[inline]
    pub fn coord(&self, x: &Vec3) -> [usize; 3] {
        std::array::from_fn(|a| self.clamped(a, ((x[a] - self.origin[a]) / self.size[a]).floor()))
    }

    /// Cell index along axis `a` of the coordinate `x`: wrapped into the grid
    /// when `wrap` (a periodic axis), else clamped into it.
    #[inline]
    pub fn axis_coord(&self, a: usize, x: f64, wrap: bool) -> usize {
        let k = ((x - self.origin[a]) / self.size[a]).floor();
        if wrap {
            let k = if k.is_finite() { k as i64 } else { 0 };
            k.rem_euclid(self.count[a] as i64) as usize
        } else {
            self.clamped(a, k)
        }
    }

    /// Cell of `x`, wrapped along the axes of `wrap` and clamped along the others.
    #[inline]
    pub fn coord_wrapped(&self, x: &[f64; 3], wrap: [bool; 3]) -> [usize; 3] {
        std::array::from_fn(|a| self.axis_coord(a, x[a], wrap[a]))
    }

    #[inline]
    fn clamped(&self, a: usize, k: f64) -> usize {
        (k.max(0.0) as usize).min(self.count[a] - 1)
    }

    /// Linear index of cell `c`, x fastest.
    #[inline]
    pub fn linear(&self, c: [usize; 3]) -> usize {
        c[0] + self.count[0] * (c[1] + self.count[1] * c[2])
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.count.iter().product()
    }

    /// The distinct cells within one cell of `c` along each axis (3 per axis,
    /// fewer where the grid is thinner), wrapping along the axes of `wrap`: z
    /// slowest, x fastest, each axis in the order of the offsets −1, 0, +1.
    pub fn neighbour_cells(&self, c: [usize; 3], wrap: [bool; 3], out: &mut Vec<usize>) {
        out.clear();
        let range = |a: usize| -> ([usize; 3], usize) {
            let n = self.count[a] as i64;
            let mut v = [0usize; 3];
            let mut len = 0;
            for d in [-1i64, 0, 1] {
                let k = c[a] as i64 + d;
                let k = if wrap[a] {
                    k.rem_euclid(n)
                } else if k < 0 || k >= n {
                    continue;
                } else {
                    k
                } as usize;
                if !v[..len].contains(&k) {
                    v[len] = k;
                    len += 1;
                }
            }
            (v, len)
        };
        let ((rx, nx), (ry, ny), (rz, nz)) = (range(0), range(1), range(2));
        for &z in &rz[..nz] {
            for &y in &ry[..ny] {
                for &x in &rx[..nx] {
                    out.push(self.linear([x, y, z]));
                }
            }
        }
    }
}

impl CellGrid {
    /// Calls `visit(cell, shift_code)` for the 27 cells around `c` (9 in a
    /// `planar` grid, which has one cell along y): z slowest, x fastest, each
    /// axis in the order −1, 0, +1. Off the grid, a periodic axis wraps and
    /// gives the image shift of [`crate::domain::Domain::image_shifts`]
    /// (code (s_x + 1) + 3 (s_y + 1) + 9 (s_z + 1)); a closed axis skips the cell.
    #[inline]
    pub fn for_each_stencil_cell(
        &self,
        c: [usize; 3],
        periodic: [bool; 3],
        planar: bool,
        mut visit: impl FnMut(usize, u8),
    ) {
        let stencil_y: &[isize] = if planar { &[0] } else { &[-1, 0, 1] };
        for &dz in &[-1isize, 0, 1] {
            for &dy in stencil_y {
                for &dx in &[-1isize, 0, 1] {
                    let mut cell = [0usize; 3];
                    let mut s = [0i32; 3];
                    let mut inside = true;
                    for (a, d) in [dx, dy, dz].into_iter().enumerate() {
                        let k = c[a] as isize + d;
                        let m = self.count[a] as isize;
                        if k < 0 || k >= m {
                            if !periodic[a] {
                                inside = false;
                                break;
                            }
                            s[a] = if k < 0 { -1 } else { 1 };
                            cell[a] = k.rem_euclid(m) as usize;
                        } else {
                            cell[a] = k as usize;
                        }
                    }
                    if inside {
                        let code = ((s[0] + 1) + 3 * (s[1] + 1) + 9 * (s[2] + 1)) as u8;
                        visit(self.linear(cell), code);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> CellGrid {
        CellGrid {
            origin: Vec3::zeros(),
            size: Vec3::new(1.0, 1.0, 1.0),
            count: [4, 1, 3],
        }
    }

    #[test]
    fn coordinates_clamp_or_wrap() {
        let g = grid();
        assert_eq!(g.coord(&Vec3::new(-0.5, 0.2, 7.0)), [0, 0, 2]);
        assert_eq!(
            g.coord_wrapped(&[-0.5, 0.2, 7.0], [true, false, true]),
            [3, 0, 1]
        );
        assert_eq!(g.linear([3, 0, 2]), 3 + 4 * 2);
        assert_eq!(g.cells(), 12);
    }

    #[test]
    fn neighbour_cells_are_distinct_and_wrap() {
        let g = grid();
        let mut out = Vec::new();
        g.neighbour_cells([0, 0, 0], [false; 3], &mut out);
        // x ∈ {0, 1}, z ∈ {0, 1}
        assert_eq!(out, vec![0, 1, 4, 5]);
        g.neighbour_cells([0, 0, 0], [true, true, false], &mut out);
        // x ∈ {3, 0, 1}, y ∈ {0} (one cell: its three offsets are one cell)
        assert_eq!(out, vec![3, 0, 1, 7, 4, 5]);
    }
}
