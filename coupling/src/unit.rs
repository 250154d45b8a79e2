//! The co-simulation unit interface (FMI 2.0 co-simulation, §4) and the life
//! cycle state machine every unit uses to check the order of calls.
//!
//! The states follow the co-simulation state machine of FMI 2.0 §4.2.4, reduced
//! to what an in-process unit needs: `Instantiated` (after fmi2Instantiate),
//! `InitializationMode`, `StepMode` (the standard's "slaveInitialized":
//! stepComplete / stepInProgress) and `Terminated`. Reset, free, the stepFailed /
//! error states and asynchronous steps are not modelled here.

pub use crate::pair_view::PairView;
pub use crate::references::{ReferenceBlock, ReferenceTable, contiguous};
use crate::variable::{Causality, Variable, Variables};
use std::fmt;
use thiserror::Error;

/// One state of the co-simulation life cycle (FMI 2.0 §4.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepMode,
    Terminated,
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::StepMode => "StepMode",
            State::Terminated => "Terminated",
        })
    }
}

/// A call of the unit interface, named by its FMI 2.0 function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    GetReal,
    SetReal,
    DoStep,
    Terminate,
}

impl Call {
    /// Every call, in life-cycle order.
    pub const ALL: [Call; 7] = [
        Call::SetupExperiment,
        Call::EnterInitializationMode,
        Call::ExitInitializationMode,
        Call::GetReal,
        Call::SetReal,
        Call::DoStep,
        Call::Terminate,
    ];

    /// The FMI 2.0 function name.
    pub fn fmi_name(self) -> &'static str {
        match self {
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::GetReal => "fmi2GetReal",
            Call::SetReal => "fmi2SetReal",
            Call::DoStep => "fmi2DoStep",
            Call::Terminate => "fmi2Terminate",
        }
    }
}

impl fmt::Display for Call {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.fmi_name())
    }
}

/// Why a unit refused a call.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum UnitError {
    #[error("{call} is not allowed in state {state}")]
    OutOfOrder { call: Call, state: State },
    #[error("unknown value reference {0}")]
    UnknownReference(u32),
    #[error(
        "{name} (value reference {reference}) is {} and cannot be set{}",
        causality.as_fmi(),
        if *causality == Causality::Parameter { " after initialisation" } else { "" }
    )]
    NotSettable {
        name: String,
        reference: u32,
        causality: Causality,
    },
    #[error("{call}: {references} value references but {values} values")]
    LengthMismatch {
        call: Call,
        references: usize,
        values: usize,
    },
    #[error("step failed: {0}")]
    StepFailed(String),
    /// A state could not be saved or restored ([`Unit::save_state`]): the
    /// unit refused it.
    #[error("unit state: {0}")]
    State(String),
    /// A state could not be encoded or decoded (its format).
    #[error("unit state: {0}")]
    StateFormat(#[from] crate::state::StateError),
}

/// The life-cycle state of one unit; [`LifeCycle::advance`] refuses a call the
/// current state does not allow and applies the transition otherwise.
///
/// | call                     | allowed in                                  | next state           |
/// |--------------------------|---------------------------------------------|----------------------|
/// | setup_experiment         | Instantiated                                | (unchanged)          |
/// | enter_initialization_mode| Instantiated                                | InitializationMode   |
/// | exit_initialization_mode | InitializationMode                          | StepMode             |
/// | set_real                 | Instantiated, InitializationMode, StepMode  | (unchanged)          |
/// | get_real                 | InitializationMode, StepMode, Terminated    | (unchanged)          |
/// | do_step                  | StepMode                                    | (unchanged)          |
/// | terminate                | StepMode                                    | Terminated           |
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct LifeCycle {
    state: State,
}

impl Default for LifeCycle {
    fn default() -> Self {
        Self::new()
    }
}

impl LifeCycle {
    /// A freshly instantiated unit.
    pub fn new() -> Self {
        LifeCycle {
            state: State::Instantiated,
        }
    }

