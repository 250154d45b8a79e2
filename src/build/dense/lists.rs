//! The cells and pair lists of the dense packing: the particles sorted by
//! cell, each pair of neighbouring cells visited once.

use grit_mechanical::Vec3;
use grit_mechanical::cells::CellGrid;

use crate::build::packing::spec::PackingSpec;
use crate::build::periodic::Periodicity;

/// Cells over the packing box, with each cell's distinct neighbour cells and
/// the fixed particles that can reach into it.
pub(super) struct Cells {
    pub grid: CellGrid,
    wrap: [bool; 3],
    /// CSR: cell c, then its distinct neighbours of higher index, are
    /// `nb[nb_start[c]..nb_start[c + 1]]` (each pair of cells visited once).
    nb_start: Vec<u32>,
    nb: Vec<u32>,
    /// CSR: fixed particles that can touch a centre in cell c.
    fx_start: Vec<u32>,
    fx: Vec<u32>,
}

impl Cells {
    /// Cells at least `reach` wide over the packing box (over the period on
    /// the axes that wrap), at most about 2 n + 64 of them.
    pub fn new(spec: &PackingSpec, per: &Periodicity, reach: f64, n: usize) -> Self {
        let mut lower = spec.lower;
        let mut upper = spec.upper;
        for a in 0..3 {
            if spec.wrap[a] {
                lower[a] = per.lower[a];
                upper[a] = per.upper[a];
            }
        }
        let mut width = [1.0; 3];
        let mut ncell = [1usize; 3];
        let max_cells = (2 * n + 64) as f64;
        let mut c = reach;
        loop {
            for &a in spec.axes() {
                let extent = upper[a] - lower[a];
                let k = (extent / c).floor();
                ncell[a] = if k.is_finite() && k >= 1.0 {
                    (k as usize).min(1 << 20)
                } else {
                    1
                };
                width[a] = extent / ncell[a] as f64;
            }
            if (ncell[0] * ncell[1] * ncell[2]) as f64 <= max_cells {
                break;
            }
            c *= 1.25;
        }
        if spec.two_d {
            ncell[1] = 1;
            width[1] = f64::MAX;
        }
        let grid = CellGrid {
            origin: Vec3::from(lower),
            size: Vec3::from(width),
            count: ncell,
        };
        let total = grid.cells();
        let mut cells = Cells {
            grid,
            wrap: spec.wrap,
            nb_start: Vec::with_capacity(total + 1),
            nb: Vec::with_capacity(total * if spec.two_d { 5 } else { 14 }),
            fx_start: Vec::new(),
            fx: Vec::new(),
        };
        let mut around = Vec::with_capacity(27);
        for z in 0..ncell[2] {
            for y in 0..ncell[1] {
                for x in 0..ncell[0] {
                    let me = cells.grid.linear([x, y, z]);
                    cells
                        .grid
                        .neighbour_cells([x, y, z], spec.wrap, &mut around);
                    cells.nb_start.push(cells.nb.len() as u32);
                    cells.nb.push(me as u32);
                    cells
                        .nb
                        .extend(around.iter().filter(|&&c2| c2 > me).map(|&c2| c2 as u32));
                }
            }
        }
        cells.nb_start.push(cells.nb.len() as u32);
        cells
    }

    fn index(&self, p: &[f64; 3]) -> usize {
        self.grid.linear(self.grid.coord_wrapped(p, self.wrap))
    }

    /// Lists each of `fixed` (centre, radius) in every cell whose centres it
    /// can reach: within (r + r_max)(1 + margin) + skin × r_max.
    pub fn list_fixed(
        &mut self,
        spec: &PackingSpec,
        per: &Periodicity,
        fixed: &[([f64; 3], f64)],
        r_max: f64,
        (margin, skin): (f64, f64),
    ) {
        if fixed.is_empty() {
            return;
        }
        let total = self.grid.cells();
        let (lower, width, ncell) = (self.grid.origin, self.grid.size, self.grid.count);
        let upper = cells_upper(spec, per);
        let mut per_cell: Vec<Vec<u32>> = vec![Vec::new(); total];
        for (f, (p, r)) in fixed.iter().enumerate() {
            let reach = (r + r_max) * (1.0 + margin) + skin * r_max;
            let mut ranges: [Vec<usize>; 3] = [vec![0], vec![0], vec![0]];
            for &a in spec.axes() {
                let m = ncell[a];
                let mut v: Vec<usize> = Vec::new();
                let period = per.upper[a] - per.lower[a];
                let shifts: &[f64] = if per.periodic[a] && !spec.wrap[a] {
                    &[-1.0, 0.0, 1.0]
                } else {
                    &[0.0]
                };
                for &s in shifts {
                    let x = p[a] + s * period;
                    let (lo, hi) = (x - reach, x + reach);
                    if spec.wrap[a] {
                        let span = ((hi - lo) / width[a]).ceil() as i64 + 1;
                        if span >= m as i64 {
                            v.extend(0..m);
                        } else {
                            let k0 = ((lo - lower[a]) / width[a]).floor() as i64;
                            v.extend((k0..=k0 + span).map(|k| k.rem_euclid(m as i64) as usize));
                        }
                    } else {
                        if hi < lower[a] || lo > upper[a] {
                            continue;
                        }
                        let k0 = self.grid.axis_coord(a, lo, false);
                        let k1 = self.grid.axis_coord(a, hi, false);
                        v.extend(k0..=k1);
                    }
                }
                v.sort_unstable();
                v.dedup();
                ranges[a] = v;
            }
            for &z in &ranges[2] {
                for &y in &ranges[1] {
                    for &x in &ranges[0] {
                        per_cell[self.grid.linear([x, y, z])].push(f as u32);
                    }
                }
            }
        }
        for list in &per_cell {
            self.fx_start.push(self.fx.len() as u32);
            self.fx.extend_from_slice(list);
        }
        self.fx_start.push(self.fx.len() as u32);
    }
}

