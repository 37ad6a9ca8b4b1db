//! STL reader, ASCII and binary, into an indexed [`PolyMesh`]: vertices with exactly equal
//! coordinates are welded. Our own reader (not stl_io), so errors name the line or triangle.

use crate::geom::PolyMesh;
use crate::io::error::{ErrorKind, InputError};
use crate::io::mesh_file::{check_counts, non_finite, short_face, Welder};
use glam::DVec3;

const HEADER: usize = 84;
const TRIANGLE: usize = 50;

/// Reads an ASCII or binary STL file; `file` names it in errors.
pub fn parse(file: &str, bytes: &[u8]) -> Result<PolyMesh, InputError> {
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(InputError::file(file, ErrorKind::Empty, "the file is empty"));
    }
    if !binary_size_matches(bytes) && looks_ascii(bytes) {
        parse_ascii(file, bytes)
    } else {
        parse_binary(file, bytes)
    }
}

/// True when the bytes are exactly `84 + 50 * n` long, `n` being the count at bytes 80..84.
pub fn binary_size_matches(bytes: &[u8]) -> bool {
    match triangle_count(bytes) {
        Some(n) => bytes.len() as u64 == HEADER as u64 + TRIANGLE as u64 * n as u64,
        None => false,
    }
}

fn triangle_count(bytes: &[u8]) -> Option<u32> {
    let c: [u8; 4] = bytes.get(80..84)?.try_into().ok()?;
    Some(u32::from_le_bytes(c))
}

/// Starts with `solid` and has no NUL byte early on (a binary count almost always has one).
fn looks_ascii(bytes: &[u8]) -> bool {
    let start = bytes.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(bytes.len());
    let head = &bytes[..bytes.len().min(1024)];
    bytes[start..].get(..5).is_some_and(|s| s.eq_ignore_ascii_case(b"solid")) && !head.contains(&0)
}

fn parse_binary(file: &str, bytes: &[u8]) -> Result<PolyMesh, InputError> {
    let Some(n) = triangle_count(bytes) else {
        return Err(InputError::file(
            file,
            ErrorKind::Truncated,
            format!("the file ends early: {} bytes, a binary STL header alone has 84", bytes.len()),
        ));
    };
    let need = HEADER as u64 + TRIANGLE as u64 * n as u64;
    let have = bytes.len() as u64;
    if have < need {
        return Err(InputError::file(
            file,
            ErrorKind::Truncated,
            format!("the file ends early: the header says {n} triangles ({need} bytes), the file has {have} bytes"),
        ));
    }
    if have > need {
        return Err(InputError::file(
            file,
            ErrorKind::Syntax,
            format!("the file has {have} bytes, but the header's {n} triangles take {need}"),
        ));
    }
    check_counts(file, 0, n as u64)?;
    if n == 0 {
        return Err(InputError::file(file, ErrorKind::Empty, "the file has no faces"));
    }
    let mut w = Welder::default();
    let mut faces = Vec::with_capacity(n as usize);
    for (t, tri) in bytes[HEADER..].chunks_exact(TRIANGLE).enumerate() {
        let element = || format!("triangle {t}");
        let mut face = Vec::with_capacity(3);
        for k in 0..3 {
            let mut c = [0.0f64; 3];
            for (j, c) in c.iter_mut().enumerate() {
                let at = 12 + 12 * k + 4 * j;
                let b: [u8; 4] = tri.get(at..at + 4).and_then(|s| s.try_into().ok()).unwrap_or_default();
                *c = f32::from_le_bytes(b) as f64;
                if let Some(what) = non_finite(*c) {
                    return Err(InputError::element(file, element(), ErrorKind::NonFinite, format!("coordinate is {what}")));
                }
            }
            face.push(w.index(DVec3::from_array(c)));
        }
        if let Some(msg) = short_face(&face, 3) {
            return Err(InputError::element(file, element(), ErrorKind::ShortFace, msg));
        }
        faces.push(face);
    }
    check_counts(file, w.vertices.len() as u64, 0)?;
    Ok(PolyMesh { vertices: w.vertices, faces, lines: Vec::new() })
}

/// One non-blank line: its number, keyword and the tokens after it.
struct Line<'a> {
    no: usize,
    keyword: &'a str,
    rest: std::str::SplitAsciiWhitespace<'a>,
}

/// Numbered pieces of the body between newlines.
type Lines<'a> = std::iter::Enumerate<std::slice::Split<'a, u8, fn(&u8) -> bool>>;

