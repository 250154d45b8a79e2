//! The checks of the exchange layer, over any transport: shared by the
//! in-process tests (tests/exchange.rs, `LocalTransport`) and the MPI
//! example (examples/mpi_exchange.rs, `MpiTransport`). Every rank builds
//! the same random scene from the same seed, so each can compute serially
//! what it must hold after an exchange and compare bit for bit.
//!
//! A check that fails on one rank does not stop that rank early: it
//! finishes the collective calls of its phase, then every rank learns of
//! the failure through a sum and all stop together (no rank left waiting).
#![allow(dead_code)]

use grit_mechanical::Vec3;
use grit_mechanical::decomposition::{Decomposition, RankGrid, balanced_cuts};
use grit_mechanical::distributed::{
    Exchange, ExchangeError, GhostSet, Reach, Transport, TransportError,
};
use grit_mechanical::domain::wrap_along;
use grit_mechanical::orientation::Orientation;
use grit_mechanical::particles::ParticleSet;
use nalgebra::{UnitQuaternion, Vector3};

/// Interaction width (cut-off plus skin).
pub const WIDTH: f64 = 1.3;

#[derive(Debug, Clone, Copy)]
pub struct Layout {
    pub name: &'static str,
    pub two_d: bool,
    pub upper: [f64; 3],
    pub periodic: [bool; 3],
    /// 0 untracked, 1 planar, 2 spatial.
    pub orientation: u8,
    pub particles: usize,
}

/// 3D and 2D boxes, periodic on none, some and all axes.
pub const LAYOUTS: [Layout; 6] = [
    Layout {
        name: "3D, walls all round",
        two_d: false,
        upper: [8.0, 6.0, 7.0],
        periodic: [false, false, false],
        orientation: 2,
        particles: 360,
    },
    Layout {
        name: "3D, periodic x and y",
        two_d: false,
        upper: [8.0, 6.0, 7.0],
        periodic: [true, true, false],
        orientation: 0,
        particles: 360,
    },
    Layout {
        name: "3D, periodic all round",
        two_d: false,
        upper: [8.0, 6.0, 7.0],
        periodic: [true, true, true],
        orientation: 2,
        particles: 360,
    },
    Layout {
        name: "2D, walls all round",
        two_d: true,
        upper: [9.0, 1.0, 8.0],
        periodic: [false, false, false],
        orientation: 1,
        particles: 160,
    },
    Layout {
        name: "2D, periodic x",
        two_d: true,
        upper: [9.0, 1.0, 8.0],
        periodic: [true, false, false],
        orientation: 0,
        particles: 160,
    },
    Layout {
        name: "2D, periodic x and z",
        two_d: true,
        upper: [9.0, 1.0, 8.0],
        periodic: [true, false, true],
        orientation: 1,
        particles: 160,
    },
];

pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
    pub fn shuffle<T>(&mut self, v: &mut [T]) {
        for i in (1..v.len()).rev() {
            v.swap(i, self.below(i + 1));
        }
    }
}

/// One scene as every rank sees it: the decomposition, where each particle
/// was (it decides the first owner) and the particles now (moved by up to
/// 0.9 w per axis, out of the box on some axes: not wrapped).
pub struct Scene {
    pub layout: Layout,
    pub d: Decomposition,
    pub before: Vec<[f64; 3]>,
    pub now: ParticleSet,
}

pub fn axes(layout: &Layout) -> &'static [usize] {
    if layout.two_d { &[0, 2] } else { &[0, 1, 2] }
}

