//! Where each table and key of the file is: a walk over the spanned TOML
//! tree that names every table as messages do (`[time]`, `material
//! "steel"`, `[[particles]] #2`, `solid "ply" law "fibre"`), and finds the
//! key or value at a byte offset (for the refusals of `super::located`).

use std::collections::HashMap;
use std::ops::Range;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::scene::error::SceneError;
use crate::scene::source::SectionInfo;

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
    pub fn err(
        &self,
        line: usize,
        context: impl Into<String>,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> SceneError {
        SceneError::new(&self.file, line, context, key, message)
    }

    pub fn line_of<T>(&self, v: &Spanned<T>) -> usize {
        self.lines.line(v.span().start)
    }
}

/// One step of a path into the tree: a key, or an entry of an array.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Seg {
    Key(String),
    Index(usize),
}

/// The path of a table, as the index keys it: `domain`, `material[0]`,
/// `stop.detached`, `solid[1].law[0]`.
pub(crate) fn path_name(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) if s.is_empty() => s.push_str(k),
            Seg::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Every table of the file, by path.
pub(crate) struct Index {
    tables: HashMap<String, Entry>,
}

/// A table: its place, and whether it is a section of its own (the root
/// tables and the entries of arrays of tables) or belongs to its parent's.
struct Entry {
    info: SectionInfo,
    section: bool,
    /// Byte offset of the table in the file (of its header, or its `{`).
    start: usize,
}

impl Index {
    pub fn new(root: &DeTable, lines: &Lines) -> Self {
        let mut index = Index {
            tables: HashMap::new(),
        };
        for (k, v) in root {
            let path = vec![Seg::Key(k.get_ref().to_string())];
            index.value(v, k.span(), &path, None, lines);
        }
        index
    }

    /// Records the tables in `v`, the value of the key at `key_span` of
    /// the table `parent` (None at the root; with its key prefix).
    fn value(
        &mut self,
        v: &Spanned<DeValue>,
        key_span: Range<usize>,
        path: &[Seg],
        parent: Option<(&DeTable, &SectionInfo, &str)>,
        lines: &Lines,
    ) {
        match v.get_ref() {
            DeValue::Table(t) => match parent {
                // a sub-table: its keys are its parent's, prefixed
                Some((_, p, prefix)) => {
                    let prefix = format!("{prefix}{}.", path_name(&path[path.len() - 1..]));
                    let line = lines.line(key_span.start);
                    let info = info(t, p.label.clone(), line, &prefix, lines);
                    self.table(t, path, (info, v.span().start), &prefix, false, lines);
                }
                None => {
                    let label = format!("[{}]", path_name(path));
                    let info = info(t, label, lines.line(v.span().start), "", lines);
                    self.table(t, path, (info, v.span().start), "", true, lines);
                }
            },
            DeValue::Array(a) => {
                for (i, e) in a.iter().enumerate() {
                    let Some(t) = e.get_ref().as_table() else {
                        continue;
                    };
                    let mut entry = path.to_vec();
                    entry.push(Seg::Index(i));
                    let label = label(&entry, t, parent.map(|p| p.0));
                    let info = info(t, label, lines.line(e.span().start), "", lines);
                    self.table(t, &entry, (info, e.span().start), "", true, lines);
                }
            }
            _ => {}
        }
    }

    fn table(
        &mut self,
        t: &DeTable,
        path: &[Seg],
        (info, start): (SectionInfo, usize),
        prefix: &str,
        section: bool,
        lines: &Lines,
    ) {
        for (k, v) in t {
            let mut sub = path.to_vec();
            sub.push(Seg::Key(k.get_ref().to_string()));
            self.value(v, k.span(), &sub, Some((t, &info, prefix)), lines);
        }
        self.tables.insert(
            path_name(path),
            Entry {
                info,
                section,
                start,
            },
        );
    }

    /// The table at `path` (see [`path_name`]), if the file has it.
    pub fn get(&self, path: &str) -> Option<&SectionInfo> {
        self.tables.get(path).map(|e| &e.info)
    }

