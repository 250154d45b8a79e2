//! The plain-data description of a thermal problem: particles (heat capacity,
//! material, initial temperature, optional positions), boundaries, the
//! integrator and the linear solver. [`ThermalSetup::validate`] refuses a bad
//! one with the key and the limit; [`crate::ThermalSolver::new`] calls it.

use crate::error::SetupError;
use crate::material::ThermalMaterial;
use crate::models::conductance::ConductanceKind;

/// Heat capacities of the particles.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Capacity {
    /// C_i in J/K, one per particle.
    HeatCapacity(Vec<f64>),
    /// m_i in kg, one per particle; C_i = m_i c with c the specific heat of
    /// the particle's material.
    Mass(Vec<f64>),
}

/// Particles held at a temperature (a wall, a reservoir, a tool).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImposedTemperature {
    pub particles: Vec<usize>,
    /// Temperature in K; changeable between steps with
    /// [`crate::ThermalSolver::set_imposed_temperature`].
    pub temperature: f64,
}

/// A wall whose surface is held at a temperature (K): node N + w of the
/// conductance graph (N the particle count, w its index here), held as an
/// imposed temperature is, with no heat capacity of its own. A particle
/// touching it through a contact spot of radius a conducts through its own
/// constriction alone ([`crate::ConductanceModel::wall_contact`]): the wall's
/// surface is isothermal. Changeable between steps with
/// [`crate::ThermalSolver::set_imposed_temperature`] (group G + w, G the
/// setup's imposed groups).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ThermalWall {
    pub name: String,
    pub temperature: f64,
}

/// A heat flow imposed on a group of particles: `power` (W, negative to cool)
/// split evenly over the group's particles.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImposedFlux {
    pub particles: Vec<usize>,
    pub power: f64,
}

/// The time integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum IntegratorKind {
    /// Forward Euler, first order, refused above min_i C_i / Σ_j H_ij.
    ExplicitEuler,
    /// θ = 1: first order, unconditionally stable and monotone.
    #[default]
    BackwardEuler,
    /// θ = ½: second order, unconditionally stable, oscillates above
    /// min_i 2C_i / Σ_j H_ij (reported per step).
    CrankNicolson,
}

/// Which linear solver the implicit integrators use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum LinearSolverKind {
    /// Chosen per step by size, dimension and diagonal dominance
    /// (see [`crate::linear::auto`]).
    #[default]
    Auto,
    /// Sparse Cholesky (faer), symbolic factorisation kept per pattern.
    Direct,
    /// Preconditioned conjugate gradient (faer), warm-started; the
    /// preconditioner is [`LinearSolverSettings::preconditioner`].
    Iterative,
}

/// Fill-reducing ordering for the direct solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum FillOrdering {
    /// Geometric nested dissection when positions are given, else AMD.
    #[default]
    Auto,
    /// faer's approximate minimum degree.
    Amd,
    /// Geometric nested dissection from the particle positions.
    NestedDissection,
}

/// Initial guess of the iterative solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum WarmStart {
    /// From the previous temperatures T⁽ⁿ⁾ (increment δ₀ = 0).
    PreviousTemperatures,
    /// From the previous step's increment scaled by its optimal factor,
    /// δ₀ = α δ⁽ⁿ⁻¹⁾, α = (δ⁽ⁿ⁻¹⁾·b)/(δ⁽ⁿ⁻¹⁾·A δ⁽ⁿ⁻¹⁾): never worse than
    /// δ₀ = 0 in the A-norm; falls back to δ₀ = 0 after a pattern change.
    #[default]
    PreviousIncrement,
}

/// The largest degree of the Chebyshev preconditioner.
pub const MAX_CHEBYSHEV_DEGREE: usize = 16;

