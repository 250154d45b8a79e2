//! The value types of the scene file, each with its own refusals: a number
//! is finite, an integer is ≥ 0 (a whole float is one), a point has three
//! numbers. A value of the wrong type is refused with an [`Expected`] mark
//! that `super::located` turns into today's message ("expected a number, got
//! a string"), naming the type found in the file.

use std::fmt;
use std::marker::PhantomData;

use serde::Deserialize;
use serde::de::value::MapAccessDeserializer;
use serde::de::{
    self, DeserializeOwned, Deserializer, IntoDeserializer, MapAccess, SeqAccess, Visitor,
};
use toml::Spanned;

use crate::build::num;

/// What a value of the wrong type was expected to be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Expected {
    Number,
    Integer,
    String,
    Boolean,
    /// A list (of points, numbers, names, or a count per axis).
    Array,
    /// A point [x, y, z].
    Triple,
    /// A table (`[name]`, an inline table, an entry of an array of tables).
    Table,
    /// An array of tables (`[[name]]`).
    Tables,
}

/// Marks the messages of [`Expected`] refusals.
const MARK: char = '\u{1}';
const ALL: [Expected; 8] = [
    Expected::Number,
    Expected::Integer,
    Expected::String,
    Expected::Boolean,
    Expected::Array,
    Expected::Triple,
    Expected::Table,
    Expected::Tables,
];

impl Expected {
    fn error<E: de::Error>(self) -> E {
        E::custom(format!("{MARK}{}", self as u8))
    }

    /// The refusal a message stands for, if it is one.
    pub(crate) fn of_message(message: &str) -> Option<Expected> {
        let code: u8 = message.strip_prefix(MARK)?.parse().ok()?;
        ALL.into_iter().find(|e| *e as u8 == code)
    }
}

/// An integer beyond the 64-bit signed range of TOML (toml takes it, as an
/// extension; the scene format does not).
struct Overflow;

impl Overflow {
    fn error<E: de::Error>(&self) -> E {
        E::custom("integer number overflowed")
    }
}

/// Refuses every kind of value the visitor does not accept with `$what`.
macro_rules! refuse_others {
    ($what:expr; $($method:ident($t:ty)),*) => {
        $(fn $method<E: de::Error>(self, _: $t) -> Result<Self::Value, E> {
            Err($what.error())
        })*
    };
}

/// Refuses the integers beyond the signed 64-bit range.
macro_rules! refuse_overflow {
    () => {
        refuse_others!(Overflow; visit_u64(u64), visit_i128(i128), visit_u128(u128));
    };
}

/// Refuses arrays and tables with `$what`, and the integers out of range.
macro_rules! refuse_compound {
    ($what:expr) => {
        refuse_overflow!();
        fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<Self::Value, A::Error> {
            Err($what.error())
        }
        fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<Self::Value, A::Error> {
            Err($what.error())
        }
    };
}

/// A finite number; integers are accepted (`density = 7800`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Num(pub f64);

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Num;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
            fn visit_f64<E: de::Error>(self, x: f64) -> Result<Num, E> {
                if x.is_finite() {
                    Ok(Num(x))
                } else {
                    Err(E::custom(format!("must be a finite number, got {x}")))
                }
            }
            refuse_others!(Expected::Number; visit_bool(bool), visit_str(&str));
            refuse_compound!(Expected::Number);
        }
        d.deserialize_any(V)
    }
}

/// An integer ≥ 0; whole floats are accepted (`steps = 1e5`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Int(pub u64);

impl<'de> Deserialize<'de> for Int {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Int;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an integer")
            }
            fn visit_i64<E: de::Error>(self, i: i64) -> Result<Int, E> {
                u64::try_from(i)
                    .map(Int)
                    .map_err(|_| E::custom(format!("must be an integer ≥ 0, got {i}")))
            }
            fn visit_f64<E: de::Error>(self, x: f64) -> Result<Int, E> {
                if x.is_finite() && x >= 0.0 && x.fract() == 0.0 && x < 9.0e15 {
                    Ok(Int(x as u64))
                } else {
                    Err(E::custom(format!("must be an integer ≥ 0, got {}", num(x))))
                }
            }
            refuse_others!(Expected::Integer; visit_bool(bool), visit_str(&str));
            refuse_compound!(Expected::Integer);
        }
        d.deserialize_any(V)
    }
}

/// A string.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Str(pub String);

impl<'de> Deserialize<'de> for Str {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Str;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a string")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<Str, E> {
                Ok(Str(s.to_string()))
            }
            fn visit_string<E: de::Error>(self, s: String) -> Result<Str, E> {
                Ok(Str(s))
            }
            refuse_others!(Expected::String; visit_bool(bool), visit_i64(i64), visit_f64(f64));
            refuse_compound!(Expected::String);
        }
        d.deserialize_any(V)
    }
}

/// `true` or `false`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Flag(pub bool);

impl<'de> Deserialize<'de> for Flag {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Flag;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("true or false")
            }
            fn visit_bool<E: de::Error>(self, b: bool) -> Result<Flag, E> {
                Ok(Flag(b))
            }
            refuse_others!(Expected::Boolean; visit_str(&str), visit_i64(i64), visit_f64(f64));
            refuse_compound!(Expected::Boolean);
        }
        d.deserialize_any(V)
    }
}

