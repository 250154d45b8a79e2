//! The workpiece of the composite-machining scenes (2D, x–z plane): a
//! laminate of fibres and matrix on a rotated lattice ([`place_laminate`]).
//! Pure geometry.

use super::common::{MAX_PARTICLES, num};
use super::lattice::LatticeKind;

/// A lattice in the x–z plane whose rows run along `angle` (radians from +x
/// toward +z), row k made of material `pattern[k mod len]`, clipped to a
/// rectangle: every node whose disc lies inside [lower, upper].
#[derive(Debug, Clone, PartialEq)]
pub struct LaminateSpec {
    /// (x, z) of the lower and upper corners.
    pub lower: [f64; 2],
    pub upper: [f64; 2],
    pub radius: f64,
    /// `Square` or `Hexagonal`.
    pub kind: LatticeKind,
    pub angle: f64,
    /// One entry per row of the repeating layer pattern: true = fibre.
    pub pattern: Vec<bool>,
}

/// One node of a laminate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// (x, z)
    pub position: [f64; 2],
    pub fibre: bool,
    /// Row index (along the second lattice vector), and index along the row.
    pub row: i64,
    pub column: i64,
}

impl LaminateSpec {
    /// The two lattice vectors: a1 along the rows, a2 to the next row.
    pub fn vectors(&self) -> ([f64; 2], [f64; 2]) {
        let s = 2.0 * self.radius;
        let second = match self.kind {
            LatticeKind::Square => std::f64::consts::FRAC_PI_2,
            _ => std::f64::consts::FRAC_PI_3,
        };
        let (a, b) = (self.angle, self.angle + second);
        ([s * a.cos(), s * a.sin()], [s * b.cos(), s * b.sin()])
    }

    /// Distance between neighbouring rows: 2R (square), √3 R (hexagonal).
    pub fn row_spacing(&self) -> f64 {
        let (a1, a2) = self.vectors();
        (a1[0] * a2[1] - a1[1] * a2[0]).abs() / (2.0 * self.radius)
    }

    /// Fibre rows over all rows of the pattern: the fibre area fraction of
    /// the lattice away from the edges.
    #[cfg(test)]
    pub fn fibre_fraction(&self) -> f64 {
        self.pattern.iter().filter(|f| **f).count() as f64 / self.pattern.len() as f64
    }

    /// Expected number of nodes (area over the lattice cell), for size checks.
    pub fn expected_count(&self) -> f64 {
        let area = (self.upper[0] - self.lower[0]) * (self.upper[1] - self.lower[1]);
        area / (2.0 * self.radius * self.row_spacing())
    }

    /// The nodes, row by row (rows in increasing k, each in increasing i).
    /// Row 0 passes through the lattice origin, the lower corner + (R, R).
    pub fn nodes(&self) -> Vec<Node> {
        let r = self.radius;
        let origin = [self.lower[0] + r, self.lower[1] + r];
        let (a1, a2) = self.vectors();
        let det = a1[0] * a2[1] - a1[1] * a2[0];
        // lattice coordinates (i, k) of the rectangle's corners bound the loops
        let (mut i_lo, mut i_hi, mut k_lo, mut k_hi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for x in [self.lower[0], self.upper[0]] {
            for z in [self.lower[1], self.upper[1]] {
                let (dx, dz) = (x - origin[0], z - origin[1]);
                let i = (dx * a2[1] - dz * a2[0]) / det;
                let k = (a1[0] * dz - a1[1] * dx) / det;
                i_lo = i_lo.min(i);
                i_hi = i_hi.max(i);
                k_lo = k_lo.min(k);
                k_hi = k_hi.max(k);
            }
        }
        // a node is kept when its disc is inside, up to round-off
        let eps = 1e-9 * r;
        let inside = |p: [f64; 2]| {
            p[0] - r >= self.lower[0] - eps
                && p[0] + r <= self.upper[0] + eps
                && p[1] - r >= self.lower[1] - eps
                && p[1] + r <= self.upper[1] + eps
        };
        let len = self.pattern.len() as i64;
        let mut out = Vec::new();
        for k in (k_lo.floor() as i64 - 1)..=(k_hi.ceil() as i64 + 1) {
            let fibre = self.pattern[k.rem_euclid(len) as usize];
            for i in (i_lo.floor() as i64 - 1)..=(i_hi.ceil() as i64 + 1) {
                let (fi, fk) = (i as f64, k as f64);
                let p = [
                    origin[0] + fi * a1[0] + fk * a2[0],
                    origin[1] + fi * a1[1] + fk * a2[1],
                ];
                if inside(p) {
                    out.push(Node {
                        position: p,
                        fibre,
                        row: k,
                        column: i,
                    });
                }
            }
        }
        out
    }
}

/// A layer pattern that is not one.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PatternError {
    #[error("must be made of F (a fibre row) and M (a matrix row), got '{0}'")]
    Letter(char),
    #[error("must hold at least one row (F or M)")]
    Empty,
    #[error("has no fibre row (F)")]
    NoFibre,
}