    pub fn state(&self) -> State {
        self.state
    }

    /// The state after `call`, or `None` when the current state refuses it.
    pub fn next(&self, call: Call) -> Option<State> {
        use State::*;
        match (call, self.state) {
            (Call::SetupExperiment, Instantiated) => Some(Instantiated),
            (Call::EnterInitializationMode, Instantiated) => Some(InitializationMode),
            (Call::ExitInitializationMode, InitializationMode) => Some(StepMode),
            (Call::SetReal, s @ (Instantiated | InitializationMode | StepMode)) => Some(s),
            (Call::GetReal, s @ (InitializationMode | StepMode | Terminated)) => Some(s),
            (Call::DoStep, StepMode) => Some(StepMode),
            (Call::Terminate, StepMode) => Some(Terminated),
            _ => None,
        }
    }

    /// Checks that `call` is allowed now, without changing the state (for a unit
    /// that has fallible work to do before committing the transition).
    pub fn check(&self, call: Call) -> Result<(), UnitError> {
        self.next(call).map(|_| ()).ok_or(UnitError::OutOfOrder {
            call,
            state: self.state,
        })
    }

    /// Checks `call` and applies its transition.
    pub fn advance(&mut self, call: Call) -> Result<(), UnitError> {
        let next = self.next(call).ok_or(UnitError::OutOfOrder {
            call,
            state: self.state,
        })?;
        self.state = next;
        Ok(())
    }

    /// Checks that `variable` may be set now: inputs always (where set_real is
    /// allowed), parameters before step mode only (they are fixed parameters),
    /// outputs and locals never.
    pub fn check_settable(&self, variable: Variable<'_>) -> Result<(), UnitError> {
        let allowed = match variable.causality() {
            Causality::Input => true,
            Causality::Parameter => self.state != State::StepMode,
            Causality::Output | Causality::Local => false,
        };
        if allowed {
            Ok(())
        } else {
            Err(UnitError::NotSettable {
                name: variable.name().into_owned(),
                reference: variable.value_reference(),
                causality: variable.causality(),
            })
        }
    }
}

/// The variable with value reference `reference` ([`Variables::get`], O(log
/// blocks)), or the error naming an unknown one.
pub fn lookup(variables: &Variables, reference: u32) -> Result<Variable<'_>, UnitError> {
    variables
        .get(reference)
        .ok_or(UnitError::UnknownReference(reference))
}

/// Refuses `call` when `references` and `values` differ in length.
pub fn check_lengths(call: Call, references: usize, values: usize) -> Result<(), UnitError> {
    if references == values {
        Ok(())
    } else {
        Err(UnitError::LengthMismatch {
            call,
            references,
            values,
        })
    }
}

/// Relative tolerance on the master's times matching a unit's (and on a
/// communication step being a whole number of a unit's own steps).
pub const STEP_TOLERANCE: f64 = 1e-9;

/// The least number k of sub-steps of h/k that keeps each at most `limit`:
/// k = ⌈h / limit⌉, corrected for round-off to the least k with h/k ≤ limit
/// in floating point (1 when h ≤ limit or the limit is infinite; `u64::MAX`
/// when h / limit ≥ 2⁵²). The rule of both of grit's units: the thermal
/// unit's explicit Euler sub-steps under its explicit limit, and the
/// mechanical unit's sub-steps of a communication step that is not a whole
/// multiple of its step Δt.
pub fn least_sub_steps(step: f64, limit: f64) -> u64 {
    let ratio = step / limit;
    if ratio.is_nan() || ratio <= 1.0 {
        return 1;
    }
    if ratio >= (1u64 << 52) as f64 {
        return u64::MAX;
    }
    let mut k = ratio.ceil() as u64;
    while k > 1 && step / (k - 1) as f64 <= limit {
        k -= 1;
    }
    while step / k as f64 > limit {
        k += 1;
    }
    k
}

