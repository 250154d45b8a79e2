//! The pair table: the contact parameters of every pair of materials.

use super::ContactModel;

/// Symmetric table of pair parameters, indexed by `a * n + b`: the model's
/// mixing rule ([`ContactModel::mix`]) for every pair, an interaction's values
/// in place of it ([`ContactModel::overridden`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PairTable<P> {
    n: usize,
    params: Vec<P>,
}

impl<P: Copy> PairTable<P> {
    /// The table of `materials`, with `interactions` ((a, b), values) applied
    /// to both orders of their pair.
    pub fn new<M: ContactModel<Pair = P>>(
        materials: &[&M::Material],
        interactions: &[((usize, usize), &M::Interaction)],
    ) -> Self {
        let n = materials.len();
        let mut params = Vec::with_capacity(n * n);
        for a in materials {
            for b in materials {
                params.push(M::mix(a, b));
            }
        }
        for &((a, b), it) in interactions {
            let p = M::overridden(params[a * n + b], it);
            params[a * n + b] = p;
            params[b * n + a] = p;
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
    pub fn get(&self, index: u16) -> &P {
        &self.params[index as usize]
    }

    pub fn pair(&self, a: usize, b: usize) -> &P {
        &self.params[a * self.n + b]
    }

    pub fn iter(&self) -> impl Iterator<Item = &P> {
        self.params.iter()
    }
}
