//! The rover as an FMI model: the glue between FMI values and [`crate::model::Rover`] (the
//! [`Model`] implementation, the FMU state's payload); its variable table, units and
//! enumerations are `table.rs`.

use crate::fmi::model::{EventUpdate, Mode, Model};
use crate::fmi::serial::{Reader, Writer};
use crate::model::exchange::MeRate;
use crate::model::validity::SMALL_ANGLE;
use crate::model::{
    Contact, Outputs, Params, QuietRun, Rover, RoverState, VecU, VecX, NU, NX, QUIET_STEPS,
};
use crate::variables::Causality::{self, CalculatedParameter, Parameter};
use crate::variables::{Access, ModelInfo, Variable};
use std::sync::OnceLock;

mod table;
use table::{ground_rate_of, output_row, EVENT_INDICATORS, IN0, INFO, OUT0, STATES, VARS};

/// The rover behind the FMI layer: the parameters as set, the inputs set before
/// initialisation, and the simulated rover once the parameters were accepted.
#[derive(Clone, Debug)]
pub struct RoverFmu {
    params: Params,
    // Inputs and slopes set before fmi2ExitInitializationMode: present from the start.
    staged_u: VecU,
    staged_ud: VecU,
    rover: Option<Rover>,
    // Before initialisation: the rover must be rebuilt from params and the staged inputs.
    stale: bool,
    initialized: bool,
    // After initialisation: a tunable parameter was set; it acts from the next step.
    pending: bool,
    out: Outputs,
    out_valid: bool,
    // Bilateral contact: whether a negative wheel load was reported in this run.
    warned: bool,
    // Whether an angle beyond the small-angle limit was reported in this run.
    angle_warned: bool,
    // A warning for the FMI logger, taken by the layer after the step.
    warning: Option<String>,
    // The interface and mode (model exchange: inputs are continuous signals between events).
    mode: Mode,
    // Model exchange: the right-hand side kept through Continuous-Time Mode (cleared on every
    // mode change and new rover, as only there may the parameters or contact state change).
    me_rate: MeRate,
}

/// A refused step's message.
#[cold]
#[inline(never)]
fn refused(e: impl std::fmt::Display) -> String {
    e.to_string()
}

impl RoverFmu {
    fn with_params(params: Params) -> Self {
        RoverFmu {
            params,
            staged_u: VecU::zeros(),
            staged_ud: VecU::zeros(),
            rover: None,
            stale: true,
            initialized: false,
            pending: false,
            out: Outputs::default(),
            out_valid: false,
            warned: false,
            angle_warned: false,
            warning: None,
            mode: Mode::CoSimulation,
            me_rate: MeRate::default(),
        }
    }

    /// Bilateral contact: the first wheel load of the run below zero that the outputs show is
    /// reported once (the linear model pulls at the ground there; unilateral contact models it).
    #[cold]
    #[inline(never)]
    fn report_negative_load(&mut self) {
        const WHEELS: [&str; 4] = ["rear-left", "rear-right", "front-left", "front-right"];
        self.warned = true;
        let wheel = self.out.loads.iter().position(|&l| l < 0.0).unwrap_or(0);
        let load = self.out.loads[wheel];
        self.warning = Some(format!(
            "the {} wheel's load is {} N, below zero: the wheel would leave the ground, and the \
             linear (bilateral) model pulls it to the ground instead; contact = unilateral \
             (2) models wheels that push only",
            WHEELS[wheel],
            crate::num::Num(load)
        ));
    }

    /// The first time the roll or pitch angle exceeds [`SMALL_ANGLE`] in a run it is reported
    /// once: the model's small-angle linearisation stops holding there.
    #[cold]
    #[inline(never)]
    fn report_large_angle(&mut self, time: f64, [roll, pitch]: [f64; 2]) {
        use crate::num::Num;
        self.angle_warned = true;
        let (what, name, angle) = if roll.abs() > SMALL_ANGLE {
            ("roll", "theta_x", roll)
        } else {
            ("pitch", "theta_z", pitch)
        };
        self.warning = Some(format!(
            "at t = {} s the {what} angle {name} = {} rad ({} deg) is beyond {} rad: the model \
             is linear in the angles (sin theta = theta, off by 0.7 % at 0.2 rad and more \
             beyond), so its results are approximate from here on; they go on (reported once)",
            Num(time),
            Num(angle),
            Num(angle.to_degrees()),
            Num(SMALL_ANGLE)
        ));
    }