struct Ascii<'a> {
    file: &'a str,
    pieces: Lines<'a>,
    /// The number of the last line when the file does not end in a newline.
    cut_line: Option<usize>,
}

fn is_newline(b: &u8) -> bool {
    *b == b'\n'
}

impl<'a> Ascii<'a> {
    fn err(&self, line: usize, kind: ErrorKind, msg: impl Into<String>) -> InputError {
        let mut e = InputError::line(self.file, line, kind, msg);
        if kind == ErrorKind::Syntax && self.cut_line == Some(line) {
            e.kind = ErrorKind::Truncated;
            e.message = format!("the file ends early, in the middle of this line ({})", e.message);
        }
        e
    }

    /// The next non-blank line, `None` at the end of the file.
    fn next(&mut self) -> Result<Option<Line<'a>>, InputError> {
        for (i, piece) in self.pieces.by_ref() {
            let piece = piece.strip_suffix(b"\r").unwrap_or(piece);
            if piece.iter().all(|b| b.is_ascii_whitespace()) {
                continue;
            }
            let Ok(text) = std::str::from_utf8(piece) else {
                return Err(InputError::line(self.file, i + 1, ErrorKind::Syntax, "the line is not valid UTF-8 text"));
            };
            let mut rest = text.split_ascii_whitespace();
            let keyword = rest.next().unwrap_or("");
            return Ok(Some(Line { no: i + 1, keyword, rest }));
        }
        Ok(None)
    }

    fn expect(&self, line: &Line, want: &str) -> Result<(), InputError> {
        if line.keyword.eq_ignore_ascii_case(want) {
            Ok(())
        } else {
            Err(self.err(line.no, ErrorKind::Syntax, format!("expected \"{want}\", found \"{}\"", shorten(line.keyword))))
        }
    }
}

fn shorten(s: &str) -> String {
    s.chars().take(24).collect()
}

