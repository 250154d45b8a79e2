//! `grit bench`: the reference granular bed of `shared/bench/` (32,000 settled
//! spheres, LAMMPS `atom_style sphere` data file), with the workload the peers
//! were timed on (`in.bed.lmp`: Hookean normal spring kn = 2·10⁵ with viscous
//! damping γn = 50, tangential spring kt = 2/7 kn with Coulomb μ = 0.5, gravity,
//! Δt = 10⁻⁴, skin 0.3, type 2 frozen), timed for each thread count.

use grit_coupling::{Master, MasterError, Scheme};
use grit_mechanical::setup::*;
use grit_mechanical::unit::MechanicalUnit;
use grit_mechanical::{MechanicalSolver, SetupError, Vec3};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Why the bed could not be read or timed.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error("{}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}:{line}: {what}", path.display())]
    Line {
        path: PathBuf,
        line: usize,
        what: String,
    },
    #[error("{}: header says {header:?} atoms, the Atoms section has {atoms}", path.display())]
    AtomCount {
        path: PathBuf,
        header: Option<usize>,
        atoms: usize,
    },
    #[error("cannot start the thread pool")]
    ThreadPool(#[from] rayon::ThreadPoolBuildError),
    #[error(transparent)]
    Setup(#[from] SetupError),
    #[error(transparent)]
    Master(#[from] MasterError),
    #[error("--unit-ratio {ratio} must divide --steps {steps} and --warmup {warmup}")]
    UnitRatio { ratio: u64, steps: u64, warmup: u64 },
    #[error("--time-step must be a positive number, not {0}")]
    TimeStep(f64),
}

/// Spheres read from a LAMMPS data file.
pub struct LammpsBed {
    pub lower: Vec3,
    pub upper: Vec3,
    /// (type, diameter, density, position), in id order.
    pub atoms: Vec<(u32, f64, f64, Vec3)>,
}

fn bad(path: &Path, line: usize, what: &str) -> BenchError {
    BenchError::Line {
        path: path.to_path_buf(),
        line,
        what: what.to_string(),
    }
}

/// Reads the header box and the `Atoms` section (`id type diameter density x y z [ix iy iz]`).
pub fn read_lammps_data(path: &Path) -> Result<LammpsBed, BenchError> {
    let text = std::fs::read_to_string(path).map_err(|source| BenchError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut lower = Vec3::zeros();
    let mut upper = Vec3::zeros();
    let mut count = None;
    let mut atoms: Vec<(u32, u32, f64, f64, Vec3)> = Vec::new();
    let mut in_atoms = false;
    for (k, raw) in text.lines().enumerate().skip(1) {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        if in_atoms {
            if words[0].chars().next().is_some_and(|c| c.is_alphabetic()) {
                in_atoms = false;
            } else {
                if words.len() < 7 {
                    return Err(bad(
                        path,
                        k + 1,
                        "an atom line needs id type diameter density x y z",
                    ));
                }
                let num = |w: &str| {
                    w.parse::<f64>()
                        .map_err(|_| bad(path, k + 1, &format!("not a number: {w}")))
                };
                let id = words[0]
                    .parse::<u32>()
                    .map_err(|_| bad(path, k + 1, "bad atom id"))?;
                let ty = words[1]
                    .parse::<u32>()
                    .map_err(|_| bad(path, k + 1, "bad atom type"))?;
                let x = Vec3::new(num(words[4])?, num(words[5])?, num(words[6])?);
                atoms.push((id, ty, num(words[2])?, num(words[3])?, x));
                continue;
            }
        }
        match words.as_slice() {
            [n, "atoms"] => count = n.parse::<usize>().ok(),
            [lo, hi, axis, _] if axis.ends_with("lo") => {
                let a = match *axis {
                    "xlo" => 0,
                    "ylo" => 1,
                    _ => 2,
                };
                lower[a] = lo.parse().map_err(|_| bad(path, k + 1, "bad box bound"))?;
                upper[a] = hi.parse().map_err(|_| bad(path, k + 1, "bad box bound"))?;
            }
            ["Atoms", ..] => in_atoms = true,
            _ => {}
        }
    }
    if count != Some(atoms.len()) {
        return Err(BenchError::AtomCount {
            path: path.to_path_buf(),
            header: count,
            atoms: atoms.len(),
        });
    }
    atoms.sort_by_key(|a| a.0);
    Ok(LammpsBed {
        lower,
        upper,
        atoms: atoms
            .into_iter()
            .map(|(_, t, d, r, x)| (t, d, r, x))
            .collect(),
    })
}

impl LammpsBed {
    /// The bed repeated `rx` × `ry` times along x and y, as LAMMPS's
    /// `replicate rx ry 1` makes it: image (ix, iy) is the bed shifted by
    /// (ix L_x, iy L_y), its atoms numbered after those of the images before
    /// it (x fastest).
    pub fn replicate(&self, rx: usize, ry: usize) -> LammpsBed {
        let length = self.upper - self.lower;
        let mut atoms = Vec::with_capacity(self.atoms.len() * rx * ry);
        for iy in 0..ry {
            for ix in 0..rx {
                let shift = Vec3::new(ix as f64 * length.x, iy as f64 * length.y, 0.0);
                atoms.extend(self.atoms.iter().map(|&(t, d, r, x)| (t, d, r, x + shift)));
            }
        }
        let mut upper = self.upper;
        upper.x = self.lower.x + rx as f64 * length.x;
        upper.y = self.lower.y + ry as f64 * length.y;
        LammpsBed {
            lower: self.lower,
            upper,
            atoms,
        }
    }
}

/// The LAMMPS workload as a grit scene. LAMMPS damps with m_eff γn v_n; the
/// paper's law damps with 2α√(K M_ij) δ̇, so α = γn √(m_eff) / (2√kn) for two
/// moving spheres (m_eff = m/2).
pub fn bed_setup(bed: &LammpsBed) -> MechanicalSetup {
    let (kn, gamma_n): (f64, f64) = (2.0e5, 50.0);
    let (d0, rho0) = (bed.atoms[0].1, bed.atoms[0].2);
    let m = rho0 * std::f64::consts::PI / 6.0 * d0.powi(3);
    let alpha = gamma_n * (0.5 * m).sqrt() / (2.0 * kn.sqrt());
    let material = MaterialSpec {
        name: "bed".into(),
        density: rho0,
        contact: ContactParams {
            stiffness: kn,
            damping: alpha,
            adhesion: 0.0,
            friction: 0.5,
            tangential_stiffness: kn * 2.0 / 7.0,
        }
        .into(),
    };
    MechanicalSetup {
        dimension: Dimension::Three,
        periodic: [true, true, false],
        box_lower: bed.lower,
        box_upper: bed.upper,
        gravity: Vec3::new(0.0, 0.0, -1.0),
        materials: vec![material],
        interactions: vec![],
        groups: vec![
            GroupSpec {
                name: "free".into(),
                motion: Motion::Free,
                ramp: Default::default(),
                rotation: Default::default(),
                centre: None,
            },
            GroupSpec {
                name: "base".into(),
                motion: Motion::Fixed,
                ramp: Default::default(),
                rotation: Default::default(),
                centre: None,
            },
        ],
        solids: vec![],
        particles: bed
            .atoms
            .iter()
            .map(|&(ty, d, _, x)| ParticleSpec {
                position: x,
                velocity: Vec3::zeros(),
                angular_velocity: Vec3::zeros(),
                radius: 0.5 * d,
                material: 0,
                group: if ty == 2 { 1 } else { 0 },
                solid: None,
            })
            .collect(),
        time_step: TimeStep::Absolute(1.0e-4),
        skin: 0.3,
        thermal: None,
        impact_speed: None,
        background_damping: 0.0,
        loads: Vec::new(),
        stages: Vec::new(),
        walls: Vec::new(),
    }
}

/// A variant of the bed's physics, to show that a model the scene does not
/// use costs nothing: each turns one model on or off against [`Variant::Base`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// The LAMMPS workload as it is: Coulomb friction, no adhesion, no joints.
    Base,
    /// Friction off (μ = 0): the frictionless tangential law, no spring history.
    Frictionless,
    /// Constant adhesion γ = 0.1 m g on every contact (paper eq. 1; m of a sphere of diameter 1).
    Adhesion,
    /// Every pair of touching free spheres joined by an unbreakable solid joint
    /// (eq. 5, K = kn, k = kn/2, the contact's α): joint arrays and orientations.
    Bonded,
}

impl Variant {
    /// `setup` with this variant's model switched.
    pub fn apply(self, setup: &mut MechanicalSetup) {
        let weight = setup.materials[0].density * std::f64::consts::PI / 6.0 * setup.gravity.norm();
        let c = setup.materials[0]
            .contact
            .linear_mut()
            .expect("the bed's contact law is linear");
        match self {
            Variant::Base => {}
            Variant::Frictionless => c.friction = 0.0,
            Variant::Adhesion => c.adhesion = 0.1 * weight,
            Variant::Bonded => {
                let bond = BondLawSpec {
                    stiffness: c.stiffness,
                    tangential_stiffness: 0.5 * c.stiffness,
                    damping: c.damping,
                    rupture: RuptureSpec::Unbreakable,
                    compressive_rupture: None,
                };
                setup.solids = vec![SolidSpec {
                    name: "bed".into(),
                    bond: bond.into(),
                    tolerance: 0.02,
                    pair_laws: vec![],
                    contact_while_bonded: false,
                }];
                for p in setup.particles.iter_mut().filter(|p| p.group == 0) {
                    p.solid = Some(0);
                }
            }
        }
    }
}

/// One timing: median particle-steps per second over `repeats` blocks.
pub struct Timing {
    pub particle_steps_per_second: Vec<f64>,
    pub contacts_per_particle: f64,
    pub rebuilds: u64,
    /// Intact solid joints at the end.
    pub joints: usize,
    /// The solver's own estimate of its arrays ([`MechanicalSolver::memory_bytes`]).
    pub memory_bytes: usize,
}

impl Timing {
    pub fn median(&self) -> f64 {
        let mut v = self.particle_steps_per_second.clone();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    }
}

/// Times the bed: the bare solver when `unit_ratio` is None, else the
/// mechanical unit stepped by the coupling master in communication steps of
/// `unit_ratio` mechanical steps (no other unit: the cost of the co-simulation
/// layer itself: life-cycle checks, per-step heat gathering, the pair list
/// at each communication step).
pub fn time_bed(
    setup: &MechanicalSetup,
    threads: usize,
    warmup: u64,
    steps: u64,
    repeats: usize,
    unit_ratio: Option<u64>,
) -> Result<Timing, BenchError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| {
        let solver = MechanicalSolver::new(setup)?;
        let n = solver.particles().len() as f64;
        let mut engine = match unit_ratio {
            None => Stepper::Solver(Box::new(solver)),
            Some(ratio) => {
                if ratio == 0 || !steps.is_multiple_of(ratio) || !warmup.is_multiple_of(ratio) {
                    return Err(BenchError::UnitRatio {
                        ratio,
                        steps,
                        warmup,
                    });
                }
                let h = ratio as f64 * solver.time_step();
                let mut unit = MechanicalUnit::new(solver, "m", "J");
                let mut master =
                    Master::new(vec!["mechanical".into()], Scheme::Sequential, h, vec![])?;
                master.initialise(&mut [&mut unit], 0.0, None)?;
                Stepper::Unit(Box::new((unit, master)), ratio)
            }
        };
        engine.advance(warmup)?;
        let builds = engine.solver().neighbours().builds;
        let mut rates = Vec::new();
        for _ in 0..repeats {
            let t0 = Instant::now();
            engine.advance(steps)?;
            rates.push(n * steps as f64 / t0.elapsed().as_secs_f64());
        }
        let solver = engine.solver();
        let moving = solver.particles().free.iter().filter(|f| **f).count() as f64;
        Ok(Timing {
            particle_steps_per_second: rates,
            contacts_per_particle: 2.0 * solver.contact_count() as f64 / moving,
            rebuilds: solver.neighbours().builds - builds,
            joints: solver.bond_count() - solver.broken_bonds() as usize,
            memory_bytes: solver.memory_bytes(),
        })
    })
}