/// Preconditioner of the iterative solver (faer's conjugate gradient).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Preconditioner {
    /// Jacobi: z = D⁻¹ r. One O(N) pass per CG iteration.
    Jacobi,
    /// Chebyshev polynomial of `degree` m in D⁻¹A, the best uniform
    /// approximation of 1/λ on the Gershgorin interval [1 − ρ, 1 + ρ] of D⁻¹A
    /// (ρ = max_i Σ_j |a_ij| / a_ii < 1): z = p_m(D⁻¹A) D⁻¹ r, symmetric
    /// positive definite. Each application costs m sparse products; CG needs
    /// about m + 1 times fewer iterations (and so fewer of faer's vector
    /// updates). `degree` in 1..=16.
    Chebyshev { degree: usize },
    /// Smoothed aggregation algebraic multigrid (Vaněk, Mandel & Brezina
    /// 1996): one symmetric V-cycle per CG iteration, Chebyshev smoothing,
    /// a dense Cholesky solve at the coarsest level; the hierarchy is built
    /// from one step's matrix and reused (its coarse levels lagged) by a rule
    /// on counts ([`crate::linear::iterative::multigrid_needs_rebuild`]).
    /// Iterations nearly independent of N and growing slowly with the step,
    /// at a build cost every few steps.
    Multigrid,
    /// Per solve, by the automatic rule's cost model ([`crate::AutoRule`]:
    /// counts and the dominance, never timings): `Multigrid` where its
    /// estimate is below Chebyshev's (large systems at large steps),
    /// else `Chebyshev { degree: 8 }`. An [`crate::IterativeSolver`] built
    /// with it on its own uses Chebyshev 8; the choice is the
    /// [`crate::AutoSolver`]'s.
    Auto,
}

impl Preconditioner {
    /// The polynomial preconditioner `Auto` falls back to: Chebyshev of
    /// degree 8, among the fastest measured on the 3D benchmark graphs at 10⁵
    /// and 10⁶ unknowns, 1–10⁴ × the explicit limit (degrees 4–12 within
    /// ~15 % of each other; the solve 2–3 × faster than with Jacobi at 100 ×
    /// and 10⁴ ×, no gain at 1 ×; docs/thermal.md).
    pub const POLYNOMIAL: Preconditioner = Preconditioner::Chebyshev { degree: 8 };
}

impl Default for Preconditioner {
    /// `Auto`: Chebyshev 8, or multigrid where the cost model says it pays.
    fn default() -> Self {
        Preconditioner::Auto
    }
}

/// Linear-solver settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LinearSolverSettings {
    pub kind: LinearSolverKind,
    /// CG stops when ‖b − A x‖₂ ≤ tolerance · ‖b‖₂, b the right-hand side of
    /// the increment system (so the tolerance is relative to the step's
    /// change, not to the absolute temperatures).
    pub tolerance: f64,
    pub max_iterations: usize,
    pub ordering: FillOrdering,
    /// Refuse a Cholesky factor larger than this (bytes of its values).
    pub max_factor_bytes: u64,
    /// Initial guess of CG.
    pub warm_start: WarmStart,
    /// Preconditioner of CG.
    pub preconditioner: Preconditioner,
}

impl Default for LinearSolverSettings {
    fn default() -> Self {
        LinearSolverSettings {
            kind: LinearSolverKind::Auto,
            tolerance: 1e-10,
            max_iterations: 10_000,
            ordering: FillOrdering::Auto,
            max_factor_bytes: 4 << 30,
            warm_start: WarmStart::default(),
            preconditioner: Preconditioner::default(),
        }
    }
}

/// A thermal problem, as plain data.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ThermalSetup {
    /// 2 (discs of unit thickness in the x–z plane) or 3 (spheres).
    pub dimension: usize,
    pub capacity: Capacity,
    /// Initial temperatures T_i in K; their count is the particle count.
    pub temperature: Vec<f64>,
    /// Material index per particle; empty means every particle uses material 0.
    pub material: Vec<usize>,
    pub materials: Vec<ThermalMaterial>,
    /// Optional positions (m), for the geometric fill-reducing ordering.
    pub positions: Option<Vec<[f64; 3]>>,
    pub imposed_temperature: Vec<ImposedTemperature>,
    pub imposed_flux: Vec<ImposedFlux>,
    /// Walls held at a temperature, nodes N.. of the graph after the particles.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub walls: Vec<ThermalWall>,
    pub integrator: IntegratorKind,
    pub solver: LinearSolverSettings,
    /// The conductance model of contacts and bonds; `None`: the dimension's
    /// default ([`ConductanceKind::default_for`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub conductance: Option<ConductanceKind>,
    /// Thermal acceleration m: a step Δt advances the heat equation by m Δt
    /// with the heat rates of the step. C dT/dτ = F(T) with τ = m t is
    /// (C/m) dT/dt = F(T), so the solver uses C_i/m — the same equations,
    /// temperature-dependent properties included. 1: none.
    #[serde(default = "no_acceleration")]
    pub acceleration: f64,
    /// Conduction acceleration r: every conductance H × r, the heat sources
    /// and capacities unchanged. For a process whose mechanics runs r times
    /// faster than the real one (a cut at r × the real cutting speed), with the
    /// same heat per unit of process: real time τ = r t and real sources Q/r
    /// turn C dT/dτ = Q/r − L T into C dT/dt = Q − r L T. 1: none.
    #[serde(default = "no_acceleration")]
    pub conduction_acceleration: f64,
}

