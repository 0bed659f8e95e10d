//! The calls only FMI 3.0 has, on the same [`Instance`]: Initialization Mode with the
//! experiment, Step Mode and Event Mode in co-simulation, steps that may end early at an event,
//! the typed accessors (Float64, Int32, Int64 for enumerations, Boolean) and the refusal of the
//! types the model does not have, variable dependencies. Everything else is the shared core's.

use super::{allowed, error, Api, BaseType, CallResult, Failure, Instance, Kind, State};
use crate::fmi::model::Model;

/// The value reference of FMI 3.0's independent variable `time`: the one after the table's
/// highest (as the FMI 3.0 description declares it).
pub fn time_reference<M: Model>() -> u32 {
    M::variables().iter().map(|v| v.vr + 1).max().unwrap_or(0)
}

/// What fmi3DoStep reports besides its status.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepEnd {
    /// eventHandlingNeeded: the step ended at an event the importer should handle in Event Mode.
    pub event_handling_needed: bool,
    /// earlyReturn: the step ended before its end time.
    pub early_return: bool,
    /// lastSuccessfulTime: where the step ended.
    pub last_successful_time: f64,
}

impl<M: Model> Instance<M> {
    /// fmi3EnterInitializationMode: the experiment's times (as fmi2SetupExperiment checks them)
    /// and Initialization Mode in one call; a refusal changes nothing.
    pub fn enter_initialization_mode_at(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        self.setup_experiment(start, stop)?;
        self.enter_initialization_mode()
    }

    /// fmi3EnterStepMode: from Event Mode into Step Mode (co-simulation with eventModeUsed).
    pub fn enter_step_mode(&mut self) -> CallResult {
        let function = "fmi3EnterStepMode";
        self.require_kind(function, Kind::CoSimulation)?;
        self.require(function, allowed::EVENT)?;
        self.enter(State::StepComplete);
        Ok(())
    }

    /// fmi3DoStep: as fmi2DoStep; with earlyReturnAllowed a contact switch inside the step ends
    /// it there (earlyReturn), and with eventModeUsed the importer is asked to handle it.
    pub fn do_step_fmi3(&mut self, current: f64, h: f64) -> Result<StepEnd, Failure> {
        let early = if self.cs.early_return_allowed {
            self.step_to::<true>(current, h)?
        } else {
            self.step_to::<false>(current, h)?
        };
        Ok(StepEnd {
            event_handling_needed: early && self.cs.event_mode_used,
            early_return: early,
            last_successful_time: self.now.time,
        })
    }

    /// Checks nValues against the value references: every variable is a scalar.
    pub fn check_value_count(function: &str, n_vrs: usize, n_values: usize) -> CallResult {
        if n_vrs != n_values {
            return Err(error(format!(
                "{function}: nValues = {n_values}, but the {n_vrs} value references are scalars that take {n_vrs}"
            )));
        }
        Ok(())
    }

    /// fmi3GetFloat64; the independent variable `time` (which FMI 3.0 declares and the table
    /// does not hold) reads the instance's time.
    pub fn get_float64(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        let function = "fmi3GetFloat64";
        let time = self.time_vr;
        if !vrs.contains(&time) {
            return self.get(vrs, out, function, BaseType::Real, |a, m| {
                a.real().map(|(g, _)| g(m))
            });
        }
        self.require(function, self.get_mask())?;
        for &vr in vrs.iter().filter(|&&vr| vr != time) {
            self.index(function, BaseType::Real, vr)?;
        }
        for (k, &vr) in vrs.iter().enumerate() {
            if vr == time {
                out[k] = self.now.time;
            } else {
                self.get(
                    &[vr],
                    &mut out[k..k + 1],
                    function,
                    BaseType::Real,
                    |a, m| a.real().map(|(g, _)| g(m)),
                )?;
            }
        }
        Ok(())
    }