/// Refuses a start and stop time that are not an interval (fmi2SetupExperiment).
pub fn check_interval(start_time: f64, stop_time: Option<f64>) -> Result<(), UnitError> {
    if !start_time.is_finite() || stop_time.is_some_and(|s| s.is_nan() || s < start_time) {
        return Err(UnitError::StepFailed(format!(
            "setup experiment: start time {start_time} and stop time {stop_time:?} are not an interval"
        )));
    }
    Ok(())
}

/// Refuses a communication step [current_time, current_time + step] that is
/// not finite and positive, does not start at the unit's `time` (within
/// [`STEP_TOLERANCE`]) or goes past `stop_time` (fmi2DoStep).
pub fn check_step(
    current_time: f64,
    step: f64,
    time: f64,
    stop_time: Option<f64>,
) -> Result<(), UnitError> {
    if !(step.is_finite() && step > 0.0) {
        return Err(UnitError::StepFailed(format!(
            "the communication step h = {step:e} must be finite and > 0"
        )));
    }
    let offset = (current_time - time).abs();
    if offset.is_nan() || offset > STEP_TOLERANCE * time.abs().max(step) {
        return Err(UnitError::StepFailed(format!(
            "the step starts at t = {current_time:e} but the unit is at t = {time:e}"
        )));
    }
    if let Some(stop) = stop_time
        && current_time + step > stop + STEP_TOLERANCE * stop.abs().max(step)
    {
        return Err(UnitError::StepFailed(format!(
            "the step to t = {:e} goes past the stop time {stop:e}",
            current_time + step
        )));
    }
    Ok(())
}

/// A co-simulation unit following the FMI 2.0 co-simulation life cycle
/// (instantiation is the implementing type's constructor). Units check the
/// order of calls with a [`LifeCycle`].
pub trait Unit {
    /// Every variable of the unit, per-particle fields as contiguous blocks of
    /// value references: a table of [`crate::VariableBlock`]s, O(blocks) in
    /// size.
    fn variables(&self) -> &Variables;

    /// fmi2SetupExperiment: the start time and, when defined, the stop time the
    /// master will not step past.
    fn setup_experiment(
        &mut self,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), UnitError>;

    /// fmi2EnterInitializationMode.
    fn enter_initialization_mode(&mut self) -> Result<(), UnitError>;

    /// fmi2ExitInitializationMode.
    fn exit_initialization_mode(&mut self) -> Result<(), UnitError>;

    /// fmi2GetReal: `out[k]` = value of the variable `refs[k]`.
    fn get_real(&self, refs: &[u32], out: &mut [f64]) -> Result<(), UnitError>;

