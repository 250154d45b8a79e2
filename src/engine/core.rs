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

/// Loads a scene and builds its solver(s), with every refusal located in the file.
pub fn prepare(path: &Path) -> Result<(Scene, Engine), EngineError> {
    let scene = scene::load(path)?;
    let solver = MechanicalSolver::new(&scene.setup).map_err(|e| scene.source.locate(&e))?;
    let engine = if scene.thermal.is_some() {
        Engine::Coupled(Box::new(Coupled::new(&scene, solver)?))
    } else {
        Engine::Mechanics(Box::new(solver))
    };
    Ok((scene, engine))
}
