//! A setting applied to the scene's TOML document, written as the setting's
//! scene file and checked as `grit run` would build it.

use toml_edit::DocumentMut;

use std::path::PathBuf;

use super::error::StudyError;
use super::knob::{Knob, KnobError, Setting};
use crate::engine::prepare;
use crate::scene;

/// A setting checked and ready to run.
pub struct Planned {
    pub label: String,
    pub setting: Setting,
    pub is_reference: bool,
    pub scene_file: PathBuf,
    pub nc: PathBuf,
    pub json: PathBuf,
}

/// The base document and what every setting changes in it.
pub struct Edit<'a> {
    pub doc: &'a DocumentMut,
    pub knobs: &'a [Knob],
    /// The base scene's title, kept when the file has none (the default title
    /// would be the setting file's name).
    pub title: &'a str,
    pub end_time: Option<f64>,
}

impl Edit<'_> {
    /// The scene text of `setting`.
    fn text(&self, setting: &Setting, only: Option<usize>) -> Result<String, KnobError> {
        let mut d = self.doc.clone();
        if d.get("title").is_none() {
            d["title"] = toml_edit::value(self.title);
        }
        for (i, (k, v)) in self.knobs.iter().zip(&setting.0).enumerate() {
            if only.is_none_or(|o| o == i) {
                k.apply(&mut d, v)?;
            }
        }
        if let Some(t) = self.end_time
            && let Some(stop) = d.get_mut("stop").and_then(|s| s.as_table_like_mut())
        {
            stop.remove("steps");
            stop.insert("end_time", toml_edit::value(t));
        }
        Ok(d.to_string())
    }

    /// Writes the setting's scene file and builds it as `grit run` would;
    /// a refusal names the `--vary` argument(s) responsible.
    pub fn check(&self, p: &Planned) -> Result<(), StudyError> {
        let text = self.text(&p.setting, None)?;
        std::fs::write(&p.scene_file, &text).map_err(|source| StudyError::WriteScene {
            path: p.scene_file.clone(),
            source,
        })?;
        let Err(e) = prepare(&p.scene_file) else {
            return Ok(());
        };
        let name = p.scene_file.display().to_string();
        // which knob is refused on its own
        let alone: Vec<String> = (0..self.knobs.len())
            .filter(|&i| {
                self.text(&p.setting, Some(i)).is_ok_and(|t| {
                    scene::parse(&t, &name).map_or(true, |s| {
                        grit_mechanical::MechanicalSolver::new(&s.setup).is_err()
                    })
                })
            })
            .map(|i| {
                format!(
                    "--vary {} (value {})",
                    self.knobs[i].arg, p.setting.0[i].text
                )
            })
            .collect();
        let who = if alone.is_empty() {
            format!(
                "the setting {} ({})",
                p.label,
                self.knobs
                    .iter()
                    .zip(&p.setting.0)
                    .map(|(k, v)| format!("--vary {} value {}", k.arg, v.text))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        } else {
            alone.join(", ")
        };
        Err(StudyError::Refused {
            who,
            source: Box::new(e),
        })
    }
}
