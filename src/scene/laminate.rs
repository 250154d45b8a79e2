//! Generators of the composite-machining scenes (2D, x–z plane): a laminate of
//! fibres and matrix on a rotated lattice, and a polygon filled with particles
//! (a tool with rake and clearance faces). Pure geometry; the keys are read in
//! `cutting.rs`.

use super::generate::LatticeKind;

/// A lattice in the x–z plane whose rows run along `angle` (radians from +x
/// toward +z), row k made of material `pattern[k mod len]`, clipped to a
/// rectangle: every node whose disc lies inside [lower, upper].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LaminateSpec {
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
pub(crate) struct Node {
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

/// Parses a layer pattern such as `"FFMFFMFFMM"` (F fibre, M matrix rows).
pub(crate) fn parse_pattern(s: &str) -> Result<Vec<bool>, String> {
    let rows: Result<Vec<bool>, String> = s
        .chars()
        .map(|c| match c {
            'F' | 'f' => Ok(true),
            'M' | 'm' => Ok(false),
            other => Err(format!(
                "must be made of F (a fibre row) and M (a matrix row), got '{other}'"
            )),
        })
        .collect();
    let rows = rows?;
    if rows.is_empty() {
        return Err("must hold at least one row (F or M)".into());
    }
    if !rows.iter().any(|f| *f) {
        return Err("has no fibre row (F)".into());
    }
    Ok(rows)
}

/// Twice the signed area of a polygon (counter-clockwise > 0).
fn signed_area2(v: &[[f64; 2]]) -> f64 {
    (0..v.len())
        .map(|a| {
            let (p, q) = (v[a], v[(a + 1) % v.len()]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum()
}

fn segments_cross(p1: [f64; 2], p2: [f64; 2], q1: [f64; 2], q2: [f64; 2]) -> bool {
    let orient = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    };
    let (d1, d2) = (orient(q1, q2, p1), orient(q1, q2, p2));
    let (d3, d4) = (orient(p1, p2, q1), orient(p1, p2, q2));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Why a polygon cannot be filled, if it cannot: fewer than 3 vertices,
/// repeated vertices, zero area, crossing edges, or a polygon too thin for
/// one particle of radius `radius` along some edge.
pub(crate) fn polygon_problem(v: &[[f64; 2]], radius: f64) -> Option<String> {
    let n = v.len();
    if n < 3 {
        return Some(format!("needs at least 3 vertices, got {n}"));
    }
    for a in 0..n {
        let (p, q) = (v[a], v[(a + 1) % n]);
        if (p[0] - q[0]).hypot(p[1] - q[1]) == 0.0 {
            return Some(format!("vertices {a} and {} coincide", (a + 1) % n));
        }
    }
    for a in 0..n {
        for b in a + 1..n {
            if b == a + 1 || (a == 0 && b == n - 1) {
                continue;
            }
            if segments_cross(v[a], v[(a + 1) % n], v[b], v[(b + 1) % n]) {
                return Some(format!(
                    "edges {a}–{} and {b}–{} cross: the polygon must be simple",
                    (a + 1) % n,
                    (b + 1) % n
                ));
            }
        }
    }
    if signed_area2(v).abs() < 1e-12 * bounding_span(v).powi(2) {
        return Some("has no area (its vertices are on one line)".into());
    }
    if inset_polygon(v, radius).is_none() {
        return Some(format!(
            "is too thin for particles of radius {radius}: inset by the radius, it has no area left"
        ));
    }
    None
}

fn bounding_span(v: &[[f64; 2]]) -> f64 {
    let span = |c: usize| {
        let lo = v.iter().map(|p| p[c]).fold(f64::INFINITY, f64::min);
        let hi = v.iter().map(|p| p[c]).fold(f64::NEG_INFINITY, f64::max);
        hi - lo
    };
    span(0).max(span(1))
}

/// The polygon moved inward by `d` along each edge normal (vertices where the
/// inset edges meet), counter-clockwise; None when an inset edge turns over
/// (the polygon is thinner than 2d somewhere) or the result has no area.
pub(crate) fn inset_polygon(v: &[[f64; 2]], d: f64) -> Option<Vec<[f64; 2]>> {
    let mut v = v.to_vec();
    if signed_area2(&v) < 0.0 {
        v.reverse();
    }
    let n = v.len();
    // inward normal of edge a (counter-clockwise: to the left)
    let normal = |a: usize| {
        let (p, q) = (v[a], v[(a + 1) % n]);
        let (ex, ez) = (q[0] - p[0], q[1] - p[1]);
        let l = ex.hypot(ez);
        [-ez / l, ex / l]
    };
    let mut out = Vec::with_capacity(n);
    for (a, &corner) in v.iter().enumerate() {
        let prev = (a + n - 1) % n;
        let (n1, n2) = (normal(prev), normal(a));
        // point on both inset lines: x·n1 = v[a]·n1 + d, x·n2 = v[a]·n2 + d
        let det = n1[0] * n2[1] - n1[1] * n2[0];
        if det.abs() < 1e-12 {
            // straight through: offset along the common normal
            out.push([corner[0] + d * n2[0], corner[1] + d * n2[1]]);
            continue;
        }
        let c1 = corner[0] * n1[0] + corner[1] * n1[1] + d;
        let c2 = corner[0] * n2[0] + corner[1] * n2[1] + d;
        out.push([
            (c1 * n2[1] - c2 * n1[1]) / det,
            (n1[0] * c2 - n2[0] * c1) / det,
        ]);
    }
    // every inset edge keeps its direction
    for a in 0..n {
        let (p, q) = (v[a], v[(a + 1) % n]);
        let (p2, q2) = (out[a], out[(a + 1) % n]);
        let along = (q[0] - p[0]) * (q2[0] - p2[0]) + (q[1] - p[1]) * (q2[1] - p2[1]);
        if along <= 0.0 {
            return None;
        }
    }
    (signed_area2(&out) > 0.0).then_some(out)
}

fn point_in_polygon(p: [f64; 2], v: &[[f64; 2]]) -> bool {
    let mut inside = false;
    let n = v.len();
    for a in 0..n {
        let (q1, q2) = (v[a], v[(a + 1) % n]);
        if (q1[1] > p[1]) != (q2[1] > p[1]) {
            let x = q1[0] + (p[1] - q1[1]) / (q2[1] - q1[1]) * (q2[0] - q1[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

fn distance_to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (ex, ez) = (b[0] - a[0], b[1] - a[1]);
    let t = (((p[0] - a[0]) * ex + (p[1] - a[1]) * ez) / (ex * ex + ez * ez)).clamp(0.0, 1.0);
    (p[0] - a[0] - t * ex).hypot(p[1] - a[1] - t * ez)
}

/// Centres of discs of radius `radius` filling a polygon: first along its
/// edges (centres on the polygon inset by the radius, one at every inset
/// vertex and evenly spaced, at least 2R apart, in between), then the nodes of
/// a lattice of spacing 2R inside the inset polygon that keep 2R from the edge
/// discs. Every disc lies inside the polygon; none overlaps another. The
/// edges come out smooth (a rake face is a straight row of discs), and the
/// corner between two faces becomes an edge of radius R.
pub(crate) fn fill_polygon(v: &[[f64; 2]], radius: f64, kind: LatticeKind) -> Vec<[f64; 2]> {
    let Some(inset) = inset_polygon(v, radius) else {
        return Vec::new();
    };
    let s = 2.0 * radius;
    let n = inset.len();
    let mut out: Vec<[f64; 2]> = Vec::new();
    for a in 0..n {
        let (p, q) = (inset[a], inset[(a + 1) % n]);
        let len = (q[0] - p[0]).hypot(q[1] - p[1]);
        let gaps = ((len / s) * (1.0 + 1e-12)).floor().max(1.0) as usize;
        // the first end of each edge (the last is the next edge's first)
        for g in 0..gaps {
            let t = g as f64 / gaps as f64;
            out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    // corners closer than 2R to a point of an adjacent edge (sharp angles):
    // drop the later of two overlapping edge discs
    let mut kept: Vec<[f64; 2]> = Vec::with_capacity(out.len());
    for p in out {
        if kept
            .iter()
            .all(|k| (k[0] - p[0]).hypot(k[1] - p[1]) >= s * (1.0 - 1e-9))
        {
            kept.push(p);
        }
    }
    let edge = kept.len();
    let spec = LaminateSpec {
        lower: [
            inset.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min) - radius,
            inset.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min) - radius,
        ],
        upper: [
            inset.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max) + radius,
            inset.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max) + radius,
        ],
        radius,
        kind,
        angle: 0.0,
        pattern: vec![true],
    };
    for node in spec.nodes() {
        let p = node.position;
        if !point_in_polygon(p, &inset) {
            continue;
        }
        // 2R from the inset boundary, so no interior disc touches an edge disc
        // closer than contact
        let clear_of_edges = (0..n)
            .all(|a| distance_to_segment(p, inset[a], inset[(a + 1) % n]) >= s * (1.0 - 1e-9));
        let clear_of_discs = kept[..edge]
            .iter()
            .all(|k| (k[0] - p[0]).hypot(k[1] - p[1]) >= s * (1.0 - 1e-9));
        if clear_of_edges && clear_of_discs {
            kept.push(p);
        }
    }
    kept
}

#[cfg(test)]
mod tests {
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
    fn pairs_within(p: &[[f64; 2]], d: f64) -> Vec<(usize, usize, f64)> {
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
        assert!(parse_pattern("FFX").unwrap_err().contains("'X'"));
        assert!(parse_pattern("").is_err());
        assert!(parse_pattern("MM").unwrap_err().contains("no fibre"));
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

    #[test]
    fn a_polygon_is_filled_inside_without_overlap_and_with_straight_faces() {
        // a tool: edge at (0, 0), rake face 10° from the vertical, clearance
        // face 10° above the horizontal
        let (rake, clearance) = (10f64.to_radians(), 10f64.to_radians());
        let top = 12.0;
        let v = vec![
            [0.0, 0.0],
            [-top * rake.tan(), top],
            [-16.0, top],
            [-16.0, 16.0 * clearance.tan()],
        ];
        assert!(polygon_problem(&v, 0.5).is_none());
        let p = fill_polygon(&v, 0.5, LatticeKind::Hexagonal);
        assert!(p.len() > 100, "{}", p.len());
        // inside: every disc within the polygon (distance to each edge ≥ R
        // on the inner side)
        for q in &p {
            assert!(point_in_polygon(*q, &v));
            for a in 0..v.len() {
                let d = distance_to_segment(*q, v[a], v[(a + 1) % v.len()]);
                assert!(d >= 0.5 - 1e-9, "{q:?} is {d} from edge {a}");
            }
        }
        assert!(pairs_within(&p, 1.0 - 1e-9).is_empty(), "overlap");
        // the rake face is a straight row of discs, each R from the face
        let on_rake = p
            .iter()
            .filter(|q| (distance_to_segment(**q, v[0], v[1]) - 0.5).abs() < 1e-9)
            .count();
        assert!(on_rake >= 11, "{on_rake} discs along the rake face");
        // the lowest disc is the edge disc, at the inset corner: R / sin(β/2)
        // from the edge along the bisector of the wedge (β = 70°, the
        // bisector at 135° from +x)
        let lowest = p.iter().map(|q| q[1]).fold(f64::INFINITY, f64::min);
        let expected = 0.5 / 35f64.to_radians().sin() * 135f64.to_radians().sin();
        assert!((lowest - expected).abs() < 1e-9, "{lowest} vs {expected}");
        // clockwise vertices give the same discs
        let mut cw = v.clone();
        cw.reverse();
        assert_eq!(
            fill_polygon(&cw, 0.5, LatticeKind::Hexagonal).len(),
            p.len()
        );
    }

    #[test]
    fn bad_polygons_are_named() {
        assert!(
            polygon_problem(&[[0.0, 0.0], [1.0, 0.0]], 0.1)
                .unwrap()
                .contains("3 vertices")
        );
        let line = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert!(polygon_problem(&line, 0.1).unwrap().contains("no area"));
        let bow = [[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]];
        assert!(polygon_problem(&bow, 0.1).unwrap().contains("cross"));
        let thin = [[0.0, 0.0], [10.0, 0.0], [10.0, 0.5], [0.0, 0.5]];
        assert!(polygon_problem(&thin, 0.5).unwrap().contains("too thin"));
        let same = [[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]];
        assert!(polygon_problem(&same, 0.1).unwrap().contains("coincide"));
    }
}
