//! PLY reader (ASCII, binary little and big endian) into a [`PolyMesh`]: `vertex` x, y, z and
//! `face` `vertex_indices` (or `vertex_index`) lists; other properties and elements are skipped.
//! Our own reader (not ply-rs-bw), so errors name the header line or the element
//! (`surface.ply: vertex 17: file ends early`) and header counts never size an allocation.

use crate::geom::PolyMesh;
use crate::io::error::{ErrorKind, InputError};
use crate::io::mesh_file::{check_counts, non_finite, short_face};
use glam::DVec3;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scalar { I8, U8, I16, U16, I32, U32, F32, F64 }

impl Scalar {
    fn from_name(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
    fn is_int(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Debug, Clone, Copy)]
enum Prop { Scalar(Scalar), List(Scalar, Scalar) }

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    line: usize,
    props: Vec<(String, Prop)>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding { Ascii, Little, Big }

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Byte offset of the body and the number of header lines.
    body: usize,
    lines: usize,
}

/// Reads a PLY file; `file` names it in errors.
pub fn parse(file: &str, bytes: &[u8]) -> Result<PolyMesh, InputError> {
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(InputError::file(file, ErrorKind::Empty, "the file is empty"));
    }
    let h = header(file, bytes)?;
    let body = bytes.get(h.body..).unwrap_or(&[]);
    match h.encoding {
        Encoding::Ascii => read_body(file, &h, Ascii::new(body, h.lines)),
        e => read_body(file, &h, Binary { b: body, pos: 0, big: e == Encoding::Big }),
    }
}

fn header(file: &str, bytes: &[u8]) -> Result<Header, InputError> {
    let err = |line: usize, msg: String| InputError::line(file, line, ErrorKind::Syntax, msg);
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut pos = 0;
    let mut no = 0;
    while pos < bytes.len() {
        no += 1;
        let end = bytes[pos..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |p| pos + p);
        let raw = &bytes[pos..end];
        pos = (end + 1).min(bytes.len());
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let Ok(text) = std::str::from_utf8(raw) else {
            return Err(err(no, "the header line is not valid UTF-8 text".into()));
        };
        let toks: Vec<&str> = text.split_ascii_whitespace().collect();
        if no == 1 {
            if toks != ["ply"] {
                return Err(err(1, "not a PLY file: the first line must be \"ply\"".into()));
            }
            continue;
        }
        match toks.first().copied() {
            None | Some("comment") | Some("obj_info") => {}
            Some("format") => {
                encoding = Some(match toks.get(1).copied() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::Little,
                    Some("binary_big_endian") => Encoding::Big,
                    f => return Err(err(no, format!("unknown PLY format \"{}\"", shorten(f.unwrap_or(""))))),
                });
            }
            Some("element") => {
                let (Some(name), Some(count), None) = (toks.get(1), toks.get(2), toks.get(3)) else {
                    return Err(err(no, "an element line needs a name and a count".into()));
                };
                let count = count
                    .parse::<u64>()
                    .map_err(|_| err(no, format!("cannot read \"{}\" as an element count", shorten(count))))?;
                elements.push(Element { name: name.to_string(), count, line: no, props: Vec::new() });
            }
            Some("property") => {
                let Some(el) = elements.last_mut() else {
                    return Err(err(no, "a property comes before any element".into()));
                };
                let ty = |s: &str| {
                    Scalar::from_name(s).ok_or_else(|| err(no, format!("unknown property type \"{}\"", shorten(s))))
                };
                let (prop, name) = match toks[1..] {
                    ["list", c, i, name] => {
                        let (c, i) = (ty(c)?, ty(i)?);
                        if !c.is_int() {
                            return Err(err(no, "a list length must have an integer type".into()));
                        }
                        (Prop::List(c, i), name)
                    }
                    [t, name] if t != "list" => (Prop::Scalar(ty(t)?), name),
                    _ => return Err(err(no, "a property line needs a type and a name".into())),
                };
                el.props.push((name.to_string(), prop));
            }
            Some("end_header") => {
                let Some(encoding) = encoding else {
                    return Err(err(no, "the header has no \"format\" line".into()));
                };
                return Ok(Header { encoding, elements, body: pos, lines: no });
            }
            Some(t) => return Err(err(no, format!("unknown header line \"{}\"", shorten(t)))),
        }
    }
    Err(InputError::file(file, ErrorKind::Truncated, "the file ends inside the header, before \"end_header\""))
}

