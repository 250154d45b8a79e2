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

/// A value that the scene file names by a keyword: the keyword it is read
/// from, for the outputs (the summary, `grit check`) to spell it the same way.
pub trait Keyword {
    fn keyword(self) -> &'static str;
}

/// A choice that the solver keeps as its own enum of the same variants: the
/// two conversions and the solver enum's keyword, which is the choice's
/// serde name (`snake_case`, the one the scene file takes). The
/// correspondence is written once, here; the spelling once, in the derive.
macro_rules! solver_choice {
    ($name:ident <=> $kind:ty { $($variant:ident),+ $(,)? }) => {
        impl From<$name> for $kind {
            fn from(name: $name) -> Self {
                match name {
                    $($name::$variant => <$kind>::$variant,)+
                }
            }
        }

        impl From<$kind> for $name {
            fn from(kind: $kind) -> Self {
                match kind {
                    $(<$kind>::$variant => $name::$variant,)+
                }
            }
        }

        impl Keyword for $name {
            fn keyword(self) -> &'static str {
                // the variants in declaration order, the order of `as usize`
                super::fields::variants::<$name>()[self as usize]
            }
        }

        impl Keyword for $kind {
            fn keyword(self) -> &'static str {
                $name::from(self).keyword()
            }
        }
    };
}

/// The keyword of a choice the resolved scene keeps as it is.
macro_rules! scene_choice {
    ($($name:ty),+) => {
        $(impl Keyword for $name {
            fn keyword(self) -> &'static str {
                super::fields::variants::<$name>()[self as usize]
            }
        })+
    };
}

scene_choice!(Axis, crate::scene::Surface);

/// The keyword of axis `index` (0, 1, 2: `"x"`, `"y"`, `"z"`).
pub fn axis_keyword(index: usize) -> &'static str {
    super::fields::variants::<Axis>()[index]
}

solver_choice!(IntegratorName <=> grit_thermal::IntegratorKind {
    ExplicitEuler,
    BackwardEuler,
    CrankNicolson,
});
solver_choice!(SolverName <=> grit_thermal::LinearSolverKind {
    Auto,
    Direct,
    Iterative,
});
solver_choice!(SchemeName <=> grit_coupling::Scheme {
    Sequential,
    Parallel,
});

#[cfg(test)]
mod tests {
    use super::*;
    use grit_coupling::Scheme;
    use grit_thermal::{IntegratorKind, LinearSolverKind};

    /// Every solver value's keyword is the name the scene file reads it from.
    #[test]
    fn keywords_are_the_names_the_scene_takes() {
        fn back<C: serde::de::DeserializeOwned>(k: &str) -> C {
            use serde::de::IntoDeserializer;
            let d: serde::de::value::StrDeserializer<serde::de::value::Error> =
                k.into_deserializer();
            C::deserialize(d).unwrap()
        }
        for k in [
            IntegratorKind::ExplicitEuler,
            IntegratorKind::BackwardEuler,
            IntegratorKind::CrankNicolson,
        ] {
            assert_eq!(IntegratorKind::from(back::<IntegratorName>(k.keyword())), k);
        }
        for k in [
            LinearSolverKind::Auto,
            LinearSolverKind::Direct,
            LinearSolverKind::Iterative,
        ] {
            assert_eq!(LinearSolverKind::from(back::<SolverName>(k.keyword())), k);
        }
        for k in [Scheme::Sequential, Scheme::Parallel] {
            assert_eq!(Scheme::from(back::<SchemeName>(k.keyword())), k);
            assert_eq!(k.keyword(), k.name());
        }
        assert_eq!(IntegratorKind::BackwardEuler.keyword(), "backward_euler");
        assert_eq!(LinearSolverKind::Auto.keyword(), "auto");
        assert_eq!(crate::scene::Surface::Max.keyword(), "max");
        assert_eq!([0, 1, 2].map(axis_keyword), ["x", "y", "z"]);
    }
}
