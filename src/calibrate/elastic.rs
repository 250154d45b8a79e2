//! Uniaxial tension and compression at a small strain: Young's modulus and
//! Poisson's ratio.
//!
//! The lower grip is held; the upper grip is a rigid body under an imposed
//! force F along the axis, free along it and held across (`Motion::Force`).
//! The test relaxes to equilibrium and fits, over the interior of the
//! measuring region (`Sample::interior`), the axial displacement against the
//! axial initial position (slope ε_a) and each lateral one against its own
//! (slopes ε_l): E = σ / ε_a, ν = −⟨ε_l⟩ / ε_a, with σ the interior's stress
//! from its joints (Love–Weber, free of the surface layer, whose particles
//! have fewer joints), or F / A when contacts carry force too. (F / A)/ε_a,
//! the sample's modulus with its surface layer, is reported beside it. It has converged when E and ν change by
//! less than 10⁻⁵ (relative) between two evaluations and the grip force
//! balances F to 10⁻⁴. F is chosen for a strain of about 10⁻⁴ (10⁻⁵, 10⁻⁶
//! if joints break) from the
//! joints' normal stiffness K (E ≈ K / d̄ in 3D, K in 2D), small enough for
//! the response to be linear and large enough for round-off not to matter.

use grit_mechanical::setup::Motion;
use grit_mechanical::{MechanicalSolver, Vec3};

use super::error::CalibrateError;
use super::relax::{Damping, relax};
use super::sample::{Sample, slope};

/// What one elastic test measured.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Elastic {
    /// σ/ε of the interior (the bulk).
    pub young_modulus: f64,
    /// (F/A)/ε: the sample's with its surface layer.
    pub sample_modulus: f64,
    pub poisson_ratio: f64,
    /// G₁₂ = τ₁₂ / γ₁₂ in the material's axes (`Sample::material_angle`),
    /// from the interior's stress and strain tensors ([`shear_modulus`]);
    /// None when not asked or the axes are near the load's.
    pub shear_modulus: Option<f64>,
    /// ε_a reached.
    pub strain: f64,
    pub steps: u64,
    /// |ε| at which the most loaded joint would break under this sign of
    /// load, by linear scaling of this test's joint forces (None: no joint
    /// breaks under it: unbreakable, or in compression without
    /// `compressive_rupture`).
    pub first_rupture_strain: Option<f64>,
    /// The same for the joint law whose first joint breaks last (a
    /// composite's fibres after its matrix).
    pub last_law_rupture_strain: Option<f64>,
}

pub const TARGET_STRAIN: f64 = 1e-4;
const TOLERANCE: f64 = 1e-5;
const BALANCE: f64 = 1e-4;
/// Evaluations (a quarter period of the lowest axial mode apart) before giving up.
const MAX_EVALUATIONS: u64 = 400;

/// The strains (ε_a, ⟨ε_l⟩) of the region in the current state.
pub fn strains(sample: &Sample, m: &MechanicalSolver) -> (f64, f64) {
    let index = m.index_of_id();
    let p = m.particles();
    let interior = sample.region.iter().copied().filter(|&id| {
        sample
            .interior
            .contains(&sample.setup.particles[id].position)
    });
    let fit = |a: usize| {
        slope(interior.clone().map(|id| {
            let x0 = sample.setup.particles[id].position[a];
            (x0, p.position[index[id] as usize][a] - x0)
        }))
    };
    let lateral = sample.lateral.iter().map(|&a| fit(a)).sum::<f64>() / sample.lateral.len() as f64;
    (fit(sample.axis), lateral)
}

/// σ_aa of the interior from the joints (Love–Weber: (1/V) Σ l_a f_a, l =
/// x_j − x_i, f the force on i), or None when contacts also carry force.
pub fn interior_stress(sample: &Sample, m: &MechanicalSolver) -> Option<f64> {
    if m.contact_count() > 0 {
        return None;
    }
    let bonds = m.bonds()?;
    let x = &m.particles().position;
    let a = sample.axis;
    Some(
        sample
            .interior
            .density((0..bonds.len()).filter(|&b| bonds.intact[b]).map(|b| {
                let (xi, xj) = (x[bonds.i[b] as usize], x[bonds.j[b] as usize]);
                (0.5 * (xi + xj), (xj - xi)[a] * bonds.slots[b].force_i[a])
            })),
    )
}