    /// fmi2SetReal: the variable `refs[k]` takes `values[k]`.
    fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), UnitError>;

    /// [`Self::get_real`] of a contiguous block (the master's connections).
    /// Default: `get_real(block.refs(), out)`; a unit overrides it to check
    /// the block once and copy whole segments.
    fn get_real_block(&self, block: ReferenceBlock<'_>, out: &mut [f64]) -> Result<(), UnitError> {
        self.get_real(block.refs(), out)
    }

    /// [`Self::set_real`] of a contiguous block. Default: `set_real(block.refs(), values)`.
    fn set_real_block(
        &mut self,
        block: ReferenceBlock<'_>,
        values: &[f64],
    ) -> Result<(), UnitError> {
        self.set_real(block.refs(), values)
    }

    /// The block when it is a pair list this unit holds as one ([`PairView`]),
    /// checked as [`Self::get_real_block`] checks it: an in-process master
    /// hands it over so, without its f64 values. Default `None`: by values.
    fn get_pair_block(&self, block: ReferenceBlock<'_>) -> Result<Option<PairView<'_>>, UnitError> {
        let _ = block;
        Ok(None)
    }

    /// Sets the block to the values of `pairs` ([`PairView`]), checked as
    /// [`Self::set_real_block`] checks it; `Ok(false)` (the default, and for a
    /// block that is not the unit's pair list): nothing set, the master sets
    /// the values.
    fn set_pair_block(
        &mut self,
        block: ReferenceBlock<'_>,
        pairs: PairView<'_>,
    ) -> Result<bool, UnitError> {
        let _ = (block, pairs);
        Ok(false)
    }

    /// fmi2DoStep: advances the communication step [current_time, current_time + step].
    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), UnitError>;

    /// fmi2Terminate.
    fn terminate(&mut self) -> Result<(), UnitError>;

    /// The warnings the last [`Unit::do_step`] raised, handed over once (a
    /// second call gives none): the step succeeded, but something is not
    /// quite right. An exported unit logs each one with status fmi2Warning
    /// (category `logStatusWarning`) and returns fmi2Warning from that
    /// fmi2DoStep; the master collects them ([`crate::Master::take_warnings`]).
    /// Default: none.
    fn take_warnings(&mut self) -> Vec<String> {
        Vec::new()
    }

    /// The unit's whole dynamic state (life-cycle state, time, solver state,
    /// inputs and outputs) as bytes ([`crate::state::encode`]): what
    /// fmi2GetFMUstate keeps and fmi2SerializeFMUstate hands out. A unit that
    /// cannot says so.
    fn save_state(&self) -> Result<Vec<u8>, UnitError> {
        Err(UnitError::State("this unit cannot save its state".into()))
    }

    /// Returns to a state of [`Unit::save_state`] of a unit built from the same
    /// description; refuses (and changes nothing) when the bytes do not fit it.
    fn restore_state(&mut self, _state: &[u8]) -> Result<(), UnitError> {
        Err(UnitError::State("this unit cannot restore a state".into()))
    }
}

/// Life cycles in each state, for the tests of this crate.
#[cfg(test)]
pub(crate) mod test_states {
    use super::*;

    pub(crate) fn in_state(state: State) -> LifeCycle {
        let mut l = LifeCycle::new();
        let path: &[Call] = match state {
            State::Instantiated => &[],
            State::InitializationMode => &[Call::EnterInitializationMode],
            State::StepMode => &[Call::EnterInitializationMode, Call::ExitInitializationMode],
            State::Terminated => &[
                Call::EnterInitializationMode,
                Call::ExitInitializationMode,
                Call::Terminate,
            ],
        };
        for &c in path {
            l.advance(c).unwrap();
        }
        assert_eq!(l.state(), state);
        l
    }

    pub(crate) const STATES: [State; 4] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepMode,
        State::Terminated,
    ];
}

#[cfg(test)]
mod tests {
    use super::test_states::*;
    use super::*;
    use crate::VariableBlock;

    #[test]
    fn the_normal_life_cycle_is_accepted() {
        let mut l = LifeCycle::new();
        assert_eq!(l.state(), State::Instantiated);
        for (call, state) in [
            (Call::SetReal, State::Instantiated),
            (Call::SetupExperiment, State::Instantiated),
            (Call::EnterInitializationMode, State::InitializationMode),
            (Call::SetReal, State::InitializationMode),
            (Call::GetReal, State::InitializationMode),
            (Call::ExitInitializationMode, State::StepMode),
            (Call::SetReal, State::StepMode),
            (Call::DoStep, State::StepMode),
            (Call::GetReal, State::StepMode),
            (Call::DoStep, State::StepMode),
            (Call::Terminate, State::Terminated),
            (Call::GetReal, State::Terminated),
        ] {
            l.advance(call).unwrap();
            assert_eq!(l.state(), state, "after {call}");
        }
    }

