//! One communication step of [`ThermalUnit`]: the inputs checked, the graph
//! filled (`conductances.rs`), one implicit solver step or k explicit Euler
//! sub-steps, and the outputs (set and reservoir heat, heat content, the
//! maximum-principle tally).

use super::ThermalUnit;
use super::sub_steps::{MAX_SUB_STEPS, explicit_sub_steps};
use crate::graph::all_finite_nonnegative;
use crate::report::{LastStep, OscillationTally, StepReport};
use grit_coupling::unit::{Call, UnitError, check_step};

pub(super) fn step_failed(message: impl Into<String>) -> UnitError {
    UnitError::StepFailed(message.into())
}

/// What makes a pair of the input list valid: both ids particles (1..=n) or
/// walls (n+1..=nodes), distinct, not two walls; radius and length finite
/// and ≥ 0, a wall's length 0; the radii of its particles > 0 where the
/// conductance law reads them (for a touching contact).
struct PairRules<'a> {
    n: usize,
    nodes: usize,
    radii_needed_by: Option<&'static str>,
    radius: &'a [f64],
}

/// The first rule a pair breaks, in the order [`PairRules::check`] tests them.
#[derive(Clone, Copy)]
enum PairFault {
    Id(&'static str, f64),
    ToItself(u32),
    Negative(&'static str, f64),
    TwoWalls(u32, u32),
    WallLength(f64),
    Radius(&'static str, u32),
}

impl PairRules<'_> {
    /// The pair's 0-based ids, or the first rule it breaks. No formatting:
    /// this runs for every pair of every step.
    #[inline]
    fn check(&self, vi: f64, vj: f64, r: f64, l: f64) -> Result<[u32; 2], PairFault> {
        // in range first, then whole (a cast, not a call to trunc)
        let id = |v: f64, what| {
            if v >= 1.0 && v <= self.nodes as f64 && (v as u32) as f64 == v {
                Ok(v as u32 - 1)
            } else {
                Err(PairFault::Id(what, v))
            }
        };
        let (i, j) = (id(vi, "pair_i")?, id(vj, "pair_j")?);
        if i == j {
            return Err(PairFault::ToItself(i));
        }
        for (what, v) in [("pair_radius", r), ("pair_length", l)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(PairFault::Negative(what, v));
            }
        }
        self.check_placement(i, j, r, l)?;
        Ok([i, j])
    }

    /// The rules on the ends of a pair of distinct nodes i, j < nodes with
    /// radius r and length l finite and ≥ 0: not two walls, a wall's length
    /// 0, the particles' radii where the law reads them.
    #[inline]
    fn check_placement(&self, i: u32, j: u32, r: f64, l: f64) -> Result<(), PairFault> {
        let (wi, wj) = (i as usize >= self.n, j as usize >= self.n);
        if wi && wj {
            return Err(PairFault::TwoWalls(i, j));
        }
        if (wi || wj) && l > 0.0 {
            return Err(PairFault::WallLength(l));
        }
        if let Some(law) = self.radii_needed_by
            && l == 0.0
            && r > 0.0
        {
            for (x, wall) in [(i, wi), (j, wj)] {
                if !wall && self.radius[x as usize] <= 0.0 {
                    return Err(PairFault::Radius(law, x));
                }
            }
        }
        Ok(())
    }

    /// Whether no pair of a list given by 0-based ids (taken as such)
    /// breaks a rule of [`Self::check`]: the radii and lengths checked a
    /// column at a time ([`all_finite_nonnegative`]), then the ids and
    /// [`Self::check_placement`] pair by pair.
    fn valid_ids(&self, pairs: &[[u32; 2]], radius: &[f64], length: &[f64]) -> bool {
        if !(all_finite_nonnegative(radius) && all_finite_nonnegative(length)) {
            return false;
        }
        let nodes = self.nodes as u32;
        (pairs.iter().zip(radius).zip(length)).all(|((&[i, j], &r), &l)| {
            i < nodes && j < nodes && i != j && self.check_placement(i, j, r, l).is_ok()
        })
    }

    /// Whether a list whose ids already passed [`Self::valid_ids`] breaks
    /// no rule with these radii and lengths: the columns finite and ≥ 0, a
    /// wall's length 0, and, where the law reads the particles' radii, the
    /// smallest of them (`smallest_radius`) > 0 — otherwise the pair-by-pair
    /// [`Self::valid_ids`] decides. Cost O(pairs) compares, none without walls.
    fn valid_values(
        &self,
        pairs: &[[u32; 2]],
        radius: &[f64],
        length: &[f64],
        smallest_radius: f64,
    ) -> bool {
        if self.radii_needed_by.is_some() && smallest_radius <= 0.0 {
            return self.valid_ids(pairs, radius, length);
        }
        if !(all_finite_nonnegative(radius) && all_finite_nonnegative(length)) {
            return false;
        }
        let n = self.n as u32;
        self.nodes == self.n
            || (pairs.iter().zip(length)).all(|(&[i, j], &l)| (i < n && j < n) || l == 0.0)
    }

    /// The message of pair k's fault.
    #[cold]
    fn message(&self, k: usize, fault: PairFault) -> String {
        let (n, nodes, k) = (self.n, self.nodes, k + 1);
        match fault {
            PairFault::Id(what, v) => {
                let walls = if nodes > n {
                    format!(" or a wall in {}..={nodes}", n + 1)
                } else {
                    String::new()
                };
                format!("pair {k}: {what}[{k}] = {v} is not a particle id in 1..={n}{walls}")
            }
            PairFault::ToItself(i) => format!("pair {k}: joins particle {} to itself", i + 1),
            PairFault::Negative(what, v) => {
                format!("pair {k}: {what}[{k}] = {v} must be finite and ≥ 0")
            }
            PairFault::TwoWalls(i, j) => {
                format!("pair {k}: joins two walls ({} and {})", i + 1, j + 1)
            }
            PairFault::WallLength(l) => format!(
                "pair {k}: a wall's pair is a contact, its pair_length[{k}] must be 0, got {l}"
            ),
            PairFault::Radius(law, x) => format!("pair {k}: the {law} needs radius[{}] > 0", x + 1),
        }
    }
}

impl ThermalUnit {
    /// [`grit_coupling::Unit::do_step`]: advances from `current_time` by `step`.
    pub(super) fn advance(&mut self, current_time: f64, step: f64) -> Result<(), UnitError> {
        self.warnings.clear();
        self.life.check(Call::DoStep)?;
        check_step(current_time, step, self.time, self.stop_time)?;
        self.read_pairs()?;
        self.fill_graph()?;
        self.flows.fill(0.0);
        let mut residual = 0.0;
        let mut tally = OscillationTally::default();
        let sub_steps = if self.explicit {
            self.explicit_steps(step, &mut residual, &mut tally)?
        } else {
            let r = self.solver_step(step, false)?;
            residual += r.residual;
            tally.add(&r);
            1
        };
        self.record_outputs(step, residual, &tally);
        self.sub_steps = sub_steps;
        self.time = current_time + step;
        self.life.advance(Call::DoStep)
    }

