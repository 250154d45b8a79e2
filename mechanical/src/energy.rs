//! Energy bookkeeping: what the scene stores and what it has lost.

/// Energies of the scene at one instant; `dissipated` and `driver_work` are
/// totals since the start. With no numerical error,
/// kinetic + rotational + elastic + gravitational + dissipated − driver_work
/// is constant ([`Energies::balance`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Energies {
    pub kinetic: f64,
    pub rotational: f64,
    /// Contact springs (with the adhesion potential −γδ), tangential springs, bonds.
    pub elastic: f64,
    /// −Σ m g·x over the particles gravity acts on.
    pub gravitational: f64,
    pub dissipated: Dissipation,
    pub driver_work: f64,
}

/// Energy dissipated since the start, by mechanism.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Dissipation {
    /// Normal damping of contacts.
    pub contact_damping: f64,
    /// Coulomb slip.
    pub friction: f64,
    /// Normal damping of solid joints.
    pub bond_damping: f64,
    /// Elastic energy released by broken joints.
    pub rupture: f64,
    /// Background viscous damping (`MechanicalSetup::background_damping`):
    /// numerical, not a mechanism of the material, so not handed to the
    /// thermal unit.
    #[serde(default)]
    pub background: f64,
}

impl Dissipation {
    pub fn total(&self) -> f64 {
        self.contact_damping + self.friction + self.bond_damping + self.rupture + self.background
    }
}

impl Energies {
    pub fn mechanical(&self) -> f64 {
        self.kinetic + self.rotational + self.elastic + self.gravitational
    }

    pub fn balance(&self) -> f64 {
        self.mechanical() + self.dissipated.total() - self.driver_work
    }
}
