//! The registry macro: from the one table of contact models (keyword, variant,
//! type) it generates the enums of their parameters ([`super::ContactSpec`] per
//! material, [`super::InteractionContact`] per interaction), the enum of pair
//! tables ([`super::ContactTable`]), the keyword table
//! ([`super::CONTACT_MODELS`]) and the one `match` that dispatches code generic
//! over the model ([`super::ContactTable::visit`]).

macro_rules! contact_models {
    ($( $(#[$doc:meta])* $keyword:literal => $variant:ident($model:ty) ),+ $(,)?) => {
        /// Contact parameters of one material, for its contact model.
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
        pub enum ContactSpec {
            $( $(#[$doc])* $variant(<$model as ContactModel>::Material), )+
        }

        /// Contact parameters of one `[[interaction]]`, overriding the mixing rule.
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
        pub enum InteractionContact {
            $( $(#[$doc])* $variant(<$model as ContactModel>::Interaction), )+
        }

        /// The pair table of the scene's contact model.
        #[derive(Debug, Clone)]
        pub enum ContactTable {
            $( $(#[$doc])* $variant(PairTable<<$model as ContactModel>::Pair>), )+
        }

        /// Every contact model: keyword and scene keys.
        pub const CONTACT_MODELS: &[ContactModelEntry] = &[
            $( ContactModelEntry {
                keyword: $keyword,
                material: <$model as ContactModel>::MATERIAL_PARAMS,
                interaction: <$model as ContactModel>::INTERACTION_PARAMS,
            }, )+
        ];

        impl ContactSpec {
            pub fn keyword(&self) -> &'static str {
                match self { $( ContactSpec::$variant(_) => $keyword, )+ }
            }

            /// The material of model `keyword` from the values of its
            /// parameters (see [`ContactModel::material`]); `None` for an
            /// unknown keyword or a required value missing. The limits are
            /// checked by [`Self::validate`].
            pub fn from_values(keyword: &str, values: &[Option<f64>]) -> Option<ContactSpec> {
                $( if keyword == $keyword {
                    let params = <$model as ContactModel>::MATERIAL_PARAMS;
                    return param::complete(params, values).then(|| {
                        ContactSpec::$variant(<$model as ContactModel>::material(values))
                    });
                } )+
                None
            }

            /// Checks every parameter against its limit; keys `{prefix}.{key}`.
            pub fn validate(&self, prefix: &str) -> Result<(), SetupError> {
                match self { $( ContactSpec::$variant(m) => param::validate(
                    prefix,
                    <$model as ContactModel>::MATERIAL_PARAMS,
                    &<$model as ContactModel>::material_values(m),
                ), )+ }
            }

            /// Why the model cannot run in `dimension`, if it cannot.
            pub fn refuses(&self, dimension: Dimension) -> Option<&'static str> {
                match self { $( ContactSpec::$variant(_) =>
                    <$model as ContactModel>::refuses(dimension), )+ }
            }
        }

        impl InteractionContact {
            pub fn keyword(&self) -> &'static str {
                match self { $( InteractionContact::$variant(_) => $keyword, )+ }
            }

            /// As [`ContactSpec::from_values`], for an interaction.
            pub fn from_values(keyword: &str, values: &[Option<f64>]) -> Option<InteractionContact> {
                $( if keyword == $keyword {
                    let params = <$model as ContactModel>::INTERACTION_PARAMS;
                    return param::complete(params, values).then(|| {
                        InteractionContact::$variant(<$model as ContactModel>::interaction(values))
                    });
                } )+
                None
            }

            pub fn validate(&self, prefix: &str) -> Result<(), SetupError> {
                match self { $( InteractionContact::$variant(i) => param::validate(
                    prefix,
                    <$model as ContactModel>::INTERACTION_PARAMS,
                    &<$model as ContactModel>::interaction_values(i),
                ), )+ }
            }
        }

        impl ContactTable {
            /// The table of every pair of `materials` (name, parameters), with
            /// the `interactions` in place of the mixing rule. Refuses materials
            /// or interactions of two models, and a model that cannot run in
            /// `dimension`.
            pub fn new(
                materials: &[(&str, &ContactSpec)],
                interactions: &[((usize, usize), &InteractionContact)],
                dimension: Dimension,
            ) -> Result<ContactTable, SetupError> {
                let Some(&(_, first)) = materials.first() else {
                    return Err(SetupError::invalid("material", "at least one material is needed"));
                };
                if let Some(reason) = first.refuses(dimension) {
                    return Err(SetupError::invalid(
                        "material[0].contact_model",
                        format!("contact_model \"{}\" {reason}", first.keyword()),
                    ));
                }
                match first { $( ContactSpec::$variant(_) => {
                    let mut mats = Vec::with_capacity(materials.len());
                    for (k, &(name, spec)) in materials.iter().enumerate() {
                        match spec {
                            ContactSpec::$variant(m) => mats.push(m),
                            #[allow(unreachable_patterns)]
                            other => return Err(mixed_models(k, name, other.keyword(), materials[0])),
                        }
                    }
                    let mut its = Vec::with_capacity(interactions.len());
                    for (k, &(pair, spec)) in interactions.iter().enumerate() {
                        match spec {
                            InteractionContact::$variant(i) => its.push((pair, i)),
                            #[allow(unreachable_patterns)]
                            other => return Err(SetupError::invalid(
                                format!("interaction[{k}]"),
                                format!(
                                    "an interaction of contact_model \"{}\" in a scene of \"{}\"",
                                    other.keyword(),
                                    $keyword
                                ),
                            )),
                        }
                    }
                    Ok(ContactTable::$variant(PairTable::new::<$model>(&mats, &its)))
                } )+ }
            }

            pub fn keyword(&self) -> &'static str {
                match self { $( ContactTable::$variant(_) => $keyword, )+ }
            }

            /// Runs `visitor` with the table's model: the one dispatch of the
            /// contact loops, once per loop.
            #[inline]
            pub fn visit<V: ContactVisitor>(&self, visitor: V) -> V::Output {
                match self { $( ContactTable::$variant(t) => visitor.visit::<$model>(t), )+ }
            }
        }
    };
}
