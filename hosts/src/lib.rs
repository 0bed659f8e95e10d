//! Native hosts of the built FMUs, shared by the tests, the examples, fmu_build's load check and
//! the fuzz targets: they load an unpacked FMU's shared library and call its C functions as a
//! master does, reading the value references from its modelDescription.xml.
//!
//! - [`host`]: FMI 2.0, co-simulation and model exchange.
//! - [`host3`]: FMI 3.0.
//! - [`fsm`]: the reference model of both versions' state machines, which the robustness tests
//!   and the fuzz targets predict the FMU's answers with.
//! - [`random`]: what the random tests of both versions share.
//! - [`thesis`]: the thesis's release experiment through the built FMU.

#![warn(missing_docs)]

pub mod fsm;
pub mod host;
pub mod host3;
pub mod random;
pub mod thesis;

use std::path::Path;

/// The repository: the workspace this crate is a member of, where `target/` is.
fn repository() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the crate is a directory of the repository")
}
