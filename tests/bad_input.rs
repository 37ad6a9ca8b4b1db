//! Mesh import: the fixtures read right, every bad-input error of OBJ, PLY and STL has its exact
//! message and kind, and no input (garbage or mutated fixtures) makes a reader panic.

use paneling::geom::PolyMesh;
use paneling::io::mesh_file::{parse_mesh, read_mesh, MAX_ELEMENTS, MAX_FILE_BYTES};
use paneling::io::{obj, ply, stl};
use paneling::ErrorKind;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(fixture_path(name)).expect("fixture")
}

fn fixture_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

/// Asserts that `bytes`, read as `file`, fail with `kind` and exactly `message`.
#[track_caller]
fn fails(file: &str, bytes: &[u8], kind: ErrorKind, message: &str) {
    match parse_mesh(file, bytes) {
        Ok(m) => panic!("{file}: expected `{message}`, got a mesh with {} faces", m.faces.len()),
        Err(e) => {
            assert_eq!(e.to_string(), message);
            assert_eq!(e.kind, kind, "{message}");
        }
    }
}

fn binary_ply(m: &PolyMesh, big: bool) -> Vec<u8> {
    let fmt = if big { "binary_big_endian" } else { "binary_little_endian" };
    let mut b = format!(
        "ply\nformat {fmt} 1.0\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\n\
         element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        m.vertices.len(),
        m.faces.len()
    )
    .into_bytes();
    for v in &m.vertices {
        for c in v.to_array() {
            b.extend(if big { c.to_be_bytes() } else { c.to_le_bytes() });
        }
    }
    for f in &m.faces {
        b.push(f.len() as u8);
        for &i in f {
            b.extend(if big { (i as i32).to_be_bytes() } else { (i as i32).to_le_bytes() });
        }
    }
    b
}

fn binary_stl(m: &PolyMesh) -> Vec<u8> {
    let tris = m.triangles();
    let mut b = b"solid binary cube written by the test, header padded".to_vec();
    b.resize(80, b' ');
    b.extend((tris.len() as u32).to_le_bytes());
    for t in tris {
        b.extend([0u8; 12]);
        for i in t {
            for c in m.vertices[i as usize].to_array() {
                b.extend((c as f32).to_le_bytes());
            }
        }
        b.extend([0u8; 2]);
    }
    b
}

/// What every reader promises of a mesh it returns.
fn assert_valid(m: &PolyMesh) {
    assert!(m.vertices.iter().all(|v| v.is_finite()));
    let n = m.vertices.len() as u32;
    assert!(!m.faces.is_empty());
    assert!(m.faces.iter().all(|f| f.len() >= 3 && f.iter().all(|&i| i < n)));
    assert!(m.lines.iter().all(|l| l.len() >= 2 && l.iter().all(|&i| i < n)));
}

#[test]
fn fixtures_read_alike() {
    let cube = parse_mesh("cube.obj", &fixture("cube.obj")).unwrap();
    assert_eq!((cube.vertices.len(), cube.faces.len()), (8, 6));
    assert!(cube.faces.iter().all(|f| f.len() == 4));
    assert_eq!(cube.lines, vec![vec![4, 5, 6, 7, 4]]);
    assert_eq!(cube.faces[4], vec![2, 3, 7, 6]);
    let ply = parse_mesh("cube_ascii.ply", &fixture("cube_ascii.ply")).unwrap();
    assert_eq!((&ply.vertices, &ply.faces), (&cube.vertices, &cube.faces));
    for big in [false, true] {
        let b = binary_ply(&cube, big);
        let m = parse_mesh("cube.ply", &b).unwrap();
        assert_eq!((&m.vertices, &m.faces), (&cube.vertices, &cube.faces));
        // Without an extension the magic decides.
        assert_eq!(parse_mesh("upload", &b).unwrap(), m);
    }
    let stl = parse_mesh("cube_ascii.stl", &fixture("cube_ascii.stl")).unwrap();
    assert_eq!((stl.vertices.len(), stl.faces.len()), (8, 12));
    let coords = |m: &PolyMesh| -> Vec<[[f64; 3]; 3]> {
        m.triangles().iter().map(|t| t.map(|i| m.vertices[i as usize].to_array())).collect()
    };
    assert_eq!(coords(&stl), coords(&cube));
    let bin = binary_stl(&cube);
    assert_eq!(parse_mesh("cube.STL", &bin).unwrap(), stl);
    assert_eq!(parse_mesh("upload.bin", &bin).unwrap(), stl);
    assert_eq!(parse_mesh("upload", &fixture("cube_ascii.stl")).unwrap(), stl);
    assert_eq!(read_mesh(&fixture_path("cube.obj")).unwrap(), cube);
}

const V3: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

