//! Conductance models: the conductance H of a contact and of a solid joint
//! (bond), one type per law behind [`ConductanceModel`], registered by keyword
//! in one table (`conductance_models!` below) that generates
//! [`ConductanceKind`], its keyword table and the one dispatching `match`
//! ([`ConductanceKind::visit`]).
//!
//! The scene's `[thermal]` picks a model with `conductance = "<keyword>"`;
//! without it, the first model of the table that holds in the scene's
//! dimension ([`ConductanceKind::default_for`]): [`BatchelorOBrien`] in 3D,
//! [`DiscConstriction`] in 2D. The pure formulas are in [`laws`].
//!
//! To add a model: write one file here with a unit struct implementing
//! [`ConductanceModel`] (the trait, in `model.rs`), and add one line to the
//! table.

pub mod disc;
pub mod laws;
mod model;
pub mod sphere;

pub use disc::DiscConstriction;
pub use model::ConductanceModel;
pub use sphere::BatchelorOBrien;

use thiserror::Error;

/// Something done with one model, statically typed: [`ConductanceKind::visit`]
/// calls [`ModelVisitor::visit`] with the model the kind names, so the work
/// inside is monomorphised per model.
pub trait ModelVisitor {
    type Output;
    fn visit<M: ConductanceModel>(self, model: M) -> Self::Output;
}

/// What the table knows of a model without its type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelInfo {
    pub keyword: &'static str,
    pub dimensions: &'static [usize],
    pub scope: &'static str,
}

impl ModelInfo {
    const fn of<M: ConductanceModel>() -> Self {
        ModelInfo {
            keyword: M::KEYWORD,
            dimensions: M::DIMENSIONS,
            scope: M::SCOPE,
        }
    }
}

/// A conductance model refused: an unknown keyword, or a model that does not
/// hold in the setup's dimension.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum ModelError {
    #[error(
        "unknown conductance model \"{keyword}\"; the known ones are {}",
        known_list()
    )]
    Unknown { keyword: String },
    #[error(
        "\"{keyword}\" holds in {}D only, and the scene is {dimension}D: {scope}",
        dimensions_list(dimensions)
    )]
    Dimension {
        keyword: &'static str,
        dimensions: &'static [usize],
        dimension: usize,
        scope: &'static str,
    },
}

fn known_list() -> String {
    ConductanceKind::KEYWORDS
        .iter()
        .map(|k| format!("\"{k}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

fn dimensions_list(d: &[usize]) -> String {
    d.iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(" and ")
}

/// The registry: each line `Variant => model type` (a unit struct
/// implementing [`ConductanceModel`]) adds the variant, its keyword and its
/// arm of the dispatching `match`. The order is the order of
/// [`ConductanceKind::default_for`]'s search.
macro_rules! conductance_models {
    ($($(#[$doc:meta])* $variant:ident => $model:ident),+ $(,)?) => {
        /// A registered conductance model, named by its keyword.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum ConductanceKind {
            $($(#[$doc])* $variant,)+
        }

        impl ConductanceKind {
            /// Every model, in the order of the table.
            pub const ALL: &'static [ConductanceKind] = &[$(ConductanceKind::$variant,)+];
            /// The keywords, in the order of the table.
            pub const KEYWORDS: &'static [&'static str] =
                &[$(<$model as ConductanceModel>::KEYWORD,)+];
            const INFO: &'static [ModelInfo] = &[$(ModelInfo::of::<$model>(),)+];

            /// Runs `visitor` with the model this kind names: the one dispatch.
            #[inline]
            pub fn visit<V: ModelVisitor>(self, visitor: V) -> V::Output {
                match self {
                    $(ConductanceKind::$variant => visitor.visit($model),)+
                }
            }
        }
    };
}

conductance_models! {
    /// H = 2 k̄ a (3D spheres, Batchelor & O'Brien); bonds k̄ π r_b² / L_b.
    BatchelorOBrien => BatchelorOBrien,
    /// Two disc constriction resistances in series (2D discs); bonds k̄ 2 r_b / L_b.
    DiscConstriction => DiscConstriction,
}

impl ConductanceKind {
    /// The keyword, the dimensions and the scope of the model.
    pub fn info(self) -> ModelInfo {
        Self::INFO[self as usize]
    }

    pub fn keyword(self) -> &'static str {
        self.info().keyword
    }

    /// The model of `keyword`; an unknown one is refused with the list of
    /// known ones.
    pub fn from_keyword(keyword: &str) -> Result<Self, ModelError> {
        Self::KEYWORDS
            .iter()
            .position(|k| *k == keyword)
            .map(|i| Self::ALL[i])
            .ok_or_else(|| ModelError::Unknown {
                keyword: keyword.to_string(),
            })
    }

    /// The first model of the table that holds in `dimension` (today's laws:
    /// Batchelor & O'Brien in 3D, the disc constriction in 2D).
    pub fn default_for(dimension: usize) -> Self {
        Self::ALL
            .iter()
            .copied()
            .find(|k| k.info().dimensions.contains(&dimension))
            .unwrap_or(Self::ALL[0])
    }

    /// Refuses a model that does not hold in `dimension`, with the reason.
    pub fn check_dimension(self, dimension: usize) -> Result<(), ModelError> {
        let info = self.info();
        if info.dimensions.contains(&dimension) {
            Ok(())
        } else {
            Err(ModelError::Dimension {
                keyword: info.keyword,
                dimensions: info.dimensions,
                dimension,
                scope: info.scope,
            })
        }
    }

    /// H of one contact (dispatched per call: for checks and tests, not for
    /// filling a graph).
    pub fn contact(self, a: f64, r_i: f64, r_j: f64, k_i: f64, k_j: f64) -> f64 {
        struct Contact([f64; 5]);
        impl ModelVisitor for Contact {
            type Output = f64;
            fn visit<M: ConductanceModel>(self, m: M) -> f64 {
                let [a, r_i, r_j, k_i, k_j] = self.0;
                m.contact(a, r_i, r_j, k_i, k_j)
            }
        }
        self.visit(Contact([a, r_i, r_j, k_i, k_j]))
    }

    /// H of one contact with an isothermal wall (dispatched per call, as
    /// [`Self::contact`]).
    pub fn wall_contact(self, a: f64, r_i: f64, k_i: f64) -> f64 {
        struct Wall([f64; 3]);
        impl ModelVisitor for Wall {
            type Output = f64;
            fn visit<M: ConductanceModel>(self, m: M) -> f64 {
                let [a, r_i, k_i] = self.0;
                m.wall_contact(a, r_i, k_i)
            }
        }
        self.visit(Wall([a, r_i, k_i]))
    }

    /// H of one bond (dispatched per call, as [`Self::contact`]).
    pub fn bond(self, r_b: f64, l_b: f64, k_i: f64, k_j: f64) -> f64 {
        struct Bond([f64; 4]);
        impl ModelVisitor for Bond {
            type Output = f64;
            fn visit<M: ConductanceModel>(self, m: M) -> f64 {
                let [r_b, l_b, k_i, k_j] = self.0;
                m.bond(r_b, l_b, k_i, k_j)
            }
        }
        self.visit(Bond([r_b, l_b, k_i, k_j]))
    }

    /// Whether the model's contact law reads the particle radii, and its name.
    pub fn particle_radii(self) -> Option<&'static str> {
        struct Radii;
        impl ModelVisitor for Radii {
            type Output = Option<&'static str>;
            fn visit<M: ConductanceModel>(self, _: M) -> Self::Output {
                M::USES_PARTICLE_RADII.then_some(M::NAME)
            }
        }
        self.visit(Radii)
    }
}

impl std::fmt::Display for ConductanceKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.keyword())
    }
}

