//! Graphs and setups shared by the thermal tests.
#![allow(dead_code)]

use grit_coupling::Unit;
use grit_thermal::unit::{Block, Scalar};
use grit_thermal::{
    ConductanceGraph, ImposedTemperature, IntegratorKind, LinearSolverKind, ThermalSetup,
    ThermalUnit,
};

/// A small deterministic generator (xorshift64*), uniform in [0, 1).
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A chain of `c.len()` free particles between two imposed-temperature
/// particles (index 0 at `t_left`, index n+1 at `t_right`); link k joins
/// particles k and k+1 with conductance h[k] (h has n+1 entries).
pub fn chain(
    c: &[f64],
    h: &[f64],
    t_left: f64,
    t_right: f64,
    initial: &[f64],
) -> (ThermalSetup, ConductanceGraph) {
    let n = c.len();
    assert_eq!(h.len(), n + 1);
    let mut cap = vec![1.0];
    cap.extend_from_slice(c);
    cap.push(1.0);
    let mut t = vec![t_left];
    t.extend_from_slice(initial);
    t.push(t_right);
    let mut setup = ThermalSetup::new(cap, t);
    setup.dimension = 2;
    setup.imposed_temperature = vec![
        ImposedTemperature {
            particles: vec![0],
            temperature: t_left,
        },
        ImposedTemperature {
            particles: vec![n + 1],
            temperature: t_right,
        },
    ];
    let mut graph = ConductanceGraph::with_pairs(n + 2, (0..=n).map(|k| (k, k + 1))).unwrap();
    graph.conductances_mut().copy_from_slice(h);
    (setup, graph)
}

/// A 3D simple-cubic lattice of m³ nodes (6 neighbours), positions on the
/// unit spacing.
pub fn lattice3d(m: usize) -> (Vec<(usize, usize)>, Vec<[f64; 3]>) {
    let id = |i: usize, j: usize, k: usize| (i * m + j) * m + k;
    let mut pairs = Vec::new();
    let mut pos = Vec::new();
    for i in 0..m {
        for j in 0..m {
            for k in 0..m {
                pos.push([i as f64, j as f64, k as f64]);
                if i + 1 < m {
                    pairs.push((id(i, j, k), id(i + 1, j, k)));
                }
                if j + 1 < m {
                    pairs.push((id(i, j, k), id(i, j + 1, k)));
                }
                if k + 1 < m {
                    pairs.push((id(i, j, k), id(i, j, k + 1)));
                }
            }
        }
    }
    (pairs, pos)
}

/// A 2D triangular lattice of m × m discs (6 neighbours) in the x–z plane.
pub fn lattice2d(m: usize) -> (Vec<(usize, usize)>, Vec<[f64; 3]>) {
    let id = |i: usize, j: usize| i * m + j;
    let mut pairs = Vec::new();
    let mut pos = Vec::new();
    for i in 0..m {
        for j in 0..m {
            pos.push([j as f64 + 0.5 * (i % 2) as f64, 0.0, i as f64 * 0.866]);
            if j + 1 < m {
                pairs.push((id(i, j), id(i, j + 1)));
            }
            if i + 1 < m {
                pairs.push((id(i, j), id(i + 1, j)));
                let jj = if i % 2 == 0 { j.wrapping_sub(1) } else { j + 1 };
                if jj < m {
                    pairs.push((id(i, j), id(i + 1, jj)));
                }
            }
        }
    }
    (pairs, pos)
}

/// An adiabatic setup over `pos.len()` particles with random capacities in
/// [0.5, 2] and random temperatures in [250, 350].
pub fn random_setup(rng: &mut Rng, pos: &[[f64; 3]], dimension: usize) -> ThermalSetup {
    let n = pos.len();
    let c = (0..n).map(|_| rng.range(0.5, 2.0)).collect();
    let t = (0..n).map(|_| rng.range(250.0, 350.0)).collect();
    let mut s = ThermalSetup::new(c, t);
    s.dimension = dimension;
    s.positions = Some(pos.to_vec());
    s
}

