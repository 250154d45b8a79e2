//! Thermal materials: conductivity, specific heat and their optional linear
//! dependence on temperature.
//!
//! With a dependence, k(T) = k₀ (1 + β_k (T − T_ref)) and
//! c(T) = c₀ (1 + β_c (T − T_ref)) (the first-order Taylor form used for
//! metals and ceramics over moderate ranges, e.g. Incropera & DeWitt,
//! *Fundamentals of Heat and Mass Transfer*, §2.2). Both are off unless a
//! material asks. The solver evaluates them at the start-of-step temperatures
//! T⁽ⁿ⁾ (see [`crate::solver`]).

/// A thermal material.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ThermalMaterial {
    /// Reference conductivity k₀ in W/(m·K). The conductances of the graph are
    /// taken to be computed with it (see [`crate::graph::ConductanceGraph`]).
    pub conductivity: f64,
    /// Reference specific heat c₀ in J/(kg·K); needed only when heat
    /// capacities are given as masses ([`crate::setup::Capacity::Mass`]).
    pub specific_heat: Option<f64>,
    /// Optional linear temperature dependence; `None` keeps k and c constant.
    pub temperature_dependence: Option<TemperatureDependence>,
}

impl ThermalMaterial {
    /// A material of constant conductivity `k` (W/(m·K)) and no specific heat.
    pub fn new(conductivity: f64) -> Self {
        ThermalMaterial {
            conductivity,
            specific_heat: None,
            temperature_dependence: None,
        }
    }

    /// Conductivity factor k(T)/k₀.
    pub fn conductivity_factor(&self, temperature: f64) -> f64 {
        match &self.temperature_dependence {
            None => 1.0,
            Some(d) => 1.0 + d.conductivity_slope * (temperature - d.reference_temperature),
        }
    }

    /// Heat-capacity factor c(T)/c₀.
    pub fn capacity_factor(&self, temperature: f64) -> f64 {
        match &self.temperature_dependence {
            None => 1.0,
            Some(d) => 1.0 + d.heat_capacity_slope * (temperature - d.reference_temperature),
        }
    }
}

/// Linear temperature dependence of a material's conductivity and specific heat.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TemperatureDependence {
    /// T_ref in K, where k = k₀ and c = c₀.
    pub reference_temperature: f64,
    /// β_k in 1/K.
    pub conductivity_slope: f64,
    /// β_c in 1/K.
    pub heat_capacity_slope: f64,
}