/// How far (degrees) the material's axes must be from the load's for a
/// uniaxial test to load shear in them: the shear stress in the material's
/// axes is σ sin 2θ / 2.
pub const SHEAR_ANGLE_MARGIN: f64 = 5.0;

/// The in-plane (x–z) stress tensor of the interior from its joints
/// (Love–Weber, symmetrised): [σ_xx, σ_zz, σ_xz]; None when contacts also
/// carry force.
fn interior_stress_tensor(sample: &Sample, m: &MechanicalSolver) -> Option<[f64; 3]> {
    if m.contact_count() > 0 {
        return None;
    }
    let bonds = m.bonds()?;
    let x = &m.particles().position;
    let intact = (0..bonds.len()).filter(|&b| bonds.intact[b]);
    let component = |a: usize, c: usize| {
        sample.interior.density(intact.clone().map(|b| {
            let (xi, xj) = (x[bonds.i[b] as usize], x[bonds.j[b] as usize]);
            let (l, f) = (xj - xi, bonds.slots[b].force_i);
            (0.5 * (xi + xj), 0.5 * (l[a] * f[c] + l[c] * f[a]))
        }))
    };
    Some([component(0, 0), component(2, 2), component(0, 2)])
}

/// The in-plane (x–z) strain tensor of the interior, [ε_xx, ε_zz, ε_xz]: the
/// symmetric part of the displacement gradient fitted (least squares,
/// weighted by the interior's window, as the stress) to u(X) = c + ∇u X.
fn interior_strain_tensor(sample: &Sample, m: &MechanicalSolver) -> Option<[f64; 3]> {
    let index = m.index_of_id();
    let p = m.particles();
    // weighted normal equations of [1, X, Z] for u_x and u_z
    let mut a = nalgebra::Matrix3::<f64>::zeros();
    let mut b = nalgebra::Matrix3x2::<f64>::zeros();
    for (id, spec) in sample.setup.particles.iter().enumerate() {
        let w = sample.interior.weight(&spec.position);
        if w <= 0.0 {
            continue;
        }
        let x0 = spec.position;
        let u = p.position[index[id] as usize] - x0;
        let row = nalgebra::Vector3::new(1.0, x0[0], x0[2]);
        a += w * row * row.transpose();
        b += w * row * nalgebra::RowVector2::new(u[0], u[2]);
    }
    let g = a.lu().solve(&b)?;
    // g[(1, c)] = ∂u_c/∂x, g[(2, c)] = ∂u_c/∂z
    Some([g[(1, 0)], g[(2, 1)], 0.5 * (g[(2, 0)] + g[(1, 1)])])
}

/// G₁₂ = τ₁₂ / (2 ε₁₂) in axes at θ from +x toward +z: with n₁ = (cos θ,
/// sin θ), n₂ = (−sin θ, cos θ), τ₁₂ = n₁·σ n₂ and ε₁₂ = n₁·ε n₂ of the
/// interior's tensors. The interior's means obey the material's law
/// whatever the grips make of the state, so an off-axis uniaxial test gives
/// G₁₂ of an orthotropic solid (for an isotropic one, E / (2(1 + ν))).
pub fn shear_modulus(sample: &Sample, m: &MechanicalSolver, theta: f64) -> Option<f64> {
    let [sxx, szz, sxz] = interior_stress_tensor(sample, m)?;
    let [exx, ezz, exz] = interior_strain_tensor(sample, m)?;
    let (sin, cos) = theta.sin_cos();
    let rotated = |xx: f64, zz: f64, xz: f64| (zz - xx) * sin * cos + xz * (cos * cos - sin * sin);
    Some(rotated(sxx, szz, sxz) / (2.0 * rotated(exx, ezz, exz)))
}

/// The normal stiffness of the sample's joints (the solid's own law).
pub fn joint_stiffness(sample: &Sample) -> Result<f64, CalibrateError> {
    let laws =
        grit_mechanical::models::bond::BondLaws::new(&[("solid", sample.setup.solids[0].bond)])?;
    Ok(laws.springs()[0][0].stiffness)
}