    #[test]
    fn every_illegal_transition_is_refused_with_its_message() {
        let legal = |call: Call, state: State| -> bool {
            use State::*;
            match call {
                Call::SetupExperiment | Call::EnterInitializationMode => state == Instantiated,
                Call::ExitInitializationMode => state == InitializationMode,
                Call::SetReal => state != Terminated,
                Call::GetReal => state != Instantiated,
                Call::DoStep | Call::Terminate => state == StepMode,
            }
        };
        let mut refused = 0;
        for state in STATES {
            for call in Call::ALL {
                let mut l = in_state(state);
                let result = l.advance(call);
                if legal(call, state) {
                    assert!(result.is_ok(), "{call} in {state}");
                    continue;
                }
                refused += 1;
                let e = result.unwrap_err();
                assert_eq!(e, UnitError::OutOfOrder { call, state });
                assert_eq!(
                    e.to_string(),
                    format!("{} is not allowed in state {}", call.fmi_name(), state)
                );
                // a refused call leaves the state as it was, and check agrees
                assert_eq!(l.state(), state);
                assert_eq!(l.check(call), Err(e));
            }
        }
        // 28 (call, state) pairs, 11 of them legal
        assert_eq!(refused, 17);
        assert_eq!(
            in_state(State::StepMode)
                .advance(Call::EnterInitializationMode)
                .unwrap_err()
                .to_string(),
            "fmi2EnterInitializationMode is not allowed in state StepMode"
        );
    }

    #[test]
    fn check_does_not_change_the_state() {
        let l = LifeCycle::new();
        l.check(Call::EnterInitializationMode).unwrap();
        assert_eq!(l.state(), State::Instantiated);
    }

    #[test]
    fn only_inputs_and_early_parameters_are_settable() {
        let table = |causality| -> Variables {
            std::iter::once(crate::VariableBlock::scalar("v", 7, causality, "", "")).collect()
        };
        let tables = [
            Causality::Input,
            Causality::Output,
            Causality::Local,
            Causality::Parameter,
        ]
        .map(table);
        let var = |causality| {
            tables
                .iter()
                .find_map(|t| t.get(7).filter(|v| v.causality() == causality))
                .unwrap()
        };
        for state in [
            State::Instantiated,
            State::InitializationMode,
            State::StepMode,
        ] {
            let l = in_state(state);
            l.check_settable(var(Causality::Input)).unwrap();
            let e = l.check_settable(var(Causality::Output)).unwrap_err();
            assert_eq!(
                e.to_string(),
                "v (value reference 7) is output and cannot be set"
            );
            assert!(l.check_settable(var(Causality::Local)).is_err());
            let parameter = l.check_settable(var(Causality::Parameter));
            assert_eq!(parameter.is_ok(), state != State::StepMode);
        }
        assert_eq!(
            in_state(State::StepMode)
                .check_settable(var(Causality::Parameter))
                .unwrap_err()
                .to_string(),
            "v (value reference 7) is parameter and cannot be set after initialisation"
        );
    }

    #[test]
    fn lookup_finds_by_reference_and_names_unknown_ones() {
        let mut vars = Variables::new();
        vars.push(VariableBlock::array("x", 0, 3, Causality::Output, "m", ""));
        assert_eq!(lookup(&vars, 2).unwrap().name(), "x[3]");
        // a gap in the references
        vars.push(VariableBlock::array("T", 10, 2, Causality::Input, "K", ""));
        assert_eq!(lookup(&vars, 11).unwrap().name(), "T[2]");
        let e = lookup(&vars, 5).unwrap_err();
        assert_eq!(e, UnitError::UnknownReference(5));
        assert_eq!(e.to_string(), "unknown value reference 5");
    }

    #[test]
    fn length_mismatch_is_named() {
        check_lengths(Call::GetReal, 2, 2).unwrap();
        let e = check_lengths(Call::SetReal, 3, 2).unwrap_err();
        assert_eq!(
            e.to_string(),
            "fmi2SetReal: 3 value references but 2 values"
        );
        assert_eq!(
            UnitError::StepFailed("boom".into()).to_string(),
            "step failed: boom"
        );
    }
}
