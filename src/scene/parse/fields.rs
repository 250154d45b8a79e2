//! The keys of a table and the names of a choice, read from the serde
//! derive itself (its `FIELDS` and `VARIANTS`), so that they are written
//! once, in the struct or enum: a deserializer that only records what the
//! derived code asks for, then stops.

use std::cell::Cell;

use serde::Deserialize;
use serde::de::{self, Deserializer, Visitor};

/// The keys of the table `T` (its fields, in their order).
pub(crate) fn fields<T: for<'de> Deserialize<'de>>() -> &'static [&'static str] {
    let seen = Cell::new(None);
    let _ = T::deserialize(Recorder { seen: &seen });
    seen.get().unwrap_or(&[])
}

/// The names of the choice `E` (its variants, in their order).
pub(crate) fn variants<E: for<'de> Deserialize<'de>>() -> &'static [&'static str] {
    let seen = Cell::new(None);
    let _ = E::deserialize(Recorder { seen: &seen });
    seen.get().unwrap_or(&[])
}

struct Recorder<'a> {
    seen: &'a Cell<Option<&'static [&'static str]>>,
}

impl<'de> Deserializer<'de> for Recorder<'_> {
    type Error = de::value::Error;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
        Err(de::Error::custom("names only"))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Self::Error> {
        self.seen.set(Some(fields));
        Err(de::Error::custom("names only"))
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _: &'static str,
        variants: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Self::Error> {
        self.seen.set(Some(variants));
        Err(de::Error::custom("names only"))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf option unit unit_struct newtype_struct seq tuple
        tuple_struct map identifier ignored_any
    }
}