fn shorten(s: &str) -> String {
    s.chars().take(24).collect()
}

/// A value read from the body.
#[derive(Clone, Copy)]
enum Num { Int(i64), Float(f64) }

impl Num {
    fn as_f64(self) -> f64 {
        match self {
            Num::Int(i) => i as f64,
            Num::Float(f) => f,
        }
    }
}

/// Why a read failed: the body ended, or a value is unreadable.
enum Fail { Eof, Bad(String) }

/// The body's encoding behind one interface.
trait Source {
    /// Starts an element (ASCII: its line).
    fn start(&mut self) -> Result<(), Fail>;
    fn value(&mut self, ty: Scalar) -> Result<Num, Fail>;
    /// Ends an element (ASCII: no values left on the line).
    fn end(&mut self) -> Result<(), Fail>;
    /// The current line, for ASCII.
    fn line(&self) -> Option<usize>;
    /// Whether `n` values of `ty` can still be there (binary: enough bytes).
    fn can_hold(&self, n: u64, ty: Scalar) -> bool;
}

struct Binary<'a> {
    b: &'a [u8],
    pos: usize,
    big: bool,
}

impl Binary<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], Fail> {
        let s = self.b.get(self.pos..self.pos + N).ok_or(Fail::Eof)?;
        self.pos += N;
        let mut a: [u8; N] = s.try_into().map_err(|_| Fail::Eof)?;
        if !self.big {
            a.reverse();
        }
        Ok(a) // big-endian order from here on
    }
}

impl Source for Binary<'_> {
    fn start(&mut self) -> Result<(), Fail> { Ok(()) }
    fn value(&mut self, ty: Scalar) -> Result<Num, Fail> {
        Ok(match ty {
            Scalar::I8 => Num::Int(i8::from_be_bytes(self.take()?) as i64),
            Scalar::U8 => Num::Int(u8::from_be_bytes(self.take()?) as i64),
            Scalar::I16 => Num::Int(i16::from_be_bytes(self.take()?) as i64),
            Scalar::U16 => Num::Int(u16::from_be_bytes(self.take()?) as i64),
            Scalar::I32 => Num::Int(i32::from_be_bytes(self.take()?) as i64),
            Scalar::U32 => Num::Int(u32::from_be_bytes(self.take()?) as i64),
            Scalar::F32 => Num::Float(f32::from_be_bytes(self.take()?) as f64),
            Scalar::F64 => Num::Float(f64::from_be_bytes(self.take()?)),
        })
    }
    fn end(&mut self) -> Result<(), Fail> { Ok(()) }
    fn line(&self) -> Option<usize> { None }
    fn can_hold(&self, n: u64, ty: Scalar) -> bool {
        let left = self.b.len().saturating_sub(self.pos) as u64;
        n.checked_mul(ty.size() as u64).is_some_and(|need| need <= left)
    }
}

/// Numbered pieces of the body between newlines.
type Lines<'a> = std::iter::Enumerate<std::slice::Split<'a, u8, fn(&u8) -> bool>>;

struct Ascii<'a> {
    pieces: Lines<'a>,
    toks: std::str::SplitAsciiWhitespace<'a>,
    first_line: usize,
    line: usize,
    /// The last line's number when the body does not end in a newline.
    cut_line: Option<usize>,
}

fn is_newline(b: &u8) -> bool {
    *b == b'\n'
}

impl<'a> Ascii<'a> {
    fn new(body: &'a [u8], header_lines: usize) -> Self {
        let lines = body.iter().filter(|&&b| b == b'\n').count() + 1;
        let cut = !body.is_empty() && body.last() != Some(&b'\n');
        Ascii {
            pieces: body.split(is_newline as fn(&u8) -> bool).enumerate(),
            toks: "".split_ascii_whitespace(),
            first_line: header_lines + 1,
            line: header_lines,
            cut_line: cut.then_some(header_lines + lines),
        }
    }
    /// A bad value on a line cut short by the end of the file is a truncation.
    fn bad(&self, msg: String) -> Fail {
        if self.cut_line == Some(self.line) {
            Fail::Eof
        } else {
            Fail::Bad(msg)
        }
    }
}

