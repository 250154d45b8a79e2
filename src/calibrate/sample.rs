//! The sample of a virtual test: a box of the solid's particles as the scene
//! builds them, gripped at its two ends along the loading axis.
//!
//! The box is the whole solid when it has at most [`MAX_PARTICLES`] and is at
//! most twice as long along the axis as it is across; else a centred box,
//! twice as long along the axis as across (as its thinnest lateral extent),
//! cut to at most that many. Its joints are made again at set-up from the same positions and
//! laws, so they are the solid's, except those across a periodic boundary or
//! the cut. The grips are the particles whose centres lie within one mean
//! diameter d̄ of the two end faces; the measuring region is the middle 40 %
//! of the length, where the ends' constraint has died out (Saint-Venant).
//!
//! Section A follows the particle count, not the hull of the centres: with φ
//! the packing's volume fraction in the interior of the region, A =
//! Σ_region V_i / (φ L_region). φ is the slope of the particle volume inside
//! a box against the box's volume, over boxes whose lateral faces lie d̄ to
//! 2 d̄ in from the sample's (a least-squares line whose intercept takes up
//! the surface layer and whose many boxes average out the lattice planes). A
//! lattice of n columns of spacing s is then n s wide, the width a continuum
//! of the same material would have.

use grit_mechanical::setup::Dimension;
use grit_mechanical::setup::{GroupSpec, Motion, ParticleSpec, TimeStep};
use grit_mechanical::{MechanicalSetup, Vec3};

use super::error::CalibrateError;
use crate::build::common::{axes, particle_volume};

/// Largest sample (particles); cost grows with it, accuracy saturates.
pub const MAX_PARTICLES: [usize; 2] = [2_500, 4_000];
/// Smallest representative sample: particles, and diameters across.
pub const MIN_PARTICLES: [usize; 2] = [150, 400];
pub const MIN_ACROSS: f64 = 8.0;

/// A sample and its geometry; ids are the particles' indices in `setup`.
#[derive(Debug, Clone)]
pub struct Sample {
    pub solid: String,
    /// Groups: 0 free, 1 the lower grip (held), 2 the upper one (per test).
    pub setup: MechanicalSetup,
    pub dimension: usize,
    pub axis: usize,
    /// The one (2D) or two (3D) lateral axes.
    pub lateral: Vec<usize>,
    pub lower_grip: Vec<usize>,
    pub upper_grip: Vec<usize>,
    /// Particles of the measuring region.
    pub region: Vec<usize>,
    /// Section A (m²; m per unit thickness in 2D) and region length (m).
    pub area: f64,
    pub region_length: f64,
    /// Distance between the two grips' inner faces (m).
    pub free_length: f64,
    /// Mass over volume of the material (kg/m³).
    pub density: f64,
    pub volume_fraction: f64,
    pub mean_diameter: f64,
    pub interior: Interior,
    /// Joints made at set-up.
    pub joints: usize,
    /// The material's first axis in the x–z plane (radians from +x toward
    /// +z), for the shear modulus in its axes; None: not asked.
    pub material_angle: Option<f64>,
}

/// The interior of the measuring region: its axial extent, and laterally the
/// sample's extent less an inset of d̄ to 2 d̄ on each side.
#[derive(Debug, Clone)]
pub struct Interior {
    lower: Vec3,
    upper: Vec3,
    axial: (f64, f64),
    axis: usize,
    lateral: Vec<usize>,
    mean_diameter: f64,
}

impl Interior {
    /// The window's ramp width: 2 d̄.
    fn ramp(&self) -> f64 {
        2.0 * self.mean_diameter
    }

    /// 0 outside [a, b], rising linearly to 1 over the ramp width inside.
    fn window(&self, x: f64, a: f64, b: f64) -> f64 {
        let t = self.ramp();
        ((x - a) / t).clamp(0.0, 1.0) * ((b - x) / t).clamp(0.0, 1.0)
    }

    /// The weight of the axial window at `x`.
    pub fn axial_weight(&self, x: &Vec3) -> f64 {
        self.window(x[self.axis], self.axial.0, self.axial.1)
    }

    /// ∫ of the axial window along the axis.
    pub fn axial_length(&self) -> f64 {
        self.axial.1 - self.axial.0 - self.ramp()
    }

    /// The weight of the interior window at `x`: the axial one times, per
    /// lateral axis, one that is 0 in the surface layer (within d̄ of the
    /// sample's faces) and rises to 1 over 2 d̄.
    pub fn weight(&self, x: &Vec3) -> f64 {
        self.lateral.iter().fold(self.axial_weight(x), |w, &a| {
            w * self.window(
                x[a],
                self.lower[a] + self.mean_diameter,
                self.upper[a] - self.mean_diameter,
            )
        })
    }

    /// Whether `x` is inside the window.
    pub fn contains(&self, x: &Vec3) -> bool {
        self.weight(x) > 0.0
    }