    fn touch(&mut self) {
        if self.initialized {
            self.pending = true;
        } else {
            self.stale = true;
        }
    }

    fn input(&self, i: usize) -> f64 {
        match (&self.rover, self.initialized) {
            (Some(r), true) => r.inputs()[i],
            _ => self.staged_u[i],
        }
    }

    /// The slope of input i in force: what the next step uses (before initialisation, the
    /// slope staged for the first step).
    fn slope(&self, i: usize) -> f64 {
        match (&self.rover, self.initialized) {
            (Some(r), true) => r.input_slopes()[i],
            _ => self.staged_ud[i],
        }
    }

    /// Sets the slope of input i over the coming step: fmi2SetRealInputDerivatives and the
    /// ground rates zdot_* both come here, so whichever was given last holds.
    fn set_slope(&mut self, i: usize, v: f64) {
        if self.initialized {
            if let Some(r) = self.rover.as_mut() {
                match self.mode {
                    Mode::CoSimulation => r.set_input_slope(i, v),
                    // Model exchange: the ground's rate now (what is read depends on it; the
                    // states do not), the contact state frozen between events.
                    Mode::Event => r.me_set_input_rate(i, v, false),
                    Mode::ContinuousTime => r.me_set_input_rate(i, v, true),
                }
            }
            self.out_valid = false;
        } else {
            self.staged_ud[i] = v;
            self.stale = true;
        }
    }

    // Hinted: the setters of the inputs call it, on the master's SetReal path.
    #[inline]
    fn set_input(&mut self, i: usize, v: f64) {
        // The rate kept for model exchange was made for the inputs before.
        self.me_rate.clear();
        if self.initialized {
            if let Some(r) = self.rover.as_mut() {
                match self.mode {
                    Mode::CoSimulation => r.set_input(i, v),
                    Mode::Event => r.me_set_input_at_event(i, v),
                    Mode::ContinuousTime => r.me_set_input(i, v),
                }
            }
            self.out_valid = false;
        } else {
            self.staged_u[i] = v;
            self.stale = true;
        }
    }

    /// The derivatives but for the usual call of [`Model::derivatives`]: in Continuous-Time
    /// Mode through (and making) the rate kept, elsewhere afresh.
    #[inline(never)]
    fn derivatives_made(&mut self, out: &mut [f64]) -> Result<(), String> {
        match &self.rover {
            Some(r) => {
                match <&mut [f64; NX]>::try_from(&mut *out) {
                    Ok(out) if self.mode == Mode::ContinuousTime => {
                        r.me_derivatives_cached(&mut self.me_rate, out)
                    }
                    _ => r.me_derivatives_into(out),
                }
                Ok(())
            }
            None => Err(refused("the model is not initialised")),
        }
    }

    /// A step after a change of tunable parameters: they act from this step on, and invalid
    /// ones refuse the step. A copy keeps the rover as it was if the step itself then fails.
    #[cold]
    #[inline(never)]
    fn step_with_new_params(&mut self, h: f64) -> Result<(), String> {
        let rover = self.rover.as_mut().ok_or("the model is not initialised")?;
        let mut r = rover.clone();
        r.set_params(self.params.clone())
            .map_err(|e| e.to_string())?;
        r.step(h).map_err(|e| e.to_string())?;
        *rover = r;
        self.pending = false;
        self.out_valid = false;
        Ok(())
    }

    fn build(&self) -> Result<Rover, String> {
        let mut r =
            Rover::with_inputs(self.params.clone(), self.staged_u).map_err(|e| e.to_string())?;
        // Finite parameters and inputs whose products overflow (an input of 1e300 m) would
        // start the rover from a state that is not a number.
        if !r.dynamic_state().xi.iter().all(|v| v.is_finite()) {
            return Err(
                "the initial state would not be finite (the inputs' start values are too large \
                 for the parameters)"
                    .into(),
            );
        }
        for i in 0..NU {
            if self.staged_ud[i] != 0.0 {
                r.set_input_slope(i, self.staged_ud[i]);
            }
        }
        Ok(r)
    }

    fn rover(&self) -> Result<&Rover, String> {
        self.rover
            .as_ref()
            .ok_or_else(|| "the model is not initialised".to_string())
    }

