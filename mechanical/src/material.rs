//! Contact parameters of every pair of materials.

use crate::setup::{ContactParams, InteractionSpec, MaterialSpec};

/// Symmetric table of contact parameters, indexed by `a * n + b`.
///
/// Materials without an explicit interaction combine as: stiffness and
/// tangential stiffness by the harmonic mean 2K₁K₂/(K₁+K₂) (two springs in
/// series, each of twice the material's stiffness), damping ratio, friction
/// and adhesion by the smaller of the two.
#[derive(Debug, Clone)]
pub struct PairTable {
    n: usize,
    params: Vec<ContactParams>,
}

fn harmonic(a: f64, b: f64) -> f64 {
    2.0 * a * b / (a + b)
}

impl PairTable {
    pub fn new(materials: &[MaterialSpec], interactions: &[InteractionSpec]) -> Self {
        let n = materials.len();
        let mut params = Vec::with_capacity(n * n);
        for a in materials {
            for b in materials {
                let (p, q) = (&a.contact, &b.contact);
                params.push(ContactParams {
                    stiffness: harmonic(p.stiffness, q.stiffness),
                    damping: p.damping.min(q.damping),
                    adhesion: p.adhesion.min(q.adhesion),
                    friction: p.friction.min(q.friction),
                    tangential_stiffness: harmonic(p.tangential_stiffness, q.tangential_stiffness),
                });
            }
        }
        for it in interactions {
            let (a, b) = it.materials;
            params[a * n + b] = it.contact;
            params[b * n + a] = it.contact;
        }
        PairTable { n, params }
    }

    /// Number of materials.
    pub fn materials(&self) -> usize {
        self.n
    }

    #[inline]
    pub fn index(&self, a: u16, b: u16) -> u16 {
        (a as usize * self.n + b as usize) as u16
    }

    #[inline]
    pub fn get(&self, index: u16) -> &ContactParams {
        &self.params[index as usize]
    }

    pub fn pair(&self, a: usize, b: usize) -> &ContactParams {
        &self.params[a * self.n + b]
    }

    pub fn iter(&self) -> impl Iterator<Item = &ContactParams> {
        self.params.iter()
    }

    pub fn any_friction(&self) -> bool {
        self.params.iter().any(|p| p.friction > 0.0)
    }

    pub fn any_adhesion(&self) -> bool {
        self.params.iter().any(|p| p.adhesion > 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat(name: &str, k: f64, alpha: f64) -> MaterialSpec {
        MaterialSpec {
            name: name.into(),
            density: 1.0,
            contact: ContactParams {
                stiffness: k,
                damping: alpha,
                adhesion: 0.0,
                friction: 0.5,
                tangential_stiffness: k / 2.0,
            },
        }
    }

    #[test]
    fn mixing_rule_and_override() {
        let mats = [mat("a", 1.0, 0.1), mat("b", 3.0, 0.3)];
        let t = PairTable::new(&mats, &[]);
        assert_eq!(t.pair(0, 0).stiffness, 1.0);
        assert_eq!(t.pair(0, 1).stiffness, 1.5);
        assert_eq!(t.pair(1, 0).damping, 0.1);
        let over = InteractionSpec {
            materials: (1, 0),
            contact: ContactParams {
                stiffness: 7.0,
                ..mats[0].contact
            },
        };
        let t = PairTable::new(&mats, &[over]);
        assert_eq!(t.pair(0, 1).stiffness, 7.0);
        assert_eq!(t.get(t.index(1, 0)).stiffness, 7.0);
        assert_eq!(t.pair(1, 1).stiffness, 3.0);
    }
}
