//! Stage 1, parse: the text into the typed shape of a scene file
//! ([`file::SceneFile`], serde derive with spans), and an [`Index`] of where
//! every table and key is. Refusals here: TOML syntax, unknown keys, values
//! of the wrong type or not finite. The contact-model keys of a material or
//! an interaction are collected beside its typed keys ([`model`]), for the
//! model's parameter table to read.
//!
//! The later stages read a table through a [`Section`] (its label, line and
//! key lines) and its typed fields (`field!(table, key)`), getting each value
//! as a [`Loc`]: the value, its line and its scene key.

pub(crate) mod choices;
pub(crate) mod fields;
pub(crate) mod file;
pub(crate) mod file_thermal;
pub(crate) mod hints;
pub(crate) mod homes;
mod index;
mod located;
pub(crate) mod model;
pub(crate) mod values;

use serde::Deserialize;
use toml::Spanned;
use toml::de::DeTable;

pub(crate) use index::{Cx, Index, Lines};

use super::error::{SceneError, num};
use super::source::SectionInfo;
use file::SceneFile;
use values::{Choice, Count3, Flag, Int, List, Num, Str, Triple};

/// A parsed scene: its typed tables, and where they are.
pub(crate) struct Parsed {
    pub file: SceneFile,
    pub index: Index,
    pub cx: Cx,
}

/// Reads `text` (named `file_name` in messages).
pub(crate) fn parse(text: &str, file_name: &str) -> Result<Parsed, SceneError> {
    let lines = Lines::new(text);
    let cx = Cx {
        file: file_name.to_string(),
        lines,
    };
    let root = DeTable::parse(text).map_err(|e| located::syntax_error(&cx, text, &e))?;
    let index = Index::new(root.get_ref(), &cx.lines);
    let file = SceneFile::deserialize(toml::de::Deserializer::from(root.clone()))
        .map_err(|e| located::refusal(&cx, text, root.get_ref(), &index, &e))?;
    Ok(Parsed { file, index, cx })
}

/// A value with the line it was read from and the key it was read under.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Loc<T> {
    pub v: T,
    pub line: usize,
    pub key: String,
}

impl<E> Loc<Choice<E>> {
    /// The choice made, without the name it was written as.
    pub fn choice(self) -> Loc<E> {
        Loc {
            v: self.v.value,
            line: self.line,
            key: self.key,
        }
    }
}

/// A list value: the elements, the line of each, and the line of the key.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LocList<T> {
    pub v: Vec<T>,
    pub lines: Vec<usize>,
    pub line: usize,
    pub key: String,
}

impl<T: Clone> LocList<T> {
    pub fn elem_key(&self, i: usize) -> String {
        format!("{}[{}]", self.key, i)
    }
    pub fn elem_line(&self, i: usize) -> usize {
        self.lines.get(i).copied().unwrap_or(self.line)
    }
    /// Element `i` as a located value.
    pub fn elem(&self, i: usize) -> Loc<T> {
        Loc {
            v: self.v[i].clone(),
            line: self.elem_line(i),
            key: self.elem_key(i),
        }
    }
}

/// A typed value of the file and what the later stages read of it.
pub(crate) trait Value {
    type Out;
    fn out(&self) -> Self::Out;
}

macro_rules! value {
    ($($t:ty => $out:ty),*) => {$(
        impl Value for $t {
            type Out = $out;
            fn out(&self) -> $out {
                self.0.clone()
            }
        }
    )*};
}
value!(Num => f64, Int => u64, Str => String, Flag => bool, Triple => [f64; 3], Count3 => [u64; 3]);

impl<E: Clone> Value for Choice<E> {
    type Out = Choice<E>;
    fn out(&self) -> Choice<E> {
        self.clone()
    }
}

/// A key of a table and its value, if given.
pub(crate) struct Field<'f, T> {
    pub key: &'static str,
    pub value: Option<&'f Spanned<T>>,
}

/// The key `$key` of the typed table `$t`: its name (the field's) and value.
macro_rules! field {
    ($t:expr, $key:ident) => {
        $crate::scene::parse::Field {
            key: stringify!($key),
            value: $t.$key.as_ref(),
        }
    };
}
pub(crate) use field;