#[test]
fn obj_errors() {
    use ErrorKind::*;
    let f = |body: &str, kind, msg: &str| fails("layout.obj", body.as_bytes(), kind, msg);
    f(&format!("{V3}v 1 NaN 0\nf 1 2 3\n"), NonFinite, "layout.obj:4: vertex coordinate is NaN");
    f(&format!("{V3}v 1 -inf 0\nf 1 2 3\n"), NonFinite, "layout.obj:4: vertex coordinate is infinite");
    f(&format!("{V3}v 1 0.5.1 0\n"), Syntax, "layout.obj:4: cannot read \"0.5.1\" as a number");
    f(&format!("{V3}v 1 2\n"), Syntax, "layout.obj:4: vertex has 2 coordinates, needs 3");
    f(&format!("{V3}f 1 2 a\n"), Syntax, "layout.obj:4: cannot read \"a\" as a vertex index");
    f(&format!("{V3}f 1 2 3\nq 1\n"), Syntax, "layout.obj:5: unknown statement \"q\"");
    f(&format!("{V3}f 0 1 2\n"), BadIndex, "layout.obj:4: index 0 is not valid: OBJ indices start at 1");
    f(&format!("{V3}f 1 2 3\nf 1 2 9051\nv 0 0 1\n"), BadIndex, "layout.obj:5: face refers to vertex 9051, file has 4");
    f(&format!("{V3}f 1 2 -7\n"), BadIndex, "layout.obj:4: face refers to vertex -7, but only 3 come before this line");
    f(&format!("{V3}f 1 2 3\nl 1 4\n"), BadIndex, "layout.obj:5: polyline refers to vertex 4, file has 3");
    f(&format!("{V3}f 1 2\n"), ShortFace, "layout.obj:4: face has 2 vertices, needs at least 3");
    f(&format!("{V3}f 1 2 1 -2\n"), ShortFace, "layout.obj:4: face has only 2 distinct vertices, needs at least 3");
    f(&format!("{V3}f 1 2 3\nl 1\n"), ShortFace, "layout.obj:5: polyline has 1 vertex, needs at least 2");
    f("", Empty, "layout.obj: the file is empty");
    f(&format!("# vertices only\n{V3}"), Empty, "layout.obj: the file has no faces");
    f(&format!("{V3}f 1 2 3\nf 1 2"), Truncated, "layout.obj:5: the file ends early, in the middle of this line (face has 2 vertices, needs at least 3)");
    f(&format!("{V3}f 1 2 3\nv 1.0 2."), Truncated, "layout.obj:5: the file ends early, in the middle of this line (vertex has 2 coordinates, needs 3)");
    fails("layout.obj", b"v 0 0 0\nv 1 0 \xe9\n", Syntax, "layout.obj:2: the line is not valid UTF-8 text");
}

#[test]
fn obj_over_the_element_limit() {
    let n = MAX_ELEMENTS + 1_000_000;
    let mut src = String::with_capacity(8 * n + 64);
    src.push_str(V3);
    for _ in 0..n {
        src.push_str("f 1 2 3\n");
    }
    fails("surface.obj", src.as_bytes(), ErrorKind::TooLarge, "surface.obj: 6000000 faces is over the limit of 5000000");
}

const PLY_HEAD: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
                        element face 1\nproperty list uchar int vertex_indices\nend_header\n";
const PLY_V3: &str = "0 0 0\n1 0 0\n0 1 0\n";

