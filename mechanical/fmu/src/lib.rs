//! The shared library of the mechanical unit: the 34 FMI 2.0 co-simulation
//! functions (docs/fmi.md) around [`grit_mechanical::unit::MechanicalUnit`],
//! which reads `resources/mechanical.json` at instantiation. `grit fmu`
//! packs it as `binaries/linux64/grit_mechanical.so`.

grit_coupling::export_fmi2!(grit_mechanical::unit::MechanicalUnit);
