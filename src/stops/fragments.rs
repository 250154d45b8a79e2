//! `kind = "fragments"`: solid `solid` has split into at least `count`
//! fragments: connected sets of its particles (those joined at set-up)
//! through its intact joints, counting only those of at least
//! `min_particles` (default 1: a particle that lost all its joints is a
//! fragment). Counted again only when joints have broken since.

use grit_mechanical::MechanicalSolver;

use super::{Kind, StopCondition, decode, encode, optional, required};
use crate::graph::components;

pub const KIND: Kind = Kind {
    keyword: "fragments",
    keys: &[
        required("solid"),
        required("count"),
        optional("min_particles"),
    ],
    build: |s| {
        Box::new(Fragments {
            solid: s.solid.expect("required"),
            count: s.count.expect("required"),
            min_particles: s.min_particles.unwrap_or(1),
            broken: u64::MAX,
            fragments: 1,
        })
    },
};

struct Fragments {
    solid: usize,
    count: u64,
    min_particles: u64,
    /// Broken joints when last counted (MAX: never counted).
    broken: u64,
    fragments: u64,
}

/// The fragments of solid `s` of at least `min` particles: the components
/// of its intact joints over the particles it joined at set-up.
fn count(m: &MechanicalSolver, s: usize, min: u64) -> u64 {
    let Some(b) = m.bonds() else {
        return 0;
    };
    let n = b.count.len();
    let edges = (0..b.len())
        .filter(|&k| b.intact[k] && b.solid[b.i[k] as usize] as usize == s)
        .map(|k| (b.i[k] as usize, b.j[k] as usize));
    let root = components(n, edges);
    let mut size = vec![0u64; n];
    for i in (0..n).filter(|&i| b.solid[i] as usize == s && b.initial_count[i] > 0) {
        size[root[i] as usize] += 1;
    }
    size.iter().filter(|&&c| c > 0 && c >= min).count() as u64
}

impl StopCondition for Fragments {
    fn holds(&mut self, m: &MechanicalSolver) -> bool {
        if m.broken_bonds() != self.broken {
            self.broken = m.broken_bonds();
            self.fragments = count(m, self.solid, self.min_particles);
        }
        self.fragments >= self.count
    }

    fn reason(&self, m: &MechanicalSolver) -> String {
        format!(
            "solid '{}' in {} fragments (of at least {} particles; limit {})",
            m.solid_names()[self.solid],
            self.fragments,
            self.min_particles,
            self.count
        )
    }

    fn save(&self) -> Vec<u8> {
        encode(&(self.broken, self.fragments))
    }

    fn restore(&mut self, state: &[u8]) -> bool {
        decode(state)
            .map(|(b, f)| (self.broken, self.fragments) = (b, f))
            .is_some()
    }
}
