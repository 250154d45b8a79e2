//! The variables of a [`MechanicalUnit`](super::MechanicalUnit): contiguous blocks of value
//! references in the layout of the table in the module doc of `unit`, one
//! [`VariableBlock`] per field (18 blocks whatever the number of particles).

use super::{Block, MotionBlock, PairBlock, TIME_REFERENCE};
use grit_coupling::{Causality, VariableBlock, Variables};

/// The variables of a unit of `n` particles and pair capacity `capacity`; `length` and
/// `energy` are the unit labels of lengths and of heat.
pub(super) fn variables(n: usize, capacity: usize, length: &str, energy: &str) -> Variables {
    let first = |b: Block| 1 + b.index() * n as u32;
    let pair_first = |b: PairBlock| 2 + 6 * n as u32 + b.index() * capacity as u32;
    let mut variables = Variables::new();
    variables.push(VariableBlock::scalar(
        "time",
        TIME_REFERENCE,
        Causality::Output,
        "s",
        "time of the mechanical unit",
    ));
    fn push_block(
        variables: &mut Variables,
        (name, first, count): (&str, u32, usize),
        causality: Causality,
        unit: &str,
        description: &str,
    ) {
        variables.push(VariableBlock::array(
            name,
            first,
            count,
            causality,
            unit,
            description,
        ));
    }
    for (name, block, causality, unit, description) in [
        ("x", Block::X, Causality::Output, length, "position x"),
        ("y", Block::Y, Causality::Output, length, "position y"),
        ("z", Block::Z, Causality::Output, length, "position z"),
        (
            "heat",
            Block::Heat,
            Causality::Output,
            energy,
            "mechanical energy dissipated into the particle over the last communication step",
        ),
        (
            "T",
            Block::Temperature,
            Causality::Input,
            "K",
            "particle temperature; acts on radii and joints when the scene has thermal coupling",
        ),
        (
            "radius",
            Block::Radius,
            Causality::Output,
            length,
            "particle radius R = R⁰ (1 + β (T − T_ref))",
        ),
    ] {
        push_block(
            &mut variables,
            (name, first(block), n),
            causality,
            unit,
            description,
        );
    }
    variables.push(VariableBlock::scalar(
        "pair_count",
        1 + 6 * n as u32,
        Causality::Output,
        "1",
        "number of conduction pairs (≤ P)",
    ));
    for (name, block, unit, description) in [
        (
            "pair_i",
            PairBlock::I,
            "1",
            "first particle id of the pair (1-based)",
        ),
        (
            "pair_j",
            PairBlock::J,
            "1",
            "second particle id of the pair (1-based), > pair_i",
        ),
        (
            "pair_radius",
            PairBlock::Radius,
            length,
            "contact radius √(R* δ) (0 when apart), or joint radius min(R_i, R_j)",
        ),
        (
            "pair_length",
            PairBlock::Length,
            length,
            "0 for a contact, centre distance for a joint",
        ),
    ] {
        push_block(
            &mut variables,
            (name, pair_first(block), capacity),
            Causality::Output,
            unit,
            description,
        );
    }
    let motion_first =
        |b: MotionBlock| 2 + 6 * n as u32 + 4 * capacity as u32 + b.index() * n as u32;
    let velocity = format!("{length}/s");
    let force = format!("{energy}/{length}");
    for (name, block, unit, description) in [
        ("vx", MotionBlock::Vx, &velocity, "velocity x"),
        ("vy", MotionBlock::Vy, &velocity, "velocity y"),
        ("vz", MotionBlock::Vz, &velocity, "velocity z"),
        ("fx", MotionBlock::Fx, &force, "contact and joint force x"),
        ("fy", MotionBlock::Fy, &force, "contact and joint force y"),
        ("fz", MotionBlock::Fz, &force, "contact and joint force z"),
    ] {
        push_block(
            &mut variables,
            (name, motion_first(block), n),
            Causality::Output,
            unit,
            description,
        );
    }
    variables
}
