//! Small scene builders shared by the verification tests.
#![allow(dead_code)]

use grit_mechanical::Vec3;
use grit_mechanical::setup::*;

pub fn contact(stiffness: f64, damping: f64) -> ContactParams {
    ContactParams {
        stiffness,
        damping,
        adhesion: 0.0,
        friction: 0.0,
        tangential_stiffness: stiffness * 2.0 / 7.0,
    }
}

pub fn material(density: f64, c: impl Into<ContactSpec>) -> MaterialSpec {
    MaterialSpec {
        name: "m".into(),
        density,
        contact: c.into(),
    }
}

pub fn particle(x: Vec3, v: Vec3, radius: f64) -> ParticleSpec {
    ParticleSpec {
        position: x,
        velocity: v,
        angular_velocity: Vec3::zeros(),
        radius,
        material: 0,
        group: 0,
        solid: None,
    }
}

pub fn setup(
    dimension: Dimension,
    materials: Vec<MaterialSpec>,
    particles: Vec<ParticleSpec>,
    fraction: f64,
) -> MechanicalSetup {
    MechanicalSetup {
        dimension,
        periodic: [false; 3],
        box_lower: Vec3::zeros(),
        box_upper: Vec3::zeros(),
        gravity: Vec3::zeros(),
        materials,
        interactions: vec![],
        groups: vec![GroupSpec {
            name: "free".into(),
            motion: Motion::Free,
            ramp: Default::default(),
            rotation: Default::default(),
            centre: None,
        }],
        solids: vec![],
        particles,
        time_step: TimeStep::Fraction(fraction),
        skin: 0.1 * particles_mean_radius(),
        thermal: None,
        impact_speed: None,
        background_damping: 0.0,
        loads: Vec::new(),
        stages: Vec::new(),
        walls: Vec::new(),
    }
}

fn particles_mean_radius() -> f64 {
    1.0
}

pub fn group(name: &str, motion: Motion) -> GroupSpec {
    GroupSpec {
        name: name.into(),
        motion,
        ramp: Default::default(),
        rotation: Default::default(),
        centre: None,
    }
}

pub fn bond_law(stiffness: f64, damping: f64, rupture: RuptureSpec) -> BondLawSpec {
    BondLawSpec {
        stiffness,
        // a quarter of the normal stiffness: 3.5 k (spheres) or 3 k (discs) stays
        // below K, so the normal spring sets the critical step
        tangential_stiffness: 0.25 * stiffness,
        damping,
        rupture,
        compressive_rupture: None,
    }
}

pub fn solid(bond: BondLawSpec, tolerance: f64) -> SolidSpec {
    SolidSpec {
        name: "solid".into(),
        bond: bond.into(),
        tolerance,
        pair_laws: Vec::new(),
        contact_while_bonded: false,
    }
}

/// Mass of a sphere (3D, density per volume) or a disc (2D, per area).
pub fn mass_of(dimension: Dimension, density: f64, radius: f64) -> f64 {
    match dimension {
        Dimension::Three => density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3),
        Dimension::Two => density * std::f64::consts::PI * radius * radius,
    }
}

/// Current index of the particle with input id `id`.
pub fn index(m: &grit_mechanical::MechanicalSolver, id: usize) -> usize {
    m.index_of_id()[id] as usize
}

/// Deterministic hash in [0, 1) of (k, salt): no random-number crate needed.
pub fn hash01(k: u64, salt: u64) -> f64 {
    let mut x = k
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(salt.wrapping_mul(0xD1B5_4A32_D192_ED03));
    x ^= x >> 31;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 29;
    x = x.wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^= x >> 32;
    (x >> 11) as f64 / (1u64 << 53) as f64
}

/// Runs `f` inside a one-thread rayon pool, on that pool's worker: the
/// few-particle scenes of the verification tests are dominated by the cost of
/// waking worker threads, and the machine is shared. The code path is the same
/// for any thread count (`tests/determinism.rs` checks that the results are too).
pub fn serial<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(f)
}

/// Two particles approaching head-on along x, centred on `centre`: `a` =
/// (radius, material, velocity along x) on the left, `b` on the right, with
/// surface gap `gap`.
pub fn approaching(
    centre: Vec3,
    a: (f64, usize, f64),
    b: (f64, usize, f64),
    gap: f64,
) -> [ParticleSpec; 2] {
    let half = 0.5 * (a.0 + b.0 + gap);
    let mut pa = particle(centre - Vec3::x() * half, Vec3::x() * a.2, a.0);
    let mut pb = particle(centre + Vec3::x() * half, Vec3::x() * b.2, b.0);
    pa.material = a.1;
    pb.material = b.1;
    [pa, pb]
}

/// Surface gap (negative: overlap) and separation rate (v_b − v_a)·n of the
/// particles with ids `a` and `b`.
pub fn gap_and_rate(m: &grit_mechanical::MechanicalSolver, a: usize, b: usize) -> (f64, f64) {
    let p = m.particles();
    let (i, j) = (index(m, a), index(m, b));
    let d = p.position[j] - p.position[i];
    let dist = d.norm();
    (
        dist - p.radius[i] - p.radius[j],
        (p.velocity[j] - p.velocity[i]).dot(&(d / dist)),
    )
}

/// One pair's course through a run: contact episodes, the deepest overlap,
/// how many times the overlap turned from growing to shrinking while in
/// contact, and the separation rate at the last step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairCourse {
    pub episodes: usize,
    pub max_overlap: f64,
    pub overlap_maxima: usize,
    pub rate: f64,
    pub gap: f64,
    growing: bool,
    touching: bool,
}

impl PairCourse {
    /// Records the pair's state after a step.
    pub fn record(&mut self, m: &grit_mechanical::MechanicalSolver, a: usize, b: usize) {
        let (gap, rate) = gap_and_rate(m, a, b);
        let touching = gap < 0.0;
        if touching && !self.touching {
            self.episodes += 1;
            self.growing = true;
        }
        if touching {
            let overlap = -gap;
            if self.growing && overlap < -self.gap {
                self.overlap_maxima += 1;
                self.growing = false;
            } else if !self.growing && overlap > -self.gap {
                self.growing = true;
            }
            self.max_overlap = self.max_overlap.max(overlap);
        } else if self.touching && self.growing {
            // left the contact while the overlap was still growing: its last
            // overlap was the maximum
            self.overlap_maxima += 1;
        }
        self.touching = touching;
        self.gap = gap;
        self.rate = rate;
    }
}

/// Every term of the energies: kinetic, rotational, elastic, gravitational,
/// the four dissipations, driver work.
pub fn energy_terms(e: &grit_mechanical::energy::Energies) -> [f64; 9] {
    let d = e.dissipated;
    [
        e.kinetic,
        e.rotational,
        e.elastic,
        e.gravitational,
        d.contact_damping,
        d.friction,
        d.bond_damping,
        d.rupture,
        e.driver_work,
    ]
}
