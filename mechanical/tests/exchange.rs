//! The exchange layer (migration and ghosts between ranks) on P = 1, 2, 3,
//! 4, 6 simulated ranks of `LocalTransport`, against the serial plan of
//! the decomposition: see tests/exchange_common for what is checked. The
//! same checks run under MPI through examples/mpi_exchange.rs
//! (tests/mpi/run.sh).

mod exchange_common;
use exchange_common::*;
use grit_mechanical::Vec3;
use grit_mechanical::decomposition::{Decomposition, RankGrid};
use grit_mechanical::distributed::{
    Exchange, ExchangeError, GhostSet, LocalTransport, Reach, Transport,
};
use grit_mechanical::orientation::Orientation;
use grit_mechanical::particles::ParticleSet;

#[test]
fn migration_and_ghosts_match_the_serial_plan_on_1_to_6_ranks() {
    for ranks in [1, 2, 3, 4, 6] {
        let out = LocalTransport::run(ranks, run_all);
        let mut pairs = 0;
        for (rank, r) in out.into_iter().enumerate() {
            let s = r.unwrap_or_else(|e| panic!("{ranks} ranks, rank {rank}: {e}"));
            assert_eq!(s.scenes, 2 * LAYOUTS.len());
            pairs += s.pairs;
            if ranks > 1 {
                assert!(
                    s.migrated > 0 && s.ghosts > 0,
                    "{ranks} ranks, rank {rank}: {s:?}"
                );
            }
        }
        assert!(
            pairs > 1000,
            "{ranks} ranks: only {pairs} close pairs checked"
        );
    }
}

#[test]
fn a_message_one_byte_short_is_refused_with_its_length() {
    for ranks in [1, 2, 4] {
        for r in LocalTransport::run(ranks, refuses_short_messages) {
            r.unwrap();
        }
    }
}

/// A particle set of `n` particles at `x`, ids from `first`.
fn at(xs: &[[f64; 3]], first: u32) -> ParticleSet {
    let n = xs.len();
    ParticleSet {
        id: (first..first + n as u32).collect(),
        position: xs.iter().map(|x| Vec3::new(x[0], x[1], x[2])).collect(),
        velocity: vec![Vec3::zeros(); n],
        angular_velocity: vec![Vec3::zeros(); n],
        force: vec![Vec3::zeros(); n],
        torque: vec![Vec3::zeros(); n],
        radius: vec![0.5; n],
        mass: vec![1.0; n],
        inv_mass: vec![1.0; n],
        inv_inertia: vec![10.0; n],
        material: vec![0; n],
        group: vec![0; n],
        free: vec![true; n],
        dissipated: vec![0.0; n],
        dissipated_total: vec![0.0; n],
        orientation: Orientation::Untracked,
    }
}

/// Three ranks along x of a box 0..9, non-periodic, cuts at `cuts`.
fn three_along_x(cuts: Vec<f64>) -> Decomposition {
    Decomposition {
        grid: RankGrid { counts: [3, 1, 1] },
        cuts: [cuts, Vec::new(), Vec::new()],
        lower: [0.0; 3],
        upper: [9.0, 2.0, 2.0],
        periodic: [false; 3],
        width: WIDTH,
    }
}

#[test]
fn a_particle_that_jumped_past_a_neighbour_is_refused_and_the_neighbour_told() {
    let d = three_along_x(vec![3.0, 6.0]);
    let out = LocalTransport::run(3, |t| {
        let rank = t.rank();
        // rank 0's particle 0 is now in rank 2's sub-box
        let xs: &[[f64; 3]] = if rank == 0 { &[[7.5, 1.0, 1.0]] } else { &[] };
        let mut p = at(xs, 0);
        let mut ex = Exchange::new(d.clone(), rank).unwrap();
        let near = ex.migrate(t, &mut p, Reach::Neighbours);
        let len_after_refusal = p.len();
        let far = ex.migrate(t, &mut p, Reach::All);
        (near, len_after_refusal, far, p.id)
    });
    assert_eq!(
        out[0].0,
        Err(ExchangeError::TooFar {
            id: 0,
            rank: 0,
            owner: 2
        })
    );
    assert_eq!(out[0].1, 1, "the refused particle stays");
    assert_eq!(out[1].0, Err(ExchangeError::PeerFailed(0)));
    assert!(out[2].0.is_ok(), "rank 2 is not rank 0's neighbour");
    // Reach::All takes it there
    assert_eq!(out[0].3, Vec::<u32>::new());
    assert_eq!(out[2].3, vec![0]);
    assert_eq!(out[2].2.as_ref().map(|m| m.received), Ok(1));
}