/// The particles of a relaxation, sorted by cell (with their ids), and the
/// pair lists of the last build.
pub(super) struct Lists {
    pub p: Vec<[f64; 3]>,
    pub r: Vec<f64>,
    pub id: Vec<u32>,
    pub start: Vec<u32>,
    pub cell_of: Vec<u32>,
    pub order: Vec<u32>,
    /// Pairs (k, l), k < l, closer than contact × grow + skin.
    pub pairs: Vec<(u32, u32)>,
    /// (particle, fixed particle) pairs as close.
    pub fixed_pairs: Vec<(u32, u32)>,
}

impl Lists {
    /// Sorts the particles by cell (carrying `id` along) and lists the pairs,
    /// and the (particle, fixed particle) pairs, closer than contact × `grow` + `skin`.
    pub fn rebuild(
        &mut self,
        cells: &Cells,
        per: &Periodicity,
        fixed: &[([f64; 3], f64)],
        grow: f64,
        skin: f64,
    ) {
        let n = self.p.len();
        let total = self.start.len() - 1;
        let start = &mut self.start;
        start.iter_mut().for_each(|s| *s = 0);
        for (k, q) in self.p.iter().enumerate() {
            let c = cells.index(q);
            self.cell_of[k] = c as u32;
            start[c + 1] += 1;
        }
        for c in 0..total {
            start[c + 1] += start[c];
        }
        let mut fill: Vec<u32> = start[..total].to_vec();
        for (k, &c) in self.cell_of[..n].iter().enumerate() {
            let c = c as usize;
            self.order[fill[c] as usize] = k as u32;
            fill[c] += 1;
        }
        self.p = self.order.iter().map(|&k| self.p[k as usize]).collect();
        self.r = self.order.iter().map(|&k| self.r[k as usize]).collect();
        self.id = self.order.iter().map(|&k| self.id[k as usize]).collect();
        let (p, r, start) = (&self.p, &self.r, &self.start);
        self.pairs.clear();
        self.fixed_pairs.clear();
        for c in 0..total {
            let (k0, k1) = (start[c] as usize, start[c + 1] as usize);
            if k0 == k1 {
                continue;
            }
            let nbs = &cells.nb[cells.nb_start[c] as usize..cells.nb_start[c + 1] as usize];
            for k in k0..k1 {
                let (pk, rk) = (p[k], r[k]);
                for (m, &c2) in nbs.iter().enumerate() {
                    let (l0, l1) = (start[c2 as usize] as usize, start[c2 as usize + 1] as usize);
                    // The own cell (listed first) from k + 1, the others whole.
                    let l0 = if m == 0 { k + 1 } else { l0 };
                    for l in l0..l1 {
                        let d = per.delta_near(&pk, &p[l]);
                        let cut = (rk + r[l]) * grow + skin;
                        if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut {
                            self.pairs.push((k as u32, l as u32));
                        }
                    }
                }
                if !fixed.is_empty() {
                    let fl = &cells.fx[cells.fx_start[c] as usize..cells.fx_start[c + 1] as usize];
                    for &f in fl {
                        let (pf, rf) = fixed[f as usize];
                        let d = per.delta_near(&pk, &pf);
                        let cut = (rk + rf) * grow + skin;
                        if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut {
                            self.fixed_pairs.push((k as u32, f));
                        }
                    }
                }
            }
        }
    }
}

/// The upper corner of the cells: the box's, or the period's along the axes that wrap.
pub(super) fn cells_upper(spec: &PackingSpec, per: &Periodicity) -> [f64; 3] {
    std::array::from_fn(|a| {
        if spec.wrap[a] {
            per.upper[a]
        } else {
            spec.upper[a]
        }
    })
}