    /// The amount per volume of a quantity carried by points (values at
    /// positions) in the interior: Σ w v / ∫ w dV with the window
    /// [`Self::weight`], whose ramps (2 d̄, longer than the plane spacing of
    /// the packings) average out the lattice planes, and which leaves out
    /// the surface layer.
    pub fn density(&self, items: impl Iterator<Item = (Vec3, f64)>) -> f64 {
        let volume = self.lateral.iter().fold(self.axial_length(), |v, &a| {
            v * (self.upper[a] - self.lower[a] - 2.0 * self.mean_diameter - self.ramp())
        });
        items.map(|(x, v)| self.weight(&x) * v).sum::<f64>() / volume
    }
}

/// The solid `name`'s sample along `axis` (None: its longest extent).
pub fn sample(
    setup: &MechanicalSetup,
    file: &str,
    name: &str,
    axis: Option<usize>,
) -> Result<Sample, CalibrateError> {
    let s = setup
        .solids
        .iter()
        .position(|x| x.name == name)
        .ok_or_else(|| CalibrateError::NoSolid {
            file: file.to_string(),
            name: name.to_string(),
            known: known(setup),
        })?;
    let dimension = match setup.dimension {
        Dimension::Two => 2,
        Dimension::Three => 3,
    };
    let axes = axes(dimension == 2);
    let members: Vec<&ParticleSpec> = setup
        .particles
        .iter()
        .filter(|p| p.solid == Some(s))
        .collect();
    let (lo, hi) = bounds(members.iter().map(|p| p.position));
    let axis = match axis {
        Some(a) if axes.contains(&a) => a,
        Some(a) => {
            return Err(CalibrateError::Axis {
                name: name.to_string(),
                axis: ['x', 'y', 'z'][a],
                dimension,
            });
        }
        None => *axes
            .iter()
            .max_by(|&&a, &&b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
            .expect("an axis"),
    };
    let lateral: Vec<usize> = axes.iter().copied().filter(|&a| a != axis).collect();
    let kept = cut(&members, &lo, &hi, axis, MAX_PARTICLES[dimension - 2]);
    let mean_diameter = crate::build::common::mean_diameter(kept.iter().map(|p| p.radius));
    let (lo, hi) = bounds(kept.iter().map(|p| p.position));
    let across = lateral
        .iter()
        .map(|&a| (hi[a] - lo[a]) / mean_diameter + 1.0)
        .fold(f64::INFINITY, f64::min);
    if kept.len() < MIN_PARTICLES[dimension - 2] || across < MIN_ACROSS || kept.is_empty() {
        return Err(CalibrateError::TooSmall {
            name: name.to_string(),
            count: kept.len(),
            across: if kept.is_empty() { 0.0 } else { across },
            min_count: MIN_PARTICLES[dimension - 2],
            min_across: MIN_ACROSS,
            dimension,
        });
    }
    Ok(assemble(
        setup,
        s,
        kept,
        dimension,
        axis,
        lateral,
        mean_diameter,
    ))
}

fn known(setup: &MechanicalSetup) -> String {
    if setup.solids.is_empty() {
        return "none".into();
    }
    let names: Vec<String> = setup
        .solids
        .iter()
        .map(|s| format!("'{}'", s.name))
        .collect();
    names.join(", ")
}

fn bounds(points: impl Iterator<Item = Vec3>) -> (Vec3, Vec3) {
    points.fold(
        (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)),
        |(lo, hi), x| (lo.inf(&x), hi.sup(&x)),
    )
}

/// The members inside the centred box of half-extents t (lateral) and 2t
/// (axis), each capped at the solid's, with t the largest that keeps at most
/// `max` particles (bisection) and no more than the thinnest lateral half
/// extent (so a thin layer gives a sample twice as long as it is thick).
fn cut<'a>(
    members: &[&'a ParticleSpec],
    lo: &Vec3,
    hi: &Vec3,
    axis: usize,
    max: usize,
) -> Vec<&'a ParticleSpec> {
    let centre = 0.5 * (lo + hi);
    let thinnest = (0..3)
        .filter(|&a| a != axis && hi[a] > lo[a])
        .map(|a| 0.5 * (hi[a] - lo[a]))
        .fold(f64::INFINITY, f64::min);
    if members.len() <= max && hi[axis] - lo[axis] <= 4.0 * thinnest {
        return members.to_vec();
    }
    let inside = |t: f64| {
        members
            .iter()
            .copied()
            .filter(|p| {
                (0..3).all(|a| {
                    let half = if a == axis { 2.0 * t } else { t };
                    (p.position[a] - centre[a]).abs() <= half.min(0.5 * (hi[a] - lo[a]))
                })
            })
            .collect::<Vec<_>>()
    };
    let (mut a, mut b) = (0.0, thinnest);
    if inside(b).len() <= max {
        return inside(b);
    }
    for _ in 0..60 {
        let t = 0.5 * (a + b);
        if inside(t).len() <= max {
            a = t;
        } else {
            b = t;
        }
    }
    inside(a)
}

