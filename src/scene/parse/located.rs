//! The refusals of the TOML reader and of serde, located like every other:
//! the file, the line, the table's label and the key, with today's messages
//! (the "did you mean" hint for an unknown key, the type found for a wrong
//! one).

use toml::de::DeTable;

use super::hints::expected_one_of;
use super::homes::elsewhere;
use super::index::{Cx, Index, Node, Seg, is_header_item, node_at, path_name, type_name};
use super::values::Expected;
use crate::scene::error::SceneError;

/// A TOML syntax error, with the text it is about when short.
pub(crate) fn syntax_error(cx: &Cx, text: &str, e: &toml::de::Error) -> SceneError {
    let line = e.span().map_or(1, |s| cx.lines.line(s.start));
    let mut message = format!("TOML syntax error: {}", e.message().trim());
    if let Some(s) = e.span()
        && s.end > s.start
        && s.end - s.start <= 60
        && let Some(snippet) = text.get(s.clone())
    {
        message.push_str(&format!(" (`{}`)", snippet.trim()));
    }
    cx.err(line, "", "", message)
}

/// What toml itself refuses in a value that its parser took (numbers out of
/// range): refused as the syntax errors they are.
const OVERFLOWS: [&str; 2] = [
    "integer number overflowed",
    "floating-point number overflowed",
];

/// A refusal of the deserializer (an unknown key, a value of the wrong type
/// or out of its range), located by its span in the spanned tree `root`.
pub(crate) fn refusal(
    cx: &Cx,
    text: &str,
    root: &DeTable,
    index: &Index,
    e: &toml::de::Error,
) -> SceneError {
    let message = e.message();
    let Some(span) = e.span().filter(|s| s.end > 0) else {
        return cx.err(1, "", "", message);
    };
    if OVERFLOWS.contains(&message) {
        return syntax_error(cx, text, e);
    }
    let line = cx.lines.line(span.start);
    let Some((path, node)) = node_at(root, &span) else {
        return cx.err(line, "", "", message);
    };
    let (context, key) = match index.section_of(&path) {
        Some((info, n)) => (info.label.clone(), path_name(&path[n..])),
        None => (String::new(), path_name(&path)),
    };
    let last = match path.last() {
        Some(Seg::Key(k)) => k.clone(),
        _ => String::new(),
    };
    if let (Some(rest), Node::Key(_)) = (message.strip_prefix("unknown field `"), &node) {
        let allowed: Vec<&str> = rest
            .split_once(", expected")
            .map(|(_, list)| list.split('`').skip(1).step_by(2).collect())
            .unwrap_or_default();
        return cx.err(
            line,
            context,
            key,
            match elsewhere(&last, &allowed) {
                Some(homes) => format!(
                    "unknown key here: it belongs in {homes}; {}",
                    expected_one_of(&last, &allowed)
                ),
                None => format!("unknown key; {}", expected_one_of(&last, &allowed)),
            },
        );
    }
    let Some(expected) = Expected::of_message(message) else {
        return cx.err(line, context, key, message);
    };
    let v = node.value();
    let found = type_name(v, text);
    let scalar = |what: &str| {
        if is_header_item(v, text) {
            format!("expected a value, got {found}")
        } else {
            format!("expected {what}, got {found}")
        }
    };
    let message = match expected {
        Expected::Number => scalar("a number"),
        Expected::Integer => scalar("an integer"),
        Expected::String => scalar("a string"),
        Expected::Boolean => scalar("true or false"),
        Expected::Array => scalar("an array"),
        Expected::Triple => scalar("an array of 3 numbers [x, y, z]"),
        Expected::Table if path.len() == 1 => format!("expected a table [{last}], got {found}"),
        Expected::Table => match path.as_slice() {
            // an entry of an array of tables: named by the array's key alone
            [.., Seg::Key(array), Seg::Index(i)] => {
                let message = format!("expected a table, got {found}");
                return cx.err(line, "", format!("{array}[{i}]"), message);
            }
            _ => format!("expected a table, got {found}"),
        },
        Expected::Tables => {
            let message = format!("expected an array of tables [[{last}]], got {found}");
            return cx.err(line, "", last, message);
        }
    };
    cx.err(line, context, key, message)
}
