//! Stepping a virtual test to its static equilibrium by dynamic relaxation
//! (`MechanicalSolver::scale_velocities`), with a measure watched for
//! convergence.

use grit_mechanical::MechanicalSolver;

/// How the motion is taken out between steps.
#[derive(Debug, Clone, Copy)]
pub enum Damping {
    /// Mass-proportional viscous damping of rate c (1/s): velocities × e^{−c Δt}.
    Viscous(f64),
    /// Velocities to zero at each peak of kinetic energy.
    Kinetic,
}

/// Takes the motion out of `m` after each of its steps.
pub struct Relaxer {
    damping: Damping,
    factor: f64,
    peak: f64,
}

impl Relaxer {
    pub fn new(damping: Damping, m: &MechanicalSolver) -> Self {
        let factor = match damping {
            Damping::Viscous(c) => (-c * m.time_step()).exp(),
            Damping::Kinetic => 0.0,
        };
        Relaxer {
            damping,
            factor,
            peak: 0.0,
        }
    }

    /// One step of `m`, then the damping.
    pub fn step(&mut self, m: &mut MechanicalSolver) {
        m.step();
        match self.damping {
            Damping::Viscous(_) => m.scale_velocities(self.factor),
            Damping::Kinetic => {
                let e = m.kinetic_energy();
                if e < self.peak {
                    m.arrest();
                    self.peak = 0.0;
                } else {
                    self.peak = e;
                }
            }
        }
    }
}

/// Steps `m` under `damping`; every `every` steps evaluates `measure`, and
/// stops once two successive values differ by at most `tolerance`
/// (relative) and the measure says its balance holds, or after `max_steps`.
/// Returns the last value and the steps taken, or the steps taken when it
/// did not converge. `tick` hears of each evaluation.
pub fn relax(
    m: &mut MechanicalSolver,
    damping: Damping,
    every: u64,
    max_steps: u64,
    tolerance: f64,
    mut measure: impl FnMut(&MechanicalSolver) -> (f64, bool),
    mut tick: impl FnMut(u64),
) -> Result<(f64, u64), u64> {
    let mut relaxer = Relaxer::new(damping, m);
    let mut last: Option<f64> = None;
    let mut steps = 0;
    while steps < max_steps {
        relaxer.step(m);
        steps += 1;
        if steps % every == 0 {
            tick(steps);
            let (v, balanced) = measure(m);
            if let Some(l) = last
                && balanced
                && (v - l).abs() <= tolerance * v.abs()
            {
                return Ok((v, steps));
            }
            last = Some(v);
        }
    }
    Err(steps)
}
