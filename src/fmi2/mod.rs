//! The FMI 2.0 layer (co-simulation and model exchange): its C boundary ([`ffi`], and
//! [`crate::export_fmi2!`], which declares the exports) over the core both FMI versions share
//! ([`crate::fmi`], re-exported here).

mod derivatives;
mod exchange;
pub mod ffi;
mod lifecycle;
mod step;
mod values;

pub use crate::fmi::{instance, model, serial};
pub use instance::{Instance, Snapshot, State, Status};
pub use model::{EventUpdate, Mode, Model};