fn assemble(
    setup: &MechanicalSetup,
    s: usize,
    kept: Vec<&ParticleSpec>,
    dimension: usize,
    axis: usize,
    lateral: Vec<usize>,
    d: f64,
) -> Sample {
    let (lo, hi) = bounds(kept.iter().map(|p| p.position));
    let solid = setup.solids[s].clone();
    let particles: Vec<ParticleSpec> = kept
        .iter()
        .map(|p| ParticleSpec {
            velocity: Vec3::zeros(),
            angular_velocity: Vec3::zeros(),
            group: if p.position[axis] < lo[axis] + d {
                1
            } else if p.position[axis] > hi[axis] - d {
                2
            } else {
                0
            },
            solid: Some(0),
            ..**p
        })
        .collect();
    let pick = |g: usize| -> Vec<usize> {
        (0..particles.len())
            .filter(|&i| particles[i].group == g)
            .collect()
    };
    let (lower_grip, upper_grip) = (pick(1), pick(2));
    let length = hi[axis] - lo[axis];
    let (r0, r1) = (lo[axis] + 0.3 * length, hi[axis] - 0.3 * length);
    let region: Vec<usize> = (0..particles.len())
        .filter(|&i| (r0..=r1).contains(&particles[i].position[axis]))
        .collect();
    let region_length = r1 - r0;
    let interior = Interior {
        lower: lo,
        upper: hi,
        axial: (r0, r1),
        axis,
        lateral: lateral.clone(),
        mean_diameter: d,
    };
    let volume_fraction = interior.density(
        particles
            .iter()
            .map(|p| (p.position, particle_volume(dimension == 2, p.radius))),
    );
    let area = particles
        .iter()
        .map(|p| interior.axial_weight(&p.position) * particle_volume(dimension == 2, p.radius))
        .sum::<f64>()
        / (volume_fraction * interior.axial_length());
    let mass: f64 = region
        .iter()
        .map(|&i| {
            setup.materials[particles[i].material].density
                * particle_volume(dimension == 2, particles[i].radius)
        })
        .sum();
    let density = mass / (area * region_length);
    let free_length = length - 2.0 * d;
    let mut sample_setup = MechanicalSetup {
        periodic: [false; 3],
        gravity: Vec3::zeros(),
        groups: vec![
            GroupSpec {
                name: "free".into(),
                motion: Motion::Free,
                ramp: Default::default(),
                rotation: Default::default(),
                centre: None,
            },
            GroupSpec {
                name: "lower_grip".into(),
                motion: Motion::Fixed,
                ramp: Default::default(),
                rotation: Default::default(),
                centre: None,
            },
            GroupSpec {
                name: "upper_grip".into(),
                motion: Motion::Fixed,
                ramp: Default::default(),
                rotation: Default::default(),
                centre: None,
            },
        ],
        solids: vec![solid],
        particles,
        thermal: None,
        ..setup.clone()
    };
    let (time_step, joints) = stable_step(&sample_setup);
    sample_setup.time_step = time_step;
    Sample {
        solid: setup.solids[s].name.clone(),
        setup: sample_setup,
        dimension,
        axis,
        lateral,
        lower_grip,
        upper_grip,
        region,
        area,
        region_length,
        free_length,
        density,
        volume_fraction,
        mean_diameter: d,
        interior,
        joints,
        material_angle: None,
    }
}

/// 0.9 Δt_c / √z_max, z_max the most joints of a particle, and the number
/// of joints: the critical step is a two-body bound, and a particle with z
/// joints oscillates up to √z faster (docs/mechanics.md, "Integration and the
/// time step"); the virtual tests are quasi-static, so their step does not
/// change what they measure. When the set-up is refused, z = 1 and no joints
/// (the tests then report why).
fn stable_step(setup: &MechanicalSetup) -> (TimeStep, usize) {
    let m = grit_mechanical::MechanicalSolver::new(setup).ok();
    let bonds = m.as_ref().and_then(|m| m.bonds());
    let z = bonds
        .and_then(|b| b.count.iter().copied().max())
        .unwrap_or(1)
        .max(1);
    let joints = bonds.map_or(0, |b| b.len());
    (TimeStep::Fraction(0.9 / f64::from(z).sqrt()), joints)
}

impl Sample {
    /// The sample's set-up with the upper grip moved by `motion`.
    pub fn with_upper_grip(&self, motion: Motion) -> MechanicalSetup {
        let mut s = self.setup.clone();
        s.groups[2].motion = motion;
        s
    }

    /// The same set-up with every particle free (the conduction test).
    pub fn all_free(&self) -> MechanicalSetup {
        let mut s = self.setup.clone();
        s.particles.iter_mut().for_each(|p| p.group = 0);
        s
    }
}

/// Least-squares slope of y against x.
pub fn slope(points: impl Iterator<Item = (f64, f64)> + Clone) -> f64 {
    let n = points.clone().count() as f64;
    let (mx, my) = points
        .clone()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (sxy, sxx) = points.fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    sxy / sxx
}
