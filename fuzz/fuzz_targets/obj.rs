#![no_main]
//! Fuzz target `obj`: see fuzz/common/entries.rs (`obj_target`) and TESTING.md.

#[path = "../common/entries.rs"]
mod entries;

libfuzzer_sys::fuzz_target!(|data: &[u8]| entries::obj_target(data));
