//! Checks of a [`MechanicalSetup`] before anything is built.

use crate::error::SetupError;
use crate::models::contact::ContactTable;
use crate::setup::{Dimension, MechanicalSetup, ThermalCoupling};

pub fn positive(key: String, value: f64) -> Result<(), SetupError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(SetupError::invalid(
            key,
            format!("must be > 0 and finite, got {value}"),
        ))
    }
}

fn non_negative(key: String, value: f64) -> Result<(), SetupError> {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(SetupError::invalid(
            key,
            format!("must be ≥ 0 and finite, got {value}"),
        ))
    }
}

/// The pair table of the setup's contact model: refuses materials or
/// interactions of two models, and a model that cannot run in the dimension.
pub fn contact_table(setup: &MechanicalSetup) -> Result<ContactTable, SetupError> {
    let materials: Vec<(&str, _)> = setup
        .materials
        .iter()
        .map(|m| (m.name.as_str(), &m.contact))
        .collect();
    let interactions: Vec<_> = setup
        .interactions
        .iter()
        .map(|it| (it.materials, &it.contact))
        .collect();
    ContactTable::new(&materials, &interactions, setup.dimension)
}

pub fn validate(setup: &MechanicalSetup) -> Result<(), SetupError> {
    if setup.particles.is_empty() {
        return Err(SetupError::invalid(
            "particles",
            "the scene has no particles",
        ));
    }
    if setup.particles.len() > u32::MAX as usize / 2 {
        return Err(SetupError::invalid("particles", "too many particles"));
    }
    if setup.materials.is_empty() || setup.materials.len() > 255 {
        return Err(SetupError::invalid(
            "material",
            "between 1 and 255 materials are needed",
        ));
    }
    if setup.groups.is_empty() || setup.groups.len() > u16::MAX as usize {
        return Err(SetupError::invalid(
            "group",
            "between 1 and 65535 groups are needed",
        ));
    }
    for (m, mat) in setup.materials.iter().enumerate() {
        positive(format!("material[{m}].density"), mat.density)?;
        mat.contact.validate(&format!("material[{m}]"))?;
    }
    for (k, it) in setup.interactions.iter().enumerate() {
        let (a, b) = it.materials;
        if a >= setup.materials.len() || b >= setup.materials.len() {
            return Err(SetupError::invalid(
                format!("interaction[{k}].materials"),
                "unknown material",
            ));
        }
        it.contact.validate(&format!("interaction[{k}]"))?;
    }
    contact_table(setup)?;
    for (s, solid) in setup.solids.iter().enumerate() {
        solid.bond.validate(&format!("solid[{s}].bond"))?;
        non_negative(format!("solid[{s}].tolerance"), solid.tolerance)?;
    }
    crate::joint_laws::validate_pair_laws(&setup.solids, setup.materials.len())?;
    for (g, group) in setup.groups.iter().enumerate() {
        motion(&format!("group[{g}]"), &group.motion)?;
        turning(&format!("group[{g}]"), group, setup)?;
    }
    positive("neighbour.skin".into(), setup.skin)?;
    if !(setup.background_damping.is_finite() && setup.background_damping >= 0.0) {
        return Err(SetupError::invalid(
            "background_damping",
            format!("must be ≥ 0 and finite, got {}", setup.background_damping),
        ));
    }
    for (k, l) in setup.loads.iter().enumerate() {
        load(&format!("load[{k}]"), l, setup)?;
    }
    for (k, stage) in setup.stages.iter().enumerate() {
        self::stage(&format!("stage[{k}]"), stage, setup)?;
    }
    for (k, w) in setup.walls.iter().enumerate() {
        wall(&format!("wall[{k}]"), w, setup)?;
    }
    if let Some(v) = setup.impact_speed {
        positive("time.impact_speed".into(), v)?;
    }
    if let Some(t) = &setup.thermal {
        let laws = setup.solids.len()
            + setup
                .solids
                .iter()
                .map(|s| s.pair_laws.len())
                .sum::<usize>();
        validate_thermal(t, setup.materials.len(), laws)?;
    }
    for a in 0..3 {
        if setup.periodic[a]
            && (setup.box_upper[a] - setup.box_lower[a]).partial_cmp(&0.0)
                != Some(std::cmp::Ordering::Greater)
        {
            return Err(SetupError::invalid(
                "domain.upper",
                "upper must exceed lower on periodic axes",
            ));
        }
    }
    let two_d = setup.dimension == Dimension::Two;
    if two_d && (setup.periodic[1] || setup.gravity.y != 0.0) {
        return Err(SetupError::invalid(
            "domain",
            "a 2D scene lies in the x–z plane: no periodic y, no gravity along y",
        ));
    }
    for (k, p) in setup.particles.iter().enumerate() {
        positive(format!("particle[{k}].radius"), p.radius)?;
        if p.material >= setup.materials.len() {
            return Err(SetupError::invalid(
                format!("particle[{k}].material"),
                "unknown material",
            ));
        }
        if p.group >= setup.groups.len() {
            return Err(SetupError::invalid(
                format!("particle[{k}].group"),
                "unknown group",
            ));
        }
        if p.solid.is_some_and(|s| s >= setup.solids.len()) {
            return Err(SetupError::invalid(
                format!("particle[{k}].solid"),
                "unknown solid",
            ));
        }
        let finite = p
            .position
            .iter()
            .chain(p.velocity.iter())
            .chain(p.angular_velocity.iter())
            .all(|v| v.is_finite());
        if !finite {
            return Err(SetupError::invalid(
                format!("particle[{k}].position"),
                "non-finite position or velocity",
            ));
        }
        if two_d
            && (p.position.y != 0.0
                || p.velocity.y != 0.0
                || p.angular_velocity.x != 0.0
                || p.angular_velocity.z != 0.0)
        {
            return Err(SetupError::invalid(
                format!("particle[{k}].position"),
                "a 2D scene lies in the x–z plane: y, v_y, ω_x and ω_z must be 0",
            ));
        }
    }
    Ok(())
}

