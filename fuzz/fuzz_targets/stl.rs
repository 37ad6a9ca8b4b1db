#![no_main]
//! Fuzz target `stl`: see fuzz/common/entries.rs (`stl_target`) and TESTING.md.

#[path = "../common/entries.rs"]
mod entries;

libfuzzer_sys::fuzz_target!(|data: &[u8]| entries::stl_target(data));
