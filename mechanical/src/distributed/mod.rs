//! The exchange layer of a run over several ranks (issue 19, stage 2; no
//! solver step uses it yet): a [`Transport`] between ranks, the migration
//! of particles to the rank that owns them and the ghost layer around each
//! rank's sub-box, both over the [`crate::decomposition::Decomposition`].
//!
//! **Transport.** [`Transport`]: rank, size, a sparse all-to-all of byte
//! messages among a symmetric list of peers (one message each way per
//! peer, empty ones included), sums of u64 and f64 over all ranks, a
//! barrier. [`LocalTransport`]: P ranks as threads of one process, for
//! ordinary tests; `MpiTransport` (cargo feature `mpi`): MPI processes.
//!
//! **Messages.** One per peer per call: a 7-byte header (kind, a failed
//! flag, the orientation kind, the record count) and fixed-size records,
//! little-endian, so every value arrives bit for bit. A message whose length
//! is not the header's count of records, of another kind or orientation kind,
//! is refused with its [`ExchangeError`]; a rank that fails in a call still
//! sends its messages, flagged, so that its peers return
//! [`ExchangeError::PeerFailed`] instead of waiting.
//!
//! **Migration** ([`Exchange::migrate`]): positions wrapped into the box on
//! periodic axes ([`crate::domain::wrap_along`]), every particle whose
//! owner is another rank sent there with all its arrays, arrivals appended,
//! the set sorted by id (so the result does not depend on the order of the
//! messages or the rank count).
//!
//! **Ghosts** ([`Exchange::build_ghosts`]): every owned particle to every
//! (rank, image shift) of [`crate::decomposition::Decomposition::ghost_destinations`],
//! a [`GhostSet`] sorted by (id, shift) on arrival; [`Exchange::update_ghosts`]
//! refreshes positions, velocities, angular velocities and orientations of
//! that ghost list in place.

mod exchange;
mod ghosts;
mod message;
#[cfg(feature = "mpi")]
mod mpi;
mod transport;

pub use exchange::{Exchange, ExchangeError, Migrated, Reach};
pub use ghosts::GhostSet;
#[cfg(feature = "mpi")]
pub use mpi::MpiTransport;
pub use transport::{LocalTransport, Transport, TransportError};