pub fn scene(layout: Layout, ranks: usize, seed: u64) -> Result<Scene, String> {
    let mut rng = Rng(seed);
    let lower = [0.0; 3];
    let upper = layout.upper;
    let active = axes(&layout);
    let grid = RankGrid::choose(ranks, upper, active, WIDTH).map_err(|e| e.to_string())?;
    let n = layout.particles;
    let before: Vec<[f64; 3]> = (0..n)
        .map(|_| {
            std::array::from_fn(|a| {
                if active.contains(&a) {
                    upper[a] * rng.next()
                } else {
                    0.0
                }
            })
        })
        .collect();
    let cuts = std::array::from_fn(|a| {
        let x: Vec<f64> = before.iter().map(|p| p[a]).collect();
        balanced_cuts(&x, lower[a], upper[a], grid.counts[a], WIDTH)
    });
    let d = Decomposition {
        grid,
        cuts,
        lower,
        upper,
        periodic: layout.periodic,
        width: WIDTH,
    };
    let mut ids: Vec<u32> = (0..n as u32).collect();
    rng.shuffle(&mut ids);
    let random_vec = |rng: &mut Rng, scale: f64| {
        Vec3::from_fn(|a, _| {
            if active.contains(&a) {
                scale * (2.0 * rng.next() - 1.0)
            } else {
                0.0
            }
        })
    };
    let mut p = ParticleSet::default();
    for (i, b) in before.iter().enumerate() {
        p.id.push(ids[i]);
        let step = random_vec(&mut rng, 0.9 * WIDTH);
        p.position.push(Vec3::new(b[0], b[1], b[2]) + step);
        p.velocity.push(random_vec(&mut rng, 3.0));
        p.angular_velocity.push(random_vec(&mut rng, 10.0));
        p.force.push(random_vec(&mut rng, 1e3));
        p.torque.push(random_vec(&mut rng, 1e2));
        let r = 0.2 + 0.4 * rng.next();
        let m = r * r * r * (1.0 + rng.next());
        p.radius.push(r);
        p.mass.push(m);
        p.inv_mass.push(1.0 / m);
        p.inv_inertia.push(2.5 / (m * r * r));
        p.material.push(rng.below(4) as u16);
        p.group.push(rng.below(3) as u16);
        p.free.push(rng.next() < 0.8);
        p.dissipated.push(1e-3 * rng.next());
        p.dissipated_total.push(rng.next());
    }
    p.orientation = match layout.orientation {
        1 => Orientation::Planar((0..n).map(|_| 6.0 * rng.next() - 3.0).collect()),
        2 => Orientation::Spatial(
            (0..n)
                .map(|_| {
                    UnitQuaternion::from_scaled_axis(Vector3::new(
                        rng.next(),
                        rng.next() - 0.5,
                        2.0 * rng.next(),
                    ))
                })
                .collect(),
        ),
        _ => Orientation::Untracked,
    };
    Ok(Scene {
        layout,
        d,
        before,
        now: p,
    })
}