    /// Model exchange: continuous state i (0 before initialisation has built the rover).
    fn me_state(&self, i: usize) -> f64 {
        self.rover.as_ref().map_or(0.0, |r| r.me_state()[i])
    }

    /// Model exchange: the derivative of continuous state i.
    fn me_derivative(&self, i: usize) -> f64 {
        self.rover.as_ref().map_or(0.0, |r| r.me_derivatives()[i])
    }

    /// Model exchange: event indicator i, the switching function the contact law watches (N);
    /// 1 (no event) before the rover is built.
    fn event_indicator(&self, i: usize) -> f64 {
        self.rover.as_ref().map_or(1.0, |r| r.event_indicators()[i])
    }

    fn modal_f(&self, i: usize) -> f64 {
        self.rover.as_ref().map_or(0.0, |r| r.modal().f[i])
    }

    fn modal_zeta(&self, i: usize) -> f64 {
        self.rover.as_ref().map_or(0.0, |r| r.modal().zeta[i])
    }
}

fn write_params(out: &mut Vec<u8>, p: &Params) {
    let tmp = RoverFmu::with_params(p.clone());
    for v in VARS.iter().filter(|v| v.causality == Parameter) {
        match v.access {
            Access::Real(get, _) => Writer(out).f64(get(&tmp)),
            Access::Enumeration(_, get, _) | Access::Integer(get, _) => Writer(out).i32(get(&tmp)),
            Access::Boolean(..) => {}
        }
    }
}

fn read_params(r: &mut Reader) -> Result<Params, String> {
    let mut tmp = RoverFmu::with_params(Params::default());
    for v in VARS.iter().filter(|v| v.causality == Parameter) {
        match v.access {
            Access::Real(_, Some(set)) => set(&mut tmp, r.f64()?),
            Access::Enumeration(ty, _, Some(set)) => {
                let x = r.i32()?;
                if !ty.contains(x) {
                    return Err(format!("invalid {} = {x} in the state", v.name));
                }
                set(&mut tmp, x);
            }
            _ => {}
        }
    }
    Ok(tmp.params)
}

fn write_vec<const N: usize>(w: &mut Writer, v: &nalgebra::SVector<f64, N>) {
    for x in v.iter() {
        w.f64(*x);
    }
}

fn read_vec<const N: usize>(r: &mut Reader) -> Result<nalgebra::SVector<f64, N>, String> {
    let mut v = nalgebra::SVector::<f64, N>::zeros();
    for x in v.iter_mut() {
        *x = r.f64()?;
        if !x.is_finite() {
            return Err("non-finite value in the state".into());
        }
    }
    Ok(v)
}

