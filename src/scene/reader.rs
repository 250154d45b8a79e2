//! Typed, located access to a parsed TOML document (toml_edit spans).
//!
//! A [`Section`] wraps one table (a `[section]`, one `[[array]]` entry or an
//! inline table), refuses keys it does not know as soon as it is made, and
//! hands out values together with the line they came from, so that every
//! refusal later on names the file, the line and the key.

use std::ops::Range;

use toml_edit::{Item, TableLike, Value};

use super::error::{SceneError, num};
use super::locate::SectionInfo;

/// Byte offset → 1-based line.
#[derive(Debug, Clone)]
pub(crate) struct Lines {
    starts: Vec<usize>,
}

impl Lines {
    pub fn new(text: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Lines { starts }
    }

    pub fn line(&self, offset: usize) -> usize {
        match self.starts.binary_search(&offset) {
            Ok(i) => i + 1,
            Err(i) => i,
        }
    }
}

/// File name and line index shared by all sections of one document.
pub(crate) struct Cx {
    pub file: String,
    pub lines: Lines,
}

impl Cx {
    pub fn line_of(&self, span: Option<Range<usize>>, fallback: usize) -> usize {
        span.map(|s| self.lines.line(s.start)).unwrap_or(fallback)
    }

    pub fn err(
        &self,
        line: usize,
        context: impl Into<String>,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> SceneError {
        SceneError::new(&self.file, line, context, key, message)
    }
}

/// A value with the line it was read from and the key it was read under.
#[derive(Debug, Clone)]
pub(crate) struct Loc<T> {
    pub v: T,
    pub line: usize,
    pub key: String,
}

/// A list value: the elements, the line of each, and the line of the key.
#[derive(Debug, Clone)]
pub(crate) struct LocList<T> {
    pub v: Vec<T>,
    pub lines: Vec<usize>,
    pub line: usize,
    pub key: String,
}

impl<T> LocList<T> {
    pub fn elem_key(&self, i: usize) -> String {
        format!("{}[{}]", self.key, i)
    }
    pub fn elem_line(&self, i: usize) -> usize {
        self.lines.get(i).copied().unwrap_or(self.line)
    }
}

pub(crate) fn type_name(item: &Item) -> &'static str {
    match item {
        Item::None => "nothing",
        Item::Table(_) => "a table",
        Item::ArrayOfTables(_) => "an array of tables",
        Item::Value(v) => value_type_name(v),
    }
}

pub(crate) fn value_type_name(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date-time",
        Value::Array(_) => "an array",
        Value::InlineTable(_) => "an inline table",
    }
}

fn value_f64(v: &Value) -> Option<f64> {
    match v {
        Value::Float(f) => Some(*f.value()),
        Value::Integer(i) => Some(*i.value() as f64),
        _ => None,
    }
}

/// Levenshtein distance, for "did you mean" hints.
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The entry of `allowed` closest to `word`, if it is close enough to be a typo.
pub(crate) fn closest<'b>(word: &str, allowed: &[&'b str]) -> Option<&'b str> {
    if word.len() > 64 {
        return None;
    }
    allowed
        .iter()
        .filter(|a| a.len() <= 64)
        .map(|a| (distance(word, a), *a))
        .min_by_key(|(d, _)| *d)
        .filter(|(d, a)| *d <= 2 || (*d <= 3 && a.chars().count() > 8))
        .map(|(_, a)| a)
}

/// A hint naming the closest of `allowed`, and the list of them.
pub(crate) fn expected_one_of(word: &str, allowed: &[&str]) -> String {
    let list = allowed
        .iter()
        .map(|a| format!("'{a}'"))
        .collect::<Vec<_>>()
        .join(", ");
    match closest(word, allowed) {
        Some(a) => format!("did you mean '{a}'? (expected one of {list})"),
        None => format!("expected one of {list}"),
    }
}

/// One table of the scene, with located typed getters.
pub(crate) struct Section<'a> {
    pub cx: &'a Cx,
    table: &'a dyn TableLike,
    pub info: SectionInfo,
    /// Prefix of the keys of a nested table, e.g. `detached.`.
    prefix: String,
}

impl<'a> Section<'a> {
    /// Wraps `table`, refusing at once any key not in `allowed`.
    pub fn new(
        cx: &'a Cx,
        table: &'a dyn TableLike,
        label: impl Into<String>,
        line: usize,
        allowed: &[&str],
    ) -> Result<Self, SceneError> {
        Self::nested(cx, table, label.into(), line, allowed, String::new())
    }

    fn nested(
        cx: &'a Cx,
        table: &'a dyn TableLike,
        label: String,
        line: usize,
        allowed: &[&str],
        prefix: String,
    ) -> Result<Self, SceneError> {
        let mut info = SectionInfo {
            label,
            line,
            keys: Vec::new(),
            elements: Vec::new(),
        };
        for (k, _) in table.iter() {
            let key_line = table
                .get_key_value(k)
                .map(|(key, _)| cx.line_of(key.span(), line))
                .unwrap_or(line);
            if !allowed.contains(&k) {
                return Err(cx.err(
                    key_line,
                    info.label.clone(),
                    format!("{prefix}{k}"),
                    format!("unknown key; {}", expected_one_of(k, allowed)),
                ));
            }
            info.keys.push((format!("{prefix}{k}"), key_line));
        }
        Ok(Section {
            cx,
            table,
            info,
            prefix,
        })
    }

