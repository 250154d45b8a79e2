//! What a scene needs in memory, from counts known before its particles are
//! made: per part (particles, neighbour pairs, solid joints, walls, the heat
//! solver's graph and matrices, a Cholesky factor, the output frame) the
//! number of items times the bytes of each, as the solvers lay them out
//! (`grit_mechanical::footprint`, `grit_thermal::footprint`), plus what
//! the program itself takes. docs/memory.md gives the measured peaks the
//! estimate is checked against.

use grit_mechanical::footprint as mechanical;
use grit_thermal::footprint as thermal;

/// What the program takes before any scene: code, runtime, the font of the
/// figures, the thread pool (measured: 23 MiB at 32 particles).
pub const PROGRAM_BYTES: f64 = 32.0 * 1048576.0;

/// Values per particle of the output frame in id order (positions,
/// velocities, forces, radius, temperature, state, …), written one
/// variable at a time.
pub const FRAME_FLOATS: f64 = 8.0;

/// A joint's entry in the list of candidates the joints are chosen from
/// (the two particles and their distance, and the list's growth).
pub const CANDIDATE_BYTES: f64 = 96.0;

/// The name of the Cholesky factor's part (the refusal of a scene whose
/// largest part it is names `[thermal] solver`).
pub const FACTOR: &str = "heat: Cholesky factor";

/// The counts an estimate is made from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Counts {
    pub particles: f64,
    /// Particles that belong to a solid (their joints are estimated).
    pub in_solids: f64,
    /// 2 or 3.
    pub dimension: usize,
    /// The Verlet skin over the mean radius.
    pub skin_fraction: f64,
    pub walls: usize,
    /// `[thermal]`, if the run has heat.
    pub thermal: Option<Heat>,
}

/// The heat solver's part of [`Counts`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heat {
    /// Whether a Cholesky factor may be held, and at most how large.
    pub factor: Factor,
    /// Whether a multigrid hierarchy may be held (the preconditioner asked
    /// for, or the automatic one at a size where it may pick it).
    pub multigrid: bool,
}

/// A Cholesky factor the heat solver may hold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Factor {
    /// CG only, or an explicit integrator.
    None,
    /// The direct solver, or the automatic rule where it may pick it: at
    /// most this many bytes (the solver's own cap).
    UpTo(f64),
}

/// One part of an [`Estimate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    pub what: &'static str,
    /// Items of the part (particles, pairs, joints, …).
    pub count: f64,
    pub bytes_each: f64,
}

impl Part {
    pub fn bytes(&self) -> f64 {
        self.count * self.bytes_each
    }
}

/// What a scene needs, part by part.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    pub parts: Vec<Part>,
}

/// Neighbour pairs per particle: the contacts of a close packing (12 in 3D,
/// 6 in 2D), widened by the skin s (× the mean radius) as z (1 + s/2),
/// halved (each pair is held once). An fcc lattice holds 5.9 per particle
/// at s = 0.2 (its surface has fewer), a hexagonal one 3.0; random
/// packings fewer.
pub fn pairs_per_particle(dimension: usize, skin_fraction: f64) -> f64 {
    let z = if dimension == 2 { 6.0 } else { 12.0 };
    0.5 * z * (1.0 + 0.5 * skin_fraction.max(0.0))
}

/// Joints per particle of a solid: the contacts of a close packing, halved.
pub fn joints_per_particle(dimension: usize) -> f64 {
    if dimension == 2 { 3.0 } else { 6.0 }
}

impl Estimate {
    /// The estimate of a scene of these counts.
    pub fn of(c: &Counts) -> Estimate {
        let n = c.particles;
        let pairs = n * pairs_per_particle(c.dimension, c.skin_fraction);
        let joints = c.in_solids * joints_per_particle(c.dimension);
        let one = |l: mechanical::Lengths| mechanical::array_bytes(&l) as f64;
        let coupled = c.thermal.is_some();
        // a particle: the solver's arrays, the set-up it was made from (a
        // second copy in a coupled run: the units' descriptions), the spatial
        // sort's key, the output frame
        let copies = if coupled { 2.0 } else { 1.0 };
        let particle = one(mechanical::Lengths {
            particles: 1,
            thermal: coupled,
            ..Default::default()
        }) + copies
            * std::mem::size_of::<grit_mechanical::setup::ParticleSpec>() as f64
            + 12.0
            + 8.0 * FRAME_FLOATS;
        // a pair: its entry and history, half as much again for the lists a
        // rebuild fills before the old ones are dropped, its slot if it
        // crosses a chunk (a few do), its key in the conduction hand-over
        let pair = 1.5 * mechanical::pair_bytes(true) as f64
            + 0.1
                * one(mechanical::Lengths {
                    slots: 1,
                    ..Default::default()
                })
            + if coupled {
                one(mechanical::Lengths {
                    pair_keys: 1,
                    ..Default::default()
                })
            } else {
                0.0
            };
        let mut parts = vec![
            Part {
                what: "program",
                count: 1.0,
                bytes_each: PROGRAM_BYTES,
            },
            Part {
                what: "particles",
                count: n,
                bytes_each: particle,
            },
            Part {
                what: "neighbour pairs",
                count: pairs,
                bytes_each: pair,
            },
        ];
        if joints > 0.0 {
            parts.push(Part {
                what: "solid joints",
                count: joints,
                bytes_each: mechanical::JOINT_BYTES as f64
                    + CANDIDATE_BYTES
                    + if coupled { thermal::JOINT_BYTES } else { 0.0 },
            });
        }
        if c.walls > 0 {
            parts.push(Part {
                what: "wall histories",
                count: c.walls as f64 * n,
                bytes_each: 24.0,
            });
        }
        if let Some(h) = &c.thermal {
            parts.push(Part {
                what: "heat: nodes",
                count: n,
                bytes_each: thermal::NODE_BYTES,
            });
            parts.push(Part {
                what: "heat: conductances",
                count: pairs + joints,
                bytes_each: thermal::EDGE_BYTES,
            });
            if h.multigrid {
                parts.push(Part {
                    what: "heat: multigrid hierarchy",
                    count: n,
                    bytes_each: thermal::multigrid_node_bytes(c.dimension),
                });
            }
            if let Factor::UpTo(cap) = h.factor {
                // the factor's values, and half as much again for its
                // structure and the numeric factorisation's workspace
                let bytes = 1.5 * thermal::factor_bytes(c.dimension, n as usize).min(cap);
                parts.push(Part {
                    what: FACTOR,
                    count: 1.0,
                    bytes_each: bytes,
                });
            }
        }
        Estimate { parts }
    }

    pub fn total(&self) -> f64 {
        self.parts.iter().map(Part::bytes).sum()
    }

    /// The largest part.
    pub fn largest(&self) -> &Part {
        self.parts
            .iter()
            .max_by(|a, b| a.bytes().total_cmp(&b.bytes()))
            .expect("an estimate has the program part")
    }
}