/// A graph over `n` particles with random conductances in [0.5, 1.5].
pub fn random_graph(rng: &mut Rng, n: usize, pairs: &[(usize, usize)]) -> ConductanceGraph {
    let mut g = ConductanceGraph::with_pairs(n, pairs.iter().copied()).unwrap();
    for h in g.conductances_mut() {
        *h = rng.range(0.5, 1.5);
    }
    g
}

/// Every integrator × linear-solver combination (explicit has no linear solver).
pub fn all_schemes() -> Vec<(IntegratorKind, LinearSolverKind)> {
    vec![
        (IntegratorKind::ExplicitEuler, LinearSolverKind::Auto),
        (IntegratorKind::BackwardEuler, LinearSolverKind::Direct),
        (IntegratorKind::BackwardEuler, LinearSolverKind::Iterative),
        (IntegratorKind::CrankNicolson, LinearSolverKind::Direct),
        (IntegratorKind::CrankNicolson, LinearSolverKind::Iterative),
    ]
}

pub fn with_scheme(
    mut s: ThermalSetup,
    integrator: IntegratorKind,
    linear: LinearSolverKind,
) -> ThermalSetup {
    s.integrator = integrator;
    s.solver.kind = linear;
    s
}

pub fn heat_content(c: &[f64], t: &[f64]) -> f64 {
    c.iter().zip(t).map(|(c, t)| c * t).sum()
}

/// Euclidean distance ‖a − b‖ of two temperature fields.
pub fn l2_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Asserts that CG's temperatures are within the error bound of its stopping
/// rule of the direct solver's: CG stops at ‖r‖ ≤ tol ‖b‖, so the error in the
/// increment is at most κ times that, κ ≤ 1 + 2 Δt/Δt_explicit (Jacobi-scaled).
pub fn assert_cg_within_bound(
    label: &str,
    t0: &[f64],
    direct: &[f64],
    cg: &[f64],
    tol: f64,
    multiple: f64,
    iterations: usize,
) {
    let rel = l2_distance(direct, cg) / l2_distance(direct, t0);
    let bound = (1.0 + 2.0 * multiple) * tol;
    println!(
        "{label} at {multiple:e} × limit, CG tol {tol:e}: ‖T_cg − T_direct‖/‖ΔT‖ = {rel:.2e} ({iterations} iterations; bound κ·tol = {bound:.1e})"
    );
    assert!(rel <= bound, "{label}: {rel:e} > {bound:e}");
}

// The thermal unit driven through its value references.

/// A pair of the list: 1-based ids, radius, length (0 for a contact).
pub type Pair = (usize, usize, f64, f64);

pub fn initialised(mut u: ThermalUnit) -> ThermalUnit {
    u.setup_experiment(0.0, None).unwrap();
    u.enter_initialization_mode().unwrap();
    u.exit_initialization_mode().unwrap();
    u
}

pub fn set_pairs(u: &mut ThermalUnit, pairs: &[Pair]) {
    let mut refs = vec![u.scalar_reference(Scalar::PairCount)];
    let mut values = vec![pairs.len() as f64];
    for (k, &(i, j, r, l)) in pairs.iter().enumerate() {
        refs.extend([
            u.reference(Block::PairI, k),
            u.reference(Block::PairJ, k),
            u.reference(Block::PairRadius, k),
            u.reference(Block::PairLength, k),
        ]);
        values.extend([i as f64, j as f64, r, l]);
    }
    u.set_real(&refs, &values).unwrap();
}

pub fn set_block(u: &mut ThermalUnit, block: Block, values: &[f64]) {
    let refs: Vec<u32> = (0..values.len()).map(|k| u.reference(block, k)).collect();
    u.set_real(&refs, values).unwrap();
}

pub fn get(u: &ThermalUnit, r: u32) -> f64 {
    let mut out = [0.0];
    u.get_real(&[r], &mut out).unwrap();
    out[0]
}

pub fn temperatures(u: &ThermalUnit) -> Vec<f64> {
    (0..u.particle_count())
        .map(|i| get(u, u.reference(Block::Temperature, i)))
        .collect()
}

/// Steps the unit from its own time.
pub fn step(u: &mut ThermalUnit, h: f64) {
    let t = u.time();
    u.do_step(t, h).unwrap();
}
