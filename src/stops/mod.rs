//! Stop conditions that watch the run (`[[stop.when]]`, docs/scenes.md):
//! the kinetic energy settled, a group force fallen from its peak, a solid
//! split into fragments, a recorded series past a value.
//!
//! A condition is a type implementing [`StopCondition`], registered by
//! keyword, with its scene keys, in [`KINDS`]: a new condition is one file and
//! one line of that table. The scene reads a `[[stop.when]]` table into a
//! [`WhenSpec`] (the keys its kind lists, checked and names resolved);
//! [`Watch`] builds the conditions and asks them after every step (every
//! communication step of a coupled run), combined by `[stop] combine`
//! ("any" or "all"). Their state goes into checkpoints.

mod force_drop;
mod fragments;
mod kinetic;
mod series;

use grit_mechanical::MechanicalSolver;

/// A condition on the state of the run, asked after each step.
pub trait StopCondition: Send {
    /// Whether the condition holds after the step just taken.
    fn holds(&mut self, m: &MechanicalSolver) -> bool;
    /// What holds, for the run's stop reason.
    fn reason(&self, m: &MechanicalSolver) -> String;
    /// The state kept between steps, for a checkpoint.
    fn save(&self) -> Vec<u8>;
    /// Back to a saved state; false when the bytes are not one.
    fn restore(&mut self, state: &[u8]) -> bool;
    /// The recorded series (name, 0-based column) it watches, if it watches
    /// one: the run hands it that column at every frame ([`Self::frame`]).
    fn series(&self) -> Option<(&str, usize)> {
        None
    }
    /// The values of its series at the frame just written.
    fn frame(&mut self, _values: &[f64]) {}
}

/// A key of a kind: its name and whether it must be given.
#[derive(Debug, Clone, Copy)]
pub struct Key {
    pub name: &'static str,
    pub required: bool,
}

const fn required(name: &'static str) -> Key {
    Key {
        name,
        required: true,
    }
}

const fn optional(name: &'static str) -> Key {
    Key {
        name,
        required: false,
    }
}

/// A registered kind of condition.
pub struct Kind {
    pub keyword: &'static str,
    /// Its keys besides `kind` (and `after`, which every kind takes).
    pub keys: &'static [Key],
    pub build: fn(&WhenSpec) -> Box<dyn StopCondition>,
}

/// Every kind of condition, by keyword.
pub const KINDS: &[Kind] = &[
    kinetic::KIND,
    force_drop::KIND,
    fragments::KIND,
    series::KIND,
];

/// The kind of `keyword`.
pub fn find(keyword: &str) -> Option<&'static Kind> {
    KINDS.iter().find(|k| k.keyword == keyword)
}

/// The keywords, quoted, for a message.
pub fn known() -> String {
    KINDS
        .iter()
        .map(|k| format!("\"{}\"", k.keyword))
        .collect::<Vec<_>>()
        .join(", ")
}

/// One `[[stop.when]]` as the scene resolved it: the values its kind takes
/// (the others `None`), in the scene's units, names as indices.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WhenSpec {
    pub kind: &'static str,
    /// Not asked before this time.
    pub after: f64,
    pub below: Option<f64>,
    pub window: Option<f64>,
    pub group: Option<usize>,
    pub axis: Option<usize>,
    pub fraction: Option<f64>,
    pub solid: Option<usize>,
    pub count: Option<u64>,
    pub min_particles: Option<u64>,
    pub series: Option<String>,
    pub above: Option<f64>,
    /// 1-based.
    pub column: Option<u64>,
}

/// How the conditions of `[[stop.when]]` combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Combine {
    /// The run stops when one holds.
    #[default]
    Any,
    /// When all hold at once.
    All,
}

/// The conditions of a run.
pub struct Watch {
    conditions: Vec<(f64, Box<dyn StopCondition>)>,
    combine: Combine,
    /// Per condition, the index of its series among the recorded ones.
    series: Vec<Option<usize>>,
    /// Per condition, whether it held at the last check (reused).
    held: Vec<bool>,
}

