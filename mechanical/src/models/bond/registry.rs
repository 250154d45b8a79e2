//! The registry macro of bond laws: from the one table (keyword, variant, type)
//! it generates the enum of a solid's law ([`super::BondSpec`]), the enum of a
//! scene's laws ([`super::BondLaws`]), the keyword table ([`super::BOND_LAWS`])
//! and the one `match` that dispatches code generic over the law
//! ([`super::BondLaws::visit`]).

macro_rules! bond_laws {
    ($( $(#[$doc:meta])* $keyword:literal => $variant:ident($law:ty) ),+ $(,)?) => {
        /// The joint law of a solid (or of a pair of materials in it).
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
        pub enum BondSpec {
            $( $(#[$doc])* $variant(<$law as BondLaw>::Params), )+
        }

        /// Every joint law of a scene, of one bond law, in law order.
        #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
        pub enum BondLaws {
            $( $(#[$doc])* $variant(Vec<<$law as BondLaw>::Params>), )+
        }

        /// Every bond law: keyword and scene keys.
        pub const BOND_LAWS: &[BondLawEntry] = &[
            $( BondLawEntry {
                keyword: $keyword,
                params: <$law as BondLaw>::PARAMS,
            }, )+
        ];

        impl BondSpec {
            pub fn keyword(&self) -> &'static str {
                match self { $( BondSpec::$variant(_) => $keyword, )+ }
            }

            /// The joint law of bond law `keyword` from the values of its
            /// parameters (see [`BondLaw::params`]); `None` for an unknown
            /// keyword or a required value missing, the law's refusal for
            /// values that break its rule. The limits are checked by
            /// [`Self::validate`].
            pub fn from_values(
                keyword: &str,
                values: &[Option<f64>],
            ) -> Option<Result<BondSpec, RuleError>> {
                $( if keyword == $keyword {
                    let params = <$law as BondLaw>::PARAMS;
                    return param::complete(params, values).then(|| {
                        <$law as BondLaw>::params(values).map(BondSpec::$variant)
                    });
                } )+
                None
            }

            /// The law's rupture criterion.
            pub fn rupture(&self) -> RuptureSpec {
                match self { $( BondSpec::$variant(p) => <$law as BondLaw>::rupture(p), )+ }
            }

            /// Checks the law's parameters; keys `{prefix}.{key}`.
            pub fn validate(&self, prefix: &str) -> Result<(), SetupError> {
                match self { $( BondSpec::$variant(p) => <$law as BondLaw>::validate(p, prefix), )+ }
            }
        }

        impl BondLaws {
            /// The laws (name, law) of a scene; refuses laws of two bond laws.
            pub fn new(laws: &[(&str, BondSpec)]) -> Result<BondLaws, SetupError> {
                let Some(&(first_name, first)) = laws.first() else {
                    return Ok(BondLaws::default());
                };
                match first { $( BondSpec::$variant(_) => {
                    let mut out = Vec::with_capacity(laws.len());
                    for &(name, spec) in laws {
                        match spec {
                            BondSpec::$variant(p) => out.push(p),
                            #[allow(unreachable_patterns)]
                            other => return Err(SetupError::invalid(
                                "solid",
                                format!(
                                    "joint law \"{name}\" is \"{}\" and \"{first_name}\" is \"{}\": \
                                     a scene has one bond law for all its joints",
                                    other.keyword(),
                                    $keyword
                                ),
                            )),
                        }
                    }
                    Ok(BondLaws::$variant(out))
                } )+ }
            }

            pub fn len(&self) -> usize {
                match self { $( BondLaws::$variant(v) => v.len(), )+ }
            }

            pub fn is_empty(&self) -> bool {
                self.len() == 0
            }

            /// Law `k`.
            pub fn get(&self, k: usize) -> BondSpec {
                match self { $( BondLaws::$variant(v) => BondSpec::$variant(v[k]), )+ }
            }

            /// Runs `visitor` with the scene's bond law: the one dispatch of
            /// the joint loops, once per loop.
            #[inline]
            pub fn visit<V: BondVisitor>(&self, visitor: V) -> V::Output {
                match self { $( BondLaws::$variant(v) => visitor.visit::<$law>(v), )+ }
            }
        }

        impl Default for BondLaws {
            fn default() -> Self {
                bond_laws!(@first $( $variant )+)
            }
        }
    };
    (@first $first:ident $( $rest:ident )*) => { BondLaws::$first(Vec::new()) };
}
