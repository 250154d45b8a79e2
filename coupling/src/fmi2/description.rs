//! The modelDescription.xml (FMI 2.0 §2.2) of a unit exported as a
//! co-simulation FMU, generated from the unit's [`Variables`] (one
//! `ScalarVariable` per scalar of each block).
//!
//! Every variable is a `Real` scalar. Causality and variability follow the
//! life cycle of [`crate::LifeCycle`]: parameters are `fixed` (settable before
//! step mode only, `initial="exact"`), inputs, outputs and locals are
//! `continuous`; inputs and parameters carry a `start` value, outputs and locals
//! are calculated (no `start`). Every output is listed in
//! `ModelStructure/Outputs` and `ModelStructure/InitialUnknowns` (1-based
//! indices into `ModelVariables`, ascending), and every unit string is declared
//! in `UnitDefinitions`: what `fmpy validate` checks.
//!
//! One pass over the variables appends to a single pre-sized `String`
//! (units can have 10⁵ variables); names, repeats and units are checked per
//! block.

use crate::variable::{Causality, Variables, split_index};
use std::collections::{BTreeMap, BTreeSet, HashSet};
use std::fmt::Write;
use thiserror::Error;

/// A modelDescription.xml that `fmpy validate` would refuse, refused here.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelDescriptionError {
    #[error("modelName is empty")]
    NoModelName,
    #[error("guid is empty")]
    NoGuid,
    #[error("modelIdentifier '{0}' is not a C identifier")]
    Identifier(String),
    #[error("the unit has no variables (ModelVariables needs one)")]
    NoVariables,
    #[error("DefaultExperiment {name} = {value} is not finite")]
    DefaultExperiment { name: &'static str, value: f64 },
    #[error("variable name '{name}' (value reference {reference}) is not a legal structured name")]
    IllegalName { name: String, reference: u32 },
    #[error("variable name '{0}' appears twice")]
    Repeated(String),
    /// `causality` is "input" or "parameter".
    #[error("{causality} {name} (value reference {reference}) has no start value")]
    NoStart {
        causality: &'static str,
        name: String,
        reference: u32,
    },
    #[error(
        "{causality} {name} (value reference {reference}) has the start value {value}, which is not finite"
    )]
    StartNotFinite {
        causality: &'static str,
        name: String,
        reference: u32,
        value: f64,
    },
}

/// The model-level attributes of a modelDescription.xml.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelInfo {
    /// `modelName`.
    pub model_name: String,
    /// `CoSimulation/@modelIdentifier`: a C identifier, also the name of the
    /// shared library in the FMU (`binaries/linux64/<modelIdentifier>.so`).
    pub model_identifier: String,
    /// `guid`: fmi2Instantiate refuses any other fmuGUID.
    pub guid: String,
    /// `description` (left out when empty).
    pub description: String,
    /// `generationTool` (left out when empty).
    pub generation_tool: String,
    /// `DefaultExperiment/@stepSize`: the preferred communication step.
    pub default_step: Option<f64>,
    /// `DefaultExperiment/@stopTime`.
    pub default_stop: Option<f64>,
}

/// The log categories the exported functions use (name, description), declared
/// in `LogCategories`.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    (
        "logStatusWarning",
        "fmi2DoStep returned fmi2Warning: the step succeeded but is not quite right (always logged)",
    ),
    (
        "logStatusError",
        "Calls that returned fmi2Error (always logged)",
    ),
    (
        "logStatusFatal",
        "Calls that returned fmi2Fatal: a panic in the unit (always logged)",
    ),
    ("logAll", "Every call, with its arguments (debug logging)"),
];

/// The modelDescription.xml of a unit with `variables`; `start(vr)` gives the
/// start value of the input or parameter with value reference `vr` (the
/// unit's own initial value: FMPy does not apply the XML start values unless
/// asked).
///
/// Refused: an empty modelName or guid, a modelIdentifier that is not a C
/// identifier, no variables, a variable name that is not a legal structured
/// name (FMI 2.0 §2.2.9) or appears twice, an input or parameter without a
/// finite start value.
pub fn model_description(
    info: &ModelInfo,
    variables: &Variables,
    start: &dyn Fn(u32) -> Option<f64>,
) -> Result<String, ModelDescriptionError> {
    check_info(info, variables)?;
    let units = declared_units(variables)?;
    let mut xml = String::with_capacity(1024 + 200 * variables.len());
    push_header(&mut xml, info, &units);
    let outputs = push_variables(&mut xml, variables, start)?;
    push_structure(&mut xml, &outputs);
    Ok(xml)
}

