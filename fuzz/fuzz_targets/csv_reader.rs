#![no_main]
//! cargo-fuzz target: the CSV column reader of hydrorotor on arbitrary bytes.
include!("readers.rs");
libfuzzer_sys::fuzz_target!(|data: &[u8]| csv_reader(data));
