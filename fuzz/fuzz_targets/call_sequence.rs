#![no_main]
//! See fuzz/src/call_sequence.rs.
libfuzzer_sys::fuzz_target!(|data: &[u8]| mars_rover_fuzz::by_model::<
    mars_rover_fuzz::call_sequence::Target,
>(data));