/// A `"series"` condition names a series the run does not record, or a
/// column beyond its width.
#[derive(Debug, thiserror::Error)]
#[error(
    "[[stop.when]] #{entry} key 'series': '{name}' column {column} is not a recorded series of this run (its series and widths: {known})"
)]
pub struct UnknownSeries {
    pub entry: usize,
    pub name: String,
    pub column: usize,
    pub known: String,
}

impl Watch {
    pub fn new(specs: &[WhenSpec], combine: Combine) -> Self {
        let conditions = specs
            .iter()
            .map(|s| {
                let kind = find(s.kind).expect("a kind the scene checked");
                (s.after, (kind.build)(s))
            })
            .collect();
        Watch {
            conditions,
            combine,
            series: vec![None; specs.len()],
            held: vec![false; specs.len()],
        }
    }

    /// The same conditions with their `after` counted from `start` (a
    /// stage's start), not from the run's.
    pub fn starting_at(mut self, start: f64) -> Self {
        for (after, _) in &mut self.conditions {
            *after += start;
        }
        self
    }

    /// Finds each watched series among the run's (names and widths, in
    /// the order of its frames' series).
    pub fn bind(&mut self, recorded: &[(String, usize)]) -> Result<(), UnknownSeries> {
        for (k, (_, c)) in self.conditions.iter().enumerate() {
            let Some((name, column)) = c.series() else {
                continue;
            };
            let found = recorded.iter().position(|(n, w)| n == name && column < *w);
            if found.is_none() {
                return Err(UnknownSeries {
                    entry: k + 1,
                    name: name.to_string(),
                    column: column + 1,
                    known: recorded
                        .iter()
                        .map(|(n, w)| format!("{n} ({w})"))
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            }
            self.series[k] = found;
        }
        Ok(())
    }

    /// Hands the conditions that watch a series its values at this frame.
    pub fn frame(&mut self, series: &[Vec<f64>]) {
        for ((_, c), s) in self.conditions.iter_mut().zip(&self.series) {
            if let Some(s) = s {
                c.frame(&series[*s]);
            }
        }
    }

    pub fn is_empty(&self) -> bool {
        self.conditions.is_empty()
    }

    /// Asks every condition (each keeps its state up to date, whether or not
    /// the others hold); the reason when they stop the run.
    pub fn check(&mut self, m: &MechanicalSolver) -> Option<String> {
        if self.conditions.is_empty() {
            return None;
        }
        for ((after, c), held) in self.conditions.iter_mut().zip(&mut self.held) {
            *held = m.time() >= *after && c.holds(m);
        }
        let stop = match self.combine {
            Combine::Any => self.held.iter().any(|&h| h),
            Combine::All => self.held.iter().all(|&h| h),
        };
        stop.then(|| {
            let reasons: Vec<String> = self
                .conditions
                .iter()
                .zip(&self.held)
                .filter(|(_, h)| **h)
                .map(|((_, c), _)| c.reason(m))
                .collect();
            reasons.join(" and ")
        })
    }

    pub fn save(&self) -> Vec<Vec<u8>> {
        self.conditions.iter().map(|(_, c)| c.save()).collect()
    }

    /// Back to the states of [`Self::save`]; false when they do not fit.
    pub fn restore(&mut self, states: &[Vec<u8>]) -> bool {
        states.len() == self.conditions.len()
            && self
                .conditions
                .iter_mut()
                .zip(states)
                .all(|((_, c), s)| c.restore(s))
    }
}

/// postcard of a condition's state.
fn encode<T: serde::Serialize>(state: &T) -> Vec<u8> {
    postcard::to_allocvec(state).expect("a condition's state encodes")
}

fn decode<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Option<T> {
    postcard::from_bytes(bytes).ok()
}