#[test]
fn a_sub_box_narrower_than_the_width_is_refused_when_ghosts_skip_it() {
    // slab 1 is 1.0 wide, under w = 1.3: a particle of slab 0 at x = 0.9 is
    // within w of slab 2, which is not rank 0's neighbour
    let d = three_along_x(vec![1.0, 2.0]);
    let out = LocalTransport::run(3, |t| {
        let rank = t.rank();
        let xs: &[[f64; 3]] = if rank == 0 { &[[0.9, 1.0, 1.0]] } else { &[] };
        let p = at(xs, 5);
        let mut ex = Exchange::new(d.clone(), rank).unwrap();
        ex.build_ghosts(t, &p, &mut GhostSet::default())
    });
    assert_eq!(
        out[0],
        Err(ExchangeError::GhostTooFar {
            id: 5,
            rank: 0,
            to: 2
        })
    );
    assert_eq!(out[1], Err(ExchangeError::PeerFailed(0)));
    assert_eq!(out[2], Ok(0));
}

#[test]
fn mismatched_ranks_orientations_and_stale_ghosts_are_refused() {
    let d = three_along_x(vec![3.0, 6.0]);
    assert!(matches!(
        Exchange::new(d.clone(), 3),
        Err(ExchangeError::Rank { rank: 3, ranks: 3 })
    ));
    // a decomposition of 3 ranks over a transport of 2
    let out = LocalTransport::run(2, |t| {
        let mut ex = Exchange::new(d.clone(), t.rank()).unwrap();
        ex.migrate(t, &mut at(&[], 0), Reach::All)
    });
    assert!(matches!(
        out[0],
        Err(ExchangeError::Ranks {
            transport: 2,
            decomposition: 3
        })
    ));
    // rank 1 tracks planar orientations, rank 0 none
    let d2 = Decomposition {
        grid: RankGrid { counts: [2, 1, 1] },
        cuts: [vec![4.5], Vec::new(), Vec::new()],
        ..d.clone()
    };
    let out = LocalTransport::run(2, |t| {
        let rank = t.rank();
        let mut p = at(&[[4.0 + rank as f64, 1.0, 1.0]], rank as u32);
        if rank == 1 {
            p.orientation = Orientation::Planar(vec![0.5]);
        }
        let mut ex = Exchange::new(d2.clone(), rank).unwrap();
        ex.build_ghosts(t, &p, &mut GhostSet::default())
    });
    assert_eq!(
        out[0],
        Err(ExchangeError::Orientation {
            from: 1,
            expected: 0,
            got: 1
        })
    );
    // arrays of different lengths; ghosts updated after a migration: on
    // rank 0 only, and rank 1 is told rather than left waiting
    let out = LocalTransport::run(2, |t| {
        let rank = t.rank();
        let mut ex = Exchange::new(d2.clone(), rank).unwrap();
        let mut p = at(&[[4.0 + rank as f64, 1.0, 1.0]], rank as u32);
        let mut bad = p.clone();
        if rank == 0 {
            bad.radius.clear();
        }
        let arrays = ex.migrate(t, &mut bad, Reach::All);
        let mut g = GhostSet::default();
        let ghost_arrays = ex.build_ghosts(t, &bad, &mut g).map(|_| ());
        ex.build_ghosts(t, &p, &mut g).unwrap();
        let fresh = ex.update_ghosts(t, &p, &mut g);
        let mut broken = g.clone();
        if rank == 0 {
            broken.velocity.pop();
        }
        let inconsistent = ex.update_ghosts(t, &p, &mut broken);
        // rank 0's particles are not those the ghosts were built from
        let other = if rank == 0 {
            at(&[[4.0, 1.0, 1.0], [4.1, 1.0, 1.0]], 0)
        } else {
            p.clone()
        };
        let grown = ex.update_ghosts(t, &other, &mut g);
        // after a migration, on every rank
        ex.migrate(t, &mut p, Reach::Neighbours).unwrap();
        let stale = ex.update_ghosts(t, &p, &mut g);
        (
            arrays,
            ghost_arrays,
            fresh,
            inconsistent,
            grown,
            stale,
            g.len(),
        )
    });
    let mine = |e| [Err(e), Err(ExchangeError::PeerFailed(0))];
    for (rank, (arrays, ghost_arrays, fresh, inconsistent, grown, stale, ghosts)) in
        out.into_iter().enumerate()
    {
        assert_eq!(arrays.map(|_| ()), mine(ExchangeError::Arrays(1))[rank]);
        assert_eq!(ghost_arrays, mine(ExchangeError::Arrays(1))[rank]);
        assert_eq!(fresh, Ok(()));
        assert_eq!(inconsistent, mine(ExchangeError::Stale)[rank]);
        assert_eq!(grown, mine(ExchangeError::Stale)[rank]);
        assert_eq!(stale, Err(ExchangeError::Stale));
        assert_eq!(ghosts, 1, "each rank holds the other's particle as a ghost");
    }
}

