//! Ride dynamics of RPI's 0.4-scale Mars Roving Vehicle (Ryder, 1973) as an FMI 2.0
//! co-simulation FMU.
//!
//! - [`model`]: the physics and its solvers, a plain Rust API without FMI types.
//! - [`variables`]: the variable table types; [`rover`] and [`terrain`] hold the two models'
//!   tables.
//! - [`fmi2`]: the FMI 2.0 layer, generic over a [`fmi2::Model`].
//! - [`description`]: modelDescription.xml, the documentation and the GUID, from the table.
//! - [`num`]: how messages print numbers.

pub mod description;
pub mod fmi2;
pub mod model;
// Compiled in the crate built for size (cold/), re-exported here.
pub use mars_rover_cold::num;
pub mod rover;
pub mod terrain;
pub mod variables;

// One shared library exports one model: the rover by default, the terrain with the feature
// `terrain-fmu` (fmu_build builds both, in separate target directories).
#[cfg(not(feature = "terrain-fmu"))]
export_fmi2!(rover::RoverFmu);
#[cfg(feature = "terrain-fmu")]
export_fmi2!(terrain::TerrainFmu);