    /// fmi3SetFloat64: `time` cannot be set (FMI 3.0: the importer sets it with fmi3SetTime or
    /// by stepping). In model exchange's Continuous-Time Mode the continuous states may be set
    /// one by one too (FMI 3.0, 3.2.1), as fmi3SetContinuousStates sets them (in Event Mode they
    /// are declared reinit: set only through the state vector's calls).
    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        let function = "fmi3SetFloat64";
        if vrs.contains(&self.time_vr) {
            self.require(function, allowed::SET)?;
            return Err(error(format!(
                "{function}: 'time' is the independent variable and cannot be set (fmi3SetTime or fmi3DoStep advance it)"
            )));
        }
        if self.state == State::ContinuousTimeMode && self.kind == Kind::ModelExchange {
            return self.set_float64_with_states(vrs, values);
        }
        self.set_real_named(function, vrs, values)
    }

    /// fmi3SetFloat64 in Continuous-Time Mode: the states among the references are set through
    /// the state vector after every other value is checked and set (a refusal changes nothing).
    fn set_float64_with_states(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        let function = "fmi3SetFloat64";
        let mut x = vec![0.0; self.states.len()];
        self.now.model.continuous_states(&mut x);
        let (mut others, mut other_values, mut any_state) = (vec![], vec![], false);
        for (&vr, &v) in vrs.iter().zip(values) {
            let i = self.index(function, BaseType::Real, vr)?;
            match self.states.iter().position(|s| s.0 == i) {
                Some(k) => {
                    if !v.is_finite() {
                        return Err(error(format!(
                            "{function}: {} = {} is not finite",
                            M::variables()[i].name,
                            crate::num::Num(v)
                        )));
                    }
                    x[k] = v;
                    any_state = true;
                }
                None => {
                    others.push(vr);
                    other_values.push(v);
                }
            }
        }
        self.set_real_named(function, &others, &other_values)?;
        if any_state {
            self.now.model.set_continuous_states(&x);
        }
        Ok(())
    }

    /// Refuses an integer call for a variable of the other integer type: the switches are
    /// Enumerations (fmi3GetInt64/fmi3SetInt64), the others Int32.
    fn check_integer_type(&self, function: &str, vrs: &[u32], enumeration: bool) -> CallResult {
        for &vr in vrs {
            let i = self.index(function, BaseType::Integer, vr)?;
            let v = &M::variables()[i];
            if v.access.enumeration().is_some() != enumeration {
                return Err(error(format!(
                    "{function}: value reference {vr} is the {} '{}', not an {}",
                    self.type_name(v),
                    v.name,
                    if enumeration { "Int64" } else { "Int32" }
                )));
            }
        }
        Ok(())
    }

    /// fmi3GetInt32 (`enumeration` false) and fmi3GetInt64 (the Enumerations).
    pub fn get_int<T: Copy + From<i32>>(
        &mut self,
        function: &str,
        vrs: &[u32],
        out: &mut [T],
        enumeration: bool,
    ) -> CallResult {
        self.require(function, self.get_mask())?;
        self.check_integer_type(function, vrs, enumeration)?;
        self.get(vrs, out, function, BaseType::Integer, |a, m| {
            a.integer().map(|(g, _)| T::from(g(m)))
        })
    }

    /// fmi3SetInt32 and fmi3SetInt64: a value outside Int32's range or none of a switch's items
    /// is refused.
    pub fn set_int<T: Copy + Into<i64>>(
        &mut self,
        function: &str,
        vrs: &[u32],
        values: &[T],
        enumeration: bool,
    ) -> CallResult {
        self.require(function, allowed::SET)?;
        self.check_integer_type(function, vrs, enumeration)?;
        self.set_integer_checked(function, vrs, values, |x| x.into())
    }

    /// fmi3GetBoolean.
    pub fn get_bool(&mut self, vrs: &[u32], out: &mut [bool]) -> CallResult {
        self.get(vrs, out, "fmi3GetBoolean", BaseType::Boolean, |a, m| {
            a.boolean().map(|(g, _)| g(m))
        })
    }

    /// fmi3SetBoolean.
    pub fn set_bool(&mut self, vrs: &[u32], values: &[bool]) -> CallResult {
        self.set_boolean_checked("fmi3SetBoolean", vrs, values, |x| x)
    }

    /// The getters and setters of types the model has none of (Float32, the other integer
    /// types, String, Binary, Clock): refused, naming what the first reference is.
    pub fn refuse_type(&self, function: &str, vrs: &[u32], set: bool) -> CallResult {
        self.require(function, if set { allowed::SET } else { self.get_mask() })?;
        let Some(&vr) = vrs.first() else {
            return Ok(());
        };
        let wanted = function.get(7..).unwrap_or("");
        Err(error(match M::variables().iter().find(|v| v.vr == vr) {
            Some(v) => format!(
                "{function}: value reference {vr} is the {} '{}', not a {wanted} (the model has no {wanted} variables)",
                self.type_name(v),
                v.name
            ),
            None => format!(
                "{function}: unknown value reference {vr} (the model has no {wanted} variables)"
            ),
        }))
    }

    /// fmi3EnterConfigurationMode, fmi3ExitConfigurationMode: the model has no structural
    /// parameters, and the standard allows these calls only for a model that has them.
    pub fn configuration_mode(&self, function: &str) -> CallResult {
        self.require(function, allowed::ANY)?;
        Err(error(format!(
            "{function}: the model has no structural parameters, so there is no Configuration Mode"
        )))
    }

    /// A function for what the model does not have (clocks, evaluation of discrete states
    /// outside an event iteration): refused with the reason.
    pub fn not_provided(&self, function: &str, what: &str) -> CallResult {
        self.require(function, allowed::ANY)?;
        Err(error(format!("{function}: {what}")))
    }

    /// fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators (any state).
    pub fn counts(&self, function: &str) -> Result<(usize, usize), Failure> {
        self.require(function, allowed::ANY)?;
        Ok((self.states.len(), M::event_indicator_count()))
    }

    /// Checks that a value reference is a declared variable of any type, the independent
    /// variable `time` included (fmi3GetVariableDependencies: it depends on nothing).
    pub fn any_variable(&self, function: &str, vr: u32) -> CallResult {
        if vr == self.time_vr || M::variables().iter().any(|v| v.vr == vr) {
            return Ok(());
        }
        Err(error(format!("{function}: unknown value reference {vr}")))
    }

    /// Whether this is an FMI 3.0 instance (for the boundary's checks).
    pub fn is_fmi3(&self) -> bool {
        self.api() == Api::Fmi3
    }
}