pub fn xyz(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The particles `keep` selects, in the order of `which`.
pub fn select(p: &ParticleSet, which: &[usize]) -> ParticleSet {
    let mut q = ParticleSet {
        orientation: match &p.orientation {
            Orientation::Untracked => Orientation::Untracked,
            Orientation::Planar(_) => Orientation::Planar(Vec::new()),
            Orientation::Spatial(_) => Orientation::Spatial(Vec::new()),
        },
        ..Default::default()
    };
    for &i in which {
        q.id.push(p.id[i]);
        q.position.push(p.position[i]);
        q.velocity.push(p.velocity[i]);
        q.angular_velocity.push(p.angular_velocity[i]);
        q.force.push(p.force[i]);
        q.torque.push(p.torque[i]);
        q.radius.push(p.radius[i]);
        q.mass.push(p.mass[i]);
        q.inv_mass.push(p.inv_mass[i]);
        q.inv_inertia.push(p.inv_inertia[i]);
        q.material.push(p.material[i]);
        q.group.push(p.group[i]);
        q.free.push(p.free[i]);
        q.dissipated.push(p.dissipated[i]);
        q.dissipated_total.push(p.dissipated_total[i]);
        match (&mut q.orientation, &p.orientation) {
            (Orientation::Planar(t), Orientation::Planar(s)) => t.push(s[i]),
            (Orientation::Spatial(t), Orientation::Spatial(s)) => t.push(s[i]),
            _ => {}
        }
    }
    q
}

/// What `rank` starts with: the particles its sub-box held before they
/// moved (`Reach::Neighbours`), or a deal by id over all ranks
/// (`Reach::All`), in a shuffled order.
pub fn start(s: &Scene, rank: usize, reach: Reach, seed: u64) -> ParticleSet {
    let ranks = s.d.grid.ranks();
    let mut which: Vec<usize> = (0..s.now.len())
        .filter(|&i| match reach {
            Reach::Neighbours => s.d.owner(s.before[i]) == rank,
            Reach::All => (s.now.id[i] as usize * 7 + 3) % ranks == rank,
        })
        .collect();
    Rng(seed ^ (rank as u64 + 1).wrapping_mul(0x9e37_79b9)).shuffle(&mut which);
    select(&s.now, &which)
}

/// The whole scene with positions wrapped as the exchange wraps them.
pub fn wrapped(s: &Scene) -> ParticleSet {
    let mut p = s.now.clone();
    for x in &mut p.position {
        for a in 0..3 {
            if s.d.periodic[a] {
                x[a] = wrap_along(x[a], s.d.lower[a], s.d.upper[a]);
            }
        }
    }
    p
}

/// What `rank` owns after a migration, computed serially: sorted by id.
pub fn expected_owned(all: &ParticleSet, d: &Decomposition, rank: usize) -> ParticleSet {
    let mut which: Vec<usize> = (0..all.len())
        .filter(|&i| d.owner(xyz(&all.position[i])) == rank)
        .collect();
    which.sort_by_key(|&i| all.id[i]);
    select(all, &which)
}

/// `rank`'s ghosts computed serially from `ghost_destinations`.
pub fn expected_ghosts(all: &ParticleSet, d: &Decomposition, rank: usize) -> GhostSet {
    let mut list: Vec<(u32, [i8; 3], usize)> = Vec::new();
    let mut dest = Vec::new();
    for i in 0..all.len() {
        d.ghost_destinations(xyz(&all.position[i]), &mut dest);
        for &(r, shift) in &dest {
            if r == rank {
                list.push((all.id[i], shift, i));
            }
        }
    }
    list.sort();
    let mut g = GhostSet {
        orientation: match &all.orientation {
            Orientation::Untracked => Orientation::Untracked,
            Orientation::Planar(_) => Orientation::Planar(Vec::new()),
            Orientation::Spatial(_) => Orientation::Spatial(Vec::new()),
        },
        ..Default::default()
    };
    for (id, shift, i) in list {
        let x = xyz(&all.position[i]);
        let y = d.image(x, shift);
        g.id.push(id);
        g.shift.push(shift);
        g.owner.push(d.owner(x) as u32);
        g.position.push(Vec3::new(y[0], y[1], y[2]));
        g.velocity.push(all.velocity[i]);
        g.angular_velocity.push(all.angular_velocity[i]);
        g.radius.push(all.radius[i]);
        g.mass.push(all.mass[i]);
        g.material.push(all.material[i]);
        g.group.push(all.group[i]);
        g.free.push(all.free[i]);
        match (&mut g.orientation, &all.orientation) {
            (Orientation::Planar(t), Orientation::Planar(s)) => t.push(s[i]),
            (Orientation::Spatial(t), Orientation::Spatial(s)) => t.push(s[i]),
            _ => {}
        }
    }
    g
}

fn bits3(v: &[Vec3]) -> Vec<[u64; 3]> {
    v.iter()
        .map(|x| [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()])
        .collect()
}
fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}
fn orientation_bits(o: &Orientation) -> (u8, Vec<u64>) {
    match o {
        Orientation::Untracked => (0, Vec::new()),
        Orientation::Planar(t) => (1, bits(t)),
        Orientation::Spatial(q) => (
            2,
            q.iter()
                .flat_map(|q| q.coords.iter().map(|c| c.to_bits()).collect::<Vec<_>>())
                .collect(),
        ),
    }
}

