#![no_main]
//! See fuzz/src/fmu_state.rs.
libfuzzer_sys::fuzz_target!(|data: &[u8]| mars_rover_fuzz::by_model::<
    mars_rover_fuzz::fmu_state::Target,
>(data));
