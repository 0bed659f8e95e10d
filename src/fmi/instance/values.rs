//! Get and set: values read and written through the variable table, each value reference
//! looked up by base type, every argument of a set call checked before any is set.

use super::{allowed, error, type_slot, Api, CallResult, Failure, Instance, State, Status};
use crate::fmi::model::Model;
use crate::num::Num;
use crate::variables::{Access, BaseType, Causality, Variability, Variable};

impl<M: Model> Instance<M> {
    #[inline]
    pub(super) fn index(&self, function: &str, t: BaseType, vr: u32) -> Result<usize, Failure> {
        match self.lookup[type_slot(t)].get(vr as usize) {
            Some(Some(i)) => Ok(*i as usize),
            _ => Err(self.bad_reference(function, t, vr)),
        }
    }

    /// The message for a value reference that is not one of base type t.
    #[cold]
    #[inline(never)]
    fn bad_reference(&self, function: &str, t: BaseType, vr: u32) -> Failure {
        let other = M::variables().iter().find(|v| v.vr == vr);
        // What the call reads or writes: FMI 3.0 names it in the function (fmi3GetInt8, ...).
        let wanted = match self.api() {
            Api::Fmi2 => format!("{t:?}"),
            Api::Fmi3 => function.get(7..).unwrap_or("").to_string(),
        };
        error(match other {
            Some(v) => format!(
                "{function}: value reference {vr} is the {} '{}', not a {wanted}",
                self.type_name(v),
                v.name
            ),
            None => format!("{function}: unknown value reference {vr}"),
        })
    }

