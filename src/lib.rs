//! Ride dynamics of RPI's 0.4-scale Mars Roving Vehicle (Ryder, 1973) as FMUs: FMI 2.0 and
//! FMI 3.0, co-simulation and model exchange.
//!
//! - [`model`]: the physics and its solvers, a plain Rust API without FMI types.
//! - [`variables`]: the variable table types; [`fmu`] holds the two models'
//!   tables and their glue.
//! - [`fmi`]: the core both FMI versions share: the instance and its state machines, the
//!   [`fmi::model::Model`] trait, FMU states, the C boundary.
//! - [`fmi2`], [`fmi3`]: the FMI 2.0 and FMI 3.0 layers over it.
//! - [`description`]: modelDescription.xml, the documentation and the GUID, from the table.
//! - [`num`]: how messages print numbers.

pub mod description;
pub mod fmi;
pub mod fmi2;
pub mod fmi3;
pub mod fmu;
pub mod model;
pub mod num;
pub mod variables;

// One shared library exports one model in one FMI version: the rover by default, the terrain
// with the feature `terrain-fmu`; FMI 2.0 by default, FMI 3.0 with the feature `fmi3` (fmu_build
// builds all four, in separate target directories).
#[cfg(all(not(feature = "terrain-fmu"), not(feature = "fmi3")))]
export_fmi2!(fmu::rover::RoverFmu);
#[cfg(all(feature = "terrain-fmu", not(feature = "fmi3")))]
export_fmi2!(fmu::terrain::TerrainFmu);
#[cfg(all(not(feature = "terrain-fmu"), feature = "fmi3"))]
export_fmi3!(fmu::rover::RoverFmu);
#[cfg(all(feature = "terrain-fmu", feature = "fmi3"))]
export_fmi3!(fmu::terrain::TerrainFmu);
