#![no_main]
//! Fuzz target `ply`: see fuzz/common/entries.rs (`ply_target`) and TESTING.md.

#[path = "../common/entries.rs"]
mod entries;

libfuzzer_sys::fuzz_target!(|data: &[u8]| entries::ply_target(data));
