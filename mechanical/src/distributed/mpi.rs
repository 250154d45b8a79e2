//! [`Transport`] over MPI (rsmpi 0.8, cargo feature `mpi`).

use super::transport::{Transport, TransportError, check_peers};
use mpi::collective::SystemOperation;
use mpi::datatype::Equivalence;
use mpi::point_to_point::{Destination, Source};
use mpi::topology::{Communicator, SimpleCommunicator};
use mpi::traits::CommunicatorCollectives;

/// The tag of the exchange's messages. Messages between two ranks do not
/// overtake one another, so one tag is enough while every rank makes the
/// same calls in the same order.
const TAG: i32 = 19;

/// A communicator's ranks as a [`Transport`]. The caller keeps the
/// `mpi::environment::Universe` alive while it is used.
pub struct MpiTransport {
    world: SimpleCommunicator,
}

impl MpiTransport {
    pub fn new(world: SimpleCommunicator) -> Self {
        MpiTransport { world }
    }

    pub fn communicator(&self) -> &SimpleCommunicator {
        &self.world
    }
}

impl Transport for MpiTransport {
    fn rank(&self) -> usize {
        self.world.rank() as usize
    }

    fn size(&self) -> usize {
        self.world.size() as usize
    }

    /// Immediate sends to every peer, then for each peer in turn a matched
    /// probe (for the length) and a receive into the resized buffer, then
    /// the sends are waited for. The request handles (one per peer) are the
    /// one allocation of a call.
    fn exchange(
        &mut self,
        peers: &[usize],
        send: &[Vec<u8>],
        receive: &mut [Vec<u8>],
    ) -> Result<(), TransportError> {
        check_peers(self.rank(), self.size(), peers, send.len(), receive.len())?;
        if let Some(long) = send.iter().find(|m| i32::try_from(m.len()).is_err()) {
            return Err(TransportError::TooLong(long.len()));
        }
        let world = &self.world;
        mpi::request::scope(|scope| {
            let requests: Vec<_> = peers
                .iter()
                .zip(send)
                .map(|(&peer, message)| {
                    world.process_at_rank(peer as i32).immediate_send_with_tag(
                        scope,
                        &message[..],
                        TAG,
                    )
                })
                .collect();
            for (&peer, buffer) in peers.iter().zip(receive.iter_mut()) {
                let (message, status) = world
                    .process_at_rank(peer as i32)
                    .matched_probe_with_tag(TAG);
                let count = status.count(u8::equivalent_datatype()).max(0) as usize;
                buffer.clear();
                buffer.resize(count, 0);
                message.matched_receive_into(&mut buffer[..]);
            }
            for request in requests {
                request.wait();
            }
        });
        Ok(())
    }

    fn all_reduce_sum_u64(&mut self, values: &mut [u64]) -> Result<(), TransportError> {
        let mine = values.to_vec();
        self.world
            .all_reduce_into(&mine[..], values, SystemOperation::sum());
        Ok(())
    }

    fn all_reduce_sum_f64(&mut self, values: &mut [f64]) -> Result<(), TransportError> {
        let mine = values.to_vec();
        self.world
            .all_reduce_into(&mine[..], values, SystemOperation::sum());
        Ok(())
    }

    fn barrier(&mut self) -> Result<(), TransportError> {
        self.world.barrier();
        Ok(())
    }
}
