//! The FMI 3.0 layer (co-simulation and model exchange): its C boundary ([`ffi`], and
//! [`crate::export_fmi3!`], which declares the exports) over the core FMI 2.0 shares
//! ([`crate::fmi`]): the same instance, model trait, FMU states and panic boundary.

mod clocks;
mod dependencies;
mod derivatives;
mod exchange;
pub mod ffi;
mod lifecycle;
mod step;
mod values;