macro_rules! same {
    ($what:expr, $field:literal, $a:expr, $b:expr) => {
        if $a != $b {
            return Err(format!("{}: {} differ", $what, $field));
        }
    };
}

/// Every array of `got` equal to `want`'s, bit for bit.
pub fn same_particles(what: &str, got: &ParticleSet, want: &ParticleSet) -> Result<(), String> {
    if got.id != want.id {
        return Err(format!(
            "{what}: ids differ: {} held, {} expected (first held {:?}, expected {:?})",
            got.len(),
            want.len(),
            &got.id[..got.len().min(8)],
            &want.id[..want.len().min(8)]
        ));
    }
    same!(
        what,
        "positions",
        bits3(&got.position),
        bits3(&want.position)
    );
    same!(
        what,
        "velocities",
        bits3(&got.velocity),
        bits3(&want.velocity)
    );
    same!(
        what,
        "angular velocities",
        bits3(&got.angular_velocity),
        bits3(&want.angular_velocity)
    );
    same!(what, "forces", bits3(&got.force), bits3(&want.force));
    same!(what, "torques", bits3(&got.torque), bits3(&want.torque));
    same!(what, "radii", bits(&got.radius), bits(&want.radius));
    same!(what, "masses", bits(&got.mass), bits(&want.mass));
    same!(
        what,
        "inverse masses",
        bits(&got.inv_mass),
        bits(&want.inv_mass)
    );
    same!(
        what,
        "inverse inertias",
        bits(&got.inv_inertia),
        bits(&want.inv_inertia)
    );
    same!(what, "materials", got.material, want.material);
    same!(what, "groups", got.group, want.group);
    same!(what, "free flags", got.free, want.free);
    same!(
        what,
        "dissipated",
        bits(&got.dissipated),
        bits(&want.dissipated)
    );
    same!(
        what,
        "dissipated totals",
        bits(&got.dissipated_total),
        bits(&want.dissipated_total)
    );
    same!(
        what,
        "orientations",
        orientation_bits(&got.orientation),
        orientation_bits(&want.orientation)
    );
    Ok(())
}

/// Every array of `got` equal to `want`'s, bit for bit.
pub fn same_ghosts(what: &str, got: &GhostSet, want: &GhostSet) -> Result<(), String> {
    let keys = |g: &GhostSet| -> Vec<(u32, [i8; 3])> {
        g.id.iter().copied().zip(g.shift.iter().copied()).collect()
    };
    if keys(got) != keys(want) {
        return Err(format!(
            "{what}: ghost lists differ: {} held, {} expected",
            got.len(),
            want.len()
        ));
    }
    same!(what, "ghost owners", got.owner, want.owner);
    same!(
        what,
        "ghost positions",
        bits3(&got.position),
        bits3(&want.position)
    );
    same!(
        what,
        "ghost velocities",
        bits3(&got.velocity),
        bits3(&want.velocity)
    );
    same!(
        what,
        "ghost angular velocities",
        bits3(&got.angular_velocity),
        bits3(&want.angular_velocity)
    );
    same!(what, "ghost radii", bits(&got.radius), bits(&want.radius));
    same!(what, "ghost masses", bits(&got.mass), bits(&want.mass));
    same!(what, "ghost materials", got.material, want.material);
    same!(what, "ghost groups", got.group, want.group);
    same!(what, "ghost free flags", got.free, want.free);
    same!(
        what,
        "ghost orientations",
        orientation_bits(&got.orientation),
        orientation_bits(&want.orientation)
    );
    Ok(())
}