/// What the benchmark steps.
enum Stepper {
    Solver(Box<MechanicalSolver>),
    Unit(Box<(MechanicalUnit, Master)>, u64),
}

impl Stepper {
    fn solver(&self) -> &MechanicalSolver {
        match self {
            Stepper::Solver(s) => s,
            Stepper::Unit(u, _) => u.0.solver(),
        }
    }

    fn advance(&mut self, steps: u64) -> Result<(), BenchError> {
        match self {
            Stepper::Solver(s) => {
                for _ in 0..steps {
                    s.step();
                }
            }
            Stepper::Unit(u, ratio) => {
                let (unit, master) = &mut **u;
                for _ in 0..steps / *ratio {
                    master.do_step(&mut [unit])?;
                }
            }
        }
        Ok(())
    }
}

/// The timed blocks of a benchmark: `warmup` untimed steps, then `repeats`
/// blocks of `steps` (the median block is reported).
pub struct Blocks {
    pub steps: u64,
    pub warmup: u64,
    pub repeats: usize,
}

/// Refuses a `--time-step` that is not a positive number.
pub fn check_time_step(time_step: Option<f64>) -> Result<(), BenchError> {
    match time_step {
        Some(dt) if !(dt.is_finite() && dt > 0.0) => Err(BenchError::TimeStep(dt)),
        _ => Ok(()),
    }
}

