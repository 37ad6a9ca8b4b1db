//! Bad input at the project level: each kind gives a clear error naming the element.

use paneling::analytic;
use paneling::io::error::{Error, ErrorKind};
use paneling::io::project::Project;
use paneling::problem::Problem;

fn err(p: &Project) -> (ErrorKind, String) {
    match Problem::from_project(p) {
        Err(Error::Input(e)) => (e.kind, e.to_string()),
        Err(e) => panic!("not an input error: {e}"),
        Ok(_) => panic!("accepted bad input"),
    }
}

#[test]
fn layout_far_from_the_surface_says_how_far() {
    let mut p = analytic::plane(4.0, 2.0, 4, 2);
    p.layout.vertices[3][2] = 0.25;
    let (k, m) = err(&p);
    assert_eq!(k, ErrorKind::FarFromSurface);
    assert_eq!(m, "layout: vertex 3: lies 250.0 mm from the surface, farther than the deviation margin of 50 mm");
}

#[test]
fn nan_and_bad_indices_and_degenerate_faces() {
    let mut p = analytic::plane(4.0, 2.0, 4, 2);
    p.surface.vertices[5][0] = f64::NAN;
    assert_eq!(err(&p), (ErrorKind::NonFinite, "surface: vertex 5: coordinate is NaN or infinite".into()));
    let mut p = analytic::plane(4.0, 2.0, 4, 2);
    p.surface.triangles[7][1] = 100_000;
    let (k, m) = err(&p);
    assert_eq!(k, ErrorKind::BadIndex);
    assert!(m.starts_with("surface: triangle 7: refers to vertex 100000"), "{m}");
    let mut p = analytic::plane(4.0, 2.0, 4, 2);
    p.layout.faces[2] = vec![0, 1];
    assert_eq!(err(&p).0, ErrorKind::ShortFace);
    let mut p = analytic::plane(4.0, 2.0, 4, 2);
    p.layout.faces[2] = vec![0, 1, 2];
    assert_eq!(err(&p), (ErrorKind::Degenerate, "layout: face 2: has zero area".into()));
    let mut p = analytic::plane(4.0, 2.0, 4, 2);
    p.layout.faces.push(vec![0, 1, 6]);
    p.layout.faces.push(vec![1, 0, 7]);
    assert_eq!(err(&p).0, ErrorKind::NonManifold);
}

#[test]
fn bad_settings() {
    let mut p = analytic::plane(4.0, 2.0, 4, 2);
    p.thresholds.kink_deg = -1.0;
    assert_eq!(err(&p).1, "project: thresholds.kink_deg: -1 must be a positive number");
    let mut p = analytic::plane(4.0, 2.0, 4, 2);
    p.units = "furlong".into();
    assert!(err(&p).1.contains("unknown units"));
    let mut p = analytic::plane(4.0, 2.0, 4, 2);
    p.types = vec!["blob".into()];
    assert!(err(&p).1.contains("unknown mold type \"blob\""));
    let mut p = analytic::plane(4.0, 2.0, 4, 2);
    p.seam_samples = 1;
    assert!(err(&p).1.contains("seam_samples"));
}

#[test]
fn limits_have_clear_messages() {
    let mut p = analytic::plane(4.0, 2.0, 1, 1);
    p.layout.faces = vec![vec![0, 1, 3]; paneling::problem::MAX_SEGMENTS + 1];
    let (k, m) = err(&p);
    assert_eq!(k, ErrorKind::TooLarge);
    assert_eq!(m, "layout: 50001 segments is over the limit of 50000");
}

#[test]
fn broken_project_json() {
    let good = analytic::plane(2.0, 2.0, 1, 1).to_json();
    let cut = &good[..good.len() / 2];
    let e = Project::from_bytes("p.paneling.json", cut.as_bytes()).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Truncated);
    assert!(e.to_string().starts_with("p.paneling.json:"), "{e}");
    let e = Project::from_bytes("p.paneling.json", b"  ").unwrap_err();
    assert_eq!(e.to_string(), "p.paneling.json: the file is empty");
    let e = Project::from_bytes("p.paneling.json", good.replace("\"version\": 1", "\"version\": 7").as_bytes()).unwrap_err();
    assert!(e.to_string().contains("version 7 is not supported"), "{e}");
    let e = Project::from_bytes("p.paneling.json", b"{\"format\": 3}").unwrap_err();
    assert_eq!(e.kind, ErrorKind::Syntax);
}

#[test]
fn adaptive_divergence_and_deviation_ranges_are_checked() {
    use paneling::io::project::ImportanceJson;
    let mut p = analytic::plane(4.0, 2.0, 4, 2);
    let n = p.layout.vertices.len();
    let imp = ImportanceJson { importance_values: Some(vec![0.5; n]), kink_min_deg: 1.0, kink_max_deg: 6.0, ..Default::default() };
    // min above the global 3 mm (the missing max): rejected, naming the field.
    p.importance = Some(ImportanceJson { divergence_min_mm: Some(4.0), ..imp.clone() });
    let (k, m) = err(&p);
    assert_eq!(k, ErrorKind::OutOfRange);
    assert!(m.starts_with("project: importance.divergence_min_mm: divergence_min_mm 4 and divergence_max_mm 3 must be"), "{m}");
    p.importance = Some(ImportanceJson { deviation_min_mm: Some(-1.0), ..imp.clone() });
    assert!(err(&p).1.contains("importance.deviation_min_mm"));
    // A valid range interpolates: importance 0.5 halfway between 2 and the global 3 mm.
    p.importance = Some(ImportanceJson { divergence_min_mm: Some(2.0), ..imp });
    let pr = Problem::from_project(&p).unwrap();
    assert!(pr.divergence_limits.unwrap().iter().flatten().all(|&d| (d - 2.5).abs() < 1e-12));
    assert!(pr.deviation_limits.is_none());
}
