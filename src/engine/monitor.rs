//! What a run reports while it goes.

/// What a run tells its caller while it goes: the command line draws a
/// progress bar and prints the units' warnings on stderr.
pub trait Monitor: Send {
    /// The run starts at step `first` of `expected` (when the stop
    /// conditions fix it).
    fn start(&mut self, _expected: Option<u64>, _first: u64) {}
    /// About every 100 steps: the step, the simulated time (in `time_unit`)
    /// and the particle-steps per second so far.
    fn progress(&mut self, _step: u64, _time: f64, _time_unit: &str, _rate: f64) {}
    /// A unit's warning (the thermal unit's first oscillating step, …).
    fn warning(&mut self, _text: &str) {}
    /// A line about a longer task's progress (a study's runs).
    fn note(&mut self, _text: &str) {}
    /// The steps are over (done, failed or interrupted).
    fn finish(&mut self) {}
}

/// A [`Monitor`] that shows nothing.
pub struct Silent;

impl Monitor for Silent {}
