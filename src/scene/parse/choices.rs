//! The choices of the scene file: the names a string key takes, one enum
//! per key (serde's `snake_case` names), listed in the hints in this order.

use serde::Deserialize;

/// `"x"`, `"y"` or `"z"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub fn index(self) -> usize {
        self as usize
    }
}

/// `motion` of a `[[group]]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum MotionKind {
    Free,
    Fixed,
    Velocity,
    Force,
    Servo,
}

/// `rotation` of a `[[group]]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum RotationKind {
    Imposed,
    Free,
}

/// `kind` of a `[[wall]]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum WallKind {
    Plane,
    Cylinder,
}

/// `kind` of a `[[lattice]]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum LatticeName {
    Square,
    Hexagonal,
    Cubic,
    Fcc,
}

/// `method` of a `[[packing]]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum MethodName {
    Rsa,
    Dense,
}

/// `orientation` of a `[[clusters]]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum OrientationName {
    Random,
    X,
    Y,
    Z,
}

/// `kind` of a `[[laminate]]` or a `[[polygon]]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum PlaneLattice {
    Hexagonal,
    Square,
}

/// `integrator` of `[thermal]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum IntegratorName {
    ExplicitEuler,
    BackwardEuler,
    CrankNicolson,
}

/// `solver` of `[thermal]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum SolverName {
    Auto,
    Direct,
    Iterative,
}

/// `scheme` of `[coupling]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum SchemeName {
    Sequential,
    Parallel,
}

/// `softening` of `[[thermal.solid]]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum SofteningName {
    Linear,
    Tanh,
    Table,
}