/// Every pair closer than w (minimum image) with one end owned by `rank`
/// has its other end there too: owned, or a ghost whose position is the
/// partner's image next to the first. Returns the number of pairs.
pub fn pairs_covered(
    all: &ParticleSet,
    d: &Decomposition,
    rank: usize,
    owned: &ParticleSet,
    ghosts: &GhostSet,
) -> Result<usize, String> {
    let length: [f64; 3] = std::array::from_fn(|a| d.upper[a] - d.lower[a]);
    let mut pairs = 0;
    for (i, p) in owned.position.iter().enumerate() {
        for j in 0..all.len() {
            if all.id[j] == owned.id[i] {
                continue;
            }
            let q = all.position[j];
            let mut shift = [0i8; 3];
            let mut r2 = 0.0;
            for a in 0..3 {
                let mut dx = q[a] - p[a];
                if d.periodic[a] {
                    let t = -(dx / length[a]).round();
                    dx += t * length[a];
                    shift[a] = t as i8;
                }
                r2 += dx * dx;
            }
            if r2 >= WIDTH * WIDTH {
                continue;
            }
            pairs += 1;
            let id = all.id[j];
            let as_owned = shift == [0, 0, 0] && owned.id.binary_search(&id).is_ok();
            let image = d.image(xyz(&q), shift);
            let as_ghost = (0..ghosts.len()).any(|k| {
                ghosts.id[k] == id
                    && ghosts.shift[k] == shift
                    && xyz(&ghosts.position[k]).map(f64::to_bits) == image.map(f64::to_bits)
            });
            if !(as_owned || as_ghost) {
                return Err(format!(
                    "rank {rank}: the pair of {} and {id} (closer than w, shift {shift:?}) is not on it",
                    owned.id[i]
                ));
            }
        }
    }
    Ok(pairs)
}

/// Moves every particle of `p` by a small step (less than a sub-box) and
/// changes velocities, as a few steps of a run would.
pub fn nudge(p: &mut ParticleSet, two_d: bool, k: f64) {
    for (i, x) in p.position.iter_mut().enumerate() {
        let s = 0.01 * k * (1.0 + (p.id[i] % 7) as f64);
        x.x += s;
        x.z -= 0.5 * s;
        if !two_d {
            x.y += 0.3 * s;
        }
        p.velocity[i] *= 1.0 - 0.01 * k;
        p.angular_velocity[i].y += k;
    }
    match &mut p.orientation {
        Orientation::Planar(t) => t.iter_mut().for_each(|t| *t += 0.1 * k),
        Orientation::Spatial(q) => q.iter_mut().for_each(|q| {
            *q = UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.1 * k, 0.0)) * *q
        }),
        Orientation::Untracked => {}
    }
}

/// What one rank saw over all the checks.
#[derive(Debug, Default, Clone, Copy)]
pub struct Summary {
    pub scenes: usize,
    pub migrated: usize,
    pub ghosts: usize,
    pub pairs: usize,
}

/// Sums one failure flag over all ranks: true when every rank passed.
fn all_passed<T: Transport>(t: &mut T, ok: bool) -> Result<bool, String> {
    let mut failed = [u64::from(!ok)];
    t.all_reduce_sum_u64(&mut failed)
        .map_err(|e| e.to_string())?;
    Ok(failed[0] == 0)
}