#[test]
fn ply_errors() {
    use ErrorKind::*;
    let f = |body: &str, kind, msg: &str| fails("surface.ply", body.as_bytes(), kind, msg);
    f(&format!("{PLY_HEAD}0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n"), NonFinite, "surface.ply:11: vertex 1: coordinate is infinite");
    f(&format!("{PLY_HEAD}0 0 0\n1 x 0\n"), Syntax, "surface.ply:11: vertex 1: cannot read \"x\" as a number");
    f(&format!("{PLY_HEAD}{PLY_V3}3 0 1 9051\n"), BadIndex, "surface.ply:13: face 0: refers to vertex 9051, file has 3");
    f(&format!("{PLY_HEAD}{PLY_V3}3 0 -1 2\n"), BadIndex, "surface.ply:13: face 0: refers to vertex -1");
    f(&format!("{PLY_HEAD}{PLY_V3}2 0 1\n"), ShortFace, "surface.ply:13: face 0: has 2 vertices, needs at least 3");
    f(&format!("{PLY_HEAD}{PLY_V3}3 0 1 0\n"), ShortFace, "surface.ply:13: face 0: has only 2 distinct vertices, needs at least 3");
    f(&format!("{PLY_HEAD}0 0 0\n1 0 0\n"), Truncated, "surface.ply: vertex 2: file ends early");
    f(&format!("{PLY_HEAD}{PLY_V3}3 0 1"), Truncated, "surface.ply: face 0: file ends early");
    f("", Empty, "surface.ply: the file is empty");
    f(&PLY_HEAD.replace("face 1", "face 0"), Empty, "surface.ply: the file has no faces");
    f("ply\nformat ascii 1.0\nelement vertex 3\n", Truncated, "surface.ply: the file ends inside the header, before \"end_header\"");
    f("ply\nformat ascii 2\nelement vertex 3\nproperty float16 x\n", Syntax, "surface.ply:4: unknown property type \"float16\"");
    f("solid\n", Syntax, "surface.ply:1: not a PLY file: the first line must be \"ply\"");
    f(&PLY_HEAD.replace("face 1", "face 6000000"), TooLarge, "surface.ply: 6000000 faces is over the limit of 5000000");
    f(&PLY_HEAD.replace("vertex 3", "vertex 4000000000"), TooLarge, "surface.ply: 4000000000 vertices is over the limit of 5000000");

    // Binary: the same problems, named by element.
    let cube = parse_mesh("cube.obj", &fixture("cube.obj")).unwrap();
    for big in [false, true] {
        let b = binary_ply(&cube, big);
        let face_bytes = 6 * (1 + 4 * 4);
        fails("surface.ply", &b[..b.len() - face_bytes - 1], Truncated, "surface.ply: vertex 7: file ends early");
        fails("surface.ply", &b[..b.len() - 3], Truncated, "surface.ply: face 5: file ends early");
        let mut nan = cube.clone();
        nan.vertices[3].y = f64::NAN;
        fails("surface.ply", &binary_ply(&nan, big), NonFinite, "surface.ply: vertex 3: coordinate is NaN");
        let mut bad = cube.clone();
        bad.faces[2][1] = 8;
        fails("surface.ply", &binary_ply(&bad, big), BadIndex, "surface.ply: face 2: refers to vertex 8, file has 8");
        bad.faces[2] = vec![1, 2, 1];
        fails("surface.ply", &binary_ply(&bad, big), ShortFace, "surface.ply: face 2: has only 2 distinct vertices, needs at least 3");
    }
}

const STL_TRI: &str = "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n";

#[test]
fn stl_errors() {
    use ErrorKind::*;
    let f = |body: &str, kind, msg: &str| fails("surface.stl", body.as_bytes(), kind, msg);
    f(&STL_TRI.replace("vertex 1 0 0", "vertex 1 nan 0"), NonFinite, "surface.stl:5: vertex coordinate is NaN");
    f(&STL_TRI.replace("vertex 1 0 0", "vertex 1 0 z"), Syntax, "surface.stl:5: cannot read \"z\" as a number");
    f(&STL_TRI.replace("outer loop", "loop"), Syntax, "surface.stl:3: expected \"outer\", found \"loop\"");
    f(&STL_TRI.replace("vertex 1 0 0", "vertex 0 0 0"), ShortFace, "surface.stl:2: facet has only 2 distinct vertices, needs at least 3");
    f(&STL_TRI.replace("   vertex 1 0 0\n", ""), ShortFace, "surface.stl:2: facet has 2 vertices, needs at least 3");
    f(&STL_TRI[..STL_TRI.len() - 11], Truncated, "surface.stl: the file ends early, before \"endsolid\"");
    f(&STL_TRI[..60], Truncated, "surface.stl: triangle 0: file ends early");
    f(&STL_TRI[..STL_TRI.len() - 14], Truncated, "surface.stl:8: the file ends early, in the middle of this line (expected \"endfacet\", found \"endfac\")");
    f("", Empty, "surface.stl: the file is empty");
    f("solid empty\nendsolid empty\n", Empty, "surface.stl: the file has no faces");
    fails("surface.stl", b"solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 \xff\n", Syntax, "surface.stl:4: the line is not valid UTF-8 text");

    let cube = parse_mesh("cube.obj", &fixture("cube.obj")).unwrap();
    let b = binary_stl(&cube);
    fails("surface.stl", &b[..b.len() - 20], Truncated, "surface.stl: the file ends early: the header says 12 triangles (684 bytes), the file has 664 bytes");
    // (A binary header that starts with "solid" and is cut before the count reads as ASCII.)
    let mut head = b[..40].to_vec();
    head[0] = b'S';
    head[1] = b'T';
    fails("surface.stl", &head, Truncated, "surface.stl: the file ends early: 40 bytes, a binary STL header alone has 84");
    let mut long = b.clone();
    long.extend([0u8; 7]);
    fails("surface.stl", &long, Syntax, "surface.stl: the file has 691 bytes, but the header's 12 triangles take 684");
    let mut nan = b.clone();
    nan[84 + 50 * 5 + 12 + 4..][..4].copy_from_slice(&f32::INFINITY.to_le_bytes());
    fails("surface.stl", &nan, NonFinite, "surface.stl: triangle 5: coordinate is infinite");
    let mut short = b.clone();
    let (a, c) = (84 + 50 * 7 + 12, 84 + 50 * 7 + 24);
    short.copy_within(a..a + 12, c);
    fails("surface.stl", &short, ShortFace, "surface.stl: triangle 7: has only 2 distinct vertices, needs at least 3");
    let mut none = b[..84].to_vec();
    none[80..84].copy_from_slice(&0u32.to_le_bytes());
    fails("surface.stl", &none, Empty, "surface.stl: the file has no faces");
}