/// Memory bandwidth of this machine as the copy kernel of STREAM measures
/// it (McCalpin 1995): `b[i] = a[i]` over two arrays of `bytes` each, far
/// larger than the caches, on `threads` threads in fixed halves; bytes moved
/// counted as STREAM does (16 per element: one read, one write; the
/// write-allocate read of `b` is not counted). The median of `repeats`
/// passes, in bytes per second.
pub fn copy_bandwidth(bytes: usize, threads: usize, repeats: usize) -> Result<f64, BenchError> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let n = bytes / 8;
    pool.install(|| {
        let a: Vec<f64> = (0..n).into_par_iter().map(|k| k as f64).collect();
        let mut b = vec![0.0f64; n];
        let piece = n.div_ceil(threads.max(1)).max(1);
        let mut rates = Vec::with_capacity(repeats);
        for _ in 0..repeats.max(1) {
            let t0 = Instant::now();
            b.par_chunks_mut(piece)
                .zip(a.par_chunks(piece))
                .for_each(|(b, a)| b.copy_from_slice(a));
            rates.push(16.0 * n as f64 / t0.elapsed().as_secs_f64());
            std::hint::black_box(&b);
        }
        rates.sort_by(f64::total_cmp);
        Ok(rates[rates.len() / 2])
    })
}