impl Source for Ascii<'_> {
    fn start(&mut self) -> Result<(), Fail> {
        for (i, piece) in self.pieces.by_ref() {
            self.line = self.first_line + i;
            let piece = piece.strip_suffix(b"\r").unwrap_or(piece);
            if piece.iter().all(|b| b.is_ascii_whitespace()) {
                continue;
            }
            let Ok(text) = std::str::from_utf8(piece) else {
                return Err(self.bad("the line is not valid UTF-8 text".into()));
            };
            self.toks = text.split_ascii_whitespace();
            return Ok(());
        }
        Err(Fail::Eof)
    }
    fn value(&mut self, ty: Scalar) -> Result<Num, Fail> {
        let Some(tok) = self.toks.next() else {
            return Err(self.bad("too few values on the line".into()));
        };
        if ty.is_int() {
            tok.parse().map(Num::Int).map_err(|_| self.bad(format!("cannot read \"{}\" as an integer", shorten(tok))))
        } else {
            tok.parse().map(Num::Float).map_err(|_| self.bad(format!("cannot read \"{}\" as a number", shorten(tok))))
        }
    }
    fn end(&mut self) -> Result<(), Fail> {
        match self.toks.next() {
            Some(_) => Err(self.bad("too many values on the line".into())),
            None => Ok(()),
        }
    }
    fn line(&self) -> Option<usize> {
        Some(self.line)
    }
    fn can_hold(&self, _n: u64, _ty: Scalar) -> bool {
        true
    }
}

/// What each element is to us.
enum Role { Vertex([usize; 3]), Face(usize), Other }

fn roles(file: &str, h: &Header) -> Result<Vec<Role>, InputError> {
    let mut roles = Vec::new();
    let (mut vertex, mut face) = (false, false);
    for el in &h.elements {
        let err = |msg: String| InputError::line(file, el.line, ErrorKind::Syntax, msg);
        let find = |n: &str| el.props.iter().position(|(p, _)| p == n);
        let role = match el.name.as_str() {
            "vertex" if !vertex => {
                vertex = true;
                let mut xyz = [0; 3];
                for (k, c) in ["x", "y", "z"].into_iter().enumerate() {
                    xyz[k] = match find(c) {
                        Some(i) if matches!(el.props[i].1, Prop::Scalar(_)) => i,
                        Some(_) => return Err(err(format!("the vertex property \"{c}\" is a list"))),
                        None => return Err(err(format!("the vertex element has no \"{c}\" property"))),
                    };
                }
                Role::Vertex(xyz)
            }
            "face" if !face => {
                face = true;
                match find("vertex_indices").or_else(|| find("vertex_index")) {
                    Some(i) => match el.props[i].1 {
                        Prop::List(_, t) if t.is_int() => Role::Face(i),
                        _ => return Err(err("the face vertex indices must be a list of integers".into())),
                    },
                    None => return Err(err("the face element has no \"vertex_indices\" list".into())),
                }
            }
            _ => Role::Other,
        };
        roles.push(role);
    }
    if !vertex {
        return Err(InputError::file(file, ErrorKind::Syntax, "the header has no \"vertex\" element"));
    }
    Ok(roles)
}

