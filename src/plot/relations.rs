//! The micro–macro relations of `src/bulk/relations.toml` as one figure
//! (docs/calibration.md): E d̄^(D−2)/K and ν against k_s/k_n for the four
//! reference packings, and the conductivity factor k/k_p against the joints
//! per particle.

use std::path::Path;

use crate::bulk::Relations;

use super::chart::{Line, color, draw_lines};
use super::error::PlotError;
use super::render::{register_font, render_with};

/// Three panels side by side.
const SIZE: (u32, u32) = (1800, 600);

/// Draws the relations of `table` to the PNG file `path`.
pub fn draw(table: &Relations, path: &Path) -> Result<(), PlotError> {
    register_font()?;
    let lines = |f: &dyn Fn(&crate::bulk::PackingRelation) -> Vec<(f64, f64)>| -> Vec<Line> {
        table
            .packing
            .iter()
            .enumerate()
            .map(|(k, p)| Line {
                label: p.packing.describe().to_string(),
                color: color(k),
                points: f(p),
            })
            .collect()
    };
    let modulus = lines(&|p| {
        p.point
            .iter()
            .map(|q| (q.stiffness_ratio, q.modulus_factor))
            .collect()
    });
    let poisson = lines(&|p| {
        p.point
            .iter()
            .map(|q| (q.stiffness_ratio, q.poisson_ratio))
            .collect()
    });
    let conduction = lines(&|p| {
        p.conduction
            .iter()
            .map(|c| (c.coordination, c.conductivity_factor))
            .collect()
    });
    render_with(SIZE, path, |area| {
        let panels = area.split_evenly((1, 3));
        draw_lines(
            &panels[0],
            "Young's modulus",
            "k_s/k_n",
            "E d^(D-2)/K",
            &modulus,
            &[0.0],
        )?;
        draw_lines(
            &panels[1],
            "Poisson's ratio",
            "k_s/k_n",
            "ν",
            &poisson,
            &[0.0],
        )?;
        draw_lines(
            &panels[2],
            "Conductivity (joint tolerance varied)",
            "joints per particle z",
            "k/k_p",
            &conduction,
            &[0.0],
        )
    })
    .map_err(|e| e.at(path))
}
