//! `kind = "force_drop"`: the contact and joint force on `group` (its
//! component along `axis`, in magnitude, or |F| without `axis`) has fallen
//! below `fraction` of the largest it has been. A failure under load.

use grit_mechanical::MechanicalSolver;

use super::{Kind, StopCondition, decode, encode, optional, required};

pub const KIND: Kind = Kind {
    keyword: "force_drop",
    keys: &[required("group"), required("fraction"), optional("axis")],
    build: |s| {
        Box::new(ForceDrop {
            group: s.group.expect("required"),
            axis: s.axis,
            fraction: s.fraction.expect("required"),
            peak: 0.0,
        })
    },
};

struct ForceDrop {
    group: usize,
    axis: Option<usize>,
    fraction: f64,
    peak: f64,
}

impl ForceDrop {
    fn force(&self, m: &MechanicalSolver) -> f64 {
        let f = m.group_force(self.group);
        self.axis.map_or(f.norm(), |a| f[a].abs())
    }
}

impl StopCondition for ForceDrop {
    fn holds(&mut self, m: &MechanicalSolver) -> bool {
        let f = self.force(m);
        self.peak = self.peak.max(f);
        self.peak > 0.0 && f < self.fraction * self.peak
    }

    fn reason(&self, m: &MechanicalSolver) -> String {
        format!(
            "force on group '{}' {:e}, below {} of its peak {:e}",
            m.groups()[self.group].name,
            self.force(m),
            self.fraction,
            self.peak
        )
    }

    fn save(&self) -> Vec<u8> {
        encode(&self.peak)
    }

    fn restore(&mut self, state: &[u8]) -> bool {
        decode(state).map(|p| self.peak = p).is_some()
    }
}
