//! The bench machinery on the 100-panel generated layout, one run: every stage is in the table
//! and the CSV with a positive time. Not a timed test: nothing is asserted about speed.

use paneling::bench::{self, Case, STAGES};

#[test]
fn bench_n100_one_run_has_all_stages() {
    let case = Case::build("n100").expect("n100 is a case");
    assert_eq!(case.panels, 100);
    assert!(!case.big());
    let mut seen = 0;
    let t = bench::time_case(&case, 1, &mut |k, r| {
        assert_eq!(k, 0);
        assert!(r.seconds.contains_key("total") && r.valid);
        seen += 1;
    })
    .expect("n100 solves");
    assert_eq!(seen, 1);
    assert_eq!(t.runs.len(), 1);
    for st in STAGES {
        let x = t.stat(st).unwrap_or_else(|| panic!("no stat for {st}"));
        assert!(t.runs[0].contains_key(st), "stage {st} missing from the report's seconds");
        assert!(x.median > 0.0 && x.min == x.median && x.max == x.median, "{st}: {x:?}");
    }

    let table = bench::table(std::slice::from_ref(&t));
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 3, "{table}");
    for st in STAGES {
        assert!(lines[0].split('|').any(|c| c.trim() == st), "table header lacks {st}: {}", lines[0]);
    }
    let row: Vec<&str> = lines[2].split('|').map(str::trim).filter(|c| !c.is_empty()).collect();
    assert_eq!(row[..3], ["n100", "100", "1"]);
    for cell in &row[3..] {
        let v: f64 = cell.parse().unwrap_or_else(|_| panic!("cell {cell:?} is not a number"));
        assert!(v >= 0.0, "{cell}");
    }

    let csv = bench::csv(std::slice::from_ref(&t));
    let mut rows = csv.lines();
    assert_eq!(rows.next(), Some("case,panels,stage,median_s,min_s,max_s,runs"));
    let rows: Vec<Vec<&str>> = rows.map(|r| r.split(',').collect()).collect();
    for st in STAGES {
        let r = rows.iter().find(|r| r[2] == st).unwrap_or_else(|| panic!("csv lacks stage {st}"));
        assert_eq!((r[0], r[1], r[6]), ("n100", "100", "1"));
        for v in &r[3..6] {
            assert!(v.parse::<f64>().unwrap() > 0.0, "{st}: {r:?}");
        }
    }
    // One grid case: no growth fit.
    assert!(bench::growth(&[t]).is_none());
}

/// A warm case re-solves after the kink change from the cold solve's state: its timed report
/// is the warm one, at 1.5 × the threshold; warm grids are not cases.
#[test]
fn bench_warm_case_times_the_warm_resolve() {
    let case = Case::build("facade-warm").unwrap();
    assert!(case.warm && case.grid.is_none());
    assert!(Case::build("n100-warm").is_err() && Case::build("nope-warm").is_err());
    assert!(bench::case_names().iter().any(|c| c == "library-warm"));
    let mut seen = Vec::new();
    let t = bench::time_case(&case, 1, &mut |_, r| seen.push((r.thresholds.kink_deg, r.messages.clone(), r.valid))).unwrap();
    assert_eq!(t.runs.len(), 1);
    let (kink, messages, valid) = &seen[0];
    assert!((kink - case.project.thresholds.kink_deg * bench::WARM_KINK_FACTOR).abs() < 1e-12, "{kink}");
    assert!(valid);
    assert!(messages.iter().any(|m| m.contains("warm-started")), "{messages:?}");
}
