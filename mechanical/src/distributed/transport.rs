//! The few operations the exchange layer asks of the processes it runs on:
//! rank and size, a sparse all-to-all of byte messages among neighbour
//! ranks, sums over all ranks, a barrier. [`LocalTransport`] runs P
//! simulated ranks as threads of one process (the tests);
//! `MpiTransport` (cargo feature `mpi`) runs them as MPI processes.

use std::sync::mpsc::{Receiver, Sender, channel};
use thiserror::Error;

/// A transport call that could not be carried out.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum TransportError {
    #[error(
        "rank {rank} is not a peer of rank {me} among {size} ranks (itself, out of range or listed twice)"
    )]
    Peer { rank: usize, me: usize, size: usize },
    #[error("{peers} peers but {send} send and {receive} receive buffers")]
    Buffers {
        peers: usize,
        send: usize,
        receive: usize,
    },
    #[error("rank {0} has gone: its end of the transport was dropped")]
    Gone(usize),
    #[error("a message of {0} bytes is longer than the transport can count")]
    TooLong(usize),
}

/// Point-to-point and collective operations among `size()` ranks. Every
/// rank makes the same calls in the same order (SPMD), as with MPI.
pub trait Transport {
    /// This rank, in 0..size().
    fn rank(&self) -> usize;

    /// The number of ranks.
    fn size(&self) -> usize;

    /// Sparse all-to-all: `send[k]` goes to rank `peers[k]`, and the message
    /// that rank sends here lands in `receive[k]` (resized to its length;
    /// the buffer's capacity is reused). One message each way per peer,
    /// empty ones included. The peer lists must be symmetric (b in a's list
    /// if and only if a in b's) and exclude the rank itself.
    fn exchange(
        &mut self,
        peers: &[usize],
        send: &[Vec<u8>],
        receive: &mut [Vec<u8>],
    ) -> Result<(), TransportError>;

    /// Element-wise sum over all ranks, the result on every rank.
    fn all_reduce_sum_u64(&mut self, values: &mut [u64]) -> Result<(), TransportError>;

    /// Element-wise sum over all ranks, the result on every rank (the order
    /// of the additions is the transport's: for conservation checks with a
    /// tolerance, not for bit-exact results).
    fn all_reduce_sum_f64(&mut self, values: &mut [f64]) -> Result<(), TransportError>;

    /// Returns once every rank has called it.
    fn barrier(&mut self) -> Result<(), TransportError>;
}

/// Checks `peers` against the rank and size, and the buffers against `peers`.
pub(crate) fn check_peers(
    me: usize,
    size: usize,
    peers: &[usize],
    send: usize,
    receive: usize,
) -> Result<(), TransportError> {
    if send != peers.len() || receive != peers.len() {
        return Err(TransportError::Buffers {
            peers: peers.len(),
            send,
            receive,
        });
    }
    for (k, &rank) in peers.iter().enumerate() {
        if rank == me || rank >= size || peers[..k].contains(&rank) {
            return Err(TransportError::Peer { rank, me, size });
        }
    }
    Ok(())
}

/// One of P simulated ranks in one process: each pair of ranks shares a
/// channel each way, so messages between two ranks arrive in the order they
/// were sent and a call never waits on a rank that has returned (it gets
/// [`TransportError::Gone`]). Messages are copied (this transport is for
/// tests; the exchange layer's own buffers are reused).
pub struct LocalTransport {
    rank: usize,
    /// `to[r]`: the channel from this rank to rank r (none to itself).
    to: Vec<Option<Sender<Vec<u8>>>>,
    /// `from[r]`: the channel from rank r to this rank.
    from: Vec<Option<Receiver<Vec<u8>>>>,
}

impl LocalTransport {
    /// The `size` connected ranks, in rank order.
    pub fn ranks(size: usize) -> Vec<LocalTransport> {
        let mut to: Vec<Vec<Option<Sender<Vec<u8>>>>> = (0..size)
            .map(|_| (0..size).map(|_| None).collect())
            .collect();
        let mut from: Vec<Vec<Option<Receiver<Vec<u8>>>>> = (0..size)
            .map(|_| (0..size).map(|_| None).collect())
            .collect();
        for a in 0..size {
            for b in 0..size {
                if a != b {
                    let (tx, rx) = channel();
                    to[a][b] = Some(tx);
                    from[b][a] = Some(rx);
                }
            }
        }
        to.into_iter()
            .zip(from)
            .enumerate()
            .map(|(rank, (to, from))| LocalTransport { rank, to, from })
            .collect()
    }

    /// Runs `f` on `size` ranks, one thread each, and returns their results
    /// in rank order.
    pub fn run<R: Send>(size: usize, f: impl Fn(&mut LocalTransport) -> R + Sync) -> Vec<R> {
        let f = &f;
        std::thread::scope(|s| {
            let handles: Vec<_> = Self::ranks(size)
                .into_iter()
                .map(|mut t| s.spawn(move || f(&mut t)))
                .collect();
            handles
                .into_iter()
                .map(|h| match h.join() {
                    Ok(r) => r,
                    Err(panic) => std::panic::resume_unwind(panic),
                })
                .collect()
        })
    }

