//! Logging: the log categories, the failures a call ends with and the status they return,
//! tracing of calls, and FMI 3.0's names for the FMI 2.0 names the core writes its messages
//! in.

use super::{allowed, Api, Instance, State, Status};
use crate::fmi::model::Model;
use crate::variables::text;
use std::borrow::Cow;

/// FMI 2.0 names whose FMI 3.0 counterpart is not the same name with the other prefix.
const FMI3_NAMES: [(&str, &str); 16] = [
    ("fmi2GetFMUstate", "fmi3GetFMUState"),
    ("fmi2SetFMUstate", "fmi3SetFMUState"),
    ("fmi2FreeFMUstate", "fmi3FreeFMUState"),
    ("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize"),
    ("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
    ("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
    ("fmi2GetDerivatives", "fmi3GetContinuousStateDerivatives"),
    ("fmi2NewDiscreteStates", "fmi3UpdateDiscreteStates"),
    ("fmi2SetupExperiment", "fmi3EnterInitializationMode"),
    ("fmi2GetRealOutputDerivatives", "fmi3GetOutputDerivatives"),
    ("fmi2ModelExchange", "fmi3InstantiateModelExchange"),
    ("fmi2CoSimulation", "fmi3InstantiateCoSimulation"),
    ("fmi2GetReal", "fmi3GetFloat64"),
    ("fmi2SetReal", "fmi3SetFloat64"),
    ("fmi2GetInteger", "fmi3GetInt64"),
    ("fmi2SetInteger", "fmi3SetInt64"),
];

impl Api {
    /// `text` (a function name or a message naming functions in FMI 2.0's names) in this
    /// version's names: each whole name `fmi2...` is replaced by its FMI 3.0 counterpart.
    pub fn translate(self, text: &str) -> Cow<'_, str> {
        if self == Api::Fmi2 {
            return Cow::Borrowed(text);
        }
        // By bytes: the names are ASCII, so every cut below falls on a character boundary
        // (and no substring search is compiled in).
        let b = text.as_bytes();
        let mut out: Option<String> = None;
        let (mut copied, mut i) = (0, 0);
        while i + 4 <= b.len() {
            if &b[i..i + 4] != b"fmi2" {
                i += 1;
                continue;
            }
            let end = i
                + 4
                + b[i + 4..]
                    .iter()
                    .take_while(|c| c.is_ascii_alphanumeric())
                    .count();
            let name = &text[i..end];
            let o = out.get_or_insert_with(|| String::with_capacity(text.len() + 16));
            o.push_str(&text[copied..i]);
            match FMI3_NAMES.iter().find(|(a, _)| *a == name) {
                Some((_, n)) => o.push_str(n),
                None => {
                    o.push_str("fmi3");
                    o.push_str(&name[4..]);
                }
            }
            (copied, i) = (end, end);
        }
        match out {
            None => Cow::Borrowed(text),
            Some(mut o) => {
                o.push_str(&text[copied..]);
                Cow::Owned(o)
            }
        }
    }
}

/// The logging categories, in the order of the description's LogCategories.
pub const LOG_CATEGORIES: [(&str, &str); 6] = [
    ("logStatusWarning", text!("Calls that return fmi2Warning")),
    ("logStatusDiscard", text!("Calls that return fmi2Discard")),
    (
        "logStatusError",
        text!("Calls that return fmi2Error (always logged)"),
    ),
    (
        "logStatusFatal",
        text!("Calls that return fmi2Fatal (always logged)"),
    ),
    (
        "logCalls",
        text!("Every FMI call by name; fmi2DoStep with its communication point and step size"),
    ),
    ("logAll", text!("All of the above")),
];
const CAT_WARNING: usize = 0;
const CAT_DISCARD: usize = 1;
const CAT_ERROR: usize = 2;
const CAT_FATAL: usize = 3;
pub(super) const CAT_CALLS: usize = 4;

/// A refused or failed call: its status (Warning .. Fatal) and the message to log.
#[derive(Debug)]
pub struct Failure {
    /// The status to return.
    pub status: Status,
    /// What to log.
    pub message: String,
    /// The message quotes the importer's text (a name it passed): logged as it is, after the
    /// function's name in the instance's version, so that FMI 3.0's renaming of FMI 2.0 names
    /// never alters what the importer gave.
    pub verbatim: bool,
}

/// The result of an FMI call before it reaches C.
pub type CallResult = Result<(), Failure>;

/// fmi2Error with a message.
pub fn error(message: impl Into<String>) -> Failure {
    Failure {
        status: Status::Error,
        message: message.into(),
        verbatim: false,
    }
}

/// fmi2Error with a message that quotes the importer's text (see [`Failure::verbatim`]); it
/// does not start with the function's name.
pub fn error_verbatim(message: impl Into<String>) -> Failure {
    Failure {
        verbatim: true,
        ..error(message)
    }
}

/// fmi2Discard with a message.
pub fn discard(message: impl Into<String>) -> Failure {
    Failure {
        status: Status::Discard,
        message: message.into(),
        verbatim: false,
    }
}

/// Where log messages go: the callback the environment gave, already wrapped by the export
/// layer. Arguments: status, category, message.
pub type LogSink = Box<dyn Fn(Status, &str, &str) + Send>;

impl<M: Model> Instance<M> {
    /// Logs a message if its category is on; errors and fatal errors always.
    pub fn log(&self, status: Status, message: &str) {
        self.log_as_is(status, &self.api().translate(message))
    }

    /// [`Instance::log`] of a message already in the instance's version's names (or quoting the
    /// importer's text), without renaming.
    fn log_as_is(&self, status: Status, message: &str) {
        let cat = match status {
            Status::Ok => CAT_CALLS,
            Status::Warning => CAT_WARNING,
            Status::Discard => CAT_DISCARD,
            Status::Error => CAT_ERROR,
            Status::Fatal => CAT_FATAL,
        };
        let always = matches!(status, Status::Error | Status::Fatal);
        if always || (self.logging_on && self.categories[cat]) {
            (self.log)(status, LOG_CATEGORIES[cat].0, message);
        }
    }

    /// Traces a call (category logCalls).
    #[inline]
    pub fn trace(&self, what: impl FnOnce() -> String) {
        // logging_on is set exactly when some category is on.
        if self.categories[CAT_CALLS] {
            self.trace_now(what);
        }
    }

    /// [`Instance::trace`] of a message already in the instance's version's names that quotes
    /// the importer's text (the resource location of an instantiation): not renamed.
    pub fn trace_verbatim(&self, what: impl FnOnce() -> String) {
        if self.categories[CAT_CALLS] {
            (self.log)(Status::Ok, LOG_CATEGORIES[CAT_CALLS].0, &what());
        }
    }

    /// Traces a call by its name (category logCalls).
    #[inline]
    pub fn trace_call(&self, function: &'static str) {
        if self.categories[CAT_CALLS] {
            self.trace_now(|| function.to_string());
        }
    }

    // Out of line, so that a call without tracing carries none of the formatting.
    #[cold]
    #[inline(never)]
    pub(super) fn trace_now(&self, what: impl FnOnce() -> String) {
        (self.log)(
            Status::Ok,
            LOG_CATEGORIES[CAT_CALLS].0,
            &self.api().translate(&what()),
        );
    }

    /// Turns a call's result into its status: logs a failure, and enters the Error state on
    /// fmi2Error (the standard allows only restore, reset, free and reads after it).
    #[inline]
    pub fn finish(&mut self, function: &str, r: CallResult) -> Status {
        match r {
            Ok(()) if self.warned => {
                self.warned = false;
                Status::Warning
            }
            Ok(()) => Status::Ok,
            Err(f) => {
                self.warned = false;
                self.fail(function, f)
            }
        }
    }

    /// After the state advanced (a step, a completed integrator step, an event update, the
    /// end of initialisation): the model checks it against its limits, and a warning it
    /// raises is logged and makes the call return fmi2Warning.
    #[inline(always)]
    pub(crate) fn watch(&mut self, function: &str) {
        self.now.model.watch(self.now.time);
        if let Some(w) = self.now.model.take_warning() {
            self.warn(function, &w);
        }
    }

    #[cold]
    #[inline(never)]
    fn warn(&mut self, function: &str, w: &str) {
        self.log(Status::Warning, &format!("{function}: {w}"));
        self.warned = true;
    }

    // Out of line: the successful call's path stays short.
    #[cold]
    #[inline(never)]
    fn fail(&mut self, function: &str, f: Failure) -> Status {
        // Most messages already say which function they come from (in either version's
        // names: an FMI 3.0 export may run a body that names its FMI 2.0 counterpart).
        let function = self.api().translate(function);
        if f.verbatim {
            self.log_as_is(f.status, &format!("{function}: {}", f.message));
        } else {
            let message = self.api().translate(&f.message);
            if message.starts_with(&*function) {
                self.log_as_is(f.status, &message);
            } else {
                self.log_as_is(f.status, &format!("{function}: {message}"));
            }
        }
        match f.status {
            Status::Error => self.state = State::Error,
            Status::Fatal => self.state = State::Fatal,
            _ => {}
        }
        f.status
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> CallResult {
        self.require("fmi2SetDebugLogging", allowed::ANY)?;
        let mut idx = Vec::with_capacity(categories.len());
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => idx.push(i),
                None => {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|c| c.0).collect();
                    // (The importer's text: not renamed.)
                    return Err(error_verbatim(format!(
                        "unknown log category '{c}' (categories: {})",
                        known.join(", ")
                    )));
                }
            }
        }
        self.logging_on = on || self.categories.iter().any(|&c| c);
        if idx.is_empty() {
            self.categories = [on; LOG_CATEGORIES.len()];
        } else {
            for i in idx {
                if i == LOG_CATEGORIES.len() - 1 {
                    self.categories = [on; LOG_CATEGORIES.len()];
                } else {
                    self.categories[i] = on;
                }
            }
        }
        self.logging_on = self.categories.iter().any(|&c| c);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::Api;

    /// Whole names are translated, the rest of the text is kept byte for byte.
    #[test]
    fn fmi3_messages_name_fmi3_functions() {
        let cases = [
            ("fmi2DoStep: h = 0", "fmi3DoStep: h = 0"),
            (
                "after fmi2Error only fmi2SetFMUstate, fmi2Reset and fmi2FreeInstance",
                "after fmi3Error only fmi3SetFMUState, fmi3Reset and fmi3FreeInstance",
            ),
            ("fmi2GetReal(vr 3)", "fmi3GetFloat64(vr 3)"),
            ("fmi2GetRealOutputDerivatives", "fmi3GetOutputDerivatives"),
            ("no name here", "no name here"),
            ("fmi2", "fmi3"),
            ("fmi", "fmi"),
            ("é fmi2SetIntegerü, fmi2Get", "é fmi3SetInt64ü, fmi3Get"),
            ("xfmi2CoSimulation.", "xfmi3InstantiateCoSimulation."),
        ];
        for (fmi2, fmi3) in cases {
            assert_eq!(Api::Fmi3.translate(fmi2), fmi3);
            assert_eq!(Api::Fmi2.translate(fmi2), fmi2);
        }
    }
}