/// One table of the scene, with located typed getters and refusals.
pub(crate) struct Section<'a> {
    pub cx: &'a Cx,
    pub info: SectionInfo,
    /// Prefix of the keys of a sub-table, e.g. `detached.`.
    prefix: String,
}

impl<'a> Section<'a> {
    /// The table at `path` of the index (`domain`, `material[2]`, …), if the file has it.
    pub fn at(cx: &'a Cx, index: &Index, path: &str) -> Option<Self> {
        index.get(path).map(|info| Section {
            cx,
            info: info.clone(),
            prefix: String::new(),
        })
    }

    /// The entries of the array of tables at `path`.
    pub fn entries(cx: &'a Cx, index: &Index, path: &str) -> Vec<Self> {
        index
            .entries(path)
            .into_iter()
            .map(|info| Section {
                cx,
                info: info.clone(),
                prefix: String::new(),
            })
            .collect()
    }

    /// The sub-table `key` of the table at `path` (its keys reported as `key.sub`).
    pub fn sub(cx: &'a Cx, index: &Index, path: &str, key: &str) -> Option<Self> {
        index.get(&format!("{path}.{key}")).map(|info| Section {
            cx,
            info: info.clone(),
            prefix: format!("{key}."),
        })
    }

    pub fn line(&self) -> usize {
        self.info.line
    }

    pub fn full_key(&self, key: &str) -> String {
        format!("{}{}", self.prefix, key)
    }

    pub fn key_line(&self, key: &str) -> usize {
        self.info
            .key_line(&self.full_key(key))
            .unwrap_or(self.info.line)
    }

    /// An error about `key` (already prefixed or not: the caller's key is used as is).
    pub fn err_at(&self, key: &str, line: usize, message: impl Into<String>) -> SceneError {
        self.cx.err(line, self.info.label.clone(), key, message)
    }

    /// An error about `key` of this section, on the key's line.
    pub fn err(&self, key: &str, message: impl Into<String>) -> SceneError {
        self.err_at(&self.full_key(key), self.key_line(key), message)
    }

    pub fn missing(&self, key: &str) -> SceneError {
        self.err_at(
            &self.full_key(key),
            self.info.line,
            "required key is missing",
        )
    }

    /// `value`, or the refusal of `key` as missing.
    pub fn req<T>(&self, key: &str, value: Option<T>) -> Result<T, SceneError> {
        value.ok_or_else(|| self.missing(key))
    }

    /// Refuses `loc` unless `ok`, saying `limit` and the value found.
    pub fn check(&self, loc: &Loc<f64>, ok: bool, limit: &str) -> Result<(), SceneError> {
        if ok {
            Ok(())
        } else {
            Err(self.err_at(&loc.key, loc.line, format!("{limit}, got {}", num(loc.v))))
        }
    }

    /// The value of a key, located.
    pub fn get<T: Value>(&self, f: Field<T>) -> Option<Loc<T::Out>> {
        f.value.map(|v| Loc {
            v: v.get_ref().out(),
            line: self.cx.line_of(v),
            key: self.full_key(f.key),
        })
    }

    /// A required key.
    pub fn need<T: Value>(&self, f: Field<T>) -> Result<Loc<T::Out>, SceneError> {
        let key = f.key;
        self.get(f).ok_or_else(|| self.missing(key))
    }

    /// A list-valued key, each element located.
    pub fn list<T: Value>(&self, f: Field<List<T>>) -> Option<LocList<T::Out>> {
        let list = f.value?;
        Some(LocList {
            v: list.get_ref().0.iter().map(|e| e.get_ref().out()).collect(),
            lines: list
                .get_ref()
                .0
                .iter()
                .map(|e| self.cx.line_of(e))
                .collect(),
            line: self.cx.line_of(list),
            key: self.full_key(f.key),
        })
    }

    /// Keeps the lines of the elements of `list` in the section, for
    /// [`SectionInfo::element_line`] (the particles of explicit lists).
    pub fn record<T>(&mut self, list: &LocList<T>) {
        self.info.elements.push((
            list.key.clone(),
            list.lines.iter().map(|&l| l as u32).collect(),
        ));
    }
}

/// The keys of the table `T`, for the documentation tests.
#[cfg(test)]
pub(crate) fn keys<T: for<'de> Deserialize<'de>>() -> &'static [&'static str] {
    fields::fields::<T>()
}
