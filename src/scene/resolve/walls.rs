//! `[[wall]]`: each plane or cylinder, its material, bounds, motion (the
//! motion keys of a `[[group]]`, default `"fixed"`) and thermal condition
//! (`temperature`, or adiabatic), and the refusal of a wall that starts
//! inside particles.

use grit_mechanical::setup::{MechanicalSetup, Motion};
use grit_mechanical::wall::{WallShape, WallSpec};

use super::bodies::{group_motion, group_ramp, v3};
use super::names::{Names, name, resolve, unique};
use crate::scene::error::{SceneError, num};
use crate::scene::parse::choices::WallKind;
use crate::scene::parse::file::{Group, Wall};
use crate::scene::parse::{Loc, Parsed, Section, field};

/// Why a plane of a 2D scene has no spin.
pub(crate) const PLANE_SPIN_2D: &str =
    "a plane of a 2D scene cannot spin (its axis, the normal, lies in the plane)";

/// Most overlap of a particle with a wall at set-up, × its radius.
pub(crate) const MAX_START_OVERLAP: f64 = 0.05;

/// The walls in file order.
pub(crate) fn walls(p: &Parsed, names: &Names, two_d: bool) -> Result<Vec<WallSpec>, SceneError> {
    let secs = Section::entries(&p.cx, &p.index, "wall");
    let mut out = Vec::with_capacity(secs.len());
    let mut named = Vec::with_capacity(secs.len());
    for (sec, w) in secs.iter().zip(&p.file.wall.0) {
        let n = name(sec, sec.get(field!(w, name)))?;
        let material = sec.need(field!(w, material))?;
        let material = resolve(sec, &material, "material", &names.materials())?;
        let kind = sec.need(field!(w, kind))?;
        // y = 0 of a 2D scene's point, normal and velocity: `check::dimension`
        let point = sec.need(field!(w, point))?;
        let only = |key: &str, given: bool, of: &str| -> Result<(), SceneError> {
            if given {
                Err(sec.err(
                    key,
                    format!("is a key of a {of} wall, not of kind = \"{}\"", kind.v.name),
                ))
            } else {
                Ok(())
            }
        };
        let shape = match kind.v.value {
            WallKind::Plane => {
                only("direction", w.direction.is_some(), "cylinder")?;
                only("radius", w.radius.is_some(), "cylinder")?;
                only("inside", w.inside.is_some(), "cylinder")?;
                let normal = unit(sec, sec.need(field!(w, normal))?)?;
                WallShape::Plane {
                    point: v3(point.v),
                    normal,
                }
            }
            WallKind::Cylinder => {
                only("normal", w.normal.is_some(), "plane")?;
                let direction = unit(sec, sec.need(field!(w, direction))?)?;
                if two_d && (direction[0] != 0.0 || direction[2] != 0.0) {
                    return Err(sec.err(
                        "direction",
                        "must be along y in a 2D scene (a circle in the x–z plane): [0, 1, 0]",
                    ));
                }
                let radius = sec.need(field!(w, radius))?;
                sec.check(&radius, radius.v > 0.0, "must be > 0 and finite")?;
                WallShape::Cylinder {
                    point: v3(point.v),
                    direction,
                    radius: radius.v,
                    inside: sec.get(field!(w, inside)).is_none_or(|l| l.v),
                }
            }
        };
        let bounds = match (sec.get(field!(w, lower)), sec.get(field!(w, upper))) {
            (None, None) => None,
            (Some(lo), Some(hi)) => {
                if let Some(a) = (0..3).find(|&a| lo.v[a] > hi.v[a]) {
                    return Err(sec.err_at(
                        &format!("{}[{a}]", hi.key),
                        hi.line,
                        format!("must be ≥ lower: {} < {}", num(hi.v[a]), num(lo.v[a])),
                    ));
                }
                Some([v3(lo.v), v3(hi.v)])
            }
            (Some(_), None) => return Err(sec.missing("upper")),
            (None, Some(_)) => return Err(sec.missing("lower")),
        };
        let drive = drive_keys(w);
        let motion = if w.motion.is_some() {
            group_motion(sec, &drive)?
        } else {
            let given = [
                ("velocity", w.velocity.is_some()),
                ("axis", w.axis.is_some()),
                ("force", w.force.is_some()),
                ("servo_gain", w.servo_gain.is_some()),
                ("max_speed", w.max_speed.is_some()),
            ];
            if let Some((key, _)) = given.iter().find(|(_, g)| *g) {
                return Err(sec.err(key, "needs motion = \"velocity\", \"force\" or \"servo\" beside it (a wall is fixed without motion)"));
            }
            Motion::Fixed
        };
        if motion == Motion::Free {
            return Err(sec.err("motion", "a wall is never free: \"fixed\" (the default), \"velocity\", \"force\" or \"servo\""));
        }
        let ramp = group_ramp(sec, &drive, &motion)?;
        let mass = match (sec.get(field!(w, mass)), &motion) {
            (Some(m), Motion::Force { .. }) => {
                sec.check(&m, m.v > 0.0, "must be > 0 and finite")?;
                m.v
            }
            (None, Motion::Force { .. }) => {
                return Err(sec.err_at(
                    &sec.full_key("mass"),
                    sec.line(),
                    "required with motion = \"force\": the wall's mass, which the force accelerates",
                ));
            }
            (Some(m), _) => {
                return Err(sec.err_at(&m.key, m.line, "is only used with motion = \"force\""));
            }
            (None, _) => 0.0,
        };
        let spin = match sec.get(field!(w, spin)) {
            Some(s) => {
                if two_d && matches!(shape, WallShape::Plane { .. }) && s.v != 0.0 {
                    return Err(sec.err_at(&s.key, s.line, PLANE_SPIN_2D));
                }
                s.v
            }
            None => 0.0,
        };
        let temperature = match sec.get(field!(w, temperature)) {
            Some(t) => {
                sec.check(&t, t.v > 0.0, "must be > 0 K and finite")?;
                if p.file.thermal.is_none() {
                    return Err(sec.err_at(
                        &t.key,
                        t.line,
                        "needs a [thermal] section: it holds the wall's surface at this temperature in a coupled run (without it a wall is adiabatic)",
                    ));
                }
                Some(t.v)
            }
            None => None,
        };
        named.push(n.clone());
        out.push(WallSpec {
            name: n.v,
            shape,
            material,
            motion,
            ramp,
            mass,
            spin,
            bounds,
            temperature,
        });
    }
    unique("wall", &secs.iter().zip(&named).collect::<Vec<_>>())?;
    Ok(out)
}