fn no_acceleration() -> f64 {
    1.0
}

impl ThermalSetup {
    /// A 3D, adiabatic setup with heat capacities `heat_capacity` (J/K),
    /// initial temperatures `temperature` (K), one material of conductivity
    /// 1 W/(m·K), backward Euler and the automatic linear solver.
    pub fn new(heat_capacity: Vec<f64>, temperature: Vec<f64>) -> Self {
        ThermalSetup {
            dimension: 3,
            capacity: Capacity::HeatCapacity(heat_capacity),
            temperature,
            material: Vec::new(),
            materials: vec![ThermalMaterial::new(1.0)],
            positions: None,
            imposed_temperature: Vec::new(),
            imposed_flux: Vec::new(),
            walls: Vec::new(),
            integrator: IntegratorKind::BackwardEuler,
            solver: LinearSolverSettings::default(),
            conductance: None,
            acceleration: 1.0,
            conduction_acceleration: 1.0,
        }
    }

    /// The conductance model in use: the one asked for, or the dimension's default.
    pub fn conductance_model(&self) -> ConductanceKind {
        self.conductance
            .unwrap_or_else(|| ConductanceKind::default_for(self.dimension))
    }

    /// The number of particles.
    pub fn particle_count(&self) -> usize {
        self.temperature.len()
    }

    /// The number of nodes of the graph: the particles, then the walls.
    pub fn node_count(&self) -> usize {
        self.temperature.len() + self.walls.len()
    }

    /// Checks every entry; the error names the key and the limit.
    pub fn validate(&self) -> Result<(), SetupError> {
        self.check_particles()?;
        self.check_materials()?;
        self.check_capacities()?;
        self.check_boundaries()?;
        self.check_solver()
    }

    /// The dimension and its conductance model, the particle count, the
    /// initial temperatures.
    fn check_particles(&self) -> Result<(), SetupError> {
        let n = self.particle_count();
        if self.dimension != 2 && self.dimension != 3 {
            return Err(SetupError::invalid(
                "dimension",
                format!("must be 2 or 3, got {}", self.dimension),
            ));
        }
        if let Some(model) = self.conductance {
            model
                .check_dimension(self.dimension)
                .map_err(|e| SetupError::invalid("conductance", e.to_string()))?;
        }
        if n == 0 {
            return Err(SetupError::invalid(
                "temperature",
                "at least one particle is needed",
            ));
        }
        if u32::try_from(n).is_err() {
            return Err(SetupError::invalid(
                "temperature",
                format!("{n} particles is above the limit of {}", u32::MAX),
            ));
        }
        for (i, t) in self.temperature.iter().enumerate() {
            if !t.is_finite() {
                return Err(SetupError::invalid(
                    format!("particle[{i}].temperature"),
                    format!("must be finite, got {t}"),
                ));
            }
        }
        Ok(())
    }

