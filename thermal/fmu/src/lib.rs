//! The shared library of the thermal unit: the 34 FMI 2.0 co-simulation
//! functions (docs/fmi.md) around [`grit_thermal::unit::ThermalUnit`], which
//! reads `resources/thermal.json` at instantiation. `grit fmu` packs it as
//! `binaries/linux64/grit_thermal.so`.

grit_coupling::export_fmi2!(grit_thermal::unit::ThermalUnit);