/// A point or a vector [x, y, z].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Triple(pub [f64; 3]);

impl<'de> Deserialize<'de> for Triple {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Triple;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an array of 3 numbers [x, y, z]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Triple, A::Error> {
                // the length first, as the message says it
                if let Some(n) = seq.size_hint().filter(|&n| n != 3) {
                    return Err(de::Error::custom(format!(
                        "expected 3 numbers [x, y, z], got {n}"
                    )));
                }
                let mut out = [0.0; 3];
                let mut n = 0;
                while let Some(Num(x)) = seq.next_element()? {
                    if n < 3 {
                        out[n] = x;
                    }
                    n += 1;
                }
                if n != 3 {
                    return Err(de::Error::custom(format!(
                        "expected 3 numbers [x, y, z], got {n}"
                    )));
                }
                Ok(Triple(out))
            }
            fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<Triple, A::Error> {
                Err(Expected::Triple.error())
            }
            refuse_others!(Expected::Triple; visit_bool(bool), visit_str(&str), visit_i64(i64), visit_f64(f64));
            refuse_overflow!();
        }
        d.deserialize_any(V)
    }
}

/// A count per axis [nx, ny, nz].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Count3(pub [u64; 3]);

impl<'de> Deserialize<'de> for Count3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Count3;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an array of 3 integers [nx, ny, nz]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Count3, A::Error> {
                if let Some(n) = seq.size_hint().filter(|&n| n != 3) {
                    return Err(de::Error::custom(format!(
                        "expected 3 integers [nx, ny, nz], got {n} entries"
                    )));
                }
                let mut out = [0u64; 3];
                let mut n = 0;
                while let Some(Int(k)) = seq.next_element()? {
                    if n < 3 {
                        out[n] = k;
                    }
                    n += 1;
                }
                if n != 3 {
                    return Err(de::Error::custom(format!(
                        "expected 3 integers [nx, ny, nz], got {n} entries"
                    )));
                }
                Ok(Count3(out))
            }
            fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<Count3, A::Error> {
                Err(Expected::Array.error())
            }
            refuse_others!(Expected::Array; visit_bool(bool), visit_str(&str), visit_i64(i64), visit_f64(f64));
            refuse_overflow!();
        }
        d.deserialize_any(V)
    }
}

/// A list of values, each with its place in the file.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct List<T>(pub Vec<Spanned<T>>);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for List<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = List<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an array")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<List<T>, A::Error> {
                let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0));
                while let Some(e) = seq.next_element()? {
                    out.push(e);
                }
                Ok(List(out))
            }
            fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<List<T>, A::Error> {
                Err(Expected::Array.error())
            }
            refuse_others!(Expected::Array; visit_bool(bool), visit_str(&str), visit_i64(i64), visit_f64(f64));
            refuse_overflow!();
        }
        d.deserialize_any(V(PhantomData))
    }
}

/// A table of the file (`[name]`, an inline table, or an entry of an array of tables).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Table<T>(pub T);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Table<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Table<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table")
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Table<T>, A::Error> {
                T::deserialize(MapAccessDeserializer::new(map)).map(Table)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<Table<T>, A::Error> {
                Err(Expected::Table.error())
            }
            refuse_others!(Expected::Table; visit_bool(bool), visit_str(&str), visit_i64(i64), visit_f64(f64));
            refuse_overflow!();
        }
        d.deserialize_any(V(PhantomData))
    }
}

/// An array of tables (`[[name]]`, or an inline array of inline tables).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tables<T>(pub Vec<T>);

impl<T> Default for Tables<T> {
    fn default() -> Self {
        Tables(Vec::new())
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Tables<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Tables<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an array of tables")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Tables<T>, A::Error> {
                let mut out = Vec::new();
                while let Some(Table(t)) = seq.next_element()? {
                    out.push(t);
                }
                Ok(Tables(out))
            }
            refuse_others!(Expected::Tables; visit_bool(bool), visit_str(&str), visit_i64(i64), visit_f64(f64));
            refuse_overflow!();
            fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<Tables<T>, A::Error> {
                Err(Expected::Tables.error())
            }
        }
        d.deserialize_any(V(PhantomData))
    }
}

/// A string naming one of the variants of the enum `C` (`snake_case`), with
/// the name as written.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Choice<E> {
    pub value: E,
    pub name: String,
}

impl<'de, C: DeserializeOwned> Deserialize<'de> for Choice<C> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<C>(PhantomData<C>);
        impl<'de, C: DeserializeOwned> Visitor<'de> for V<C> {
            type Value = Choice<C>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a string")
            }
            fn visit_str<E: de::Error>(self, name: &str) -> Result<Choice<C>, E> {
                let value: Result<C, de::value::Error> = C::deserialize(name.into_deserializer());
                let Ok(value) = value else {
                    let list = super::fields::variants::<C>()
                        .iter()
                        .map(|c| format!("\"{c}\""))
                        .collect::<Vec<_>>()
                        .join(", ");
                    return Err(E::custom(format!("must be one of {list}, got \"{name}\"")));
                };
                Ok(Choice {
                    value,
                    name: name.to_string(),
                })
            }
            refuse_others!(Expected::String; visit_bool(bool), visit_i64(i64), visit_f64(f64));
            refuse_compound!(Expected::String);
        }
        d.deserialize_any(V(PhantomData))
    }
}
