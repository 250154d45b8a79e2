//! The engine of a run and how a scene file becomes one.

use std::path::Path;

use grit_mechanical::MechanicalSolver;

use super::coupled::Coupled;
use super::error::EngineError;
use crate::scene::{self, Scene};

/// What advances a run: the mechanical solver alone (a scene without
/// `[thermal]`: no thermal state, no master), or the coupled units.
pub enum Engine {
    Mechanics(Box<MechanicalSolver>),
    Coupled(Box<Coupled>),
}

impl Engine {
    pub fn solver(&self) -> &MechanicalSolver {
        match self {
            Engine::Mechanics(m) => m,
            Engine::Coupled(c) => c.mechanics.solver(),
        }
    }

    pub fn solver_mut(&mut self) -> &mut MechanicalSolver {
        match self {
            Engine::Mechanics(m) => m,
            Engine::Coupled(c) => c.mechanics.solver_mut(),
        }
    }

    pub fn coupled(&self) -> Option<&Coupled> {
        match self {
            Engine::Mechanics(_) => None,
            Engine::Coupled(c) => Some(c),
        }
    }

    pub fn coupled_mut(&mut self) -> Option<&mut Coupled> {
        match self {
            Engine::Mechanics(_) => None,
            Engine::Coupled(c) => Some(c),
        }
    }

    /// Mechanical steps per advance: 1, or the communication step n.
    pub fn stride(&self) -> u64 {
        self.coupled().map_or(1, Coupled::ratio)
    }

    /// One mechanical step, or one communication step of the coupled units.
    pub fn advance(&mut self) -> Result<(), EngineError> {
        match self {
            Engine::Mechanics(m) => {
                m.step();
                Ok(())
            }
            Engine::Coupled(c) => c.advance(),
        }
    }

    /// Puts the engine in stage `stage` of `scene`, begun at `start`: the
    /// mechanics' drivers, loads and damping, the thermal unit's imposed
    /// temperatures and fluxes (the stage's where it sets them, else the
    /// scene's).
    /// `resumed`: the engine was restored from a state taken in the stage.
    pub fn enter_stage(
        &mut self,
        scene: &Scene,
        stage: usize,
        start: f64,
        resumed: bool,
    ) -> Result<(), EngineError> {
        let m = self.solver_mut();
        if resumed {
            m.resume_stage(Some(stage), start)
        } else {
            m.enter_stage(Some(stage), start)
        }
        .map_err(EngineError::StageMechanics)?;
        if let (Some(c), Some(t)) = (self.coupled_mut(), scene.thermal.as_ref()) {
            c.enter_stage(t, &scene.stages[stage], resumed)?;
        }
        Ok(())
    }

    /// The warnings the units raised since the last call (none for the
    /// mechanics alone).
    pub fn take_warnings(&mut self) -> Vec<String> {
        match self {
            Engine::Mechanics(_) => Vec::new(),
            Engine::Coupled(c) => c.take_warnings(),
        }
    }
}

/// Steps past which a run's clock stops: once t / Δt passes 2⁵³,
/// t + Δt rounds to t in double precision.
pub const MAX_STEPS: f64 = 9_007_199_254_740_992.0;

/// Refuses a stop that the clock would never reach: an `end_time`,
/// `duration` or `steps` of more than [`MAX_STEPS`] steps of `dt`.
fn check_run_length(scene: &Scene, dt: f64) -> Result<(), grit_mechanical::SetupError> {
    let check = |key: String, steps: f64, what: String| {
        if steps > MAX_STEPS || !steps.is_finite() {
            return Err(grit_mechanical::SetupError::invalid(
                key,
                format!(
                    "{what} needs {steps:.3e} steps of Δt = {dt:e}, more than 2⁵³ = 9.0e15, \
                     past which the clock no longer advances (t + Δt rounds to t); shorten the \
                     run or raise the step"
                ),
            ));
        }
        Ok(())
    };
    let stops = std::iter::once(("stop".to_string(), &scene.stop)).chain(
        scene
            .stages
            .iter()
            .enumerate()
            .map(|(k, s)| (format!("stage[{k}].stop"), &s.stop)),
    );
    for (at, stop) in stops {
        if let Some(t) = stop.end_time {
            check(
                format!("{at}.end_time"),
                t / dt,
                format!("end_time = {t:e}"),
            )?;
        }
        if let Some(t) = stop.duration {
            check(
                format!("{at}.duration"),
                t / dt,
                format!("duration = {t:e}"),
            )?;
        }
        if let Some(n) = stop.steps {
            check(format!("{at}.steps"), n as f64, format!("steps = {n}"))?;
        }
    }
    Ok(())
}

/// Loads a scene and builds its solver(s), with every refusal located in the file.
pub fn prepare(path: &Path) -> Result<(Scene, Engine), EngineError> {
    prepare_scene(scene::load(path)?)
}

/// [`prepare`] of a scene already read (`scene::parse_within`).
pub fn prepare_scene(scene: Scene) -> Result<(Scene, Engine), EngineError> {
    let solver = MechanicalSolver::new(&scene.setup).map_err(|e| scene.source.locate(&e))?;
    check_run_length(&scene, solver.time_step()).map_err(|e| scene.source.locate(&e))?;
    let engine = if scene.thermal.is_some() {
        let mut coupled = Coupled::new(&scene, solver)?;
        super::conductance_check::check_conductances(&scene, &mut coupled)?;
        Engine::Coupled(Box::new(coupled))
    } else {
        Engine::Mechanics(Box::new(solver))
    };
    Ok((scene, engine))
}