    /// Each material's conductivity, specific heat and temperature dependence.
    fn check_materials(&self) -> Result<(), SetupError> {
        if self.materials.is_empty() {
            return Err(SetupError::invalid(
                "materials",
                "at least one material is needed",
            ));
        }
        for (m, mat) in self.materials.iter().enumerate() {
            if !(mat.conductivity.is_finite() && mat.conductivity > 0.0) {
                return Err(SetupError::invalid(
                    format!("material[{m}].conductivity"),
                    format!("must be finite and > 0, got {}", mat.conductivity),
                ));
            }
            if let Some(c) = mat.specific_heat
                && !(c.is_finite() && c > 0.0)
            {
                return Err(SetupError::invalid(
                    format!("material[{m}].specific_heat"),
                    format!("must be finite and > 0, got {c}"),
                ));
            }
            if let Some(d) = &mat.temperature_dependence {
                for (name, v) in [
                    ("reference_temperature", d.reference_temperature),
                    ("conductivity_slope", d.conductivity_slope),
                    ("heat_capacity_slope", d.heat_capacity_slope),
                ] {
                    if !v.is_finite() {
                        return Err(SetupError::invalid(
                            format!("material[{m}].temperature_dependence.{name}"),
                            format!("must be finite, got {v}"),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// The material of each particle, the heat capacities, and the
    /// temperature-dependent properties at the initial temperatures.
    fn check_capacities(&self) -> Result<(), SetupError> {
        let n = self.particle_count();
        if !self.material.is_empty() && self.material.len() != n {
            return Err(SetupError::invalid(
                "material",
                format!(
                    "has {} entries for {n} particles (give one per particle, or none)",
                    self.material.len()
                ),
            ));
        }
        for (i, &m) in self.material.iter().enumerate() {
            if m >= self.materials.len() {
                return Err(SetupError::invalid(
                    format!("particle[{i}].material"),
                    format!(
                        "index {m} is above the last material {}",
                        self.materials.len() - 1
                    ),
                ));
            }
        }
        let material_of = |i: usize| self.material.get(i).copied().unwrap_or(0);
        let (values, what) = match &self.capacity {
            Capacity::HeatCapacity(c) => (c, "heat_capacity"),
            Capacity::Mass(m) => (m, "mass"),
        };
        if values.len() != n {
            return Err(SetupError::invalid(
                format!("capacity.{what}"),
                format!("has {} entries for {n} particles", values.len()),
            ));
        }
        for (i, v) in values.iter().enumerate() {
            if !(v.is_finite() && *v > 0.0) {
                return Err(SetupError::invalid(
                    format!("particle[{i}].{what}"),
                    format!("must be finite and > 0, got {v}"),
                ));
            }
            if matches!(self.capacity, Capacity::Mass(_))
                && self.materials[material_of(i)].specific_heat.is_none()
            {
                return Err(SetupError::invalid(
                    format!("material[{}].specific_heat", material_of(i)),
                    format!("is needed: particle {i} has its heat capacity given as a mass"),
                ));
            }
            if let (Capacity::Mass(_), Some(c)) = (
                &self.capacity,
                self.materials[material_of(i)].specific_heat.as_ref(),
            ) {
                let heat_capacity = v * c;
                if !(heat_capacity.is_finite() && heat_capacity >= f64::MIN_POSITIVE) {
                    return Err(SetupError::invalid(
                        format!("material[{}].specific_heat", material_of(i)),
                        format!(
                            "particle {i}'s heat capacity m c = {heat_capacity:e} (m = {v:e}) is \
                             not a finite number > 0: it {}",
                            if heat_capacity.is_finite() {
                                "underflows"
                            } else {
                                "overflows"
                            }
                        ),
                    ));
                }
            }
        }
        // Temperature-dependent properties must stay positive at the start.
        for i in 0..n {
            let mat = &self.materials[material_of(i)];
            let t = self.temperature[i];
            if mat.conductivity_factor(t) <= 0.0 {
                return Err(SetupError::invalid(
                    format!(
                        "material[{}].temperature_dependence.conductivity_slope",
                        material_of(i)
                    ),
                    format!("gives k ≤ 0 at particle {i}'s initial temperature {t} K"),
                ));
            }
            if mat.capacity_factor(t) <= 0.0 {
                return Err(SetupError::invalid(
                    format!(
                        "material[{}].temperature_dependence.heat_capacity_slope",
                        material_of(i)
                    ),
                    format!("gives c ≤ 0 at particle {i}'s initial temperature {t} K"),
                ));
            }
        }
        Ok(())
    }

    /// The positions, the imposed temperatures and the imposed fluxes.
    fn check_boundaries(&self) -> Result<(), SetupError> {
        let n = self.particle_count();
        if let Some(p) = &self.positions {
            if p.len() != n {
                return Err(SetupError::invalid(
                    "positions",
                    format!("has {} entries for {n} particles", p.len()),
                ));
            }
            for (i, x) in p.iter().enumerate() {
                if x.iter().any(|c| !c.is_finite()) {
                    return Err(SetupError::invalid(
                        format!("positions[{i}]"),
                        format!("must be finite, got {x:?}"),
                    ));
                }
            }
        }
        let mut owner = vec![usize::MAX; n];
        for (g, group) in self.imposed_temperature.iter().enumerate() {
            if !group.temperature.is_finite() {
                return Err(SetupError::invalid(
                    format!("imposed_temperature[{g}].temperature"),
                    format!("must be finite, got {}", group.temperature),
                ));
            }
            if group.particles.is_empty() {
                return Err(SetupError::invalid(
                    format!("imposed_temperature[{g}].particles"),
                    "is empty",
                ));
            }
            for (k, &i) in group.particles.iter().enumerate() {
                if i >= n {
                    return Err(SetupError::invalid(
                        format!("imposed_temperature[{g}].particles[{k}]"),
                        format!("index {i} is above the last particle {}", n - 1),
                    ));
                }
                if owner[i] != usize::MAX {
                    return Err(SetupError::invalid(
                        format!("imposed_temperature[{g}].particles[{k}]"),
                        format!(
                            "particle {i} is already held by imposed_temperature[{}]",
                            owner[i]
                        ),
                    ));
                }
                owner[i] = g;
            }
        }
        for (w, wall) in self.walls.iter().enumerate() {
            if !(wall.temperature.is_finite() && wall.temperature > 0.0) {
                return Err(SetupError::invalid(
                    format!("walls[{w}].temperature"),
                    format!("must be finite and > 0 K, got {}", wall.temperature),
                ));
            }
        }
        if u32::try_from(self.node_count()).is_err() {
            return Err(SetupError::invalid(
                "walls",
                format!(
                    "{} nodes is above the limit of {}",
                    self.node_count(),
                    u32::MAX
                ),
            ));
        }
        for (g, group) in self.imposed_flux.iter().enumerate() {
            if !group.power.is_finite() {
                return Err(SetupError::invalid(
                    format!("imposed_flux[{g}].power"),
                    format!("must be finite, got {}", group.power),
                ));
            }
            if group.particles.is_empty() {
                return Err(SetupError::invalid(
                    format!("imposed_flux[{g}].particles"),
                    "is empty",
                ));
            }
            for (k, &i) in group.particles.iter().enumerate() {
                if i >= n {
                    return Err(SetupError::invalid(
                        format!("imposed_flux[{g}].particles[{k}]"),
                        format!("index {i} is above the last particle {}", n - 1),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The linear solver's settings.
    fn check_solver(&self) -> Result<(), SetupError> {
        if !(self.acceleration.is_finite() && self.acceleration > 0.0) {
            return Err(SetupError::invalid(
                "acceleration",
                format!("must be finite and > 0, got {}", self.acceleration),
            ));
        }
        if !(self.conduction_acceleration.is_finite() && self.conduction_acceleration > 0.0) {
            return Err(SetupError::invalid(
                "conduction_acceleration",
                format!(
                    "must be finite and > 0, got {}",
                    self.conduction_acceleration
                ),
            ));
        }
        let s = &self.solver;
        if !(s.tolerance.is_finite() && s.tolerance > 0.0 && s.tolerance < 1.0) {
            return Err(SetupError::invalid(
                "solver.tolerance",
                format!("must lie in (0, 1), got {}", s.tolerance),
            ));
        }
        if s.max_iterations == 0 {
            return Err(SetupError::invalid(
                "solver.max_iterations",
                "must be at least 1",
            ));
        }
        if let Preconditioner::Chebyshev { degree } = s.preconditioner
            && !(1..=MAX_CHEBYSHEV_DEGREE).contains(&degree)
        {
            return Err(SetupError::invalid(
                "solver.preconditioner.degree",
                format!("must lie in 1..={MAX_CHEBYSHEV_DEGREE}, got {degree}"),
            ));
        }
        if s.ordering == FillOrdering::NestedDissection && self.positions.is_none() {
            return Err(SetupError::invalid(
                "solver.ordering",
                "nested dissection needs the particle positions",
            ));
        }
        Ok(())
    }
}