/// A decomposition of `counts` uniform cuts over a box of 10 per axis.
fn uniform(counts: [usize; 3], periodic: [bool; 3]) -> Decomposition {
    Decomposition {
        grid: RankGrid { counts },
        cuts: std::array::from_fn(|a| {
            (1..counts[a])
                .map(|k| 10.0 * k as f64 / counts[a] as f64)
                .collect()
        }),
        lower: [0.0; 3],
        upper: [10.0; 3],
        periodic,
        width: WIDTH,
    }
}

#[test]
fn the_neighbour_stencil_gives_the_message_counts_of_the_docs() {
    let count = |counts, periodic, rank| {
        Exchange::new(uniform(counts, periodic), rank)
            .unwrap()
            .neighbours()
            .len()
    };
    // interior of 3D and 2D grids: 26 and 8
    assert_eq!(count([3, 3, 3], [false; 3], 13), 26);
    assert_eq!(count([3, 3, 3], [true; 3], 0), 26);
    assert_eq!(count([3, 1, 3], [false; 3], 4), 8);
    // the reference bed's 2 × 1 × 2, walled or periodic along x: 3
    assert_eq!(count([2, 1, 2], [false; 3], 0), 3);
    assert_eq!(count([2, 1, 2], [true, false, false], 3), 3);
    // two ranks along a periodic axis: one neighbour, on both sides
    assert_eq!(count([2, 1, 1], [true, false, false], 0), 1);
    // a walled row of 4: the ends 1, the middle 2
    assert_eq!(count([4, 1, 1], [false; 3], 0), 1);
    assert_eq!(count([4, 1, 1], [false; 3], 2), 2);
    // one rank: none, periodic or not
    assert_eq!(count([1, 1, 1], [true; 3], 0), 0);
    // symmetric: b is a's neighbour exactly when a is b's
    for (counts, periodic) in [
        ([4, 3, 2], [true, false, true]),
        ([5, 1, 3], [false, false, true]),
        ([2, 2, 2], [true, true, false]),
    ] {
        let d = uniform(counts, periodic);
        let n = d.grid.ranks();
        let lists: Vec<Vec<usize>> = (0..n)
            .map(|r| Exchange::new(d.clone(), r).unwrap().neighbours().to_vec())
            .collect();
        for a in 0..n {
            for &b in &lists[a] {
                assert!(lists[b].contains(&a), "{counts:?}: {a} → {b} only");
            }
        }
    }
}