impl Model for RoverFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn parameter_rules() -> Vec<(&'static str, String)> {
        let system = crate::model::validity::SYSTEM_RULES
            .iter()
            .map(|&(name, rule)| (name, format!("{name} {rule}")));
        crate::model::RULES
            .iter()
            .map(|r| (r.name, r.text()))
            .chain(system)
            .collect()
    }

    fn variables() -> &'static [Variable<Self>] {
        &VARS
    }

    fn guid() -> &'static str {
        static GUID: OnceLock<[u8; 38]> = OnceLock::new();
        crate::description::cached_guid::<Self>(&GUID, option_env!("MARSROVER_GUID"))
    }

    fn instantiation_token() -> &'static str {
        static TOKEN: OnceLock<[u8; 38]> = OnceLock::new();
        crate::description::fmi3::cached_token::<Self>(&TOKEN, option_env!("MARSROVER_TOKEN"))
    }

    fn dependencies() -> &'static crate::fmi::dependencies::Dependencies {
        crate::embedded_dependencies!("MARSROVER_DEPENDENCIES")
    }

    fn dependency_probes() -> Vec<Vec<(&'static str, f64)>> {
        // The defaults (full coupling, unilateral contact: the event indicators are its
        // switching functions), then the bilateral variants of both couplings.
        let bilateral = |coupling: f64| vec![("coupling", coupling), ("contact", 1.0)];
        let compliant = |mut v: Vec<(&'static str, f64)>| {
            v.push(("front_mount", 2.0));
            v
        };
        vec![
            vec![],
            compliant(vec![]),
            bilateral(1.0),
            bilateral(2.0),
            compliant(bilateral(1.0)),
            compliant(bilateral(2.0)),
        ]
    }

    fn new() -> Self {
        RoverFmu::with_params(Params::default())
    }

    fn update(&mut self) -> Result<(), String> {
        if !self.initialized && (self.stale || self.rover.is_none()) {
            self.rover = Some(self.build()?);
            self.stale = false;
            self.out_valid = false;
        }
        if !self.out_valid {
            self.out = self.rover()?.outputs();
            self.out_valid = true;
            // Where the loads are computed anyway: the step itself carries no check.
            if !self.warned && self.out.lift_off && self.params.contact == Contact::Bilateral {
                self.report_negative_load();
            }
        }
        Ok(())
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), String> {
        let mut r = self.build()?;
        if self.mode != Mode::CoSimulation {
            // Model exchange starts in Event Mode with its contact state decided.
            r.me_freeze();
        }
        self.rover = Some(r);
        self.me_rate.clear();
        self.stale = false;
        self.initialized = true;
        self.out_valid = false;
        Ok(())
    }

    #[inline]
    fn do_step(&mut self, _current_time: f64, h: f64) -> Result<(), String> {
        if self.pending {
            return self.step_with_new_params(h);
        }
        // The messages are made out of line: the usual step carries none of it.
        match self.rover.as_mut().map(|r| r.step(h)) {
            Some(Ok(())) => {
                self.out_valid = false;
                Ok(())
            }
            Some(Err(e)) => Err(refused(e)),
            None => Err(refused("the model is not initialised")),
        }
    }

    fn do_step_until_event(&mut self, current_time: f64, h: f64) -> Result<f64, String> {
        if self.pending {
            // A tunable parameter set since the last step: the step applies it first, with
            // nothing ending it early (the rare path).
            // (Not through do_step: its one caller keeps it inlined into the layer's step.)
            let _ = current_time;
            return self.step_with_new_params(h).map(|()| h);
        }
        match self.rover.as_mut().map(|r| r.step_until_switch(h)) {
            Some(Ok(reached)) => {
                self.out_valid = false;
                Ok(reached)
            }
            Some(Err(e)) => Err(refused(e)),
            None => Err(refused("the model is not initialised")),
        }
    }

    #[inline]
    fn take_warning(&mut self) -> Option<String> {
        self.warning.take()
    }

    #[inline]
    fn watch(&mut self, time: f64) {
        if let (false, Some(r)) = (self.angle_warned, &self.rover) {
            let [roll, pitch] = r.angles();
            if roll.abs() > SMALL_ANGLE || pitch.abs() > SMALL_ANGLE {
                self.report_large_angle(time, [roll, pitch]);
            }
        }
    }

    fn input_derivative_exists(&self, var: usize) -> Result<(), String> {
        if let Some(i) = ground_rate_of(var) {
            let z = VARS[IN0 + i].name;
            return Err(format!(
                "'{}' is itself the slope of {z} (set it with fmi2SetReal, or give the slope of \
                 {z} here): the model uses no second derivative of the ground",
                VARS[var].name
            ));
        }
        var.checked_sub(IN0)
            .filter(|&i| i < NU)
            .map(|_| ())
            .ok_or_else(|| format!("'{}' is not an input", VARS[var].name))
    }

    fn set_input_derivative(&mut self, var: usize, value: f64) -> Result<(), String> {
        self.input_derivative_exists(var)?;
        if self.initialized && self.rover.is_none() {
            return Err("the model is not initialised".into());
        }
        self.set_slope(var - IN0, value);
        Ok(())
    }

    fn output_derivative_exists(&self, var: usize) -> Result<(), String> {
        output_row(var).map(|_| ())
    }

    fn output_derivative(&mut self, var: usize) -> Result<f64, String> {
        let row = output_row(var)?;
        Ok(self.rover()?.output_rates()[row])
    }

    fn partial_derivative(&mut self, unknown: usize, known: usize) -> Result<f64, String> {
        let state = |i: usize| STATES.iter().position(|s| s.0 == VARS[i].name);
        let derivative = STATES.iter().position(|s| s.1 == VARS[unknown].name);
        if VARS[unknown].causality == CalculatedParameter {
            return Ok(0.0); // the modes depend on neither inputs nor states
        }
        if let Some(j) = state(known) {
            // x = s + B1 u: the outputs move with the states through cx; the derivatives by A.
            let r = self.rover()?;
            if let Some(row) = derivative {
                return Ok(r.me_jacobian().0[(row, j)]);
            }
            let row = unknown
                .checked_sub(OUT0)
                .filter(|&r| r < crate::model::system::NY)
                .ok_or_else(|| format!("'{}' is not a Real output", VARS[unknown].name))?;
            return Ok(r.system_now().out.cx[(row, j)]);
        }
        // A ground rate is the slope of its wheel input: its column is that of u'.
        let rate = ground_rate_of(known);
        let col = rate
            .or_else(|| known.checked_sub(IN0).filter(|&i| i < NU))
            .ok_or("known is not an input")?;
        if let Some(row) = derivative {
            // The states' rates take no input rate.
            let b = self.rover()?.me_jacobian().1;
            return Ok(if rate.is_some() { 0.0 } else { b[(row, col)] });
        }
        let row = unknown
            .checked_sub(OUT0)
            .filter(|&r| r < crate::model::system::NY);
        let row = row.ok_or_else(|| format!("'{}' is not a Real output", VARS[unknown].name))?;
        let sys = self.rover()?.system_now();
        if rate.is_some() {
            // The outputs take u' through dd alone, in initialisation and after it.
            return Ok(sys.out.dd[(row, col)]);
        }
        let d = if self.initialized {
            sys.feedthrough()
        } else {
            sys.initial_feedthrough()
        };
        Ok(d[(row, col)])
    }

    fn states() -> &'static [(&'static str, &'static str)] {
        &STATES
    }

    fn event_indicator_count() -> usize {
        crate::model::exchange::NZ
    }

    fn event_indicator_variables() -> &'static [&'static str] {
        &EVENT_INDICATORS
    }

    fn set_mode(&mut self, mode: Mode) {
        self.mode = mode;
        self.me_rate.clear();
    }

    fn set_time(&mut self, _t: f64) {
        // Time-invariant: the equations do not depend on the time.
    }

    fn continuous_states(&self, out: &mut [f64]) {
        match &self.rover {
            Some(r) => out.copy_from_slice(r.me_state().as_slice()),
            None => out.fill(0.0),
        }
    }

    #[inline(always)]
    fn set_continuous_states(&mut self, x: &[f64]) {
        if let Some(r) = self.rover.as_mut() {
            r.set_me_state_from(x);
            self.out_valid = false;
        }
    }

    #[inline(always)]
    fn derivatives(&mut self, out: &mut [f64]) -> Result<(), String> {
        // The integrator's usual call: the rate kept since the last clear (only Continuous-Time
        // Mode makes it; every mode change and input set clears it).
        if let (Some(r), true, Ok(out)) = (
            &self.rover,
            self.me_rate.is_ready(),
            <&mut [f64; NX]>::try_from(&mut *out),
        ) {
            r.me_derivatives_ready(&mut self.me_rate, out);
            return Ok(());
        }
        self.derivatives_made(out)
    }

    fn event_indicators(&mut self, out: &mut [f64]) -> Result<(), String> {
        out.copy_from_slice(&self.rover()?.event_indicators());
        Ok(())
    }

    fn nominals(&self, out: &mut [f64]) {
        out.copy_from_slice(&crate::model::exchange::NOMINALS);
    }

    fn event_update(&mut self) -> Result<EventUpdate, String> {
        self.me_rate.clear();
        let rover = self.rover.as_mut().ok_or("the model is not initialised")?;
        let before = rover.me_state_held();
        if self.pending {
            // Tunable parameters set in Event Mode act from here on (x kept, so s may move).
            let mut r = rover.clone();
            r.set_params(self.params.clone())
                .map_err(|e| e.to_string())?;
            *rover = r;
            self.pending = false;
        }
        rover.me_freeze();
        let states_changed = before != rover.me_state();
        self.out_valid = false;
        Ok(EventUpdate {
            states_changed,
            next_time: None,
        })
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        write_params(out, &self.params);
        let mut w = Writer(out);
        w.u8(self.initialized as u8);
        w.u8(self.pending as u8);
        // Which warnings were given: bit 0 a negative wheel load, bit 1 a large angle.
        w.u8(self.warned as u8 | (self.angle_warned as u8) << 1);
        write_vec(&mut w, &self.staged_u);
        write_vec(&mut w, &self.staged_ud);
        match (&self.rover, self.initialized) {
            (Some(r), true) => {
                w.u8(1);
                let s = r.dynamic_state();
                write_vec(&mut w, &s.xi);
                write_vec(&mut w, &s.u);
                write_vec(&mut w, &s.ud);
                for g in s.ud_given {
                    w.u8(g as u8);
                }
                write_vec(&mut w, &s.u_cp);
                w.u8(s.mask_end.unwrap_or(u8::MAX));
                write_vec(&mut w, &s.quiet.xi);
                w.f64(s.quiet.left);
                w.i32(s.quiet.steps as i32);
                write_params(out, r.params());
            }
            _ => w.u8(0),
        }
    }

    fn deserialize(bytes: &[u8]) -> Result<Self, String> {
        let mut r = Reader::new(bytes);
        let params = read_params(&mut r)?;
        let mut m = RoverFmu::with_params(params);
        m.initialized = r.bool()?;
        m.pending = r.bool()?;
        let warned = r.u8()?;
        if warned > 3 {
            return Err(format!("invalid warning flags {warned}"));
        }
        (m.warned, m.angle_warned) = (warned & 1 != 0, warned & 2 != 0);
        m.staged_u = read_vec(&mut r)?;
        m.staged_ud = read_vec(&mut r)?;
        let has_rover = r.bool()?;
        // serialize writes the rover exactly when initialised: an uninitialised state with one
        // would restore outputs that its own serialization then drops.
        if has_rover && !m.initialized {
            return Err("an uninitialised state with a rover".into());
        }
        if has_rover {
            let xi: VecX = read_vec::<NX>(&mut r)?;
            let u = read_vec(&mut r)?;
            let ud = read_vec(&mut r)?;
            let mut ud_given = [false; NU];
            for g in ud_given.iter_mut() {
                *g = r.bool()?;
            }
            let u_cp = read_vec(&mut r)?;
            let mask_end = match r.u8()? {
                u8::MAX => None,
                m if m <= crate::model::support::ALL => Some(m),
                m => return Err(format!("invalid contact state {m} in the state")),
            };
            let (xi_q, left, steps) = (read_vec(&mut r)?, r.f64()?, r.i32()?);
            // A proof covers at most QUIET_MAX seconds and QUIET_STEPS steps.
            let max = crate::model::contact::QUIET_MAX;
            if !(left >= 0.0 && left <= max && (0..=QUIET_STEPS as i32).contains(&steps)) {
                return Err("invalid quiet stretch in the state".into());
            }
            let quiet = QuietRun {
                xi: xi_q,
                left,
                steps: steps as u32,
            };
            let active = read_params(&mut r)?;
            let rover = Rover::from_state(
                active,
                RoverState {
                    xi,
                    u,
                    ud,
                    ud_given,
                    u_cp,
                    mask_end,
                    quiet,
                },
            )
            .map_err(|e| format!("invalid parameters in the state: {e}"))?;
            m.rover = Some(rover);
            m.stale = false;
        }
        if m.initialized && m.rover.is_none() {
            return Err("an initialised state without its rover".into());
        }
        r.finish()?;
        Ok(m)
    }
}

