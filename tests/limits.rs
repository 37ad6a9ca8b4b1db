//! Every size limit has a test of its exact error message (kind TooLarge). Those already in
//! tests/bad_input.rs (OBJ faces, PLY vertices and faces, `read_mesh` on a file over 1 GiB) and
//! tests/bad_project.rs (MAX_SEGMENTS) are not repeated; this file has the rest: the byte limit
//! of `parse_mesh`, OBJ vertices and polylines, binary and ASCII STL faces and vertices, and the
//! problem's MAX_TRIANGLES and MAX_SEAM_SAMPLES.
//!
//! Big inputs are cheap where the limit is checked before reading: a zeroed buffer is only
//! mapped, not touched (`vec![0; n]` allocates zeroed pages lazily).

use paneling::analytic;
use paneling::io::error::Error;
use paneling::io::mesh_file::{parse_mesh, MAX_ELEMENTS, MAX_FILE_BYTES};
use paneling::io::project::Project;
use paneling::io::stl;
use paneling::problem::{Problem, MAX_SEAM_SAMPLES, MAX_TRIANGLES};
use paneling::ErrorKind;

#[track_caller]
fn too_large(r: Result<paneling::geom::PolyMesh, paneling::InputError>, message: &str) {
    let e = r.expect_err(message);
    assert_eq!(e.to_string(), message);
    assert_eq!(e.kind, ErrorKind::TooLarge, "{message}");
}

#[track_caller]
fn problem_err(p: &Project) -> (ErrorKind, String) {
    match Problem::from_project(p) {
        Err(Error::Input(e)) => (e.kind, e.to_string()),
        Err(e) => panic!("not an input error: {e}"),
        Ok(_) => panic!("accepted a project over a limit"),
    }
}

#[test]
fn parse_mesh_refuses_bytes_over_one_gib() {
    assert_eq!(MAX_FILE_BYTES, 1 << 30);
    let big = vec![0u8; MAX_FILE_BYTES as usize + 1];
    for name in ["upload.obj", "upload.ply", "upload.stl", "upload"] {
        too_large(parse_mesh(name, &big), &format!("{name}: the file is 1073741825 bytes, over the limit of 1073741824 bytes (1 GiB)"));
    }
    // Exactly at the limit it is read (and fails for what it holds, not for its size).
    let at = &big[..MAX_FILE_BYTES as usize];
    assert_ne!(parse_mesh("upload.stl", at).unwrap_err().kind, ErrorKind::TooLarge);
}

#[test]
fn obj_vertex_limit() {
    let n = MAX_ELEMENTS + 1;
    let mut src = String::with_capacity(8 * n + 16);
    for _ in 0..n {
        src.push_str("v 0 0 0\n");
    }
    src.push_str("f 1 2 3\n");
    too_large(parse_mesh("surface.obj", src.as_bytes()), "surface.obj: 5000001 vertices is over the limit of 5000000");
}

#[test]
fn obj_polyline_limit() {
    let n = MAX_ELEMENTS + 1;
    let mut src = String::with_capacity(6 * n + 64);
    src.push_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    for _ in 0..n {
        src.push_str("l 1 2\n");
    }
    too_large(parse_mesh("layout.obj", src.as_bytes()), "layout.obj: 5000001 polylines is over the limit of 5000000");
}

/// A binary STL of `n` triangles whose body is all zeros (only the header is written).
fn zero_binary_stl(n: u32) -> Vec<u8> {
    let mut b = vec![0u8; 84 + 50 * n as usize];
    b[80..84].copy_from_slice(&n.to_le_bytes());
    b
}

#[test]
fn binary_stl_face_limit() {
    let b = zero_binary_stl(MAX_ELEMENTS as u32 + 1);
    assert!(stl::binary_size_matches(&b));
    too_large(parse_mesh("surface.stl", &b), "surface.stl: 5000001 faces is over the limit of 5000000");
    // The dispatcher finds a binary STL by its size without the extension, too.
    too_large(parse_mesh("upload", &b), "upload: 5000001 faces is over the limit of 5000000");
}

/// `n` triangles with all-distinct corners: 3n vertices after welding.
fn distinct_triangle(t: u32) -> [[f32; 3]; 3] {
    let (x, y) = ((t % 4096) as f32, (t / 4096) as f32);
    [[x, y, 0.0], [x, y, 0.5], [x, y, 1.0]]
}

#[test]
fn binary_stl_vertex_limit() {
    let n = (MAX_ELEMENTS / 3 + 1) as u32; // 1666667 triangles, 5000001 welded vertices
    let mut b = zero_binary_stl(n);
    for t in 0..n {
        let at = 84 + 50 * t as usize + 12;
        for (k, v) in distinct_triangle(t).iter().enumerate() {
            for (j, c) in v.iter().enumerate() {
                b[at + 12 * k + 4 * j..][..4].copy_from_slice(&c.to_le_bytes());
            }
        }
    }
    too_large(parse_mesh("surface.stl", &b), "surface.stl: 5000001 vertices is over the limit of 5000000");
}

#[test]
fn ascii_stl_vertex_limit() {
    use std::fmt::Write;
    let n = (MAX_ELEMENTS / 3 + 1) as u32;
    let mut s = String::with_capacity(80 * n as usize + 32);
    s.push_str("solid big\n");
    for t in 0..n {
        s.push_str("facet\nouter\n");
        for v in distinct_triangle(t) {
            let _ = writeln!(s, "vertex {} {} {}", v[0], v[1], v[2]);
        }
        s.push_str("endloop\nendfacet\n");
    }
    s.push_str("endsolid big\n");
    too_large(parse_mesh("surface.stl", s.as_bytes()), "surface.stl: 5000001 vertices is over the limit of 5000000");
}

#[test]
fn problem_triangle_limit() {
    let mut p = analytic::plane(4.0, 2.0, 1, 1);
    p.surface.triangles = vec![[0, 1, 6]; MAX_TRIANGLES + 1];
    assert_eq!(problem_err(&p), (ErrorKind::TooLarge, "surface: 5000001 triangles is over the limit of 5000000".into()));
}

#[test]
fn seam_sample_limits() {
    for (n, ok) in [(1, false), (2, true), (MAX_SEAM_SAMPLES, true), (MAX_SEAM_SAMPLES + 1, false), (usize::MAX, false)] {
        let mut p = analytic::plane(2.0, 2.0, 1, 1);
        p.seam_samples = n;
        match Problem::from_project(&p) {
            Ok(_) => assert!(ok, "seam_samples {n} accepted"),
            Err(Error::Input(e)) => {
                assert!(!ok, "seam_samples {n}: {e}");
                assert_eq!(e.kind, ErrorKind::OutOfRange);
                assert_eq!(e.to_string(), format!("project: seam_samples: {n} must be between 2 and 64"));
            }
            Err(e) => panic!("{e}"),
        }
    }
}