    /// The explicit Euler limit min_i C_i / Σ_j H_ij (in the unit's time:
    /// the heat capacities are C_i/m under an acceleration m) of the graph
    /// the inputs give now, and the particle (0-based id) that sets it; ∞
    /// when no free particle conducts. Nothing is advanced. Cost O(pairs + N).
    pub fn explicit_limit(&mut self) -> Result<(f64, usize), UnitError> {
        self.read_pairs()?;
        self.fill_graph()?;
        self.solver
            .explicit_limit(&self.graph)
            .map_err(|e| step_failed(format!("thermal solver: {e}")))
    }

    /// k = ⌈h / Δt_max⌉ explicit Euler sub-steps of h/k with heat/k each; a
    /// refused later sub-step rolls the earlier ones back. Returns k.
    fn explicit_steps(
        &mut self,
        step: f64,
        residual: &mut f64,
        tally: &mut OscillationTally,
    ) -> Result<u64, UnitError> {
        let (limit, _) = self
            .solver
            .explicit_limit(&self.graph)
            .map_err(|e| step_failed(format!("thermal solver: {e}")))?;
        let k = explicit_sub_steps(step, limit);
        if k > MAX_SUB_STEPS {
            return Err(step_failed(format!(
                "h = {step:e} s needs more than {MAX_SUB_STEPS} explicit Euler sub-steps \
                 (limit {limit:e} s); use an implicit integrator"
            )));
        }
        let dt = step / k as f64;
        for (s, q) in self.sub_heat.iter_mut().zip(&self.heat) {
            *s = q / k as f64;
        }
        if k > 1 {
            self.solver.checkpoint(&mut self.checkpoint);
        }
        for s in 0..k {
            match self.solver_step(dt, true) {
                Ok(r) => {
                    *residual += r.residual;
                    tally.add(&r);
                }
                Err(e) => {
                    if s > 0 {
                        self.solver.rollback(&self.checkpoint);
                    }
                    return Err(e);
                }
            }
        }
        Ok(k)
    }

