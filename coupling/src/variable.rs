//! Variable descriptions of a co-simulation unit (FMI 2.0 §2.2.7).

/// FMI 2.0 causality of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    Local,
}

impl Causality {
    /// The attribute value in a modelDescription.xml.
    pub fn as_fmi(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

/// One scalar variable; per-particle fields are contiguous blocks of value
/// references with structured names `T[1]`, `T[2]`, …
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    pub unit: String,
    pub description: String,
}

impl Variable {
    /// The block of variables `name[1]`…`name[count]` starting at `first_reference`.
    pub fn block(
        name: &str,
        first_reference: u32,
        count: usize,
        causality: Causality,
        unit: &str,
    ) -> Vec<Variable> {
        (0..count)
            .map(|k| Variable {
                name: format!("{name}[{}]", k + 1),
                value_reference: first_reference + k as u32,
                causality,
                unit: unit.to_string(),
                description: String::new(),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_has_structured_names_and_contiguous_references() {
        let b = Variable::block("T", 100, 3, Causality::Output, "K");
        assert_eq!(b[0].name, "T[1]");
        assert_eq!(b[2].name, "T[3]");
        assert_eq!(b[2].value_reference, 102);
        assert_eq!(b[1].causality.as_fmi(), "output");
    }
}
