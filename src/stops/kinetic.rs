//! `kind = "kinetic_energy"`: the kinetic energy per particle (translation
//! and rotation of the free particles, and the rigid groups'; as
//! `MechanicalSolver::kinetic_energy`) has stayed below `below` for at least
//! `window` (default 0: at once). The settling of a bed.

use grit_mechanical::MechanicalSolver;

use super::{Kind, StopCondition, decode, encode, optional, required};

pub const KIND: Kind = Kind {
    keyword: "kinetic_energy",
    keys: &[required("below"), optional("window")],
    build: |s| {
        Box::new(KineticEnergy {
            below: s.below.expect("required"),
            window: s.window.unwrap_or(0.0),
            since: None,
        })
    },
};

struct KineticEnergy {
    below: f64,
    window: f64,
    /// When the energy last fell below the threshold (None: it is above).
    since: Option<f64>,
}

/// E_k / N.
fn per_particle(m: &MechanicalSolver) -> f64 {
    m.kinetic_energy() / m.particles().len().max(1) as f64
}

impl StopCondition for KineticEnergy {
    fn holds(&mut self, m: &MechanicalSolver) -> bool {
        if per_particle(m) < self.below {
            let since = *self.since.get_or_insert(m.time());
            m.time() - since >= self.window
        } else {
            self.since = None;
            false
        }
    }

    fn reason(&self, m: &MechanicalSolver) -> String {
        format!(
            "kinetic energy per particle {:e} below {:e} for {:e} (window {:e})",
            per_particle(m),
            self.below,
            m.time() - self.since.unwrap_or(m.time()),
            self.window
        )
    }

    fn save(&self) -> Vec<u8> {
        encode(&self.since)
    }

    fn restore(&mut self, state: &[u8]) -> bool {
        decode(state).map(|s| self.since = s).is_some()
    }
}