/// The model-level refusals: names, identifier, no variables, the default experiment.
fn check_info(info: &ModelInfo, variables: &Variables) -> Result<(), ModelDescriptionError> {
    if info.model_name.is_empty() {
        return Err(ModelDescriptionError::NoModelName);
    }
    if info.guid.is_empty() {
        return Err(ModelDescriptionError::NoGuid);
    }
    if !is_c_identifier(&info.model_identifier) {
        return Err(ModelDescriptionError::Identifier(
            info.model_identifier.clone(),
        ));
    }
    if variables.is_empty() {
        return Err(ModelDescriptionError::NoVariables);
    }
    for (name, value) in [
        ("stepSize", info.default_step),
        ("stopTime", info.default_stop),
    ] {
        if let Some(v) = value
            && !v.is_finite()
        {
            return Err(ModelDescriptionError::DefaultExperiment { name, value: v });
        }
    }
    Ok(())
}

/// The units the variables use (each once), after refusing an illegal or
/// repeated name (the first in declaration order). Per block: `name[k]` is
/// legal when `name[1]` is, and the index ranges of one name must not overlap.
fn declared_units(variables: &Variables) -> Result<BTreeSet<&str>, ModelDescriptionError> {
    let mut seen = SeenNames::default();
    let mut units = BTreeSet::new();
    for b in variables.blocks() {
        let first = b.scalar_name(0);
        if !is_structured_name(&first) {
            return Err(ModelDescriptionError::IllegalName {
                name: first.into_owned(),
                reference: b.first_reference,
            });
        }
        let repeated = match (b.first_index, split_index(&b.name)) {
            (Some(i), _) => seen
                .range(&b.name, i, i + (b.count - 1))
                .map(|k| format!("{}[{k}]", b.name)),
            (None, Some((base, k))) => seen.range(base, k, k).map(|_| b.name.clone()),
            (None, None) => (!seen.plain.insert(&b.name)).then(|| b.name.clone()),
        };
        if let Some(name) = repeated {
            return Err(ModelDescriptionError::Repeated(name));
        }
        if !b.unit.is_empty() {
            units.insert(b.unit.as_str());
        }
    }
    Ok(units)
}

/// The names declared so far: plain names, and the index ranges of each
/// array name (disjoint).
#[derive(Default)]
struct SeenNames<'a> {
    plain: HashSet<&'a str>,
    /// (name, first index) → last index.
    ranges: BTreeMap<(&'a str, u32), u32>,
}

impl<'a> SeenNames<'a> {
    /// The first index of `name[lo..=hi]` declared already; records the range
    /// when there is none.
    fn range(&mut self, name: &'a str, lo: u32, hi: u32) -> Option<u32> {
        if let Some((&(n, _), &last)) = self.ranges.range(..=(name, lo)).next_back()
            && n == name
            && last >= lo
        {
            return Some(lo);
        }
        if let Some((&(_, first), _)) = self.ranges.range((name, lo)..=(name, hi)).next() {
            return Some(first);
        }
        self.ranges.insert((name, lo), hi);
        None
    }
}

