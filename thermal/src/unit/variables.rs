//! The variables of [`super::ThermalUnit`] (names, causalities, units and
//! descriptions), in value-reference order.

use super::layout::{Block, Layout, Scalar};
use crate::report::OscillationTally;
use grit_coupling::{Causality, VariableBlock, Variables};

/// Every variable of a unit of `layout`; `names` are the monitored sets,
/// `walls` the walls held at a temperature (the last reservoirs), `length`
/// and `energy` the unit labels. One block per per-particle or per-pair
/// field; the monitored sets, reservoirs and tally outputs, which have a
/// description (or name) each, one block per scalar.
pub(super) fn describe(
    layout: &Layout,
    names: &[String],
    walls: &[String],
    length: &str,
    energy: &str,
) -> Variables {
    let mut v = Variables::new();
    let scalar =
        |v: &mut Variables, s: Scalar, name: &str, causality, unit: &str, description: &str| {
            v.push(VariableBlock::scalar(
                name,
                layout.scalar(s),
                causality,
                unit,
                description,
            ))
        };
    let block =
        |v: &mut Variables, b: Block, name: &str, causality, unit: &str, description: &str| {
            let (first, count) = layout.first(b);
            v.push(VariableBlock::array(
                name,
                first,
                count as usize,
                causality,
                unit,
                description,
            ))
        };
    // the element k (from 0) of block `b`, with a description of its own
    let element =
        |v: &mut Variables, b: Block, k: u32, name: &str, unit: &str, description: &str| {
            let (first, _) = layout.first(b);
            v.push(
                VariableBlock::array(name, first + k, 1, Output, unit, description)
                    .from_index(k + 1),
            )
        };
    use Causality::{Input, Output};
    scalar(
        &mut v,
        Scalar::Time,
        "time",
        Output,
        "s",
        "time of the thermal unit",
    );
    block(
        &mut v,
        Block::Temperature,
        "T",
        Output,
        "K",
        "particle temperature at the end of the last communication step",
    );
    block(
        &mut v,
        Block::Heat,
        "heat",
        Input,
        energy,
        "energy released into the particle over the communication step",
    );
    block(
        &mut v,
        Block::Radius,
        "radius",
        Input,
        length,
        "particle radius R (the 2D disc contact law)",
    );
    scalar(
        &mut v,
        Scalar::PairCount,
        "pair_count",
        Input,
        "1",
        "number of pairs in use, at most the pair capacity",
    );
    block(
        &mut v,
        Block::PairI,
        "pair_i",
        Input,
        "1",
        "id of the pair's first particle (1-based)",
    );
    block(
        &mut v,
        Block::PairJ,
        "pair_j",
        Input,
        "1",
        "id of the pair's second particle (1-based)",
    );
    block(
        &mut v,
        Block::PairRadius,
        "pair_radius",
        Input,
        length,
        "contact radius a (0 if not touching), or the joint radius r_b",
    );
    block(
        &mut v,
        Block::PairLength,
        "pair_length",
        Input,
        length,
        "0 for a contact, the joint length L_b > 0 for a solid joint",
    );
    scalar(
        &mut v,
        Scalar::HeatContent,
        "heat_content",
        Output,
        energy,
        "Σ C_i T_i over every particle",
    );
    scalar(
        &mut v,
        Scalar::BalanceResidual,
        "balance_residual",
        Output,
        energy,
        "Σ C_i ΔT_i − heat in over the free particles, last communication step (round-off)",
    );
    let (_, sets) = layout.first(Block::SetHeatIn);
    for k in 0..sets {
        let description = names.get(k as usize).map_or(String::new(), |name| {
            format!(
                "heat conducted into monitored set '{name}' across its boundary over the last communication step"
            )
        });
        element(
            &mut v,
            Block::SetHeatIn,
            k,
            "set_heat_in",
            energy,
            &description,
        );
    }
    let (_, groups) = layout.first(Block::ReservoirHeat);
    let imposed = groups as usize - walls.len();
    for g in 0..groups as usize {
        let description = match walls.get(g.wrapping_sub(imposed)) {
            Some(wall) if g >= imposed => {
                format!("heat conducted into wall '{wall}' over the last communication step")
            }
            _ => format!(
                "heat absorbed by imposed_temperature[{g}] over the last communication step (conducted in, plus heat released into it)"
            ),
        };
        element(
            &mut v,
            Block::ReservoirHeat,
            g as u32,
            "reservoir_heat",
            energy,
            &description,
        );
    }
    let (first, tally) = layout.first(Block::MaximumPrinciple);
    for k in 0..tally {
        match OscillationTally::OUTPUTS.get(k as usize) {
            Some((name, unit, description)) => v.push(VariableBlock::scalar(
                &format!("maximum_principle.{name}"),
                first + k,
                Output,
                unit,
                description,
            )),
            None => element(
                &mut v,
                Block::MaximumPrinciple,
                k,
                "maximum_principle",
                "",
                "",
            ),
        }
    }
    debug_assert!(
        v.iter()
            .enumerate()
            .all(|(k, x)| x.value_reference() == k as u32)
    );
    debug_assert_eq!(v.len() as u32, layout.len());
    v
}