/// T_ref finite; one β ≥ 0 (finite) per material; one valid softening law or
/// None per joint law; conduction factors finite and > 0, one per law.
fn validate_thermal(t: &ThermalCoupling, materials: usize, laws: usize) -> Result<(), SetupError> {
    let t_ref = t.reference_temperature;
    if !t_ref.is_finite() {
        return Err(SetupError::invalid(
            "thermal.reference_temperature",
            format!("must be finite, got {t_ref}"),
        ));
    }
    if t.expansion.len() != materials {
        return Err(SetupError::invalid(
            "thermal.expansion",
            format!(
                "one coefficient per material is needed: {materials} materials, {} coefficients",
                t.expansion.len()
            ),
        ));
    }
    for (m, &beta) in t.expansion.iter().enumerate() {
        non_negative(format!("thermal.expansion[{m}]"), beta)?;
    }
    if t.softening.len() != laws {
        return Err(SetupError::invalid(
            "thermal.softening",
            format!(
                "one entry per joint law is needed: {laws} laws, {} entries",
                t.softening.len()
            ),
        ));
    }
    for (l, soft) in t.softening.iter().enumerate() {
        if let Some(law) = soft {
            law.validate(&format!("thermal.softening[{l}]"), t_ref)?;
        }
    }
    if !t.conduction_radius_factor.is_empty() && t.conduction_radius_factor.len() != laws {
        return Err(SetupError::invalid(
            "thermal.conduction_radius_factor",
            format!(
                "one factor per joint law is needed: {laws} laws, {} factors",
                t.conduction_radius_factor.len()
            ),
        ));
    }
    for (l, &f) in t.conduction_radius_factor.iter().enumerate() {
        if !(f.is_finite() && f > 0.0) {
            return Err(SetupError::invalid(
                format!("thermal.conduction_radius_factor[{l}]"),
                format!("must be finite and > 0, got {f}"),
            ));
        }
    }
    Ok(())
}

/// The keys of a driven motion: a servo's gain and speed, an axis, a finite force.
fn motion(key: &str, motion: &crate::setup::Motion) -> Result<(), SetupError> {
    use crate::setup::Motion;
    if let Motion::Servo {
        gain, max_speed, ..
    } = *motion
    {
        positive(format!("{key}.servo_gain"), gain)?;
        positive(format!("{key}.max_speed"), max_speed)?;
    }
    if let Motion::Force { axis, force, .. } | Motion::Servo { axis, force, .. } = *motion {
        if axis > 2 {
            return Err(SetupError::invalid(
                format!("{key}.axis"),
                "axis must be x, y or z",
            ));
        }
        if !force.is_finite() {
            return Err(SetupError::invalid(
                format!("{key}.force"),
                "must be finite",
            ));
        }
    }
    Ok(())
}