/// The checks of one scene on this rank: migration (from the old owners
/// or from a deal over all ranks), conservation, ghosts against the serial
/// plan, pair coverage, a ghost update after a nudge, a second migration.
fn check_scene<T: Transport>(
    t: &mut T,
    s: &Scene,
    reach: Reach,
    seed: u64,
    summary: &mut Summary,
) -> Result<(), String> {
    let rank = t.rank();
    let d = &s.d;
    let what = format!(
        "{} on {} ranks ({:?}), rank {rank}, reach {reach:?}",
        s.layout.name,
        t.size(),
        d.grid.counts
    );
    let mut local = start(s, rank, reach, seed);
    let mut ex = Exchange::new(d.clone(), rank).map_err(|e| format!("{what}: {e}"))?;
    let migrated = ex.migrate(t, &mut local, reach);
    let all = wrapped(s);
    let first = (|| -> Result<usize, String> {
        let m = migrated.map_err(|e| format!("{what}: migration: {e}"))?;
        same_particles(
            &format!("{what}, after migration"),
            &local,
            &expected_owned(&all, d, rank),
        )?;
        Ok(m.sent)
    })();
    if !all_passed(t, first.is_ok())? {
        return Err(first
            .err()
            .unwrap_or_else(|| format!("{what}: another rank failed")));
    }
    summary.migrated += first.unwrap_or(0);
    // conservation: count, Σ id, Σ id², Σ m over the ranks
    let mut sums = [local.len() as u64, 0, 0];
    for &id in &local.id {
        sums[1] += u64::from(id);
        sums[2] += u64::from(id) * u64::from(id);
    }
    let mut mass = [local.mass.iter().sum::<f64>()];
    t.all_reduce_sum_u64(&mut sums).map_err(|e| e.to_string())?;
    t.all_reduce_sum_f64(&mut mass).map_err(|e| e.to_string())?;
    let n = all.len() as u64;
    let want = [n, n * (n - 1) / 2, (n - 1) * n * (2 * n - 1) / 6];
    let total_mass: f64 = all.mass.iter().sum();
    let conserved = sums == want && (mass[0] - total_mass).abs() <= 1e-12 * total_mass;
    if !all_passed(t, conserved)? {
        return Err(format!(
            "{what}: not conserved: count, Σ id, Σ id² {sums:?} for {want:?}, Σ m {} for {total_mass}",
            mass[0]
        ));
    }
    // ghosts
    let mut ghosts = GhostSet::default();
    let built = ex.build_ghosts(t, &local, &mut ghosts);
    let second = (|| -> Result<usize, String> {
        built.map_err(|e| format!("{what}: ghosts: {e}"))?;
        same_ghosts(
            &format!("{what}, ghosts"),
            &ghosts,
            &expected_ghosts(&all, d, rank),
        )?;
        pairs_covered(&all, d, rank, &local, &ghosts).map_err(|e| format!("{what}: {e}"))
    })();
    if !all_passed(t, second.is_ok())? {
        return Err(second
            .err()
            .unwrap_or_else(|| format!("{what}: another rank failed")));
    }
    summary.pairs += second.unwrap_or(0);
    summary.ghosts += ghosts.len();
    // the same ghost list, refreshed after every particle moved a little
    let before = ghosts.clone();
    let mut all_moved = all.clone();
    nudge(&mut all_moved, s.layout.two_d, 1.0);
    nudge(&mut local, s.layout.two_d, 1.0);
    let updated = ex.update_ghosts(t, &local, &mut ghosts);
    let third = (|| -> Result<(), String> {
        updated.map_err(|e| format!("{what}: ghost update: {e}"))?;
        let index = {
            let mut index = vec![0usize; all_moved.len()];
            for (i, &id) in all_moved.id.iter().enumerate() {
                index[id as usize] = i;
            }
            index
        };
        let mut want = before.clone();
        for k in 0..want.len() {
            let i = index[want.id[k] as usize];
            let y = d.image(xyz(&all_moved.position[i]), want.shift[k]);
            want.position[k] = Vec3::new(y[0], y[1], y[2]);
            want.velocity[k] = all_moved.velocity[i];
            want.angular_velocity[k] = all_moved.angular_velocity[i];
            match (&mut want.orientation, &all_moved.orientation) {
                (Orientation::Planar(t), Orientation::Planar(s)) => t[k] = s[i],
                (Orientation::Spatial(t), Orientation::Spatial(s)) => t[k] = s[i],
                _ => {}
            }
        }
        same_ghosts(&format!("{what}, updated ghosts"), &ghosts, &want)
    })();
    if !all_passed(t, third.is_ok())? {
        return Err(third
            .err()
            .unwrap_or_else(|| format!("{what}: another rank failed")));
    }
    // a second migration, through the neighbours, from the nudged state
    let again = ex.migrate(t, &mut local, Reach::Neighbours);
    let moved_wrapped = {
        let mut p = all_moved.clone();
        for x in &mut p.position {
            for a in 0..3 {
                if d.periodic[a] {
                    x[a] = wrap_along(x[a], d.lower[a], d.upper[a]);
                }
            }
        }
        p
    };
    let fourth = (|| -> Result<(), String> {
        again.map_err(|e| format!("{what}: second migration: {e}"))?;
        same_particles(
            &format!("{what}, after the second migration"),
            &local,
            &expected_owned(&moved_wrapped, d, rank),
        )
    })();
    if !all_passed(t, fourth.is_ok())? {
        return Err(fourth
            .err()
            .unwrap_or_else(|| format!("{what}: another rank failed")));
    }
    summary.scenes += 1;
    Ok(())
}

