//! The parts of a modelDescription.xml the loader needs, and the file://
//! URI of a resources folder.

use crate::variable::{Causality, Variables};
use std::path::Path;
use thiserror::Error;

/// A modelDescription.xml the loader cannot use.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ReadError {
    #[error("modelDescription.xml does not parse: {0}")]
    Parse(roxmltree::Error),
    #[error("modelDescription.xml: the root element is not fmiModelDescription")]
    NotModelDescription,
    #[error("modelDescription.xml: fmiVersion is {0:?}, grit loads FMI 2.0 units")]
    Version(Option<String>),
    #[error("modelDescription.xml: <{element}> has no {key} (line {line})")]
    MissingAttribute {
        element: String,
        key: String,
        line: u32,
    },
    #[error("modelDescription.xml: no <CoSimulation>: not a co-simulation unit")]
    NotCoSimulation,
    #[error("modelDescription.xml: bad valueReference of {name:?}: {error}")]
    BadReference {
        name: Option<String>,
        error: std::num::ParseIntError,
    },
}

/// What the model description says about the unit.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub model_name: String,
    pub model_identifier: String,
    pub guid: String,
    /// The variables, consecutive elements `name[k]` with contiguous
    /// references merged into blocks ([`Variables::push_scalar`]).
    pub variables: Variables,
}

/// Reads the parts of a modelDescription.xml the loader needs.
pub fn read_model_description(text: &str) -> Result<ModelDescription, ReadError> {
    let doc = roxmltree::Document::parse(text).map_err(ReadError::Parse)?;
    let root = doc.root_element();
    if root.tag_name().name() != "fmiModelDescription" {
        return Err(ReadError::NotModelDescription);
    }
    if root.attribute("fmiVersion") != Some("2.0") {
        return Err(ReadError::Version(
            root.attribute("fmiVersion").map(str::to_string),
        ));
    }
    let attr = |node: roxmltree::Node, key: &str| -> Result<String, ReadError> {
        node.attribute(key)
            .map(str::to_string)
            .ok_or_else(|| ReadError::MissingAttribute {
                element: node.tag_name().name().to_string(),
                key: key.to_string(),
                line: doc.text_pos_at(node.range().start).row,
            })
    };
    let cs = root
        .children()
        .find(|n| n.has_tag_name("CoSimulation"))
        .ok_or(ReadError::NotCoSimulation)?;
    let mut variables = Variables::new();
    if let Some(list) = root.children().find(|n| n.has_tag_name("ModelVariables")) {
        for v in list.children().filter(|n| n.has_tag_name("ScalarVariable")) {
            let reference: u32 =
                attr(v, "valueReference")?
                    .parse()
                    .map_err(|error| ReadError::BadReference {
                        name: v.attribute("name").map(str::to_string),
                        error,
                    })?;
            let causality = match v.attribute("causality").unwrap_or("local") {
                "parameter" => Causality::Parameter,
                "input" => Causality::Input,
                "output" => Causality::Output,
                _ => Causality::Local,
            };
            let real = v.children().find(|n| n.has_tag_name("Real"));
            variables.push_scalar(
                &attr(v, "name")?,
                reference,
                causality,
                real.and_then(|r| r.attribute("unit")).unwrap_or(""),
                v.attribute("description").unwrap_or(""),
            );
        }
    }
    Ok(ModelDescription {
        model_name: attr(root, "modelName")?,
        model_identifier: attr(cs, "modelIdentifier")?,
        guid: attr(root, "guid")?,
        variables,
    })
}

/// `path` as a file:// URI, every byte outside the unreserved set and `/`
/// percent-encoded.
pub fn file_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_encode_what_is_not_plain() {
        assert_eq!(file_uri(Path::new("/tmp/a b/res")), "file:///tmp/a%20b/res");
        assert_eq!(file_uri(Path::new("/x/ü")), "file:///x/%C3%BC");
    }

    #[test]
    fn a_model_description_is_read() {
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="m" guid="{g}">
  <CoSimulation modelIdentifier="grit_m"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="output"><Real unit="s"/></ScalarVariable>
    <ScalarVariable name="T[1]" valueReference="1" causality="input" description="t"><Real unit="K" start="293.15"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;
        let d = read_model_description(xml).unwrap();
        assert_eq!(d.model_identifier, "grit_m");
        assert_eq!(d.guid, "{g}");
        assert_eq!(d.variables.len(), 2);
        let t = d.variables.get(1).unwrap();
        assert_eq!((t.name(), t.causality()), ("T[1]".into(), Causality::Input));
        assert_eq!((t.unit(), t.description()), ("K", "t"));
        let e = read_model_description(&xml.replace("2.0", "3.0"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("grit loads FMI 2.0 units"), "{e}");
        let e = read_model_description(&xml.replace(r#" valueReference="1""#, ""))
            .unwrap_err()
            .to_string();
        assert!(e.contains("has no valueReference (line 6)"), "{e}");
        let e = read_model_description("<a").unwrap_err().to_string();
        assert!(e.contains("does not parse"), "{e}");
    }
}