impl std::str::FromStr for ConductanceKind {
    type Err = ModelError;
    fn from_str(s: &str) -> Result<Self, ModelError> {
        Self::from_keyword(s)
    }
}

/// Serialised as its keyword.
impl serde::Serialize for ConductanceKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.keyword())
    }
}

impl<'de> serde::Deserialize<'de> for ConductanceKind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let keyword = String::deserialize(d)?;
        Self::from_keyword(&keyword).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wall contact is a particle contact whose other side conducts
    /// infinitely well: 3D 4 k a, the pair law's k_j → ∞; 2D the disc's own
    /// constriction, half the resistance of a contact of two equal discs.
    #[test]
    fn a_wall_contact_is_the_limit_of_an_infinitely_conducting_partner() {
        let (a, r, k) = (2e-5, 1e-3, 15.0);
        let sphere = ConductanceKind::BatchelorOBrien;
        let limit = sphere.contact(a, r, r, k, 1e12 * k);
        let wall = sphere.wall_contact(a, r, k);
        assert!((wall - 4.0 * k * a).abs() <= 1e-15 * wall);
        assert!((wall - limit).abs() <= 1e-11 * wall, "{wall} vs {limit}");
        let disc = ConductanceKind::DiscConstriction;
        let pair = disc.contact(a, r, r, k, k);
        let wall = disc.wall_contact(a, r, k);
        assert!(
            (wall - 2.0 * pair).abs() <= 1e-14 * wall,
            "{wall} vs 2 × {pair}"
        );
        let limit = disc.contact(a, r, r, k, 1e12 * k);
        assert!((wall - limit).abs() <= 1e-11 * wall);
        for m in [sphere, disc] {
            assert_eq!(m.wall_contact(0.0, r, k), 0.0);
        }
    }

    #[test]
    fn the_table_gives_keywords_defaults_and_refusals() {
        assert_eq!(
            ConductanceKind::KEYWORDS,
            ["batchelor_obrien", "disc_constriction"]
        );
        assert_eq!(
            ConductanceKind::default_for(3),
            ConductanceKind::BatchelorOBrien
        );
        assert_eq!(
            ConductanceKind::default_for(2),
            ConductanceKind::DiscConstriction
        );
        for &k in ConductanceKind::ALL {
            assert_eq!(ConductanceKind::from_keyword(k.keyword()), Ok(k));
        }
        let e = ConductanceKind::from_keyword("hertz").unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown conductance model \"hertz\"; the known ones are \"batchelor_obrien\", \"disc_constriction\""
        );
        let e = ConductanceKind::BatchelorOBrien
            .check_dimension(2)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("\"batchelor_obrien\" holds in 3D only, and the scene is 2D: "),
            "{e}"
        );
        assert!(e.contains("per unit thickness"), "{e}");
        let e = ConductanceKind::DiscConstriction
            .check_dimension(3)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("\"disc_constriction\" holds in 2D only, and the scene is 3D: "),
            "{e}"
        );
        assert_eq!(
            ConductanceKind::DiscConstriction.particle_radii(),
            Some("2D contact law")
        );
        assert_eq!(ConductanceKind::BatchelorOBrien.particle_radii(), None);
    }

    #[test]
    fn a_kind_round_trips_through_its_keyword_in_json() {
        let json = serde_json::to_string(&ConductanceKind::DiscConstriction).unwrap();
        assert_eq!(json, "\"disc_constriction\"");
        let back: ConductanceKind = serde_json::from_str(&json).unwrap();
        assert_eq!(back, ConductanceKind::DiscConstriction);
        let e = serde_json::from_str::<ConductanceKind>("\"lens\"").unwrap_err();
        assert!(e.to_string().contains("the known ones are"), "{e}");
    }
}