/// A load: on an existing group of free particles, its force finite.
fn load(key: &str, l: &crate::setup::LoadSpec, setup: &MechanicalSetup) -> Result<(), SetupError> {
    match setup.groups.get(l.group) {
        None => {
            return Err(SetupError::invalid(
                format!("{key}.group"),
                format!("group {} does not exist", l.group),
            ));
        }
        Some(g) if g.motion != crate::setup::Motion::Free => {
            return Err(SetupError::invalid(
                format!("{key}.group"),
                format!(
                    "group '{}' is rigid: a load acts on free particles (give a rigid group motion = \"force\")",
                    g.name
                ),
            ));
        }
        Some(_) => {}
    }
    if !l.force.iter().all(|f| f.is_finite()) {
        return Err(SetupError::invalid(
            format!("{key}.force"),
            "must be finite",
        ));
    }
    Ok(())
}

/// A stage: its drivers on rigid groups and rigid themselves, its loads as
/// the scene's, its damping ≥ 0.
fn stage(
    key: &str,
    stage: &crate::stage::StageSpec,
    setup: &MechanicalSetup,
) -> Result<(), SetupError> {
    use crate::setup::Motion;
    for (k, d) in stage.drivers.iter().enumerate() {
        let dkey = format!("{key}.group[{k}]");
        let Some(g) = setup.groups.get(d.group) else {
            return Err(SetupError::invalid(
                dkey,
                format!("group {} does not exist", d.group),
            ));
        };
        if g.motion == Motion::Free || d.motion == Motion::Free {
            return Err(SetupError::invalid(
                format!("{dkey}.motion"),
                format!(
                    "group '{}' is {} for the whole run: a stage changes the motion of a rigid group only (free particles are not made rigid, nor a rigid group free)",
                    g.name,
                    if g.motion == Motion::Free {
                        "free"
                    } else {
                        "rigid"
                    }
                ),
            ));
        }
        motion(&dkey, &d.motion)?;
    }
    for (k, d) in stage.walls.iter().enumerate() {
        let dkey = format!("{key}.wall[{k}]");
        let Some(w) = setup.walls.get(d.group) else {
            return Err(SetupError::invalid(
                dkey,
                format!("wall {} does not exist", d.group),
            ));
        };
        if d.motion == Motion::Free {
            return Err(SetupError::invalid(
                format!("{dkey}.motion"),
                "a wall is never free",
            ));
        }
        if matches!(d.motion, Motion::Force { .. }) && w.mass <= 0.0 {
            return Err(SetupError::invalid(
                format!("{dkey}.motion"),
                format!(
                    "wall '{}' has no mass: a stage gives motion = \"force\" to a wall whose scene motion is \"force\" (with its mass)",
                    w.name
                ),
            ));
        }
        motion(&dkey, &d.motion)?;
    }
    for (k, l) in stage.loads.iter().enumerate() {
        load(&format!("{key}.load[{k}]"), l, setup)?;
    }
    if let Some(c) = stage.background_damping {
        non_negative(format!("{key}.background_damping"), c)?;
    }
    Ok(())
}

/// A wall: its material, a driven motion (a force on a mass), its shape
/// and bounds finite.
fn wall(key: &str, w: &crate::wall::WallSpec, setup: &MechanicalSetup) -> Result<(), SetupError> {
    use crate::setup::Motion;
    use crate::wall::WallShape;
    if w.material >= setup.materials.len() {
        return Err(SetupError::invalid(
            format!("{key}.material"),
            "unknown material",
        ));
    }
    if w.motion == Motion::Free {
        return Err(SetupError::invalid(
            format!("{key}.motion"),
            "a wall is never free",
        ));
    }
    motion(key, &w.motion)?;
    if matches!(w.motion, Motion::Force { .. }) {
        positive(format!("{key}.mass"), w.mass)?;
    }
    let unit = |v: &crate::Vec3| (v.norm() - 1.0).abs() < 1e-12;
    let ok = match &w.shape {
        WallShape::Plane { point, normal } => point.iter().all(|x| x.is_finite()) && unit(normal),
        WallShape::Cylinder {
            point,
            direction,
            radius,
            ..
        } => {
            point.iter().all(|x| x.is_finite())
                && unit(direction)
                && *radius > 0.0
                && radius.is_finite()
        }
    };
    if !ok {
        return Err(SetupError::invalid(
            format!("{key}.shape"),
            "a finite point, a unit normal or direction, a radius > 0",
        ));
    }
    if !w.spin.is_finite() {
        return Err(SetupError::invalid(format!("{key}.spin"), "must be finite"));
    }
    Ok(())
}

