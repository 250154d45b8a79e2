//! `kind = "series"`: a series the run records (a probe's, as the output
//! file names it: `friction_coefficient`, `broken_bonds`,
//! `temperature_profile`, …; `column` of a wide one, default 1) has gone
//! `above` or `below` a value. Asked at every frame the run writes (`[output]
//! every`): the state in between is that of the last frame.

use grit_mechanical::MechanicalSolver;

use super::{Kind, StopCondition, WhenSpec, decode, encode, optional, required};

pub const KIND: Kind = Kind {
    keyword: "series",
    keys: &[
        required("series"),
        optional("above"),
        optional("below"),
        optional("column"),
    ],
    build: |s: &WhenSpec| {
        let (value, above) = match (s.above, s.below) {
            (Some(a), _) => (a, true),
            (None, b) => (b.expect("above or below, the scene checked"), false),
        };
        Box::new(Series {
            name: s.series.clone().expect("required"),
            column: s.column.unwrap_or(1) as usize - 1,
            value,
            above,
            last: None,
        })
    },
};

struct Series {
    name: String,
    /// 0-based.
    column: usize,
    value: f64,
    above: bool,
    /// The value at the last frame.
    last: Option<f64>,
}

impl Series {
    fn crossed(&self) -> bool {
        self.last.is_some_and(|v| {
            if self.above {
                v > self.value
            } else {
                v < self.value
            }
        })
    }
}

impl StopCondition for Series {
    fn holds(&mut self, _: &MechanicalSolver) -> bool {
        self.crossed()
    }

    fn reason(&self, _: &MechanicalSolver) -> String {
        format!(
            "{}[{}] = {:e} {} {:e}",
            self.name,
            self.column + 1,
            self.last.unwrap_or(f64::NAN),
            if self.above { "above" } else { "below" },
            self.value
        )
    }

    fn series(&self) -> Option<(&str, usize)> {
        Some((&self.name, self.column))
    }

    fn frame(&mut self, values: &[f64]) {
        self.last = values.get(self.column).copied();
    }

    fn save(&self) -> Vec<u8> {
        encode(&self.last)
    }

    fn restore(&mut self, state: &[u8]) -> bool {
        decode(state).map(|l| self.last = l).is_some()
    }
}
