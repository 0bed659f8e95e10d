//! The two models as FMUs: each model's variable table and the glue that implements
//! [`crate::fmi::model::Model`] for it, over the model layer ([`crate::model`]).

pub mod rover;
pub mod terrain;