/// One test: `sign` +1 pulls, −1 pushes. A test in which joints break (the
/// load of a random packing concentrates on a few) is repeated at a ten
/// times smaller strain, down to 10⁻⁶: the response being linear, E and ν do
/// not depend on it.
pub fn elastic(
    sample: &Sample,
    sign: f64,
    mut tick: impl FnMut(u64),
) -> Result<Elastic, CalibrateError> {
    let mut strain = TARGET_STRAIN;
    loop {
        match elastic_at(sample, sign, strain, &mut tick) {
            Err(CalibrateError::Failed { .. }) if strain > 1.5e-6 => strain /= 10.0,
            other => return other,
        }
    }
}

fn elastic_at(
    sample: &Sample,
    sign: f64,
    strain: f64,
    tick: impl FnMut(u64),
) -> Result<Elastic, CalibrateError> {
    let test = if sign > 0.0 { "tension" } else { "compression" };
    let k = joint_stiffness(sample)?;
    let e_guess = k / sample.mean_diameter.powi(sample.dimension as i32 - 2);
    let force = sign * strain * e_guess * sample.area;
    let a = sample.axis;
    let setup = sample.with_upper_grip(Motion::Force {
        axis: a,
        force,
        velocity: Vec3::zeros(),
    });
    let mut m = MechanicalSolver::new(&setup)?;
    let sigma = force / sample.area;
    let mut last_nu = f64::NAN;
    let measure = |m: &MechanicalSolver| {
        let (ea, el) = strains(sample, m);
        let nu = -el / ea;
        let steady = (nu - last_nu).abs() <= TOLERANCE;
        last_nu = nu;
        let balance = (m.group_force(2)[a] + force).abs() <= BALANCE * force.abs();
        (
            interior_stress(sample, m).unwrap_or(sigma) / ea,
            steady && balance,
        )
    };
    // the lowest axial mode of a held–free bar: ω₁ = π c / (2 L), c = √(E/ρ)
    let omega =
        std::f64::consts::PI * (e_guess / sample.density).sqrt() / (2.0 * sample.free_length);
    let every = (0.25 * std::f64::consts::TAU / omega / m.time_step())
        .ceil()
        .max(10.0) as u64;
    let (e, steps) = relax(
        &mut m,
        Damping::Viscous(2.0 * omega),
        every,
        MAX_EVALUATIONS * every,
        TOLERANCE,
        measure,
        tick,
    )
    .map_err(|steps| CalibrateError::NotConverged {
        test,
        steps,
        what: "E and ν still changing".into(),
    })?;
    if m.broken_bonds() > 0 {
        return Err(CalibrateError::Failed {
            test,
            what: format!(
                "{} joints broke at a strain of {strain:e}: the solid is too weak to be calibrated elastically",
                m.broken_bonds()
            ),
        });
    }
    let (ea, el) = strains(sample, &m);
    let sample_modulus = sigma / ea;
    let ruptures = rupture_strains(&m, ea);
    let shear_modulus = sample
        .material_angle
        .filter(|t| (2.0 * t).sin().abs() >= (2.0 * SHEAR_ANGLE_MARGIN).to_radians().sin())
        .and_then(|t| shear_modulus(sample, &m, t));
    Ok(Elastic {
        young_modulus: e,
        sample_modulus,
        poisson_ratio: -el / ea,
        shear_modulus,
        strain: ea,
        steps,
        first_rupture_strain: ruptures.map(|r| r.0),
        last_law_rupture_strain: ruptures.map(|r| r.1),
    })
}

/// Per joint law, |ε_a| / (the largest load of its joints as a fraction of
/// their rupture threshold, [`grit_mechanical::models::bond::BondLaws::rupture_load`]): the strain at which
/// the law's first joint would break under this sign of load. Returns (the
/// smallest, the largest) over the laws that can break under it.
fn rupture_strains(m: &MechanicalSolver, strain: f64) -> Option<(f64, f64)> {
    let bonds = m.bonds()?;
    let mut worst = vec![0.0_f64; bonds.laws.len()];
    for (b, slot) in bonds.slots.iter().enumerate() {
        if !bonds.intact[b] {
            continue;
        }
        let law = bonds.law[b] as usize;
        let load = bonds
            .laws
            .rupture_load(law, slot.normal_force, slot.tangential_force);
        worst[law] = worst[law].max(load);
    }
    let strains: Vec<f64> = worst
        .iter()
        .filter(|&&w| w > 0.0)
        .map(|w| strain.abs() / w)
        .collect();
    let first = strains.iter().copied().fold(f64::INFINITY, f64::min);
    let last = strains.iter().copied().fold(0.0, f64::max);
    (!strains.is_empty()).then_some((first, last))
}