/// A turning group: rigid, its ω and centre finite (ω along y in 2D), not
/// in a periodic box (its members are wrapped one by one).
fn turning(
    key: &str,
    g: &crate::setup::GroupSpec,
    setup: &MechanicalSetup,
) -> Result<(), SetupError> {
    use crate::setup::{Motion, Rotation};
    let w = match g.rotation {
        Rotation::None => return Ok(()),
        Rotation::Imposed(w) | Rotation::Free(w) => w,
    };
    if g.motion == Motion::Free {
        return Err(SetupError::invalid(
            format!("{key}.rotation"),
            "a free group does not turn as one body",
        ));
    }
    if !w
        .iter()
        .chain(g.centre.iter().flatten())
        .all(|x| x.is_finite())
    {
        return Err(SetupError::invalid(
            format!("{key}.angular_velocity"),
            "must be finite",
        ));
    }
    if setup.dimension == Dimension::Two && (w.x != 0.0 || w.z != 0.0) {
        return Err(SetupError::invalid(
            format!("{key}.angular_velocity"),
            "a 2D scene turns about y only: [0, ω, 0]",
        ));
    }
    if setup.periodic.iter().any(|&p| p) {
        return Err(SetupError::invalid(
            format!("{key}.rotation"),
            "a turning group in a periodic box is not supported (its members are wrapped one by one)",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::setup::spaced_spheres;
    use crate::softening::SofteningLaw;

    fn with_thermal(t: ThermalCoupling) -> MechanicalSetup {
        MechanicalSetup {
            thermal: Some(t),
            ..spaced_spheres(2)
        }
    }

    fn good() -> ThermalCoupling {
        ThermalCoupling {
            reference_temperature: 300.0,
            expansion: vec![1e-5],
            softening: vec![],
            conduction_radius_factor: vec![],
        }
    }

    #[test]
    fn thermal_coupling_errors_name_the_key() {
        assert_eq!(validate(&with_thermal(good())), Ok(()));
        let key = |t: ThermalCoupling| validate(&with_thermal(t)).unwrap_err().key().to_string();
        assert_eq!(
            key(ThermalCoupling {
                reference_temperature: f64::NAN,
                ..good()
            }),
            "thermal.reference_temperature"
        );
        assert_eq!(
            key(ThermalCoupling {
                expansion: vec![],
                ..good()
            }),
            "thermal.expansion"
        );
        for beta in [-1e-6, f64::INFINITY, f64::NAN] {
            assert_eq!(
                key(ThermalCoupling {
                    expansion: vec![beta],
                    ..good()
                }),
                "thermal.expansion[0]"
            );
        }
        assert_eq!(
            key(ThermalCoupling {
                softening: vec![None],
                ..good()
            }),
            "thermal.softening"
        );
        let mut s = with_thermal(ThermalCoupling {
            softening: vec![None, Some(SofteningLaw::Linear { temperature: 300.0 })],
            ..good()
        });
        let law = crate::setup::BondLawSpec {
            stiffness: 1.0,
            tangential_stiffness: 1.0,
            damping: 0.0,
            rupture: crate::setup::RuptureSpec::Unbreakable,
            compressive_rupture: None,
        };
        for name in ["a", "b"] {
            s.solids.push(crate::setup::SolidSpec {
                name: name.into(),
                bond: law.into(),
                tolerance: 0.0,
                pair_laws: Vec::new(),
                contact_while_bonded: false,
            });
        }
        let e = validate(&s).unwrap_err();
        assert_eq!(e.key(), "thermal.softening[1]");
        assert!(e.to_string().contains("above T_ref = 300"), "{e}");
        s.thermal.as_mut().unwrap().softening[1] =
            Some(SofteningLaw::Linear { temperature: 301.0 });
        assert_eq!(validate(&s), Ok(()));
    }
}
