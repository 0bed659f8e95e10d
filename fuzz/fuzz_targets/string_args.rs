#![no_main]
//! See fuzz/src/string_args.rs.
libfuzzer_sys::fuzz_target!(|data: &[u8]| mars_rover_fuzz::by_model::<
    mars_rover_fuzz::string_args::Target,
>(data));