    /// A variable's type as this FMI version declares it.
    pub(super) fn type_name(&self, v: &Variable<M>) -> &'static str {
        match (self.api(), v.base_type(), v.access.enumeration().is_some()) {
            (Api::Fmi2, BaseType::Real, _) => "Real",
            (Api::Fmi2, BaseType::Integer, _) => "Integer",
            (_, BaseType::Boolean, _) => "Boolean",
            (Api::Fmi3, BaseType::Real, _) => "Float64",
            (Api::Fmi3, BaseType::Integer, true) => "Enumeration (Int64)",
            (Api::Fmi3, BaseType::Integer, false) => "Int32",
        }
    }

    pub(super) fn prepare_read(&mut self, function: &str) -> CallResult {
        self.now
            .model
            .update()
            .map_err(|e| error(format!("{function}: {e}")))?;
        if let Some(w) = self.now.model.take_warning() {
            self.log(Status::Warning, &format!("{function}: {w}"));
        }
        Ok(())
    }

    /// Where values may be read: FMI 3.0 also reads the start values in Instantiated.
    #[inline]
    pub(super) fn get_mask(&self) -> u8 {
        match self.api() {
            Api::Fmi2 => allowed::GET,
            Api::Fmi3 => allowed::GET | State::Instantiated as u8,
        }
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        self.get(vrs, out, "fmi2GetReal", BaseType::Real, |a, m| {
            a.real().map(|(g, _)| g(m))
        })
    }

    /// fmi2GetInteger (Integers and switches).
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        self.get(vrs, out, "fmi2GetInteger", BaseType::Integer, |a, m| {
            a.integer().map(|(g, _)| g(m))
        })
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        self.get(vrs, out, "fmi2GetBoolean", BaseType::Boolean, |a, m| {
            a.boolean().map(|(g, _)| g(m) as i32)
        })
    }

    /// Reads through the table. `read` gives None for an access of another base type, which
    /// the lookup by base type excludes; it is still answered as an error, never a panic.
    pub(super) fn get<T: Copy>(
        &mut self,
        vrs: &[u32],
        out: &mut [T],
        function: &str,
        t: BaseType,
        read: impl Fn(&Access<M>, &M) -> Option<T>,
    ) -> CallResult {
        self.require(function, self.get_mask())?;
        if vrs.is_empty() {
            return Ok(());
        }
        // Every reference is checked before anything is written.
        for &vr in vrs {
            self.index(function, t, vr)?;
        }
        self.prepare_read(function)?;
        let vars = M::variables();
        for (o, &vr) in out.iter_mut().zip(vrs) {
            let v = &vars[self.index(function, t, vr)?];
            *o = read(&v.access, &self.now.model).ok_or_else(|| {
                error(format!(
                    "{function}: '{}' cannot be read as a {t:?} (internal error)",
                    v.name
                ))
            })?;
        }
        Ok(())
    }

    /// Checks that variable `i` may be set now.
    fn check_settable(&self, function: &str, i: usize) -> CallResult {
        let v = &M::variables()[i];
        let before_init = matches!(self.state, State::Instantiated | State::InitializationMode);
        let settable_now = match (v.causality, v.variability) {
            (Causality::Input, _) => true,
            // Tunable: between steps, or in Event Mode (not while the importer integrates).
            (Causality::Parameter, Variability::Tunable) => self.state != State::ContinuousTimeMode,
            (Causality::Parameter, _) => before_init,
            _ => false,
        };
        if settable_now {
            return Ok(());
        }
        Err(error(match v.causality {
            Causality::Output => format!("{function}: '{}' is an output and cannot be set", v.name),
            Causality::CalculatedParameter => {
                format!("{function}: '{}' is a calculated parameter and cannot be set", v.name)
            }
            Causality::Local => format!(
                "{function}: '{}' is a local variable (a continuous state, a state derivative or an event indicator) and cannot be set (fmi2SetContinuousStates sets the states)",
                v.name
            ),
            Causality::Parameter if v.variability == Variability::Tunable => format!(
                "{function}: '{}' is a tunable parameter and can be set in Event Mode, not in Continuous-Time Mode",
                v.name
            ),
            _ => format!(
                "{function}: '{}' is a fixed parameter and can only be set before fmi2ExitInitializationMode",
                v.name
            ),
        }))
    }

    /// Checks every (value reference, value) pair of a set call before any is set, so that a
    /// refused call changes nothing; then sets them. `setter` gives the variable's setter (None
    /// for an access of another base type, which the lookup excludes, or a read-only one),
    /// `convert` turns the C value into its argument. No allocation: lookups are O(1).
    #[allow(clippy::too_many_arguments)]
    fn set_checked<T: Copy, S>(
        &mut self,
        function: &str,
        t: BaseType,
        vrs: &[u32],
        values: &[T],
        check: impl Fn(&Variable<M>, T) -> Result<(), String>,
        setter: impl Fn(&Access<M>) -> Option<fn(&mut M, S)>,
        convert: impl Fn(T) -> S,
    ) -> CallResult {
        self.require(function, allowed::SET)?;
        let vars = M::variables();
        for (&vr, &x) in vrs.iter().zip(values) {
            let i = self.index(function, t, vr)?;
            self.check_settable(function, i)?;
            if setter(&vars[i].access).is_none() {
                return Err(error(format!(
                    "{function}: '{}' cannot be set as a {t:?} (internal error)",
                    vars[i].name
                )));
            }
            check(&vars[i], x).map_err(|e| error(format!("{function}: {e}")))?;
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            let i = self.index(function, t, vr)?;
            if let Some(set) = setter(&vars[i].access) {
                set(&mut self.now.model, convert(x));
            }
        }
        Ok(())
    }

    /// fmi2SetReal: non-finite values are refused.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        self.set_real_named("fmi2SetReal", vrs, values)
    }

    /// Sets Reals (fmi2SetReal, fmi3SetFloat64).
    pub(super) fn set_real_named(
        &mut self,
        function: &str,
        vrs: &[u32],
        values: &[f64],
    ) -> CallResult {
        self.set_checked(
            function,
            BaseType::Real,
            vrs,
            values,
            |v, x| {
                if x.is_finite() {
                    Ok(())
                } else {
                    Err(format!("{} = {} is not finite", v.name, Num(x)))
                }
            },
            |a| a.real().and_then(|(_, s)| s),
            |x| x,
        )
    }

    /// fmi2SetInteger (Integers and switches): a value that is none of a switch's items is
    /// refused with the items it may take.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.set_integer_checked("fmi2SetInteger", vrs, values, i64::from)
    }

    /// Sets integers given as any integer type (`wide` widens them): a value outside the
    /// variable's 32-bit range or none of a switch's items is refused.
    pub(super) fn set_integer_checked<T: Copy>(
        &mut self,
        function: &str,
        vrs: &[u32],
        values: &[T],
        wide: impl Fn(T) -> i64,
    ) -> CallResult {
        self.set_checked(
            function,
            BaseType::Integer,
            vrs,
            values,
            |v, x| {
                let x = wide(x);
                let Ok(n) = i32::try_from(x) else {
                    return Err(format!(
                        "{} = {x} is out of the range of a 32-bit integer",
                        v.name
                    ));
                };
                match v.access.enumeration() {
                    Some(e) if !e.contains(n) => Err(format!(
                        "{} = {x} is not one of {}",
                        v.name,
                        e.value_names()
                    )),
                    _ => Ok(()),
                }
            },
            |a| a.integer().and_then(|(_, s)| s),
            // Checked above to fit.
            |x| wide(x) as i32,
        )
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.set_boolean_checked("fmi2SetBoolean", vrs, values, |x| x != 0)
    }

    /// Sets Booleans given as any type (`truth` reads them).
    pub(super) fn set_boolean_checked<T: Copy>(
        &mut self,
        function: &str,
        vrs: &[u32],
        values: &[T],
        truth: impl Fn(T) -> bool,
    ) -> CallResult {
        self.set_checked(
            function,
            BaseType::Boolean,
            vrs,
            values,
            |_, _| Ok(()),
            |a| a.boolean().and_then(|(_, s)| s),
            truth,
        )
    }
}