/// One line of `grit bench`: a variant on one path at one thread count.
pub struct Line {
    pub variant: Variant,
    /// "solver", or "unit + master, n=N".
    pub path: String,
    pub threads: usize,
    pub timing: Timing,
}

/// `grit bench`: the bed for each variant, thread count and path (the bare
/// solver; with `unit_ratio`, also the unit under the master); `line` is
/// called with each timing as it is done, and stops the bench by returning
/// `ControlFlow::Break`.
pub fn run(
    bed: &LammpsBed,
    threads: &[usize],
    blocks: &Blocks,
    unit_ratio: Option<u64>,
    variants: &[Variant],
    time_step: Option<f64>,
    line: &mut dyn FnMut(Line) -> std::ops::ControlFlow<()>,
) -> Result<(), BenchError> {
    let &Blocks {
        steps,
        warmup,
        repeats,
    } = blocks;
    check_time_step(time_step)?;
    let paths: Vec<(String, Option<u64>)> = std::iter::once(("solver".to_string(), None))
        .chain(unit_ratio.map(|n| (format!("unit + master, n={n}"), Some(n))))
        .collect();
    for &variant in variants {
        let mut setup = bed_setup(bed);
        variant.apply(&mut setup);
        if let Some(dt) = time_step {
            setup.time_step = TimeStep::Absolute(dt);
        }
        for &t in threads {
            for (label, ratio) in &paths {
                let timing = time_bed(&setup, t, warmup, steps, repeats, *ratio)?;
                let done = Line {
                    variant,
                    path: label.clone(),
                    threads: t,
                    timing,
                };
                if line(done).is_break() {
                    return Ok(());
                }
            }
        }
    }
    Ok(())
}