/// From the XML declaration to `DefaultExperiment`.
fn push_header(xml: &mut String, info: &ModelInfo, units: &BTreeSet<&str>) {
    xml.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    xml.push_str("<fmiModelDescription\n  fmiVersion=\"2.0\"\n  modelName=\"");
    escape_into(xml, &info.model_name);
    xml.push_str("\"\n  guid=\"");
    escape_into(xml, &info.guid);
    xml.push('"');
    if !info.description.is_empty() {
        xml.push_str("\n  description=\"");
        escape_into(xml, &info.description);
        xml.push('"');
    }
    if !info.generation_tool.is_empty() {
        xml.push_str("\n  generationTool=\"");
        escape_into(xml, &info.generation_tool);
        xml.push('"');
    }
    xml.push_str("\n  variableNamingConvention=\"structured\"\n  numberOfEventIndicators=\"0\">\n");

    xml.push_str("  <CoSimulation\n    modelIdentifier=\"");
    escape_into(xml, &info.model_identifier);
    xml.push_str(
        "\"\n    canHandleVariableCommunicationStepSize=\"true\"\
         \n    canBeInstantiatedOnlyOncePerProcess=\"false\"\
         \n    canNotUseMemoryManagementFunctions=\"true\"\
         \n    canGetAndSetFMUstate=\"true\"\
         \n    canSerializeFMUstate=\"true\"\
         \n    providesDirectionalDerivative=\"false\"/>\n",
    );

    if !units.is_empty() {
        xml.push_str("  <UnitDefinitions>\n");
        for unit in units {
            xml.push_str("    <Unit name=\"");
            escape_into(xml, unit);
            xml.push_str("\"/>\n");
        }
        xml.push_str("  </UnitDefinitions>\n");
    }

    xml.push_str("  <LogCategories>\n");
    for (name, description) in LOG_CATEGORIES {
        let _ = writeln!(
            xml,
            "    <Category name=\"{name}\" description=\"{description}\"/>"
        );
    }
    xml.push_str("  </LogCategories>\n");

    if info.default_step.is_some() || info.default_stop.is_some() {
        xml.push_str("  <DefaultExperiment");
        if let Some(stop) = info.default_stop {
            xml.push_str(" stopTime=\"");
            push_double(xml, stop);
            xml.push('"');
        }
        if let Some(step) = info.default_step {
            xml.push_str(" stepSize=\"");
            push_double(xml, step);
            xml.push('"');
        }
        xml.push_str("/>\n");
    }
}

/// `ModelVariables`; returns the 1-based indices of the outputs.
fn push_variables(
    xml: &mut String,
    variables: &Variables,
    start: &dyn Fn(u32) -> Option<f64>,
) -> Result<Vec<usize>, ModelDescriptionError> {
    xml.push_str("  <ModelVariables>\n");
    let mut outputs = Vec::new();
    let mut k = 0;
    for b in variables.blocks() {
        let (variability, initial) = match b.causality {
            Causality::Parameter => ("fixed", Some("exact")),
            Causality::Input | Causality::Output | Causality::Local => ("continuous", None),
        };
        // what every scalar of the block shares, escaped once
        let mut name = String::new();
        escape_into(&mut name, &b.name);
        let mut description = String::new();
        escape_into(&mut description, &b.description);
        let mut unit = String::new();
        escape_into(&mut unit, &b.unit);
        for offset in 0..b.count {
            let reference = b.first_reference + offset;
            k += 1;
            xml.push_str("    <ScalarVariable name=\"");
            xml.push_str(&name);
            if let Some(first) = b.first_index {
                let _ = write!(xml, "[{}]", first + offset);
            }
            let _ = write!(
                xml,
                "\" valueReference=\"{reference}\" causality=\"{}\" variability=\"{variability}\"",
                b.causality.as_fmi(),
            );
            if let Some(initial) = initial {
                let _ = write!(xml, " initial=\"{initial}\"");
            }
            if !description.is_empty() {
                xml.push_str(" description=\"");
                xml.push_str(&description);
                xml.push('"');
            }
            xml.push_str(">\n      <Real");
            if !unit.is_empty() {
                xml.push_str(" unit=\"");
                xml.push_str(&unit);
                xml.push('"');
            }
            match b.causality {
                Causality::Input | Causality::Parameter => {
                    let name = || b.scalar_name(offset).into_owned();
                    let value = start(reference).ok_or_else(|| ModelDescriptionError::NoStart {
                        causality: b.causality.as_fmi(),
                        name: name(),
                        reference,
                    })?;
                    if !value.is_finite() {
                        return Err(ModelDescriptionError::StartNotFinite {
                            causality: b.causality.as_fmi(),
                            name: name(),
                            reference,
                            value,
                        });
                    }
                    xml.push_str(" start=\"");
                    push_double(xml, value);
                    xml.push('"');
                }
                Causality::Output => outputs.push(k),
                Causality::Local => {}
            }
            xml.push_str("/>\n    </ScalarVariable>\n");
        }
    }
    xml.push_str("  </ModelVariables>\n");
    Ok(outputs)
}

/// `ModelStructure`: every output in `Outputs` and `InitialUnknowns`.
fn push_structure(xml: &mut String, outputs: &[usize]) {
    if outputs.is_empty() {
        xml.push_str("  <ModelStructure/>\n");
    } else {
        xml.push_str("  <ModelStructure>\n");
        for list in ["Outputs", "InitialUnknowns"] {
            let _ = writeln!(xml, "    <{list}>");
            for index in outputs {
                let _ = writeln!(xml, "      <Unknown index=\"{index}\"/>");
            }
            let _ = writeln!(xml, "    </{list}>");
        }
        xml.push_str("  </ModelStructure>\n");
    }
    xml.push_str("</fmiModelDescription>\n");
}