#[test]
fn reading_files() {
    let e = read_mesh(Path::new("no/such/dir/surface.obj")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Io);
    assert!(e.to_string().starts_with("no/such/dir/surface.obj: cannot read the file: "), "{e}");
    // A sparse file just over the limit is refused from its size alone.
    let dir = std::env::temp_dir().join(format!("paneling-bad-input-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let big = dir.join("huge.obj");
    std::fs::File::create(&big).unwrap().set_len(MAX_FILE_BYTES + 1).unwrap();
    let e = read_mesh(&big).unwrap_err();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(e.kind, ErrorKind::TooLarge);
    assert_eq!(e.to_string(), format!("{}: the file is 1073741825 bytes, over the limit of 1073741824 bytes (1 GiB)", big.display()));
}

/// A deterministic 64-bit linear congruential generator.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Every reader, and the dispatcher under several names; Ok results must be valid meshes.
fn feed_all(bytes: &[u8]) {
    let results = [
        obj::parse("f.obj", bytes),
        ply::parse("f.ply", bytes),
        stl::parse("f.stl", bytes),
        parse_mesh("f", bytes),
    ];
    for m in results.iter().flatten() {
        assert_valid(m);
    }
}

#[test]
fn garbage_bytes_do_not_panic() {
    let mut r = Lcg(12345);
    let prefixes: [&[u8]; 6] = [
        b"",
        b"v 1 2 3\nf ",
        b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uint int vertex_indices\nend_header\n",
        b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list int int vertex_indices\nend_header\n",
        b"solid x\nfacet normal 0 0 1\nouter loop\nvertex ",
        b"ply\nformat binary_big_endian 1.0\nelement face 2\nproperty list int uchar vertex_indices\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\nend_header\n",
    ];
    const ALPHABET: &[u8] = b"0123456789 -+.e/\n\nvfl#\\naninf\r";
    for k in 0..2000 {
        let mut b = prefixes[k % prefixes.len()].to_vec();
        let len = r.below(400);
        let text = k % 3 == 0;
        for _ in 0..len {
            let x = r.next() as u8;
            b.push(if text { ALPHABET[x as usize % ALPHABET.len()] } else { x });
        }
        if k % 7 == 0 && b.len() > 84 {
            // Make the size fit a binary STL header count.
            let n = ((b.len() - 84) / 50) as u32;
            b.truncate(84 + 50 * n as usize);
            b[80..84].copy_from_slice(&n.to_le_bytes());
        }
        feed_all(&b);
    }
}

#[test]
fn mutated_fixtures_do_not_panic() {
    let cube = parse_mesh("cube.obj", &fixture("cube.obj")).unwrap();
    let seeds = [
        fixture("cube.obj"),
        fixture("cube_ascii.ply"),
        fixture("cube_ascii.stl"),
        binary_ply(&cube, false),
        binary_ply(&cube, true),
        binary_stl(&cube),
    ];
    let mut r = Lcg(987654321);
    let mut ok = 0;
    for seed in &seeds {
        for _ in 0..300 {
            let mut b = seed.clone();
            for _ in 0..1 + r.below(4) {
                let at = r.below(b.len());
                match r.below(6) {
                    0 => b[at] = r.next() as u8,
                    1 => b[at] ^= 1 << r.below(8),
                    2 => b.truncate(at),
                    3 => b.insert(at, b"0123456789-.\n /"[r.below(15)]),
                    4 if !b.is_empty() => {
                        b.remove(at);
                    }
                    _ => {
                        let from = r.below(b.len());
                        let piece: Vec<u8> = b[from..(from + r.below(16)).min(b.len())].to_vec();
                        b.splice(at..at, piece);
                    }
                }
                if b.is_empty() {
                    break;
                }
            }
            let names = ["m.obj", "m.ply", "m.stl", "m"];
            for name in names {
                if let Ok(m) = parse_mesh(name, &b) {
                    assert_valid(&m);
                    ok += 1;
                }
            }
            feed_all(&b);
        }
    }
    // Some mutations (in comments, names, padding) leave a readable mesh.
    assert!(ok > 0);
}