    /// Byte offset of the table at `path` (0 if the file has none): orders
    /// the particle blocks as the file does.
    pub fn offset(&self, path: &str) -> usize {
        self.tables.get(path).map_or(0, |e| e.start)
    }

    /// The entries `path[0]`, `path[1]`, … of an array of tables.
    pub fn entries(&self, path: &str) -> Vec<&SectionInfo> {
        (0..)
            .map_while(|i| self.get(&format!("{path}[{i}]")))
            .collect()
    }

    /// The section that holds the node at `path`: the longest prefix of it
    /// that is a section, with the number of segments it takes.
    pub fn section_of(&self, path: &[Seg]) -> Option<(&SectionInfo, usize)> {
        (1..path.len()).rev().find_map(|n| {
            self.tables
                .get(&path_name(&path[..n]))
                .filter(|e| e.section)
                .map(|e| (&e.info, n))
        })
    }
}

/// The place of table `t`: its label and line, and the line of each key.
fn info(t: &DeTable, label: String, line: usize, prefix: &str, lines: &Lines) -> SectionInfo {
    SectionInfo {
        label,
        line,
        keys: t
            .iter()
            .map(|(k, _)| {
                (
                    format!("{prefix}{}", k.get_ref()),
                    lines.line(k.span().start),
                )
            })
            .collect(),
        elements: Vec::new(),
    }
}

/// `name = "..."` of a table, for labels, without validation.
fn peek<'t>(t: &'t DeTable, key: &str) -> Option<&'t str> {
    t.get(key)?.get_ref().as_str()
}

/// The label of the entry at `path` (`[..., key, Index(i)]`) of an array of
/// tables, as messages name it; `parent` is the table holding the array.
fn label(path: &[Seg], t: &DeTable, parent: Option<&DeTable>) -> String {
    let keys: Vec<&str> = path
        .iter()
        .filter_map(|s| match s {
            Seg::Key(k) => Some(k.as_str()),
            Seg::Index(_) => None,
        })
        .collect();
    let i = match path.last() {
        Some(Seg::Index(i)) => *i,
        _ => 0,
    };
    let array = keys.join(".");
    let by = |key: &str, what: &str| match peek(t, key) {
        Some(n) => format!("{what} \"{n}\""),
        None => format!("[[{array}]] #{}", i + 1),
    };
    match keys.as_slice() {
        ["material"] | ["group"] | ["solid"] => by("name", &array),
        ["interaction"] => match t.get("materials").and_then(|m| m.get_ref().as_array()) {
            Some(a) if a.len() == 2 && a.iter().all(|v| v.get_ref().as_str().is_some()) => {
                let n: Vec<&str> = a.iter().filter_map(|v| v.get_ref().as_str()).collect();
                format!("interaction [\"{}\", \"{}\"]", n[0], n[1])
            }
            _ => format!("[[interaction]] #{}", i + 1),
        },
        ["solid", "law"] => {
            let solid = parent.and_then(|p| peek(p, "name")).unwrap_or_default();
            match peek(t, "name") {
                Some(n) => format!("solid \"{solid}\" law \"{n}\""),
                None => format!("solid \"{solid}\" [[solid.law]] #{}", i + 1),
            }
        }
        ["thermal", "material"] => by("material", &array),
        ["thermal", "imposed"] | ["thermal", "flux"] => by("group", &array),
        ["stage"] => by("name", "stage"),
        ["wall"] => by("name", "wall"),
        ["stage", sub] => {
            let stage = match parent.and_then(|p| peek(p, "name")) {
                Some(n) => format!("stage \"{n}\""),
                None => {
                    let k = path.iter().find_map(|s| match s {
                        Seg::Index(k) => Some(*k),
                        Seg::Key(_) => None,
                    });
                    format!("[[stage]] #{}", k.unwrap_or(0) + 1)
                }
            };
            let named = if matches!(*sub, "group" | "wall") {
                peek(t, "name").map(|n| format!("{sub} \"{n}\""))
            } else {
                // an imposed temperature's entry names a group or a wall
                peek(t, "group")
                    .map(|n| format!("{sub} \"{n}\""))
                    .or_else(|| peek(t, "wall").map(|n| format!("{sub} wall \"{n}\"")))
            };
            match named {
                Some(what) => format!("{stage} {what}"),
                None => format!("{stage} [[stage.{sub}]] #{}", i + 1),
            }
        }
        ["thermal", "solid"] => by("solid", &array),
        _ => format!("[[{array}]] #{}", i + 1),
    }
}

