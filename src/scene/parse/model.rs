//! Tables whose keys depend on a model: a `[[material]]` and an
//! `[[interaction]]` have their own typed keys (`name`, `density`,
//! `contact_model`; `materials`) and the keys of a contact model, a
//! `[[solid]]` and a `[[solid.law]]` theirs (`name`, `tolerance`,
//! `joint_model`, `law`; `name`, `materials`, `joint_model`) and the keys of
//! a bond law. The model's parameter table lists those
//! (`grit_mechanical::models::{contact, bond}`, one
//! [`grit_mechanical::models::param::Param`] per key). They are collected
//! here as numbers with their places (a flag as 1 or 0, given as a boolean),
//! and read by the model's table in the resolve stage. A key that is neither
//! the table's nor any model's is refused as serde refuses an unknown field
//! (so with the same "did you mean" hint, located at the key).
//!
//! Not `#[serde(flatten)]`: a flattened map is buffered by serde without the
//! spans of its values.

use std::fmt;
use std::marker::PhantomData;

use grit_mechanical::models::param;
use serde::Deserialize;
use serde::de::value::MapAccessDeserializer;
use serde::de::{self, DeserializeSeed, Deserializer, IntoDeserializer, MapAccess, Visitor};
use toml::Spanned;

use super::Field;
use super::values::{Flag, Num};

/// The typed keys of a table that also takes model keys.
pub(crate) trait ModelTable: for<'de> Deserialize<'de> {
    /// The table's own keys (its fields).
    fn own_keys() -> &'static [&'static str];
    /// The model keys it takes: of every model, in registry order, once each.
    fn model_keys() -> &'static [&'static str];
    /// The model keys given as booleans (flags).
    fn flag_keys() -> &'static [&'static str];
    /// Every key of the table, in the order a hint lists them: its own, then
    /// the models' (then its sub-tables).
    fn all_keys() -> &'static [&'static str];
}

/// The model keys of a table as given, in file order.
#[derive(Debug, Default)]
pub(crate) struct ModelKeys(pub Vec<(&'static str, Spanned<Num>)>);

impl ModelKeys {
    /// The key `key` and its value, if given (for `Section::get`).
    pub fn field(&self, key: &'static str) -> Field<'_, Num> {
        Field {
            key,
            value: self.0.iter().find(|(k, _)| *k == key).map(|(_, v)| v),
        }
    }

    /// Whether `key` is given.
    pub fn has(&self, key: &str) -> bool {
        self.0.iter().any(|(k, _)| *k == key)
    }
}

/// A table: its typed keys `C` and its model keys.
#[derive(Debug)]
pub(crate) struct WithModel<C> {
    pub keys: C,
    pub model: ModelKeys,
}

impl<'de, C: ModelTable> Deserialize<'de> for WithModel<C> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<C>(PhantomData<C>);
        impl<'de, C: ModelTable> Visitor<'de> for V<C> {
            type Value = WithModel<C>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table")
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<WithModel<C>, A::Error> {
                let mut model = Vec::new();
                let split = Split::<A, C> {
                    map,
                    model: &mut model,
                    table: PhantomData,
                };
                let keys = C::deserialize(MapAccessDeserializer::new(split))?;
                Ok(WithModel {
                    keys,
                    model: ModelKeys(model),
                })
            }
        }
        d.deserialize_map(V(PhantomData))
    }
}

/// The entries of a table: its own keys handed to `C`'s derive, the model
/// keys kept aside.
struct Split<'m, A, C> {
    map: A,
    model: &'m mut Vec<(&'static str, Spanned<Num>)>,
    table: PhantomData<C>,
}

impl<'de, A: MapAccess<'de>, C: ModelTable> MapAccess<'de> for Split<'_, A, C> {
    type Error = A::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        loop {
            match self.map.next_key_seed(KeyOf::<C>(PhantomData))? {
                None => return Ok(None),
                Some(Key::Own(k)) => return seed.deserialize(k.into_deserializer()).map(Some),
                Some(Key::Model(k)) if C::flag_keys().contains(&k) => {
                    let v: Spanned<Flag> = self.map.next_value()?;
                    let span = v.span();
                    let n = Num(param::flag(v.into_inner().0));
                    self.model.push((k, Spanned::new(span, n)));
                }
                Some(Key::Model(k)) => {
                    let v: Spanned<Num> = self.map.next_value()?;
                    self.model.push((k, v));
                }
            }
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, A::Error> {
        self.map.next_value_seed(seed)
    }
}

/// A key of the table `C`: its own, or a model's.
enum Key {
    Own(&'static str),
    Model(&'static str),
}

/// Reads a key of the table `C`, refusing one it does not take (the
/// deserializer places the refusal at the key).
struct KeyOf<C>(PhantomData<C>);

impl<'de, C: ModelTable> DeserializeSeed<'de> for KeyOf<C> {
    type Value = Key;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Key, D::Error> {
        d.deserialize_identifier(self)
    }
}

impl<'de, C: ModelTable> Visitor<'de> for KeyOf<C> {
    type Value = Key;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a key")
    }

    fn visit_str<E: de::Error>(self, key: &str) -> Result<Key, E> {
        let find = |keys: &'static [&'static str]| keys.iter().copied().find(|k| *k == key);
        if let Some(k) = find(C::own_keys()) {
            Ok(Key::Own(k))
        } else if let Some(k) = find(C::model_keys()) {
            Ok(Key::Model(k))
        } else {
            Err(E::unknown_field(key, C::all_keys()))
        }
    }
}
