//! Wavefront OBJ reader: `v`, `f` and `l` into a [`PolyMesh`], with the 1-based line of every
//! problem. Our own line reader (not tobj): tobj reports no line numbers and silently repairs
//! bad indices. `vn`, `vt`, groups, smoothing, materials and free-form statements are ignored.

use crate::geom::PolyMesh;
use crate::io::error::{ErrorKind, InputError};
use crate::io::mesh_file::{check_counts, non_finite, short_face, too_many, MAX_ELEMENTS};
use glam::DVec3;

/// Statements that are valid OBJ but carry nothing the solver uses.
const IGNORED: &[&str] = &[
    "vn", "vt", "vp", "g", "o", "s", "usemtl", "mtllib", "p", "cstype", "deg", "bmat", "step", "curv",
    "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end", "con", "mg", "bevel", "c_interp",
    "d_interp", "lod", "usemap", "maplib", "shadow_obj", "trace_obj", "ctech", "stech", "call", "csh",
];

/// Reads an OBJ file. `file` names it in errors (`layout.obj:812: face refers to vertex 9051,
/// file has 9000`). Faces may refer to vertices defined later; negative indices count back
/// from the last vertex read so far.
pub fn parse(file: &str, bytes: &[u8]) -> Result<PolyMesh, InputError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(InputError::file(file, ErrorKind::Empty, "the file is empty"));
    }
    let ends_in_newline = bytes.last() == Some(&b'\n');
    let last_piece = bytes.iter().filter(|&&b| b == b'\n').count();
    let mut r = Reader { file, ..Reader::default() };
    let mut joined: Vec<u8> = Vec::new();
    let mut start_line = 0;
    let mut cut_line = None;
    for (i, piece) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = i + 1;
        let piece = piece.strip_suffix(b"\r").unwrap_or(piece);
        let trimmed = trim_end(piece);
        let is_last = i == last_piece;
        if let Some(body) = trimmed.strip_suffix(b"\\") {
            if !is_last && !piece.starts_with(b"#") {
                if joined.is_empty() {
                    start_line = line;
                }
                joined.extend_from_slice(body);
                joined.push(b' ');
                continue;
            }
        }
        let continued = !joined.is_empty();
        let (text, at) = if continued {
            joined.extend_from_slice(piece);
            (&joined[..], start_line)
        } else {
            (piece, line)
        };
        let unterminated = is_last && (!ends_in_newline || continued);
        if unterminated {
            cut_line = Some(at);
        }
        if let Err(e) = r.statement(text, at) {
            return Err(if unterminated { truncated(e) } else { e });
        }
        joined.clear();
    }
    r.finish(cut_line)
}

/// A syntax error or short face on a last line cut short becomes Truncated.
fn truncated(e: InputError) -> InputError {
    match e.kind {
        ErrorKind::Syntax | ErrorKind::ShortFace => cut(e),
        _ => e,
    }
}

fn cut(e: InputError) -> InputError {
    InputError {
        kind: ErrorKind::Truncated,
        message: format!("the file ends early, in the middle of this line ({})", e.message),
        ..e
    }
}

fn trim_end(s: &[u8]) -> &[u8] {
    let n = s.iter().rposition(|b| !b.is_ascii_whitespace()).map_or(0, |p| p + 1);
    &s[..n]
}

#[derive(Default)]
struct Reader<'a> {
    file: &'a str,
    mesh: PolyMesh,
    /// The line of each face and each `l` element, for range errors found at the end.
    face_lines: Vec<usize>,
    polyline_lines: Vec<usize>,
    vertex_count: u64,
    face_count: u64,
    polyline_count: u64,
    /// The first index too large for a u32 (stored as u32::MAX): (line, index as written).
    huge: Option<(usize, i64)>,
    scratch: Vec<u32>,
}

