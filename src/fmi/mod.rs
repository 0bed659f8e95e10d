//! What the FMI 2.0 and FMI 3.0 layers share: the instance and its state machines
//! ([`instance`]), the model trait ([`model`]), FMU-state encoding ([`serial`]) and the C
//! boundary every export goes through ([`boundary`]).

pub mod boundary;
pub mod dependencies;
pub mod instance;
pub mod model;
pub mod serial;