/// The wall's motion keys as a `[[group]]`'s, for the group readers.
fn drive_keys(w: &Wall) -> Group {
    Group {
        name: None,
        motion: w.motion.clone(),
        velocity: w.velocity.clone(),
        axis: w.axis.clone(),
        force: w.force.clone(),
        servo_gain: w.servo_gain.clone(),
        max_speed: w.max_speed.clone(),
        ramp_time: w.ramp_time.clone(),
        ramp_times: w.ramp_times.clone(),
        ramp_factors: w.ramp_factors.clone(),
        angular_velocity: None,
        rotation: None,
        centre: None,
        spin: None,
    }
}

/// A direction made unit; refused when zero (or so large its norm
/// overflows).
fn unit(sec: &Section, l: Loc<[f64; 3]>) -> Result<grit_mechanical::Vec3, SceneError> {
    let v = v3(l.v);
    let n = v.norm();
    if !(n > 0.0 && n.is_finite()) {
        return Err(sec.err_at(&l.key, l.line, "must be a non-zero direction"));
    }
    Ok(v / n)
}

/// Refuses a wall that starts inside particles: one whose overlap with a
/// particle exceeds [`MAX_START_OVERLAP`] of its radius.
pub(crate) fn placement(p: &Parsed, setup: &MechanicalSetup) -> Result<(), SceneError> {
    let secs = Section::entries(&p.cx, &p.index, "wall");
    for (sec, w) in secs.iter().zip(&setup.walls) {
        let zero = grit_mechanical::Vec3::zeros();
        let inside: Vec<(usize, f64)> = setup
            .particles
            .iter()
            .enumerate()
            .filter(|(_, s)| {
                w.bounds.is_none_or(|[lo, hi]| {
                    (0..3).all(|a| lo[a] <= s.position[a] && s.position[a] <= hi[a])
                })
            })
            .filter_map(|(i, s)| {
                let (d, _) = w.shape.distance(&s.position, &zero)?;
                let overlap = s.radius - d;
                (overlap > MAX_START_OVERLAP * s.radius).then_some((i, overlap / s.radius))
            })
            .collect();
        if let Some(&(first, depth)) = inside.first() {
            return Err(sec.err_at(
                "point",
                sec.key_line("point"),
                format!(
                    "wall \"{}\" starts inside {} particle(s): particle {} (at [{}, {}, {}]) overlaps it by {:.3} of its radius (at most {MAX_START_OVERLAP}); move the wall or the particles",
                    w.name,
                    inside.len(),
                    first + 1,
                    num(setup.particles[first].position[0]),
                    num(setup.particles[first].position[1]),
                    num(setup.particles[first].position[2]),
                    depth
                ),
            ));
        }
    }
    Ok(())
}
