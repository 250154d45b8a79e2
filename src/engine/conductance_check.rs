//! The conductances of a coupled scene at set-up: each must be a finite
//! number, and not so small that it is subnormal (then C/ΣH overflows and
//! the explicit limit reads ∞). A conductance out of range is refused at
//! the `conductivity` of the material that makes it, before the run starts.

use super::coupled::Coupled;
use super::error::EngineError;
use crate::scene::Scene;

/// Fills the conductance graph of the prepared units (as the first step
/// would) and refuses a conductance out of range at its material's key.
pub fn check_conductances(scene: &Scene, c: &mut Coupled) -> Result<(), EngineError> {
    let filled = c.thermal.explicit_limit();
    let graph = c.thermal.graph();
    let n = scene.setup.particles.len();
    let material_of = |node: usize| -> Option<usize> {
        if node < n {
            return Some(scene.setup.particles[node].material);
        }
        let name = c.thermal.wall_names().get(node - n)?;
        scene
            .setup
            .walls
            .iter()
            .find(|w| &w.name == name)
            .map(|w| w.material)
    };
    for (k, (&[i, j], &h)) in graph.pairs().iter().zip(graph.conductances()).enumerate() {
        let overflows = !h.is_finite();
        if !(overflows || (h > 0.0 && h < f64::MIN_POSITIVE)) {
            continue;
        }
        let (i, j) = (i as usize, j as usize);
        // the material with the larger (overflow) or smaller (underflow) conductivity
        let conductivity = |m: Option<usize>| {
            m.and_then(|m| scene.thermal.as_ref()?.materials.get(m))
                .map_or(f64::NAN, |t| t.conductivity)
        };
        let (mi, mj) = (material_of(i), material_of(j));
        let (ki, kj) = (conductivity(mi), conductivity(mj));
        let m = if (ki >= kj) == overflows { mi } else { mj };
        let Some(m) = m else { continue };
        let message = format!(
            "the conductance of pair {k} (nodes {i} and {j}) is {h:e}: it {}; conductivity {:e} is too {} for particles of this size (conductivities {ki:e} and {kj:e})",
            if overflows {
                "overflows"
            } else {
                "underflows (subnormal)"
            },
            conductivity(Some(m)),
            if overflows { "large" } else { "small" },
        );
        return Err(scene
            .source
            .thermal_material_error(m, "conductivity", &message)
            .into());
    }
    filled.map(|_| ()).map_err(|e| EngineError::ThermalUnit {
        file: scene.source.file_name.clone(),
        message: e.to_string(),
    })
}
