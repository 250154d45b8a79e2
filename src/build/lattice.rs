//! Regular lattices of equal particles.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LatticeKind {
    /// 2D, x–z plane: nodes at origin + (i, 0, k)·s.
    Square,
    /// 2D, x–z plane: rows along x at spacing s, rows s·√3/2 apart in z, odd rows shifted by s/2.
    Hexagonal,
    /// 3D simple cubic: origin + (i, j, k)·s.
    Cubic,
    /// 3D face-centred cubic: `count` unit cells of edge a = s·√2, 4 nodes each.
    Fcc,
}

/// A lattice whose nodes are not all finite numbers.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the lattice reaches beyond the range of numbers")]
pub struct BeyondRange;

impl LatticeKind {
    pub fn is_2d(self) -> bool {
        matches!(self, Self::Square | Self::Hexagonal)
    }

    /// Nodes a lattice of `count` makes, or `None` on overflow.
    pub fn node_count(self, count: [u64; 3]) -> Option<u64> {
        let cells = count[0].checked_mul(count[1])?.checked_mul(count[2])?;
        match self {
            Self::Fcc => cells.checked_mul(4),
            _ => Some(cells),
        }
    }
}

/// [`lattice`], refused when a node is not a finite number.
pub fn finite_lattice(
    kind: LatticeKind,
    origin: [f64; 3],
    count: [u64; 3],
    spacing: f64,
) -> Result<Vec<[f64; 3]>, BeyondRange> {
    let p = lattice(kind, origin, count, spacing);
    if p.iter().any(|q| q.iter().any(|x| !x.is_finite())) {
        return Err(BeyondRange);
    }
    Ok(p)
}

/// Node centres of a lattice; `spacing` is the nearest-neighbour distance.
/// Nodes run x fastest, then y, then z.
pub fn lattice(
    kind: LatticeKind,
    origin: [f64; 3],
    count: [u64; 3],
    spacing: f64,
) -> Vec<[f64; 3]> {
    let n = kind.node_count(count).unwrap_or(0) as usize;
    let mut out = Vec::with_capacity(n);
    let s = spacing;
    match kind {
        LatticeKind::Square | LatticeKind::Cubic => {
            for k in 0..count[2] {
                for j in 0..count[1] {
                    for i in 0..count[0] {
                        out.push([
                            origin[0] + i as f64 * s,
                            origin[1] + j as f64 * s,
                            origin[2] + k as f64 * s,
                        ]);
                    }
                }
            }
        }
        LatticeKind::Hexagonal => {
            let dz = s * 3f64.sqrt() / 2.0;
            for k in 0..count[2] {
                let shift = if k % 2 == 1 { s / 2.0 } else { 0.0 };
                for i in 0..count[0] {
                    out.push([
                        origin[0] + i as f64 * s + shift,
                        origin[1],
                        origin[2] + k as f64 * dz,
                    ]);
                }
            }
        }
        LatticeKind::Fcc => {
            let a = s * 2f64.sqrt();
            let basis = [
                [0.0, 0.0, 0.0],
                [0.5, 0.5, 0.0],
                [0.5, 0.0, 0.5],
                [0.0, 0.5, 0.5],
            ];
            for k in 0..count[2] {
                for j in 0..count[1] {
                    for i in 0..count[0] {
                        for b in basis {
                            out.push([
                                origin[0] + (i as f64 + b[0]) * a,
                                origin[1] + (j as f64 + b[1]) * a,
                                origin[2] + (k as f64 + b[2]) * a,
                            ]);
                        }
                    }
                }
            }
        }
    }
    out
}
