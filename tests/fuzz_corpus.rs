//! Corpus regression: every file of the fuzz seed corpus (`fuzz/corpus/<target>/*`), which also
//! holds the reproducers of the crashes the fuzzers found, goes through the same entry point as
//! its fuzz target (`fuzz/common/entries.rs`). Ok or Err are both fine; a panic fails the test.

#[path = "../fuzz/common/entries.rs"]
mod entries;

use std::path::Path;

#[test]
fn every_corpus_file_runs_without_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus");
    let mut failures = Vec::new();
    let mut counts = Vec::new();
    for target in entries::TARGETS {
        let dir = root.join(target);
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .filter(|p| p.is_file())
            .collect();
        files.sort();
        assert!(!files.is_empty(), "{}: no seed files", dir.display());
        for f in &files {
            let bytes = std::fs::read(f).unwrap();
            if std::panic::catch_unwind(|| entries::run(target, &bytes)).is_err() {
                failures.push(f.display().to_string());
            }
        }
        counts.push(format!("{target}: {}", files.len()));
    }
    eprintln!("corpus files: {}", counts.join(", "));
    assert!(failures.is_empty(), "panicked on: {failures:#?}");
}

#[test]
fn every_corpus_dir_is_a_target() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus");
    for e in std::fs::read_dir(root).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(entries::TARGETS.contains(&name.as_str()), "fuzz/corpus/{name} has no target");
    }
}