    pub fn line(&self) -> usize {
        self.info.line
    }

    pub fn full_key(&self, key: &str) -> String {
        format!("{}{}", self.prefix, key)
    }

    pub fn key_line(&self, key: &str) -> usize {
        let full = self.full_key(key);
        self.info
            .keys
            .iter()
            .find(|(k, _)| *k == full)
            .map(|(_, l)| *l)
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

    fn value(&self, key: &str) -> Result<Option<(&'a Value, usize)>, SceneError> {
        match self.table.get(key) {
            None | Some(Item::None) => Ok(None),
            Some(Item::Value(v)) => Ok(Some((v, self.cx.line_of(v.span(), self.key_line(key))))),
            Some(other) => {
                Err(self.err(key, format!("expected a value, got {}", type_name(other))))
            }
        }
    }

    fn number(&self, v: &Value, key: &str, line: usize) -> Result<f64, SceneError> {
        let x = value_f64(v).ok_or_else(|| {
            self.err_at(
                key,
                line,
                format!("expected a number, got {}", value_type_name(v)),
            )
        })?;
        if !x.is_finite() {
            return Err(self.err_at(key, line, format!("must be a finite number, got {x}")));
        }
        Ok(x)
    }

    fn integer(&self, v: &Value, key: &str, line: usize) -> Result<u64, SceneError> {
        match v {
            Value::Integer(i) => {
                let i = *i.value();
                u64::try_from(i)
                    .map_err(|_| self.err_at(key, line, format!("must be an integer ≥ 0, got {i}")))
            }
            Value::Float(f) => {
                let x = *f.value();
                if x.is_finite() && x >= 0.0 && x.fract() == 0.0 && x < 9.0e15 {
                    Ok(x as u64)
                } else {
                    Err(self.err_at(key, line, format!("must be an integer ≥ 0, got {}", num(x))))
                }
            }
            other => Err(self.err_at(
                key,
                line,
                format!("expected an integer, got {}", value_type_name(other)),
            )),
        }
    }

    pub fn f64(&self, key: &str) -> Result<Option<Loc<f64>>, SceneError> {
        let Some((v, line)) = self.value(key)? else {
            return Ok(None);
        };
        let full = self.full_key(key);
        let x = self.number(v, &full, line)?;
        Ok(Some(Loc {
            v: x,
            line,
            key: full,
        }))
    }

    pub fn int(&self, key: &str) -> Result<Option<Loc<u64>>, SceneError> {
        let Some((v, line)) = self.value(key)? else {
            return Ok(None);
        };
        let full = self.full_key(key);
        let x = self.integer(v, &full, line)?;
        Ok(Some(Loc {
            v: x,
            line,
            key: full,
        }))
    }

    pub fn string(&self, key: &str) -> Result<Option<Loc<String>>, SceneError> {
        let Some((v, line)) = self.value(key)? else {
            return Ok(None);
        };
        let full = self.full_key(key);
        match v {
            Value::String(s) => Ok(Some(Loc {
                v: s.value().clone(),
                line,
                key: full,
            })),
            other => Err(self.err_at(
                &full,
                line,
                format!("expected a string, got {}", value_type_name(other)),
            )),
        }
    }

    /// A string that must be one of `choices`.
    pub fn choice(&self, key: &str, choices: &[&str]) -> Result<Option<Loc<String>>, SceneError> {
        let Some(s) = self.string(key)? else {
            return Ok(None);
        };
        if choices.contains(&s.v.as_str()) {
            Ok(Some(s))
        } else {
            let list = choices
                .iter()
                .map(|c| format!("\"{c}\""))
                .collect::<Vec<_>>()
                .join(", ");
            Err(self.err_at(
                &s.key,
                s.line,
                format!("must be one of {list}, got \"{}\"", s.v),
            ))
        }
    }

    pub fn boolean(&self, key: &str) -> Result<Option<Loc<bool>>, SceneError> {
        let Some((v, line)) = self.value(key)? else {
            return Ok(None);
        };
        let full = self.full_key(key);
        match v {
            Value::Boolean(b) => Ok(Some(Loc {
                v: *b.value(),
                line,
                key: full,
            })),
            other => Err(self.err_at(
                &full,
                line,
                format!("expected true or false, got {}", value_type_name(other)),
            )),
        }
    }

    fn array(&self, key: &str) -> Result<Option<(&'a toml_edit::Array, usize)>, SceneError> {
        let Some((v, line)) = self.value(key)? else {
            return Ok(None);
        };
        match v {
            Value::Array(a) => Ok(Some((a, line))),
            other => Err(self.err_at(
                &self.full_key(key),
                line,
                format!("expected an array, got {}", value_type_name(other)),
            )),
        }
    }

    fn triple(&self, v: &Value, key: &str, line: usize) -> Result<[f64; 3], SceneError> {
        let Value::Array(a) = v else {
            return Err(self.err_at(
                key,
                line,
                format!(
                    "expected an array of 3 numbers [x, y, z], got {}",
                    value_type_name(v)
                ),
            ));
        };
        if a.len() != 3 {
            return Err(self.err_at(
                key,
                line,
                format!("expected 3 numbers [x, y, z], got {}", a.len()),
            ));
        }
        let mut out = [0.0; 3];
        for (c, e) in a.iter().enumerate() {
            out[c] = self.number(e, &format!("{key}[{c}]"), self.cx.line_of(e.span(), line))?;
        }
        Ok(out)
    }

    pub fn vec3(&self, key: &str) -> Result<Option<Loc<[f64; 3]>>, SceneError> {
        let Some((v, line)) = self.value(key)? else {
            return Ok(None);
        };
        let full = self.full_key(key);
        let t = self.triple(v, &full, line)?;
        Ok(Some(Loc {
            v: t,
            line,
            key: full,
        }))
    }

    pub fn count3(&self, key: &str) -> Result<Option<Loc<[u64; 3]>>, SceneError> {
        let Some((a, line)) = self.array(key)? else {
            return Ok(None);
        };
        let full = self.full_key(key);
        if a.len() != 3 {
            return Err(self.err_at(
                &full,
                line,
                format!("expected 3 integers [nx, ny, nz], got {} entries", a.len()),
            ));
        }
        let mut out = [0u64; 3];
        for (c, e) in a.iter().enumerate() {
            out[c] = self.integer(e, &format!("{full}[{c}]"), self.cx.line_of(e.span(), line))?;
        }
        Ok(Some(Loc {
            v: out,
            line,
            key: full,
        }))
    }

    fn record(&mut self, key: &str, lines: &[usize]) {
        let full = self.full_key(key);
        self.info
            .elements
            .push((full, lines.iter().map(|&l| l as u32).collect()));
    }

    pub fn vec3_list(&mut self, key: &str) -> Result<Option<LocList<[f64; 3]>>, SceneError> {
        let Some((a, line)) = self.array(key)? else {
            return Ok(None);
        };
        let full = self.full_key(key);
        let mut v = Vec::with_capacity(a.len());
        let mut lines = Vec::with_capacity(a.len());
        for (i, e) in a.iter().enumerate() {
            let l = self.cx.line_of(e.span(), line);
            v.push(self.triple(e, &format!("{full}[{i}]"), l)?);
            lines.push(l);
        }
        self.record(key, &lines);
        Ok(Some(LocList {
            v,
            lines,
            line,
            key: full,
        }))
    }

    pub fn f64_list(&mut self, key: &str) -> Result<Option<LocList<f64>>, SceneError> {
        let Some((a, line)) = self.array(key)? else {
            return Ok(None);
        };
        let full = self.full_key(key);
        let mut v = Vec::with_capacity(a.len());
        let mut lines = Vec::with_capacity(a.len());
        for (i, e) in a.iter().enumerate() {
            let l = self.cx.line_of(e.span(), line);
            v.push(self.number(e, &format!("{full}[{i}]"), l)?);
            lines.push(l);
        }
        self.record(key, &lines);
        Ok(Some(LocList {
            v,
            lines,
            line,
            key: full,
        }))
    }

    pub fn string_list(&self, key: &str) -> Result<Option<LocList<String>>, SceneError> {
        let Some((a, line)) = self.array(key)? else {
            return Ok(None);
        };
        let full = self.full_key(key);
        let mut v = Vec::with_capacity(a.len());
        let mut lines = Vec::with_capacity(a.len());
        for (i, e) in a.iter().enumerate() {
            let l = self.cx.line_of(e.span(), line);
            match e {
                Value::String(s) => v.push(s.value().clone()),
                other => {
                    return Err(self.err_at(
                        &format!("{full}[{i}]"),
                        l,
                        format!("expected a string, got {}", value_type_name(other)),
                    ));
                }
            }
            lines.push(l);
        }
        Ok(Some(LocList {
            v,
            lines,
            line,
            key: full,
        }))
    }

    /// A nested table (inline or not) under `key`, with its own allowed keys;
    /// its keys are reported as `key.sub`.
    pub fn sub(&self, key: &str, allowed: &[&str]) -> Result<Option<Section<'a>>, SceneError> {
        let Some(item) = self.table.get(key) else {
            return Ok(None);
        };
        if item.is_none() {
            return Ok(None);
        }
        let Some(t) = item.as_table_like() else {
            return Err(self.err(key, format!("expected a table, got {}", type_name(item))));
        };
        let line = self.key_line(key);
        Self::nested(
            self.cx,
            t,
            self.info.label.clone(),
            line,
            allowed,
            format!("{}.", self.full_key(key)),
        )
        .map(Some)
    }
}
