//! FMU states: a [`Snapshot`] taken and restored, and its serialized form (framed with the
//! model's name and the GUID or instantiation token, so that no FMU takes another's states).

use super::step::step_limit;
use super::{allowed, error, mode_of, Api, CallResult, Failure, Instance, Kind, Snapshot, State};
use crate::fmi::model::Model;
use crate::fmi::serial::{self, Reader, Writer};
use crate::num::Num;

impl<M: Model> Snapshot<M> {
    /// Writes the payload: the machine state, the times, then the model's bytes with their
    /// length in front (filled in after them).
    fn write_payload(&self, out: &mut Vec<u8>) {
        let mut w = Writer(out);
        w.u8(self.state as u8);
        w.u8(self.kind as u8);
        w.f64(self.time);
        w.f64(self.start_time);
        w.u8(self.stop_time.is_some() as u8);
        w.f64(self.stop_time.unwrap_or(0.0));
        // fmi2LastSuccessfulTime, which is always the time (a refused step does not move it);
        // kept in the format.
        w.f64(self.time);
        w.bytes_with(|out| self.model.serialize(out));
    }

    /// The identity a state of FMI version `api` is framed with: the GUID (FMI 2.0) or the
    /// instantiation token (FMI 3.0), so that neither FMU takes the other's states.
    fn identity(api: Api) -> &'static str {
        match api {
            Api::Fmi2 => M::guid(),
            Api::Fmi3 => M::instantiation_token(),
        }
    }

    /// The framed bytes of fmi2SerializeFMUstate (fmi3SerializeFMUState for `api` FMI 3.0),
    /// in one allocation.
    pub fn serialize(&self, api: Api) -> Vec<u8> {
        // Room for this model's payload (803 bytes framed for the rover): one allocation.
        serial::frame_with(M::info().model_name, Self::identity(api), 1024, |out| {
            self.write_payload(out)
        })
    }

    /// Parses and validates fmi2DeSerializeFMUstate's bytes (fmi3DeserializeFMUState's for
    /// `api` FMI 3.0).
    pub fn deserialize(buf: &[u8], api: Api) -> Result<Self, String> {
        let payload = serial::unframe(M::info().model_name, Self::identity(api), buf)?;
        let mut r = Reader::new(payload);
        let state = r.u8()?;
        let state = State::from_u8(state).ok_or(format!("invalid machine state {state}"))?;
        let kind = match r.u8()? {
            0 => Kind::ModelExchange,
            1 => Kind::CoSimulation,
            k => return Err(format!("invalid interface {k}")),
        };
        let foreign = match kind {
            Kind::ModelExchange => State::StepComplete,
            Kind::CoSimulation => State::ContinuousTimeMode,
        };
        // (Co-simulation reaches Event Mode in FMI 3.0 with eventModeUsed: checked against the
        // instance it is restored into.)
        if state == foreign {
            return Err(format!("machine state {state} in a {kind:?} state"));
        }
        let time = r.f64()?;
        let start_time = r.f64()?;
        let has_stop = r.bool()?;
        let stop = r.f64()?;
        let last_successful_time = r.f64()?;
        if !(time.is_finite()
            && start_time.is_finite()
            && stop.is_finite()
            && last_successful_time.is_finite())
        {
            return Err("non-finite time in the state".into());
        }
        let mut model = M::deserialize(r.bytes()?)?;
        model.set_mode(mode_of(kind, state));
        r.finish()?;
        if last_successful_time != time {
            return Err(format!(
                "last successful time {} differs from the time {}",
                Num(last_successful_time),
                Num(time)
            ));
        }
        let stop_time = has_stop.then_some(stop);
        Ok(Snapshot {
            model,
            kind,
            state,
            time,
            start_time,
            stop_time,
            step_limit: step_limit(stop_time),
        })
    }
}

impl<M: Model> Instance<M> {
    /// Refuses a state of the other interface.
    pub fn check_kind(&self, function: &str, s: &Snapshot<M>) -> CallResult {
        if s.kind != self.kind {
            return Err(error(format!(
                "{function}: the state was saved from a {:?} instance; this one is {:?}",
                s.kind, self.kind
            )));
        }
        if s.kind == Kind::CoSimulation && s.state == State::EventMode && !self.cs.event_mode_used {
            return Err(error(format!(
                "{function}: the state was saved in Event Mode; this co-simulation instance does not use Event Mode (eventModeUsed)"
            )));
        }
        Ok(())
    }

    /// fmi2GetFMUstate: a copy of the instance's state.
    pub fn get_state(&self) -> Result<Snapshot<M>, Failure> {
        self.require("fmi2GetFMUstate", allowed::ANY)?;
        let mut s = self.now.clone();
        s.state = self.state;
        Ok(s)
    }

    /// fmi2SetFMUstate: restores a copy (also out of the Error state).
    pub fn set_state(&mut self, s: &Snapshot<M>) -> CallResult {
        self.require("fmi2SetFMUstate", allowed::ANY)?;
        self.check_kind("fmi2SetFMUstate", s)?;
        self.now = s.clone();
        self.enter(s.state);
        self.earliest = s.time;
        self.last_step = f64::NEG_INFINITY;
        Ok(())
    }
}