impl Reader<'_> {
    fn err(&self, line: usize, kind: ErrorKind, msg: impl Into<String>) -> InputError {
        InputError::line(self.file, line, kind, msg)
    }

    fn statement(&mut self, text: &[u8], line: usize) -> Result<(), InputError> {
        if text.first() == Some(&b'#') {
            return Ok(());
        }
        let text = match text.iter().position(|&b| b == b'#') {
            Some(p) => &text[..p],
            None => text,
        };
        if text.iter().all(|b| b.is_ascii_whitespace()) {
            return Ok(());
        }
        let text = std::str::from_utf8(text)
            .map_err(|_| self.err(line, ErrorKind::Syntax, "the line is not valid UTF-8 text"))?;
        let mut toks = text.split_ascii_whitespace();
        let Some(keyword) = toks.next() else { return Ok(()) };
        match keyword {
            "v" => self.vertex(toks, line),
            "f" => self.face(toks, line, false),
            "l" => self.face(toks, line, true),
            k if IGNORED.contains(&k) => Ok(()),
            k => {
                let shown: String = k.chars().take(24).collect();
                Err(self.err(line, ErrorKind::Syntax, format!("unknown statement \"{shown}\"")))
            }
        }
    }

    fn vertex<'t>(&mut self, toks: impl Iterator<Item = &'t str>, line: usize) -> Result<(), InputError> {
        let mut c = [0.0f64; 3];
        let mut n = 0;
        for tok in toks.take(3) {
            let v: f64 = tok.parse().map_err(|_| {
                self.err(line, ErrorKind::Syntax, format!("cannot read \"{}\" as a number", shorten(tok)))
            })?;
            if let Some(what) = non_finite(v) {
                return Err(self.err(line, ErrorKind::NonFinite, format!("vertex coordinate is {what}")));
            }
            c[n] = v;
            n += 1;
        }
        if n < 3 {
            return Err(self.err(line, ErrorKind::Syntax, format!("vertex has {n} coordinates, needs 3")));
        }
        self.vertex_count += 1;
        if self.mesh.vertices.len() < MAX_ELEMENTS {
            self.mesh.vertices.push(DVec3::from_array(c));
        }
        Ok(())
    }

    /// An `f` (face) or `l` (polyline) statement.
    fn face<'t>(&mut self, toks: impl Iterator<Item = &'t str>, line: usize, polyline: bool) -> Result<(), InputError> {
        let what = if polyline { "polyline" } else { "face" };
        let mut idx = std::mem::take(&mut self.scratch);
        idx.clear();
        for tok in toks {
            let vpart = tok.split('/').next().unwrap_or(tok);
            let v: i64 = vpart.parse().map_err(|_| {
                self.err(line, ErrorKind::Syntax, format!("cannot read \"{}\" as a vertex index", shorten(tok)))
            })?;
            let i = if v == 0 {
                return Err(self.err(line, ErrorKind::BadIndex, "index 0 is not valid: OBJ indices start at 1"));
            } else if v < 0 {
                let r = self.vertex_count as i64 + v;
                if r < 0 {
                    let n = self.vertex_count;
                    return Err(self.err(
                        line,
                        ErrorKind::BadIndex,
                        format!("{what} refers to vertex {v}, but only {n} come before this line"),
                    ));
                }
                r as u32
            } else if v > u32::MAX as i64 {
                if self.huge.is_none() {
                    self.huge = Some((line, v));
                }
                u32::MAX
            } else {
                (v - 1) as u32
            };
            idx.push(i);
        }
        let need = if polyline { 2 } else { 3 };
        if let Some(msg) = short_face(&idx, need) {
            return Err(self.err(line, ErrorKind::ShortFace, format!("{what} {msg}")));
        }
        let (count, list, lines) = if polyline {
            (&mut self.polyline_count, &mut self.mesh.lines, &mut self.polyline_lines)
        } else {
            (&mut self.face_count, &mut self.mesh.faces, &mut self.face_lines)
        };
        *count += 1;
        if list.len() < MAX_ELEMENTS {
            list.push(idx.clone());
            lines.push(line);
        }
        self.scratch = idx;
        Ok(())
    }

    /// Limits, emptiness and the index ranges, once all vertices are known.
    /// `cut_line`: the line of the last statement when the file ends in its middle.
    fn finish(self, cut_line: Option<usize>) -> Result<PolyMesh, InputError> {
        check_counts(self.file, self.vertex_count, self.face_count)?;
        if self.polyline_count > MAX_ELEMENTS as u64 {
            return Err(too_many(self.file, self.polyline_count, "polylines"));
        }
        if self.face_count == 0 {
            return Err(InputError::file(self.file, ErrorKind::Empty, "the file has no faces"));
        }
        let n = self.mesh.vertices.len() as u64;
        let first_bad = |list: &[Vec<u32>], lines: &[usize]| {
            list.iter()
                .zip(lines)
                .find_map(|(f, &l)| f.iter().find(|&&i| i as u64 >= n).map(|&i| (l, i)))
        };
        let bad_face = first_bad(&self.mesh.faces, &self.face_lines).map(|(l, i)| (l, i, "face"));
        let bad_line = first_bad(&self.mesh.lines, &self.polyline_lines).map(|(l, i)| (l, i, "polyline"));
        let bad = match (bad_face, bad_line) {
            (Some(a), Some(b)) => Some(if b.0 < a.0 { b } else { a }),
            (a, b) => a.or(b),
        };
        if let Some((line, i, what)) = bad {
            let shown = match self.huge {
                Some((hl, v)) if i == u32::MAX && hl == line => v,
                _ => i as i64 + 1,
            };
            let e = self.err(line, ErrorKind::BadIndex, format!("{what} refers to vertex {shown}, file has {n}"));
            return Err(if cut_line == Some(line) { cut(e) } else { e });
        }
        Ok(self.mesh)
    }
}