/// Every layout, both reaches, on the transport's rank count.
pub fn run_all<T: Transport>(t: &mut T) -> Result<Summary, String> {
    let mut summary = Summary::default();
    for (k, layout) in LAYOUTS.iter().enumerate() {
        let seed = 0x2545_f491_4f6c_dd1d ^ ((k as u64 + 1) << 32) ^ t.size() as u64;
        let s = scene(*layout, t.size(), seed)?;
        for reach in [Reach::Neighbours, Reach::All] {
            check_scene(t, &s, reach, seed, &mut summary)?;
        }
    }
    Ok(summary)
}

/// A transport that drops the last byte of every message it delivers.
pub struct Truncating<'a, T>(pub &'a mut T);

impl<T: Transport> Transport for Truncating<'_, T> {
    fn rank(&self) -> usize {
        self.0.rank()
    }
    fn size(&self) -> usize {
        self.0.size()
    }
    fn exchange(
        &mut self,
        peers: &[usize],
        send: &[Vec<u8>],
        receive: &mut [Vec<u8>],
    ) -> Result<(), TransportError> {
        self.0.exchange(peers, send, receive)?;
        for m in receive.iter_mut() {
            m.pop();
        }
        Ok(())
    }
    fn all_reduce_sum_u64(&mut self, values: &mut [u64]) -> Result<(), TransportError> {
        self.0.all_reduce_sum_u64(values)
    }
    fn all_reduce_sum_f64(&mut self, values: &mut [f64]) -> Result<(), TransportError> {
        self.0.all_reduce_sum_f64(values)
    }
    fn barrier(&mut self) -> Result<(), TransportError> {
        self.0.barrier()
    }
}

/// A message one byte short is refused with [`ExchangeError::Length`] (the
/// header's length, and one less), by the migration and the ghosts, on
/// every rank that has a neighbour.
pub fn refuses_short_messages<T: Transport>(t: &mut T) -> Result<(), String> {
    let s = scene(LAYOUTS[0], t.size(), 7)?;
    let rank = t.rank();
    let mut local = start(&s, rank, Reach::Neighbours, 7);
    let mut ex = Exchange::new(s.d.clone(), rank).map_err(|e| e.to_string())?;
    let has_peers = !ex.neighbours().is_empty();
    let migrated = ex.migrate(&mut Truncating(t), &mut local, Reach::Neighbours);
    let mut ghosts = GhostSet::default();
    let built = ex.build_ghosts(&mut Truncating(t), &local, &mut ghosts);
    let short = |r: Result<(), ExchangeError>| match r {
        Err(ExchangeError::Length { expected, got, .. }) if got + 1 == expected => Ok(()),
        Ok(()) if !has_peers => Ok(()),
        other => Err(format!(
            "rank {rank}: a short message gave {other:?}, not a length error"
        )),
    };
    let ok = short(migrated.map(|_| ())).and(short(built.map(|_| ())));
    if !all_passed(t, ok.is_ok())? {
        return Err(ok.err().unwrap_or_else(|| "another rank failed".into()));
    }
    Ok(())
}