fn read_body(file: &str, h: &Header, mut src: impl Source) -> Result<PolyMesh, InputError> {
    let roles = roles(file, h)?;
    let count = |want: fn(&Role) -> bool| {
        h.elements.iter().zip(&roles).find(|(_, r)| want(r)).map_or(0, |(e, _)| e.count)
    };
    let n_vertices = count(|r| matches!(r, Role::Vertex(_)));
    let n_faces = count(|r| matches!(r, Role::Face(_)));
    check_counts(file, n_vertices, n_faces)?;
    if n_faces == 0 {
        return Err(InputError::file(file, ErrorKind::Empty, "the file has no faces"));
    }
    let mut mesh = PolyMesh {
        vertices: Vec::with_capacity((n_vertices as usize).min(1 << 16)),
        faces: Vec::with_capacity((n_faces as usize).min(1 << 16)),
        lines: Vec::new(),
    };
    let mut left = 2;
    for (el, role) in h.elements.iter().zip(&roles) {
        if el.props.is_empty() {
            continue;
        }
        for index in 0..el.count {
            let label = || format!("{} {index}", el.name);
            let fail = |src: &dyn Source, kind: ErrorKind, msg: String| match src.line() {
                Some(l) => InputError::line(file, l, kind, format!("{}: {msg}", label())),
                None => InputError::element(file, label(), kind, msg),
            };
            let fail_of = |src: &dyn Source, f: Fail| match f {
                Fail::Eof => InputError::element(file, label(), ErrorKind::Truncated, "file ends early"),
                Fail::Bad(msg) => fail(src, ErrorKind::Syntax, msg),
            };
            src.start().map_err(|f| fail_of(&src, f))?;
            let mut xyz = [0.0f64; 3];
            let mut face: Vec<u32> = Vec::new();
            for (p, (_, prop)) in el.props.iter().enumerate() {
                match *prop {
                    Prop::Scalar(t) => {
                        let v = src.value(t).map_err(|f| fail_of(&src, f))?;
                        if let Role::Vertex(ix) = role {
                            if let Some(k) = ix.iter().position(|&i| i == p) {
                                xyz[k] = v.as_f64();
                            }
                        }
                    }
                    Prop::List(ct, it) => {
                        let n = match src.value(ct).map_err(|f| fail_of(&src, f))? {
                            Num::Int(n) if n >= 0 => n as u64,
                            Num::Int(n) => return Err(fail(&src, ErrorKind::Syntax, format!("negative list length {n}"))),
                            Num::Float(_) => return Err(fail(&src, ErrorKind::Syntax, "list length is not an integer".into())),
                        };
                        if !src.can_hold(n, it) {
                            return Err(fail_of(&src, Fail::Eof));
                        }
                        let is_face = matches!(role, Role::Face(i) if *i == p);
                        for _ in 0..n {
                            let v = src.value(it).map_err(|f| fail_of(&src, f))?;
                            if is_face {
                                let Num::Int(i) = v else { continue };
                                if i < 0 || i as u64 >= n_vertices {
                                    let msg = if i < 0 {
                                        format!("refers to vertex {i}")
                                    } else {
                                        format!("refers to vertex {i}, file has {n_vertices}")
                                    };
                                    return Err(fail(&src, ErrorKind::BadIndex, msg));
                                }
                                face.push(i as u32);
                            }
                        }
                    }
                }
            }
            src.end().map_err(|f| fail_of(&src, f))?;
            match role {
                Role::Vertex(_) => {
                    if let Some(what) = xyz.iter().find_map(|&c| non_finite(c)) {
                        return Err(fail(&src, ErrorKind::NonFinite, format!("coordinate is {what}")));
                    }
                    mesh.vertices.push(DVec3::from_array(xyz));
                }
                Role::Face(_) => {
                    if let Some(msg) = short_face(&face, 3) {
                        return Err(fail(&src, ErrorKind::ShortFace, msg));
                    }
                    mesh.faces.push(face);
                }
                Role::Other => {}
            }
        }
        if !matches!(role, Role::Other) {
            left -= 1;
            if left == 0 {
                break;
            }
        }
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = "ply\nformat ascii 1.0\ncomment tri\nelement vertex 3\nproperty float x\nproperty float y\n\
                        property double z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";

    fn e(s: &str) -> String {
        parse("t.ply", s.as_bytes()).unwrap_err().to_string()
    }

    #[test]
    fn ascii_reads() {
        let m = parse("t.ply", format!("{HEAD}0 0 0 1\n1 0 0 1\n\n0 1 0.5 1\n3 0 1 2\n").as_bytes()).unwrap();
        assert_eq!(m.vertices[2], DVec3::new(0.0, 1.0, 0.5));
        assert_eq!(m.faces, vec![vec![0, 1, 2]]);
    }

    #[test]
    fn binary_both_endians() {
        for big in [false, true] {
            let fmt = if big { "binary_big_endian" } else { "binary_little_endian" };
            let mut b = format!(
                "ply\r\nformat {fmt} 1.0\r\nelement vertex 3\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n\
                 element face 1\r\nproperty list uchar uint vertex_index\r\nend_header\r\n"
            )
            .into_bytes();
            for v in [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 2.]] {
                for c in v {
                    b.extend(if big { c.to_be_bytes() } else { c.to_le_bytes() });
                }
            }
            b.push(3);
            for i in [0u32, 1, 2] {
                b.extend(if big { i.to_be_bytes() } else { i.to_le_bytes() });
            }
            let m = parse("t.ply", &b).unwrap();
            assert_eq!(m.vertices[2], DVec3::new(0.0, 1.0, 2.0));
            assert_eq!(m.faces, vec![vec![0, 1, 2]]);
            let cut = parse("t.ply", &b[..b.len() - 14]).unwrap_err();
            assert_eq!(cut.to_string(), "t.ply: vertex 2: file ends early");
            assert_eq!(parse("t.ply", &b[..b.len() - 2]).unwrap_err().to_string(), "t.ply: face 0: file ends early");
        }
    }

    #[test]
    fn body_errors() {
        assert_eq!(e(&format!("{HEAD}0 0 0 1\nnan 0 0 1\n0 1 0 1\n3 0 1 2\n")), "t.ply:13: vertex 1: coordinate is NaN");
        assert_eq!(e(&format!("{HEAD}0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 3\n")), "t.ply:15: face 0: refers to vertex 3, file has 3");
        assert_eq!(e(&format!("{HEAD}0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 -1 2\n")), "t.ply:15: face 0: refers to vertex -1");
        assert_eq!(e(&format!("{HEAD}0 0 0 1\n1 0 0 1\n0 1 0 1\n2 0 1\n")), "t.ply:15: face 0: has 2 vertices, needs at least 3");
        assert_eq!(e(&format!("{HEAD}0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 1\n")), "t.ply:15: face 0: has only 2 distinct vertices, needs at least 3");
        assert_eq!(e(&format!("{HEAD}0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1\n")), "t.ply:15: face 0: too few values on the line");
        assert_eq!(e(&format!("{HEAD}0 0 0 1 5\n")), "t.ply:12: vertex 0: too many values on the line");
        assert_eq!(e(&format!("{HEAD}0 a 0 1\n")), "t.ply:12: vertex 0: cannot read \"a\" as a number");
        assert_eq!(e(&format!("{HEAD}0 0 0 1\n1 0 0 1\n")), "t.ply: vertex 2: file ends early");
        assert_eq!(e(&format!("{HEAD}0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1")), "t.ply: face 0: file ends early");
        assert_eq!(e(&format!("{HEAD}0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2e")), "t.ply: face 0: file ends early");
    }

    #[test]
    fn header_errors() {
        assert_eq!(e("plx\n"), "t.ply:1: not a PLY file: the first line must be \"ply\"");
        assert_eq!(e("ply\nformat text 1.0\n"), "t.ply:2: unknown PLY format \"text\"");
        assert_eq!(e("ply\nformat ascii 1.0\nelement vertex x\n"), "t.ply:3: cannot read \"x\" as an element count");
        assert_eq!(e("ply\nformat ascii 1.0\nproperty float x\n"), "t.ply:3: a property comes before any element");
        assert_eq!(e("ply\nformat ascii 1.0\nelement vertex 1\nproperty list float int x\n"), "t.ply:4: a list length must have an integer type");
        assert_eq!(e("ply\nformat ascii 1.0\nbogus\n"), "t.ply:3: unknown header line \"bogus\"");
        assert_eq!(e("ply\nelement vertex 1\nend_header\n"), "t.ply:3: the header has no \"format\" line");
        let no_z = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
        assert_eq!(e(no_z), "t.ply:3: the vertex element has no \"z\" property");
        let no_face = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n";
        assert_eq!(e(no_face), "t.ply: the file has no faces");
        let huge = "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
        assert_eq!(e(huge), "t.ply: 4000000000 vertices is over the limit of 5000000");
    }

    #[test]
    fn big_counts_do_not_allocate() {
        let h = "ply\nformat binary_little_endian 1.0\nelement junk 4000000000\nelement vertex 5000000\nproperty float x\n\
                 property float y\nproperty float z\nelement face 5000000\nproperty list uint int vertex_indices\nend_header\n";
        assert_eq!(e(h), "t.ply: vertex 0: file ends early");
        let mut b = h.replace("vertex 5000000", "vertex 1").into_bytes();
        b.extend([0u8; 12]);
        b.extend(u32::MAX.to_le_bytes());
        assert_eq!(parse("t.ply", &b).unwrap_err().to_string(), "t.ply: face 0: file ends early");
    }
}