/// At most 24 characters of a token, for messages.
fn shorten(tok: &str) -> String {
    let s: String = tok.chars().take(24).collect();
    if s.len() < tok.len() {
        format!("{s}...")
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(src: &str) -> InputError {
        parse("t.obj", src.as_bytes()).unwrap_err()
    }

    #[test]
    fn reads_all_face_forms() {
        let src = "# cube corner\nmtllib a.mtl\no thing\ng g1\ns off\nusemtl m\nv 0 0 0\nv 1 0 0\nv 1 1 0 1.0\n\
                   vt 0 0\nvn 0 0 1\nv 0 1 0 0.5 0.5 0.5\nf 1 2 3\nf 1/1 3/1 4/1\nf 1//1 2//1 4//1\n\
                   f -4/1/1 -3/1/1 -2/1/1 -1/1/1\nl 1 2 3\nf 1 \\\n 2 4\r\n";
        let m = parse("t.obj", src.as_bytes()).unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.vertices[2], DVec3::new(1.0, 1.0, 0.0));
        assert_eq!(m.faces, vec![vec![0, 1, 2], vec![0, 2, 3], vec![0, 1, 3], vec![0, 1, 2, 3], vec![0, 1, 3]]);
        assert_eq!(m.lines, vec![vec![0, 1, 2]]);
    }

    #[test]
    fn forward_references_and_no_trailing_newline() {
        let m = parse("t.obj", b"f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0").unwrap();
        assert_eq!(m.faces, vec![vec![0, 1, 2]]);
        let m = parse("t.obj", b"\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 # tri\n# caf\xE9\n").unwrap();
        assert_eq!(m.faces.len(), 1);
    }

    #[test]
    fn error_messages() {
        let v3 = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        assert_eq!(err("v 0 0 0\nv nan 0 0\n").to_string(), "t.obj:2: vertex coordinate is NaN");
        assert_eq!(err("v 0 inf 0\n").to_string(), "t.obj:1: vertex coordinate is infinite");
        assert_eq!(err("v 0 1e999 0\n").kind, ErrorKind::NonFinite);
        assert_eq!(err("v 0 1,5 0\n").to_string(), "t.obj:1: cannot read \"1,5\" as a number");
        assert_eq!(err("v 0 1\nf 1 1 1\n").to_string(), "t.obj:1: vertex has 2 coordinates, needs 3");
        let e = err(&format!("{v3}f 1 0 2\n"));
        assert_eq!((e.kind, e.to_string()), (ErrorKind::BadIndex, "t.obj:4: index 0 is not valid: OBJ indices start at 1".into()));
        let e = err(&format!("{v3}f 1 2 3\nf 1 2 9051\n"));
        assert_eq!((e.kind, e.to_string()), (ErrorKind::BadIndex, "t.obj:5: face refers to vertex 9051, file has 3".into()));
        assert_eq!(err(&format!("{v3}f 1 2 3\nl 1 7\n")).to_string(), "t.obj:5: polyline refers to vertex 7, file has 3");
        assert_eq!(err(&format!("{v3}f 1 2 99999999999\n")).to_string(), "t.obj:4: face refers to vertex 99999999999, file has 3");
        assert_eq!(err(&format!("{v3}f 1 2 -4\n")).to_string(), "t.obj:4: face refers to vertex -4, but only 3 come before this line");
        assert_eq!(err(&format!("{v3}f 1 x 3\n")).to_string(), "t.obj:4: cannot read \"x\" as a vertex index");
        let e = err(&format!("{v3}f 1 2\n"));
        assert_eq!((e.kind, e.to_string()), (ErrorKind::ShortFace, "t.obj:4: face has 2 vertices, needs at least 3".into()));
        assert_eq!(err(&format!("{v3}f 1 2 2 1\n")).to_string(), "t.obj:4: face has only 2 distinct vertices, needs at least 3");
        assert_eq!(err(&format!("{v3}f 1 2 3\nl 2\n")).to_string(), "t.obj:5: polyline has 1 vertex, needs at least 2");
        assert_eq!(err(&format!("{v3}f 1 2 3\nl 2 2\n")).to_string(), "t.obj:5: polyline has only 1 distinct vertex, needs at least 2");
        let e = err("");
        assert_eq!((e.kind, e.to_string()), (ErrorKind::Empty, "t.obj: the file is empty".into()));
        assert_eq!(err(" \n\n").kind, ErrorKind::Empty);
        assert_eq!(err(&format!("# only vertices\n{v3}")).to_string(), "t.obj: the file has no faces");
        assert_eq!(err("vx 1 2 3\n").to_string(), "t.obj:1: unknown statement \"vx\"");
        let e = parse("t.obj", b"v 0 0 0\nv 1 \xff 0\n").unwrap_err();
        assert_eq!(e.to_string(), "t.obj:2: the line is not valid UTF-8 text");
    }

    #[test]
    fn truncated_last_line() {
        let v3 = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        let e = err(&format!("{v3}f 1 2 3\nf 1 2"));
        assert_eq!(e.kind, ErrorKind::Truncated);
        assert_eq!(e.to_string(), "t.obj:5: the file ends early, in the middle of this line (face has 2 vertices, needs at least 3)");
        let e = err(&format!("{v3}f 1 2 3\nv 1.0 2."));
        assert_eq!(e.to_string(), "t.obj:5: the file ends early, in the middle of this line (vertex has 2 coordinates, needs 3)");
        assert_eq!(err(&format!("{v3}f 1 2 3\nf 1 2 9")).kind, ErrorKind::Truncated);
        assert_eq!(err(&format!("{v3}f 1 2 3\nf 1 2 0")).kind, ErrorKind::BadIndex);
        assert_eq!(err(&format!("{v3}f 1 2 3\nf 1 2 \\\n")).kind, ErrorKind::Truncated);
        // A cut number that still reads is fine.
        assert!(parse("t.obj", format!("{v3}f 1 2 3\nv 1.0 2.0 3.").as_bytes()).is_ok());
        // With a final newline it is an ordinary short face.
        assert_eq!(err(&format!("{v3}f 1 2 3\nf 1 2\n")).kind, ErrorKind::ShortFace);
    }

    #[test]
    fn continuation_reports_first_line() {
        let e = err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 \\\n 2 \\\n 9\n");
        assert_eq!(e.to_string(), "t.obj:4: face refers to vertex 9, file has 3");
    }
}

/// Writes a polygon mesh as OBJ (`v`, `f`, and `l` for its polylines), 1-based indices.
pub fn write(mesh: &PolyMesh) -> String {
    use std::fmt::Write;
    let mut s = String::with_capacity(mesh.vertices.len() * 40 + mesh.faces.len() * 24);
    for v in &mesh.vertices {
        let _ = writeln!(s, "v {} {} {}", v.x, v.y, v.z);
    }
    for (tag, list) in [("f", &mesh.faces), ("l", &mesh.lines)] {
        for f in list.iter() {
            s.push_str(tag);
            for &i in f {
                let _ = write!(s, " {}", i + 1);
            }
            s.push('\n');
        }
    }
    s
}

#[cfg(test)]
mod write_tests {
    #[test]
    fn write_then_parse_round_trips() {
        let m = super::PolyMesh {
            vertices: vec![glam::DVec3::ZERO, glam::DVec3::X, glam::DVec3::new(0.1, 1.0 / 3.0, 2.0)],
            faces: vec![vec![0, 1, 2]],
            lines: vec![vec![0, 2]],
        };
        assert_eq!(super::parse("m.obj", super::write(&m).as_bytes()).unwrap(), m);
    }
}