/// Parses a layer pattern such as `"FFMFFMFFMM"` (F fibre, M matrix rows).
pub fn parse_pattern(s: &str) -> Result<Vec<bool>, PatternError> {
    let rows = s
        .chars()
        .map(|c| match c {
            'F' | 'f' => Ok(true),
            'M' | 'm' => Ok(false),
            other => Err(PatternError::Letter(other)),
        })
        .collect::<Result<Vec<bool>, _>>()?;
    if rows.is_empty() {
        return Err(PatternError::Empty);
    }
    if !rows.iter().any(|f| *f) {
        return Err(PatternError::NoFibre);
    }
    Ok(rows)
}

/// Why a laminate cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LaminateError {
    #[error(
        "must be at least a diameter 2 × radius = {} above lower[{axis}] = {}, got {}",
        num(*diameter), num(*lower), num(*upper)
    )]
    Thin {
        axis: usize,
        diameter: f64,
        lower: f64,
        upper: f64,
    },
    #[error("would make more than {MAX_PARTICLES} particles")]
    TooMany,
    #[error("the box holds no disc of radius {}", num(*radius))]
    Empty { radius: f64 },
}

/// The discs of a laminate whose rectangle is [lower, upper] (x, y, z; y = 0),
/// split by material and base: `[fibre, matrix, base fibre, base matrix]`,
/// the base being the discs whose centre lies within `base[0]` of the bottom,
/// `base[1]` of the left or `base[2]` of the right side.
pub fn place_laminate(
    lower: [f64; 3],
    upper: [f64; 3],
    spec: &LaminateSpec,
    base: [f64; 3],
) -> Result<[Vec<[f64; 3]>; 4], LaminateError> {
    for a in [0, 2] {
        if upper[a] - lower[a] < 2.0 * spec.radius {
            return Err(LaminateError::Thin {
                axis: a,
                diameter: 2.0 * spec.radius,
                lower: lower[a],
                upper: upper[a],
            });
        }
    }
    let count = spec.expected_count();
    if count.is_nan() || count > MAX_PARTICLES as f64 {
        return Err(LaminateError::TooMany);
    }
    let nodes = spec.nodes();
    if nodes.is_empty() {
        return Err(LaminateError::Empty {
            radius: spec.radius,
        });
    }
    let mut parts: [Vec<[f64; 3]>; 4] = Default::default();
    for n in &nodes {
        let [x, z] = n.position;
        let in_base = z - spec.lower[1] < base[0]
            || x - spec.lower[0] < base[1]
            || spec.upper[0] - x < base[2];
        let k = usize::from(!n.fibre) + 2 * usize::from(in_base);
        parts[k].push([n.position[0], 0.0, n.position[1]]);
    }
    Ok(parts)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    fn laminate(angle_deg: f64, kind: LatticeKind) -> LaminateSpec {
        LaminateSpec {
            lower: [0.0, 0.0],
            upper: [30.0, 20.0],
            radius: 0.5,
            kind,
            angle: angle_deg.to_radians(),
            pattern: parse_pattern("FFMFFMFFMM").unwrap(),
        }
    }

    /// Pairs of nodes closer than `d` (brute force).
    pub(crate) fn pairs_within(p: &[[f64; 2]], d: f64) -> Vec<(usize, usize, f64)> {
        let mut out = Vec::new();
        for i in 0..p.len() {
            for j in i + 1..p.len() {
                let r = (p[i][0] - p[j][0]).hypot(p[i][1] - p[j][1]);
                if r < d {
                    out.push((i, j, r));
                }
            }
        }
        out
    }

    #[test]
    fn the_pattern_gives_sixty_percent_fibre() {
        let l = laminate(0.0, LatticeKind::Hexagonal);
        assert_eq!(l.pattern.len(), 10);
        assert!((l.fibre_fraction() - 0.6).abs() < 1e-15);
        // away from the edges the rows hold equal numbers of nodes: the
        // fraction of fibre nodes follows the pattern
        let nodes = l.nodes();
        let fibre = nodes.iter().filter(|n| n.fibre).count() as f64;
        let rows: std::collections::BTreeSet<i64> = nodes.iter().map(|n| n.row).collect();
        // centres from 0.5 to 19.5, √3/2 apart
        assert_eq!(rows.len(), 22, "rows of the 0° laminate");
        assert!((fibre / nodes.len() as f64 - 0.6).abs() < 0.05);
        assert!(
            parse_pattern("FFX")
                .unwrap_err()
                .to_string()
                .contains("'X'")
        );
        assert!(parse_pattern("").is_err());
        assert!(
            parse_pattern("MM")
                .unwrap_err()
                .to_string()
                .contains("no fibre")
        );
    }

    #[test]
    fn rotated_lattices_keep_touching_neighbours_and_rows_along_the_angle() {
        for kind in [LatticeKind::Hexagonal, LatticeKind::Square] {
            let coordination = if kind == LatticeKind::Hexagonal { 6 } else { 4 };
            for angle in [0.0, 45.0, 90.0, -45.0, 30.0] {
                let l = laminate(angle, kind);
                let nodes = l.nodes();
                let p: Vec<[f64; 2]> = nodes.iter().map(|n| n.position).collect();
                assert!(
                    (p.len() as f64 / l.expected_count() - 1.0).abs() < 0.15,
                    "{kind:?} {angle}°: {} nodes, about {} expected",
                    p.len(),
                    l.expected_count()
                );
                // every disc inside the box
                for q in &p {
                    assert!(q[0] >= 0.5 - 1e-9 && q[0] <= 29.5 + 1e-9);
                    assert!(q[1] >= 0.5 - 1e-9 && q[1] <= 19.5 + 1e-9);
                }
                // no overlap; touching pairs exactly 2R apart (to round-off),
                // the next distance well beyond a bond tolerance of 0.05 R
                let close = pairs_within(&p, 1.2);
                assert!(close.iter().all(|c| (c.2 - 1.0).abs() < 1e-12), "{angle}");
                let mut count = vec![0usize; p.len()];
                for &(i, j, _) in &close {
                    count[i] += 1;
                    count[j] += 1;
                    // neighbours along a row share it; across rows, rows k and k ± 1
                    let (a, b) = (nodes[i], nodes[j]);
                    assert!((a.row - b.row).abs() <= 1);
                    if a.row == b.row {
                        let dir = [p[j][0] - p[i][0], p[j][1] - p[i][1]];
                        let cross = dir[0] * l.angle.sin() - dir[1] * l.angle.cos();
                        assert!(cross.abs() < 1e-9, "rows run along {angle}°");
                    }
                }
                // nodes away from the edges have the full coordination
                let interior = p
                    .iter()
                    .zip(&count)
                    .filter(|(q, _)| q[0] > 2.0 && q[0] < 28.0 && q[1] > 2.0 && q[1] < 18.0);
                for (q, c) in interior {
                    assert_eq!(*c, coordination, "{kind:?} {angle}° at {q:?}");
                }
            }
        }
    }
}
