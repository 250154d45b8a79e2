//! The tool of the composite-machining scenes (2D, x–z plane): a polygon
//! filled with discs ([`place_polygon`]), its faces straight rows of discs.
//! Pure geometry.

use super::common::MAX_PARTICLES;
use super::laminate::LaminateSpec;
use super::lattice::LatticeKind;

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

/// Why a polygon cannot be filled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PolygonError {
    #[error("needs at least 3 vertices, got {0}")]
    FewVertices(usize),
    #[error("vertices {0} and {1} coincide")]
    Coincide(usize, usize),
    #[error("edges {0}–{1} and {2}–{3} cross: the polygon must be simple")]
    Cross(usize, usize, usize, usize),
    #[error("has no area (its vertices are on one line)")]
    NoArea,
    #[error("is too thin for particles of radius {0}: inset by the radius, it has no area left")]
    Thin(f64),
    #[error("would make more than {MAX_PARTICLES} particles")]
    TooMany,
}

/// Why a polygon cannot be filled, if it cannot: fewer than 3 vertices,
/// repeated vertices, zero area, crossing edges, or a polygon too thin for
/// one particle of radius `radius` along some edge.
pub fn polygon_problem(v: &[[f64; 2]], radius: f64) -> Option<PolygonError> {
    let n = v.len();
    if n < 3 {
        return Some(PolygonError::FewVertices(n));
    }
    for a in 0..n {
        let (p, q) = (v[a], v[(a + 1) % n]);
        if (p[0] - q[0]).hypot(p[1] - q[1]) == 0.0 {
            return Some(PolygonError::Coincide(a, (a + 1) % n));
        }
    }
    for a in 0..n {
        for b in a + 1..n {
            if b == a + 1 || (a == 0 && b == n - 1) {
                continue;
            }
            if segments_cross(v[a], v[(a + 1) % n], v[b], v[(b + 1) % n]) {
                return Some(PolygonError::Cross(a, (a + 1) % n, b, (b + 1) % n));
            }
        }
    }
    if signed_area2(v).abs() < 1e-12 * bounding_span(v).powi(2) {
        return Some(PolygonError::NoArea);
    }
    if inset_polygon(v, radius).is_none() {
        return Some(PolygonError::Thin(radius));
    }
    None
}

/// The discs of radius `radius` filling the polygon of `vertices` (x, y, z;
/// y = 0) by [`fill_polygon`], as centres in the x–z plane.
pub fn place_polygon(
    vertices: &[[f64; 3]],
    radius: f64,
    kind: LatticeKind,
) -> Result<Vec<[f64; 3]>, PolygonError> {
    let v2: Vec<[f64; 2]> = vertices.iter().map(|v| [v[0], v[2]]).collect();
    if let Some(problem) = polygon_problem(&v2, radius) {
        return Err(problem);
    }
    let area = 0.5
        * (0..v2.len())
            .map(|a| {
                let (p, q) = (v2[a], v2[(a + 1) % v2.len()]);
                p[0] * q[1] - q[0] * p[1]
            })
            .sum::<f64>()
            .abs();
    if area / (radius * radius * 3.0) > MAX_PARTICLES as f64 {
        return Err(PolygonError::TooMany);
    }
    Ok(fill_polygon(&v2, radius, kind)
        .into_iter()
        .map(|p| [p[0], 0.0, p[1]])
        .collect())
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
pub fn inset_polygon(v: &[[f64; 2]], d: f64) -> Option<Vec<[f64; 2]>> {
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

/// About how many discs [`fill_polygon`] makes: the polygon's area over the
/// lattice's area per node (2√3 R² hexagonal, 4 R² square).
pub fn expected_count(v: &[[f64; 2]], radius: f64, kind: LatticeKind) -> f64 {
    let n = v.len();
    let twice_area: f64 = (0..n)
        .map(|a| {
            let (p, q) = (v[a], v[(a + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum();
    let per_node = match kind {
        LatticeKind::Hexagonal => 2.0 * 3f64.sqrt(),
        _ => 4.0,
    } * radius
        * radius;
    0.5 * twice_area.abs() / per_node.max(f64::MIN_POSITIVE)
}

/// Centres of discs of radius `radius` filling a polygon: first along its
/// edges (centres on the polygon inset by the radius, one at every inset
/// vertex and evenly spaced, at least 2R apart, in between), then the nodes of
/// a lattice of spacing 2R inside the inset polygon that keep 2R from the edge
/// discs. Every disc lies inside the polygon; none overlaps another. The
/// edges come out smooth (a rake face is a straight row of discs), and the
/// corner between two faces becomes an edge of radius R.
pub fn fill_polygon(v: &[[f64; 2]], radius: f64, kind: LatticeKind) -> Vec<[f64; 2]> {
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
    use super::super::laminate::tests::pairs_within;
    use super::*;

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
                .to_string()
                .contains("3 vertices")
        );
        let line = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert!(
            polygon_problem(&line, 0.1)
                .unwrap()
                .to_string()
                .contains("no area")
        );
        let bow = [[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]];
        assert!(
            polygon_problem(&bow, 0.1)
                .unwrap()
                .to_string()
                .contains("cross")
        );
        let thin = [[0.0, 0.0], [10.0, 0.0], [10.0, 0.5], [0.0, 0.5]];
        assert!(
            polygon_problem(&thin, 0.5)
                .unwrap()
                .to_string()
                .contains("too thin")
        );
        let same = [[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]];
        assert!(
            polygon_problem(&same, 0.1)
                .unwrap()
                .to_string()
                .contains("coincide")
        );
    }
}
