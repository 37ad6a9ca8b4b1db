#![no_main]
//! Fuzz target `solve_small`: see fuzz/common/entries.rs (`solve_small`) and TESTING.md.

#[path = "../common/entries.rs"]
mod entries;

libfuzzer_sys::fuzz_target!(|data: &[u8]| entries::solve_small(data));
