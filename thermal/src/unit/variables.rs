//! The variables of [`super::ThermalUnit`] (names, causalities, units and
//! descriptions), in value-reference order.

use super::layout::{Block, Layout, Scalar};
use crate::report::OscillationTally;
use grit_coupling::{Causality, Variable};

/// Every variable of a unit of `layout`; `names` are the monitored sets,
/// `walls` the walls held at a temperature (the last reservoirs), `length`
/// and `energy` the unit labels.
pub(super) fn describe(
    layout: &Layout,
    names: &[String],
    walls: &[String],
    length: &str,
    energy: &str,
) -> Vec<Variable> {
    let scalar = |s: Scalar, name: &str, causality, unit: &str, description: &str| Variable {
        name: name.into(),
        value_reference: layout.scalar(s),
        causality,
        unit: unit.into(),
        description: description.into(),
    };
    let block = |b: Block, name: &str, causality, unit: &str, description: &str| {
        let (first, count) = layout.first(b);
        let mut vars = Variable::block(name, first, count as usize, causality, unit);
        for v in &mut vars {
            v.description = description.into();
        }
        vars
    };
    use Causality::{Input, Output};
    let mut v = vec![scalar(
        Scalar::Time,
        "time",
        Output,
        "s",
        "time of the thermal unit",
    )];
    v.extend(block(
        Block::Temperature,
        "T",
        Output,
        "K",
        "particle temperature at the end of the last communication step",
    ));
    v.extend(block(
        Block::Heat,
        "heat",
        Input,
        energy,
        "energy released into the particle over the communication step",
    ));
    v.extend(block(
        Block::Radius,
        "radius",
        Input,
        length,
        "particle radius R (the 2D disc contact law)",
    ));
    v.push(scalar(
        Scalar::PairCount,
        "pair_count",
        Input,
        "1",
        "number of pairs in use, at most the pair capacity",
    ));
    v.extend(block(
        Block::PairI,
        "pair_i",
        Input,
        "1",
        "id of the pair's first particle (1-based)",
    ));
    v.extend(block(
        Block::PairJ,
        "pair_j",
        Input,
        "1",
        "id of the pair's second particle (1-based)",
    ));
    v.extend(block(
        Block::PairRadius,
        "pair_radius",
        Input,
        length,
        "contact radius a (0 if not touching), or the joint radius r_b",
    ));
    v.extend(block(
        Block::PairLength,
        "pair_length",
        Input,
        length,
        "0 for a contact, the joint length L_b > 0 for a solid joint",
    ));
    v.push(scalar(
        Scalar::HeatContent,
        "heat_content",
        Output,
        energy,
        "Σ C_i T_i over every particle",
    ));
    v.push(scalar(
        Scalar::BalanceResidual,
        "balance_residual",
        Output,
        energy,
        "Σ C_i ΔT_i − heat in over the free particles, last communication step (round-off)",
    ));
    let mut sets = block(Block::SetHeatIn, "set_heat_in", Output, energy, "");
    for (var, name) in sets.iter_mut().zip(names) {
        var.description = format!(
            "heat conducted into monitored set '{name}' across its boundary over the last communication step"
        );
    }
    v.extend(sets);
    let mut groups = block(Block::ReservoirHeat, "reservoir_heat", Output, energy, "");
    let imposed = groups.len() - walls.len();
    for (g, var) in groups.iter_mut().enumerate() {
        var.description = match walls.get(g.wrapping_sub(imposed)) {
            Some(wall) if g >= imposed => {
                format!("heat conducted into wall '{wall}' over the last communication step")
            }
            _ => format!(
                "heat absorbed by imposed_temperature[{g}] over the last communication step (conducted in, plus heat released into it)"
            ),
        };
    }
    v.extend(groups);
    let mut tally = block(Block::MaximumPrinciple, "maximum_principle", Output, "", "");
    for (var, (name, unit, description)) in tally.iter_mut().zip(OscillationTally::OUTPUTS) {
        var.name = format!("maximum_principle.{name}");
        var.unit = unit.into();
        var.description = description.into();
    }
    v.extend(tally);
    debug_assert!(
        v.iter()
            .enumerate()
            .all(|(k, x)| x.value_reference == k as u32)
    );
    debug_assert_eq!(v.len() as u32, layout.len());
    v
}