/// The causality of the variable named `name`, if there is one (for tests and tools).
pub fn causality_of(name: &str) -> Option<Causality> {
    VARS.iter().find(|v| v.name == name).map(|v| v.causality)
}

#[cfg(test)]
mod tests {
    use super::table::{EV0, N_VARS, N_ZD, ZD0};
    use super::*;

    #[test]
    fn table_layout_matches_the_index_constants() {
        assert_eq!(VARS[IN0].name, "z_rl");
        assert_eq!(VARS[OUT0].name, "y");
        assert_eq!(VARS[OUT0 + 9].name, "y_a");
        assert_eq!(VARS[OUT0 + 17].name, "N_fr");
        assert_eq!(VARS[EV0].name, "switch_spring_rl");
        assert_eq!(VARS[N_VARS - 1].name, "switch_load_f");
        for i in 0..N_ZD {
            // zdot_rl..zdot_fr beside z_rl..z_fr, same unit over time.
            assert_eq!(
                VARS[ZD0 + i].name,
                format!("zdot_{}", &VARS[IN0 + i].name[2..])
            );
            assert_eq!(VARS[ZD0 + i].unit, Some("m/s"));
        }
        for (i, v) in VARS.iter().enumerate() {
            assert_eq!(v.vr as usize, i, "{}", v.name);
        }
        let mut names: Vec<&str> = VARS.iter().map(|v| v.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), VARS.len());
    }

    #[test]
    fn event_indicator_variables_read_the_switching_functions() {
        assert_eq!(EVENT_INDICATORS.len(), RoverFmu::event_indicator_count());
        for contact in [Contact::Bilateral, Contact::Unilateral] {
            let mut m = RoverFmu::new();
            m.params.contact = contact;
            // Displaced and at rest (every wheel still on the ground): no damper force, so each
            // support's spring load and total load are its wheel loads, which the outputs
            // compute apart.
            set(&mut m, "y_0", 0.002);
            set(&mut m, "theta_z_0", 0.001);
            m.exit_initialization(0.0).unwrap();
            let mut z = [0.0; crate::model::exchange::NZ];
            m.event_indicators(&mut z).unwrap();
            for (name, want) in EVENT_INDICATORS.iter().zip(z) {
                assert_eq!(get(&mut m, name).to_bits(), want.to_bits(), "{name}");
            }
            assert!(m.out.contact.iter().all(|&c| c));
            let loads = [
                get(&mut m, "N_rl"),
                get(&mut m, "N_rr"),
                get(&mut m, "N_fl") + get(&mut m, "N_fr"),
            ];
            for (s, load) in loads.into_iter().enumerate() {
                for k in 0..2 {
                    let want = if contact == Contact::Bilateral {
                        1.0
                    } else {
                        load
                    };
                    let g = z[2 * s + k];
                    assert!(
                        (g - want).abs() <= 1e-9 * want.abs(),
                        "{contact:?} {s} {k}: {g} {want}"
                    );
                }
            }
        }
    }

    /// Sets a Real through its table row, as fmi2SetReal does.
    fn set(m: &mut RoverFmu, name: &str, v: f64) {
        let var = VARS.iter().find(|v| v.name == name).unwrap();
        (var.access.real().unwrap().1.unwrap())(m, v);
    }

    fn get(m: &mut RoverFmu, name: &str) -> f64 {
        m.update().unwrap();
        let var = VARS.iter().find(|v| v.name == name).unwrap();
        (var.access.real().unwrap().0)(m)
    }

    fn slope_call(m: &mut RoverFmu, wheel: usize, v: f64) {
        m.set_input_derivative(IN0 + wheel, v).unwrap();
    }

    /// Every Real output after a step of h from a rover set up by `calls`, and z_fl at the end
    /// (the input extrapolated by the slope the step used).
    fn after_step(calls: impl Fn(&mut RoverFmu)) -> (Vec<f64>, f64) {
        let mut m = RoverFmu::new();
        m.exit_initialization(0.0).unwrap();
        m.do_step(0.0, 0.01).unwrap();
        calls(&mut m);
        m.do_step(0.01, 0.01).unwrap();
        m.update().unwrap();
        let z = get(&mut m, "z_fl");
        (m.out.to_vector().iter().copied().collect(), z)
    }

    #[test]
    fn a_ground_rate_is_the_slope_whichever_was_given_last_in_any_order_with_the_value() {
        let (v, s, h) = (0.01, 0.3, 0.01);
        // The slope given as fmi2SetRealInputDerivatives after the value: the reference.
        let (want, z) = after_step(|m| {
            set(m, "z_fl", v);
            slope_call(m, 2, s);
        });
        assert_eq!(z, v + s * h);
        let same = |calls: &dyn Fn(&mut RoverFmu), what: &str| {
            let (got, z_end) = after_step(calls);
            assert_eq!(got, want, "{what}");
            assert_eq!(z_end, v + s * h, "{what}");
        };
        same(
            &|m| {
                set(m, "z_fl", v);
                set(m, "zdot_fl", s);
            },
            "value, then zdot",
        );
        same(
            &|m| {
                set(m, "zdot_fl", s);
                set(m, "z_fl", v);
            },
            "zdot, then value",
        );
        same(
            &|m| {
                slope_call(m, 2, s);
                set(m, "z_fl", v);
            },
            "input derivative, then value",
        );
        same(
            &|m| {
                set(m, "zdot_fl", -5.0);
                slope_call(m, 2, s);
                set(m, "z_fl", v);
            },
            "zdot, then the input derivative: the latter holds",
        );
        same(
            &|m| {
                slope_call(m, 2, -5.0);
                set(m, "z_fl", v);
                set(m, "zdot_fl", s);
            },
            "the input derivative, then zdot: the latter holds",
        );
        // No slope given: held; reading zdot shows the slope in force.
        let (held, z_end) = after_step(|m| set(m, "z_fl", v));
        assert_eq!(z_end, v);
        assert_ne!(held, want);
        let mut m = RoverFmu::new();
        m.exit_initialization(0.0).unwrap();
        set(&mut m, "zdot_fl", s);
        set(&mut m, "z_fl", v);
        assert_eq!(get(&mut m, "zdot_fl"), s);
        m.do_step(0.0, h).unwrap();
        // Nothing set after the step: the ramp goes on, and zdot reads it.
        assert_eq!(get(&mut m, "zdot_fl"), s);
        assert_eq!(get(&mut m, "z_fl"), v + s * h);
        // A value alone in the next interval: held again.
        set(&mut m, "z_fl", v);
        assert_eq!(get(&mut m, "zdot_fl"), 0.0);
        m.do_step(h, h).unwrap();
        assert_eq!(get(&mut m, "z_fl"), v);
    }

    #[test]
    fn ground_rates_set_before_initialisation_act_on_the_first_step() {
        let run = |by_rate: bool| {
            let mut m = RoverFmu::new();
            set(&mut m, "z_rr", 0.004);
            if by_rate {
                set(&mut m, "zdot_rr", -0.2);
            } else {
                slope_call(&mut m, 1, -0.2);
            }
            let before = get(&mut m, "y_ddot");
            assert_eq!(get(&mut m, "zdot_rr"), -0.2);
            m.exit_initialization(0.0).unwrap();
            m.do_step(0.0, 0.02).unwrap();
            m.update().unwrap();
            (before, m.out.to_vector())
        };
        assert_eq!(run(true), run(false));
    }

    #[test]
    fn an_input_derivative_of_a_ground_rate_is_refused_and_changes_nothing() {
        let mut m = RoverFmu::new();
        m.exit_initialization(0.0).unwrap();
        set(&mut m, "zdot_fr", 0.1);
        let e = m.input_derivative_exists(ZD0 + 3).unwrap_err();
        assert!(
            e.contains("zdot_fr") && e.contains("second derivative"),
            "{e}"
        );
        assert!(m.set_input_derivative(ZD0 + 3, 7.0).is_err());
        assert_eq!(get(&mut m, "zdot_fr"), 0.1);
        assert!(m.input_derivative_exists(IN0 + 3).is_ok());
    }

    #[test]
    fn serialization_round_trips_bit_for_bit() {
        let mut m = RoverFmu::new();
        m.params.y_0 = 0.01;
        m.set_input(1, 0.02);
        m.exit_initialization(0.0).unwrap();
        m.do_step(0.0, 0.013).unwrap();
        m.params.k_r = 5000.0;
        m.touch();
        let mut bytes = Vec::new();
        m.serialize(&mut bytes);
        let mut n = RoverFmu::deserialize(&bytes).unwrap();
        for _ in 0..5 {
            m.do_step(0.0, 0.01).unwrap();
            n.do_step(0.0, 0.01).unwrap();
        }
        m.update().unwrap();
        n.update().unwrap();
        assert_eq!(m.out.to_vector(), n.out.to_vector());
        assert_eq!(m.rover.unwrap().params().k_r, 5000.0);
    }

    /// Unilateral contact inside a stretch proven free of switches: the saved state carries
    /// what is left of it, so the restored rover takes the same steps.
    #[test]
    fn a_quiet_stretch_survives_serialization() {
        let mut m = RoverFmu::new();
        m.params.contact = Contact::Unilateral;
        m.set_input(0, 0.01);
        m.exit_initialization(0.0).unwrap();
        for _ in 0..3 {
            m.do_step(0.0, 0.001).unwrap();
        }
        let quiet = m.rover.as_ref().unwrap().dynamic_state().quiet;
        assert!(quiet.steps > 0 && quiet.left > 0.0, "{quiet:?}");
        let mut bytes = Vec::new();
        m.serialize(&mut bytes);
        let mut n = RoverFmu::deserialize(&bytes).unwrap();
        assert_eq!(n.rover.as_ref().unwrap().dynamic_state().quiet, quiet);
        for _ in 0..50 {
            m.do_step(0.0, 0.001).unwrap();
            n.do_step(0.0, 0.001).unwrap();
        }
        m.update().unwrap();
        n.update().unwrap();
        assert_eq!(m.out.to_vector(), n.out.to_vector());
    }
}