/// What lies at a span of the file.
pub(crate) enum Node<'a> {
    /// A key (the last segment of the path), with its value.
    Key(&'a Spanned<DeValue<'a>>),
    /// A value.
    Value(&'a Spanned<DeValue<'a>>),
}

impl<'a> Node<'a> {
    /// The value of the node (a key's value, for a key).
    pub fn value(&self) -> &'a Spanned<DeValue<'a>> {
        match self {
            Node::Key(v) | Node::Value(v) => v,
        }
    }
}

/// The node at `span`, and its path: the outermost value of exactly that
/// span (an array of tables and its first entry share the first header),
/// else the innermost key or value that holds its start.
pub(crate) fn node_at<'a>(
    root: &'a DeTable<'a>,
    span: &Range<usize>,
) -> Option<(Vec<Seg>, Node<'a>)> {
    let mut path = Vec::new();
    in_table(root, span, &mut path)
}

fn contains(span: &Range<usize>, at: usize) -> bool {
    span.start <= at && at < span.end
}

fn in_table<'a>(
    t: &'a DeTable<'a>,
    span: &Range<usize>,
    path: &mut Vec<Seg>,
) -> Option<(Vec<Seg>, Node<'a>)> {
    for (k, v) in t {
        path.push(Seg::Key(k.get_ref().to_string()));
        if contains(&k.span(), span.start) {
            return Some((path.clone(), Node::Key(v)));
        }
        if let Some(found) = in_value(v, span, path) {
            return Some(found);
        }
        path.pop();
    }
    None
}

fn in_value<'a>(
    v: &'a Spanned<DeValue<'a>>,
    span: &Range<usize>,
    path: &mut Vec<Seg>,
) -> Option<(Vec<Seg>, Node<'a>)> {
    if v.span() == *span {
        return Some((path.clone(), Node::Value(v)));
    }
    let inner = match v.get_ref() {
        DeValue::Table(t) => in_table(t, span, path),
        DeValue::Array(a) => a.iter().enumerate().find_map(|(i, e)| {
            path.push(Seg::Index(i));
            let found = in_value(e, span, path);
            path.pop();
            found
        }),
        _ => None,
    };
    inner.or_else(|| contains(&v.span(), span.start).then(|| (path.clone(), Node::Value(v))))
}

/// The type of a value as messages name it: "a string", "an inline table", …
/// (`text` tells a header table from an inline one, and an array of tables
/// from an inline array).
pub(crate) fn type_name(v: &Spanned<DeValue>, text: &str) -> &'static str {
    let starts = |v: &Spanned<DeValue>, c: char| {
        text.get(v.span().start..).is_some_and(|s| s.starts_with(c))
    };
    match v.get_ref() {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a date-time",
        DeValue::Table(_) if starts(v, '{') => "an inline table",
        DeValue::Table(_) => "a table",
        DeValue::Array(a)
            if !a.is_empty() && a.iter().all(|e| e.get_ref().is_table() && starts(e, '[')) =>
        {
            "an array of tables"
        }
        DeValue::Array(_) => "an array",
    }
}

/// Whether `v` is a table or an array of tables written with headers (not inline).
pub(crate) fn is_header_item(v: &Spanned<DeValue>, text: &str) -> bool {
    matches!(type_name(v, text), "a table" | "an array of tables")
}