fn parse_ascii(file: &str, bytes: &[u8]) -> Result<PolyMesh, InputError> {
    let ends_in_newline = bytes.last() == Some(&b'\n');
    let line_count = bytes.iter().filter(|&&b| b == b'\n').count() + 1;
    let mut a = Ascii {
        file,
        pieces: bytes.split(is_newline as fn(&u8) -> bool).enumerate(),
        cut_line: (!ends_in_newline).then_some(line_count),
    };
    let mut w = Welder::default();
    let mut faces: Vec<Vec<u32>> = Vec::new();
    let mut in_solid = false;
    let ends_early = |t: usize| InputError::element(file, format!("triangle {t}"), ErrorKind::Truncated, "file ends early");
    loop {
        let Some(line) = a.next()? else {
            if in_solid {
                return Err(InputError::file(file, ErrorKind::Truncated, "the file ends early, before \"endsolid\""));
            }
            break;
        };
        if !in_solid {
            a.expect(&line, "solid")?;
            in_solid = true;
            continue;
        }
        if line.keyword.eq_ignore_ascii_case("endsolid") {
            in_solid = false;
            continue;
        }
        if !line.keyword.eq_ignore_ascii_case("facet") {
            let msg = format!("expected \"facet\" or \"endsolid\", found \"{}\"", shorten(line.keyword));
            return Err(a.err(line.no, ErrorKind::Syntax, msg));
        }
        let t = faces.len();
        let facet_line = line.no;
        let line = a.next()?.ok_or_else(|| ends_early(t))?;
        a.expect(&line, "outer")?;
        let mut face = Vec::with_capacity(3);
        loop {
            let mut line = a.next()?.ok_or_else(|| ends_early(t))?;
            if line.keyword.eq_ignore_ascii_case("endloop") {
                break;
            }
            a.expect(&line, "vertex")?;
            let mut c = [0.0f64; 3];
            for (k, c) in c.iter_mut().enumerate() {
                let Some(tok) = line.rest.next() else {
                    return Err(a.err(line.no, ErrorKind::Syntax, format!("vertex has {k} coordinates, needs 3")));
                };
                *c = tok.parse().map_err(|_| {
                    a.err(line.no, ErrorKind::Syntax, format!("cannot read \"{}\" as a number", shorten(tok)))
                })?;
                if let Some(what) = non_finite(*c) {
                    return Err(a.err(line.no, ErrorKind::NonFinite, format!("vertex coordinate is {what}")));
                }
            }
            face.push(w.index(DVec3::from_array(c)));
        }
        let line = a.next()?.ok_or_else(|| ends_early(t))?;
        a.expect(&line, "endfacet")?;
        if let Some(msg) = short_face(&face, 3) {
            return Err(InputError::line(file, facet_line, ErrorKind::ShortFace, format!("facet {msg}")));
        }
        faces.push(face);
    }
    check_counts(file, w.vertices.len() as u64, faces.len() as u64)?;
    if faces.is_empty() {
        return Err(InputError::file(file, ErrorKind::Empty, "the file has no faces"));
    }
    Ok(PolyMesh { vertices: w.vertices, faces, lines: Vec::new() })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRI: &str = "solid t\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n\
                       facet normal 0 0 1\n outer loop\n  vertex 1 0 0\n  vertex 1 1 0\n  vertex 0 1 0\n endloop\nendfacet\nendsolid t\n";

    fn binary(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        for t in tris {
            b.extend_from_slice(&[0u8; 12]);
            for v in t {
                for c in v {
                    b.extend_from_slice(&c.to_le_bytes());
                }
            }
            b.extend_from_slice(&[0u8; 2]);
        }
        b
    }

    #[test]
    fn ascii_welds() {
        let m = parse("t.stl", TRI.as_bytes()).unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.faces, vec![vec![0, 1, 2], vec![1, 3, 2]]);
        let upper = TRI.to_uppercase();
        assert_eq!(parse("t.stl", upper.as_bytes()).unwrap().faces.len(), 2);
    }

    #[test]
    fn binary_welds_even_with_solid_header() {
        let mut b = binary(&[[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]], [[1., 0., 0.], [1., 1., 0.], [-0., 1., 0.]]]);
        b[..5].copy_from_slice(b"solid");
        let m = parse("t.stl", &b).unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.faces, vec![vec![0, 1, 2], vec![1, 3, 2]]);
    }

    #[test]
    fn binary_errors() {
        let good = binary(&[[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]]);
        let e = parse("t.stl", &good[..100]).unwrap_err();
        assert_eq!(e.kind, ErrorKind::Truncated);
        assert_eq!(e.to_string(), "t.stl: the file ends early: the header says 1 triangles (134 bytes), the file has 100 bytes");
        assert_eq!(parse("t.stl", &good[..50]).unwrap_err().to_string(), "t.stl: the file ends early: 50 bytes, a binary STL header alone has 84");
        let mut long = good.clone();
        long.push(0);
        assert_eq!(parse("t.stl", &long).unwrap_err().kind, ErrorKind::Syntax);
        let e = parse("t.stl", &binary(&[[[0., f32::NAN, 0.], [1., 0., 0.], [0., 1., 0.]]])).unwrap_err();
        assert_eq!(e.to_string(), "t.stl: triangle 0: coordinate is NaN");
        let e = parse("t.stl", &binary(&[[[0., 0., 0.], [1., 0., 0.], [0., 0., 0.]]])).unwrap_err();
        assert_eq!((e.kind, e.to_string()), (ErrorKind::ShortFace, "t.stl: triangle 0: has only 2 distinct vertices, needs at least 3".into()));
        assert_eq!(parse("t.stl", &binary(&[])).unwrap_err().to_string(), "t.stl: the file has no faces");
    }

    #[test]
    fn ascii_errors() {
        let e = |s: &str| parse("t.stl", s.as_bytes()).unwrap_err().to_string();
        assert_eq!(e(&TRI.replace("vertex 1 1 0", "vertex 1 nan 0")), "t.stl:12: vertex coordinate is NaN");
        assert_eq!(e(&TRI.replace("vertex 1 1 0", "vertex 1 x 0")), "t.stl:12: cannot read \"x\" as a number");
        assert_eq!(e(&TRI.replace("vertex 1 1 0", "vertex 1 1")), "t.stl:12: vertex has 2 coordinates, needs 3");
        assert_eq!(e(&TRI.replace("vertex 1 1 0", "vertex 1 0 0")), "t.stl:9: facet has only 2 distinct vertices, needs at least 3");
        assert_eq!(e(&TRI.replace("  vertex 1 1 0\n", "")), "t.stl:9: facet has 2 vertices, needs at least 3");
        assert_eq!(e(&TRI.replace("endfacet\nendsolid", "endfacet\nfoo\nendsolid")), "t.stl:16: expected \"facet\" or \"endsolid\", found \"foo\"");
        assert_eq!(e(&TRI[..TRI.len() - 11]), "t.stl: the file ends early, before \"endsolid\"");
        assert_eq!(e(&TRI[..TRI.len() - 28]), "t.stl: triangle 1: file ends early");
        assert_eq!(
            e(&TRI[..TRI.len() - 25]),
            "t.stl:14: the file ends early, in the middle of this line (expected \"vertex\", found \"end\")"
        );
    }
}