    /// The outputs of a successful step: set and reservoir heat, heat
    /// content, balance residual, and the oscillation warning of the first
    /// oscillating step.
    fn record_outputs(&mut self, step: f64, residual: f64, tally: &OscillationTally) {
        let m = self.set_heat_in.len();
        self.set_heat_in.copy_from_slice(&self.flows[..m]);
        let power = self.solver.flux_powers();
        for ((r, &q), group) in self
            .reservoir_heat
            .iter_mut()
            .zip(&self.flows[m..])
            .zip(&self.groups)
        {
            *r = q + group
                .iter()
                .map(|&i| self.heat[i as usize] + power[i as usize] * step)
                .sum::<f64>();
        }
        self.heat_content = self.solver.heat_content();
        self.balance_residual = residual;
        let oscillated_before = self.oscillation.oscillating_steps > 0;
        self.oscillation.merge(tally);
        if !oscillated_before && let Some(w) = self.oscillation.warning() {
            self.warnings.push(w);
        }
    }

    /// Checks the inputs and turns the pair list into `self.pairs` (0-based;
    /// already there for a list taken as such, whose ids are checked as ids).
    fn read_pairs(&mut self) -> Result<(), UnitError> {
        let n = self.particle_count();
        if !self.heat.iter().fold(true, |ok, q| ok & q.is_finite()) {
            for (i, &q) in self.heat.iter().enumerate() {
                if !q.is_finite() {
                    return Err(step_failed(format!("heat[{}] = {q} must be finite", i + 1)));
                }
            }
        }
        let mut smallest_radius = f64::INFINITY;
        for (i, &r) in self.radius.iter().enumerate() {
            if !(r.is_finite() && r >= 0.0) {
                return Err(step_failed(format!(
                    "radius[{}] = {r} must be finite and ≥ 0",
                    i + 1
                )));
            }
            smallest_radius = smallest_radius.min(r);
        }
        let p = self.pair_capacity();
        let count = self.pair_count;
        if !(count >= 0.0 && count.fract() == 0.0) {
            return Err(step_failed(format!(
                "pair_count = {count} is not a whole number ≥ 0"
            )));
        }
        if count > p as f64 {
            return Err(step_failed(format!(
                "pair_count = {count} is above the pair capacity P = {p}; raise coupling.pair_capacity"
            )));
        }
        let nodes = self.heat.len();
        let count = count as usize;
        let rules = PairRules {
            n,
            nodes,
            radii_needed_by: self.radii_needed_by,
            radius: &self.radius,
        };
        // a list taken as such: its ids are checked as ids (only its radii
        // and lengths when the ids passed before); a refused pair is found
        // again, with its message, by the pass over the f64 columns
        if self.pairs_taken && self.pairs.len() == count {
            let (radius, length) = (&self.pair_radius[..count], &self.pair_length[..count]);
            let valid = if self.ids_checked {
                rules.valid_values(&self.pairs, radius, length, smallest_radius)
            } else {
                rules.valid_ids(&self.pairs, radius, length)
            };
            if valid {
                self.ids_checked = true;
                return Ok(());
            }
        }
        self.ids_checked = false;
        self.pairs.clear();
        self.pairs.reserve(count);
        let columns = self.pair_i[..count]
            .iter()
            .zip(&self.pair_j[..count])
            .zip(&self.pair_radius[..count])
            .zip(&self.pair_length[..count]);
        for (k, (((&vi, &vj), &r), &l)) in columns.enumerate() {
            match rules.check(vi, vj, r, l) {
                Ok(pair) => self.pairs.push(pair),
                Err(fault) => return Err(step_failed(rules.message(k, fault))),
            }
        }
        Ok(())
    }

    /// Adds the last solver step's conduction across each set's boundary to
    /// `flows`. Cost O(pairs × memberships per particle).
    fn add_flows(
        flows: &mut [f64],
        (start, member_of): (&[u32], &[u32]),
        membership: &[u32],
        pairs: &[[u32; 2]],
        last: &LastStep<'_>,
    ) {
        let sets = |i: usize| &member_of[start[i] as usize..start[i + 1] as usize];
        for (k, &[i, j]) in pairs.iter().enumerate() {
            let (i, j) = (i as usize, j as usize);
            if membership[i] == membership[j] {
                continue;
            }
            let (si, sj) = (sets(i), sets(j));
            let q = last.pair_flow(k, i, j);
            for s in si.iter().filter(|s| !sj.contains(s)) {
                flows[*s as usize] += q;
            }
            for s in sj.iter().filter(|s| !si.contains(s)) {
                flows[*s as usize] -= q;
            }
        }
    }

    /// One solver step of `dt` with `heat`; the set flows accumulate.
    fn solver_step(&mut self, dt: f64, sub: bool) -> Result<StepReport, UnitError> {
        let heat = if sub { &self.sub_heat } else { &self.heat };
        let report = self
            .solver
            .step(dt, &self.graph, heat)
            .map_err(|e| step_failed(format!("thermal solver: {e}")))?;
        if let Some(last) = self.solver.last_step() {
            Self::add_flows(
                &mut self.flows,
                (&self.member_start, &self.member_of),
                &self.membership,
                self.graph.pairs(),
                &last,
            );
        }
        Ok(report)
    }
}