    fn post(&self, to: usize, message: Vec<u8>) -> Result<(), TransportError> {
        match &self.to[to] {
            Some(tx) => tx.send(message).map_err(|_| TransportError::Gone(to)),
            None => Err(TransportError::Peer {
                rank: to,
                me: self.rank,
                size: self.size(),
            }),
        }
    }

    fn take(&self, from: usize) -> Result<Vec<u8>, TransportError> {
        match &self.from[from] {
            Some(rx) => rx.recv().map_err(|_| TransportError::Gone(from)),
            None => Err(TransportError::Peer {
                rank: from,
                me: self.rank,
                size: self.size(),
            }),
        }
    }

    /// Every rank's `mine` gathered on every rank, in rank order, through
    /// the pair channels.
    fn all_gather(&self, mine: &[u8]) -> Result<Vec<Vec<u8>>, TransportError> {
        for r in (0..self.size()).filter(|&r| r != self.rank) {
            self.post(r, mine.to_vec())?;
        }
        (0..self.size())
            .map(|r| {
                if r == self.rank {
                    Ok(mine.to_vec())
                } else {
                    self.take(r)
                }
            })
            .collect()
    }
}

impl Transport for LocalTransport {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.to.len()
    }

    fn exchange(
        &mut self,
        peers: &[usize],
        send: &[Vec<u8>],
        receive: &mut [Vec<u8>],
    ) -> Result<(), TransportError> {
        check_peers(self.rank, self.size(), peers, send.len(), receive.len())?;
        for (&peer, message) in peers.iter().zip(send) {
            self.post(peer, message.clone())?;
        }
        for (&peer, buffer) in peers.iter().zip(receive.iter_mut()) {
            let message = self.take(peer)?;
            buffer.clear();
            buffer.extend_from_slice(&message);
        }
        Ok(())
    }

    fn all_reduce_sum_u64(&mut self, values: &mut [u64]) -> Result<(), TransportError> {
        let mine: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let all = self.all_gather(&mine)?;
        values.fill(0);
        for message in &all {
            for (v, b) in values.iter_mut().zip(message.chunks_exact(8)) {
                let mut word = [0u8; 8];
                word.copy_from_slice(b);
                *v = v.wrapping_add(u64::from_le_bytes(word));
            }
        }
        Ok(())
    }

    fn all_reduce_sum_f64(&mut self, values: &mut [f64]) -> Result<(), TransportError> {
        let mine: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let all = self.all_gather(&mine)?;
        values.fill(0.0);
        for message in &all {
            for (v, b) in values.iter_mut().zip(message.chunks_exact(8)) {
                let mut word = [0u8; 8];
                word.copy_from_slice(b);
                *v += f64::from_le_bytes(word);
            }
        }
        Ok(())
    }

    fn barrier(&mut self) -> Result<(), TransportError> {
        self.all_gather(&[]).map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_ranks_exchange_with_their_peers_and_sum() {
        let out = LocalTransport::run(4, |t| {
            let me = t.rank();
            // a ring: each rank talks to its two neighbours
            let peers = [(me + 3) % 4, (me + 1) % 4];
            let send: Vec<Vec<u8>> = peers.iter().map(|&p| vec![me as u8; p + 1]).collect();
            let mut receive = vec![Vec::new(); 2];
            t.exchange(&peers, &send, &mut receive).unwrap();
            let mut sums = [me as u64, 1];
            t.all_reduce_sum_u64(&mut sums).unwrap();
            let mut f = [0.5 * me as f64];
            t.all_reduce_sum_f64(&mut f).unwrap();
            t.barrier().unwrap();
            (receive, sums, f[0])
        });
        for (me, (receive, sums, f)) in out.into_iter().enumerate() {
            assert_eq!(receive[0], vec![((me + 3) % 4) as u8; me + 1]);
            assert_eq!(receive[1], vec![((me + 1) % 4) as u8; me + 1]);
            assert_eq!(sums, [6, 4]);
            assert_eq!(f, 3.0);
        }
    }

    #[test]
    fn bad_peer_lists_are_refused_and_a_gone_rank_is_reported() {
        let out = LocalTransport::run(3, |t| {
            let me = t.rank();
            let own = t.exchange(&[me], &[vec![]], &mut [vec![]]);
            let twice = t.exchange(
                &[(me + 1) % 3, (me + 1) % 3],
                &[vec![], vec![]],
                &mut [vec![], vec![]],
            );
            let far = t.exchange(&[7], &[vec![]], &mut [vec![]]);
            let short = t.exchange(&[(me + 1) % 3], &[], &mut [vec![]]);
            (own, twice, far, short)
        });
        for (me, (own, twice, far, short)) in out.into_iter().enumerate() {
            assert_eq!(
                own,
                Err(TransportError::Peer {
                    rank: me,
                    me,
                    size: 3
                })
            );
            assert!(matches!(twice, Err(TransportError::Peer { .. })));
            assert!(matches!(far, Err(TransportError::Peer { rank: 7, .. })));
            assert!(matches!(
                short,
                Err(TransportError::Buffers { send: 0, .. })
            ));
        }
        // rank 1 returns at once: rank 0 waiting on it is told, not left hanging
        let out = LocalTransport::run(2, |t| {
            if t.rank() == 0 {
                Some(t.exchange(&[1], &[vec![1]], &mut [vec![]]))
            } else {
                None
            }
        });
        assert!(matches!(out[0], Some(Err(TransportError::Gone(1)))));
    }
}
