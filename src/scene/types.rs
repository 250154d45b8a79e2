//! The settings of a scene that are not the mechanical set-up: unit labels,
//! stop conditions, output.

use std::path::PathBuf;

/// Labels of the scene's consistent unit set. Nothing is converted: the
/// numbers of the file are used as they are, and these labels go to the output.
/// In 2D every extensive quantity is per unit of thickness (mass kg/m, force
/// N/m, energy J/m, power W/m in SI).
#[derive(Debug, Clone, PartialEq)]
pub struct Units {
    pub length: String,
    pub mass: String,
    pub time: String,
    /// Given, or derived: `N`, else `{mass}*{length}/{time}^2`.
    pub force: String,
    /// Given, or derived: `J`, else `{mass}*{length}^2/{time}^2`.
    pub energy: String,
    /// Given, or derived: `{length}/{time}`.
    pub velocity: String,
    /// Derived: `W`, else `{energy}/{time}` (a heat flow rate).
    pub power: String,
    /// Derived: `rad/{time}`.
    pub angular_velocity: String,
    /// Derived: `N*m`, else `{mass}*{length}^2/{time}^2`; with a given
    /// force label, `{force}*{length}`.
    pub torque: String,
    /// Derived: `kg*m^2/s`, else `{mass}*{length}^2/{time}`.
    pub angular_momentum: String,
    /// Whether the base labels are SI's m, kg, s.
    pub si: bool,
    /// The mass label as given (`mass` is per unit of thickness in 2D).
    pub base_mass: String,
}

impl Default for Units {
    fn default() -> Self {
        Units::derived("m", "kg", "s", false)
    }
}

impl Units {
    /// A given force label times the length label: the torque's.
    pub fn set_force(&mut self, force: String) {
        let compound = force.contains(['*', '/', '^', '(', ' ']);
        self.torque = if compound {
            format!("({force})*{}", self.length)
        } else {
            format!("{force}*{}", self.length)
        };
        self.force = force;
    }

    /// The labels derived from a length, a mass and a time label; `two_d`:
    /// the extensive ones per `length` of thickness.
    pub fn derived(length: &str, mass: &str, time: &str, two_d: bool) -> Self {
        let si = length == "m" && mass == "kg" && time == "s";
        let (force, energy, power, torque) = if si {
            ("N".into(), "J".into(), "W".into(), "N*m".into())
        } else {
            (
                format!("{mass}*{length}/{time}^2"),
                format!("{mass}*{length}^2/{time}^2"),
                format!("{mass}*{length}^2/{time}^3"),
                format!("{mass}*{length}^2/{time}^2"),
            )
        };
        let angular_momentum = format!("{mass}*{length}^2/{time}");
        let per = |x: String| {
            if two_d {
                if si {
                    format!("{x}/{length}")
                } else {
                    format!("({x})/{length}")
                }
            } else {
                x
            }
        };
        Units {
            length: length.to_string(),
            mass: per(mass.to_string()),
            time: time.to_string(),
            force: per(force),
            energy: per(energy),
            velocity: format!("{length}/{time}"),
            power: per(power),
            angular_velocity: format!("rad/{time}"),
            torque: per(torque),
            angular_momentum: per(angular_momentum),
            si,
            base_mass: mass.to_string(),
        }
    }
}

/// When a run stops: at the first condition met. At least one is set.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StopConditions {
    /// Simulated time.
    pub end_time: Option<f64>,
    /// Simulated time since the start of the stage (`[stage.stop]` only).
    pub duration: Option<f64>,
    /// Number of steps (of the stage, in `[stage.stop]`).
    pub steps: Option<u64>,
    /// Number of broken bonds, all solids together.
    pub broken_bonds: Option<u64>,
    /// (solid index in `MechanicalSetup::solids`, count): stop once that many of
    /// the solid's particles have lost all their bonds.
    pub detached: Option<(usize, u64)>,
    /// `[[stop.when]]`: conditions watched by `crate::stops::Watch`.
    pub when: Vec<crate::stops::WhenSpec>,
    /// How they combine.
    pub combine: crate::stops::Combine,
}

/// A `[[stage]]` as resolved: when it ends and the thermal values it sets;
/// what it changes of the mechanics is `MechanicalSetup::stages`, index
/// for index.
#[derive(Debug, Clone, PartialEq)]
pub struct Stage {
    pub name: String,
    /// `duration`, `steps` and `broken_bonds` count from the stage's start;
    /// `end_time` is the run's clock.
    pub stop: StopConditions,
    /// (index in `ThermalScene::imposed`, or past them the walls held at a
    /// temperature in order, temperature) during the stage; the others keep
    /// the scene's.
    pub imposed: Vec<(usize, f64)>,
    /// (index in `ThermalScene::flux`, power) during the stage.
    pub flux: Vec<(usize, f64)>,
    /// `[stage.coupling] ratio`: the communication step n during the stage
    /// (None: the scene's).
    pub ratio: Option<u64>,
}

/// What the run writes.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSettings {
    /// Steps between frames; frame 0 and the final state are always written.
    pub every: u64,
    /// Default output file, resolved against the scene file's folder.
    pub file: Option<PathBuf>,
    /// The friction coefficient to record, if asked.
    pub friction: Option<Friction>,
}

/// μ = |F_sliding| / |F_normal| of the contact and joint force on a group.
#[derive(Debug, Clone, PartialEq)]
pub struct Friction {
    pub group: usize,
    pub normal_axis: usize,
    pub sliding_axis: usize,
}
