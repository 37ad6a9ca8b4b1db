#![no_main]
//! Fuzz target `project_json`: see fuzz/common/entries.rs (`project_json`) and TESTING.md.

#[path = "../common/entries.rs"]
mod entries;

libfuzzer_sys::fuzz_target!(|data: &[u8]| entries::project_json(data));