/// Appends `s` escaped for an XML attribute value: `& < > " '` as entities,
/// tab / newline / carriage return as character references (attribute value
/// normalisation would turn them into spaces), the other C0 controls, which XML
/// 1.0 forbids, as U+FFFD.
pub fn escape_into(out: &mut String, s: &str) {
    let special = |c: char| matches!(c, '&' | '<' | '>' | '"' | '\'') || (c as u32) < 0x20;
    if !s.contains(special) {
        out.push_str(s);
        return;
    }
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' => out.push_str("&#9;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            c if (c as u32) < 0x20 => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
}

/// Appends a finite f64 as an `xs:double` that reads back to the same value
/// (Rust's shortest round-trip form: `1.0`, `0.25`, `1e-7`, `1.5e20`).
fn push_double(out: &mut String, value: f64) {
    let _ = write!(out, "{value:?}");
}

/// `[A-Za-z_][A-Za-z0-9_]*`.
fn is_c_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// A legal name under `variableNamingConvention="structured"` (FMI 2.0 §2.2.9):
/// `B-name [arrayIndices] {"." B-name [arrayIndices]}` with `B-name` a C-like
/// identifier or a quoted `'Q-name'`, `arrayIndices` = `[1]`, `[2,3]` (unsigned
/// integers), or `der(name)` / `der(name,order)` of such a name.
pub fn is_structured_name(name: &str) -> bool {
    if let Some(inner) = name.strip_prefix("der(").and_then(|r| r.strip_suffix(')')) {
        let (base, order) = match inner.rsplit_once(',') {
            Some((base, order)) => (base, Some(order)),
            None => (inner, None),
        };
        return is_identifier_path(base) && order.is_none_or(is_unsigned);
    }
    is_identifier_path(name)
}

fn is_unsigned(s: &str) -> bool {
    !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit())
}

/// `B-name [arrayIndices] {"." B-name [arrayIndices]}`.
fn is_identifier_path(s: &str) -> bool {
    let bytes = s.as_bytes();
    let mut i = 0;
    loop {
        // B-name
        match bytes.get(i) {
            Some(b'\'') => {
                // Q-name: at least one character, no unescaped quote
                let start = i + 1;
                i = start;
                while i < bytes.len() && bytes[i] != b'\'' {
                    if bytes[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
                if i >= bytes.len() || i == start {
                    return false;
                }
                i += 1;
            }
            Some(c) if c.is_ascii_alphabetic() || *c == b'_' => {
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                    i += 1;
                }
            }
            _ => return false,
        }
        // [arrayIndices]
        if bytes.get(i) == Some(&b'[') {
            let Some(close) = s[i..].find(']') else {
                return false;
            };
            if !s[i + 1..i + close].split(',').all(is_unsigned) {
                return false;
            }
            i += close + 1;
        }
        match bytes.get(i) {
            None => return true,
            Some(b'.') => i += 1,
            Some(_) => return false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn structured_names() {
        for good in [
            "x",
            "T[1]",
            "_a1.b[2,3].c",
            "a.'q name'.b",
            "der(x)",
            "der(a.b[1],2)",
        ] {
            assert!(is_structured_name(good), "{good}");
        }
        for bad in [
            "", "1x", "x y", "T[]", "T[a]", "T[1", "a..b", "a.", "''", "der(x,)", "x-y",
        ] {
            assert!(!is_structured_name(bad), "{bad}");
        }
    }

    #[test]
    fn escaping_and_doubles() {
        let mut s = String::new();
        escape_into(&mut s, "a&b<c>d\"e'f\tg\nh\u{1}");
        assert_eq!(s, "a&amp;b&lt;c&gt;d&quot;e&apos;f&#9;g&#10;h\u{FFFD}");
        for (v, text) in [
            (1.0, "1.0"),
            (0.25, "0.25"),
            (1e-7, "1e-7"),
            (-3.5e20, "-3.5e20"),
        ] {
            let mut s = String::new();
            push_double(&mut s, v);
            assert_eq!(s, text);
            assert_eq!(s.parse::<f64>().unwrap(), v);
        }
        assert!(is_c_identifier("grit_thermal2"));
        assert!(!is_c_identifier("2grit") && !is_c_identifier("a-b") && !is_c_identifier(""));
    }
}
