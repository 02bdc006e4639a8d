#![no_main]
//! cargo-fuzz target: every TOML reader of hydrorotor on arbitrary bytes.
include!("readers.rs");
libfuzzer_sys::fuzz_target!(|data: &[u8]| toml_readers(data));
