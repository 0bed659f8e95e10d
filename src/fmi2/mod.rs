//! The FMI 2.0 layer (co-simulation and model exchange), generic over a [`Model`]: the
//! instance and its state machines ([`instance`]), FMU-state encoding ([`serial`]), and the C boundary ([`ffi`],
//! the only unsafe code, and [`crate::export_fmi2!`], which declares the exports).

pub mod ffi;
pub mod instance;
pub mod model;
pub mod serial;

pub use instance::{Instance, Snapshot, State, Status};
pub use model::{EventUpdate, Mode, Model};
