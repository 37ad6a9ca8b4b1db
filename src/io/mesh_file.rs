//! Mesh files in general: picks the reader (OBJ, PLY, STL) by extension or by content, reads
//! from disk with size limits, and holds the checks the three readers share (limits, finite
//! coordinates, distinct face vertices).

use std::path::Path;

use crate::geom::PolyMesh;
use crate::io::error::{ErrorKind, InputError};
use crate::io::{obj, ply, stl};

/// Largest mesh file read (1 GiB); larger files are refused before reading.
pub const MAX_FILE_BYTES: u64 = 1 << 30;
/// Most vertices, and most faces, one mesh file may hold.
pub const MAX_ELEMENTS: usize = 5_000_000;

/// The mesh file formats read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Obj,
    Ply,
    Stl,
}

/// Reads a mesh from bytes; `file` names it in errors and its extension (`.obj`, `.ply`, `.stl`,
/// any case) picks the format. Without a known extension the content decides.
pub fn parse_mesh(file: &str, bytes: &[u8]) -> Result<PolyMesh, InputError> {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(file_too_large(file, bytes.len() as u64));
    }
    match format_of(file, bytes) {
        Format::Obj => obj::parse(file, bytes),
        Format::Ply => ply::parse(file, bytes),
        Format::Stl => stl::parse(file, bytes),
    }
}

/// Reads a mesh file from disk (see [`parse_mesh`]). Files over [`MAX_FILE_BYTES`] are refused
/// before reading.
pub fn read_mesh(path: &Path) -> Result<PolyMesh, InputError> {
    let name = path.display().to_string();
    let io_err = |e: std::io::Error| InputError::file(&name, ErrorKind::Io, format!("cannot read the file: {e}"));
    let meta = std::fs::metadata(path).map_err(io_err)?;
    if meta.is_dir() {
        return Err(InputError::file(&name, ErrorKind::Io, "cannot read the file: it is a directory"));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(file_too_large(&name, meta.len()));
    }
    let bytes = std::fs::read(path).map_err(io_err)?;
    parse_mesh(&name, &bytes)
}

/// The format by extension, else by content: `ply` magic, a binary STL whose size fits its
/// triangle count, `solid` followed by `facet`, else OBJ.
pub fn format_of(file: &str, bytes: &[u8]) -> Format {
    let ext = file.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("obj") => return Format::Obj,
        Some("ply") => return Format::Ply,
        Some("stl") => return Format::Stl,
        _ => {}
    }
    if bytes.starts_with(b"ply\n") || bytes.starts_with(b"ply\r\n") {
        return Format::Ply;
    }
    if stl::binary_size_matches(bytes) {
        return Format::Stl;
    }
    let head = &bytes[..bytes.len().min(4096)];
    let start = head.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(head.len());
    let solid = head[start..].get(..5).is_some_and(|s| s.eq_ignore_ascii_case(b"solid"));
    if solid && head.windows(5).any(|w| w.eq_ignore_ascii_case(b"facet")) {
        return Format::Stl;
    }
    Format::Obj
}

fn file_too_large(file: &str, len: u64) -> InputError {
    InputError::file(
        file,
        ErrorKind::TooLarge,
        format!("the file is {len} bytes, over the limit of {MAX_FILE_BYTES} bytes (1 GiB)"),
    )
}

/// `6000000 faces is over the limit of 5000000` (`what` is `faces` or `vertices`).
pub(crate) fn too_many(file: &str, count: u64, what: &str) -> InputError {
    InputError::file(file, ErrorKind::TooLarge, format!("{count} {what} is over the limit of {MAX_ELEMENTS}"))
}

/// Checks vertex and face counts against [`MAX_ELEMENTS`].
pub(crate) fn check_counts(file: &str, vertices: u64, faces: u64) -> Result<(), InputError> {
    if vertices > MAX_ELEMENTS as u64 {
        return Err(too_many(file, vertices, "vertices"));
    }
    if faces > MAX_ELEMENTS as u64 {
        return Err(too_many(file, faces, "faces"));
    }
    Ok(())
}

/// `None` for a finite value, else `"NaN"` or `"infinite"`.
pub(crate) fn non_finite(v: f64) -> Option<&'static str> {
    if v.is_nan() {
        Some("NaN")
    } else if v.is_infinite() {
        Some("infinite")
    } else {
        None
    }
}

/// The number of distinct indices in a face (cheap for the usual small faces).
pub(crate) fn distinct_count(face: &[u32]) -> usize {
    if face.len() <= 16 {
        (0..face.len()).filter(|&i| !face[..i].contains(&face[i])).count()
    } else {
        let mut s = face.to_vec();
        s.sort_unstable();
        s.dedup();
        s.len()
    }
}

/// `None` when the face has at least three distinct vertices, else the ShortFace message
/// (`has 2 vertices, needs at least 3` / `has only 2 distinct vertices, needs at least 3`).
pub(crate) fn short_face(face: &[u32], need: usize) -> Option<String> {
    if face.len() < need {
        return Some(format!("has {} {}, needs at least {need}", face.len(), plural(face.len(), "vertex")));
    }
    let d = distinct_count(face);
    if d < need {
        return Some(format!("has only {d} distinct {}, needs at least {need}", plural(d, "vertex")));
    }
    None
}

/// `vertex` / `vertices`.
pub(crate) fn plural(n: usize, word: &str) -> String {
    match (n, word) {
        (1, w) => w.to_string(),
        (_, "vertex") => "vertices".to_string(),
        (_, w) => format!("{w}s"),
    }
}

/// Welds vertices with exactly equal coordinates (`-0.0` equals `0.0`) into an indexed list.
#[derive(Default)]
pub(crate) struct Welder {
    map: std::collections::HashMap<[u64; 3], u32>,
    pub vertices: Vec<glam::DVec3>,
}

impl Welder {
    /// The index of `p`, adding it when new.
    pub fn index(&mut self, p: glam::DVec3) -> u32 {
        let key = [(p.x + 0.0).to_bits(), (p.y + 0.0).to_bits(), (p.z + 0.0).to_bits()];
        let next = self.vertices.len() as u32;
        let vertices = &mut self.vertices;
        *self.map.entry(key).or_insert_with(|| {
            vertices.push(p);
            next
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_by_extension_and_content() {
        assert_eq!(format_of("a.OBJ", b"ply\n"), Format::Obj);
        assert_eq!(format_of("a.Ply", b""), Format::Ply);
        assert_eq!(format_of("a.stl", b""), Format::Stl);
        assert_eq!(format_of("mesh", b"ply\nformat ascii 1.0\n"), Format::Ply);
        assert_eq!(format_of("mesh", b"solid x\n facet normal 0 0 1\n"), Format::Stl);
        assert_eq!(format_of("mesh.dat", b"v 1 2 3\n"), Format::Obj);
        let mut bin = vec![0u8; 84 + 50];
        bin[80] = 1;
        assert_eq!(format_of("mesh", &bin), Format::Stl);
        // A binary STL whose 80-byte header starts with "solid" is still binary.
        bin[..5].copy_from_slice(b"solid");
        assert_eq!(format_of("mesh", &bin), Format::Stl);
    }

    #[test]
    fn messages() {
        assert_eq!(too_many("s.obj", 6_000_000, "faces").to_string(), "s.obj: 6000000 faces is over the limit of 5000000");
        assert_eq!(short_face(&[1, 2], 3).unwrap(), "has 2 vertices, needs at least 3");
        assert_eq!(short_face(&[1, 2, 1], 3).unwrap(), "has only 2 distinct vertices, needs at least 3");
        assert_eq!(short_face(&[1], 2).unwrap(), "has 1 vertex, needs at least 2");
        assert_eq!(short_face(&[1, 2, 3], 3), None);
        let big: Vec<u32> = (0..40).map(|i| i % 2).collect();
        assert_eq!(distinct_count(&big), 2);
    }

    #[test]
    fn welding_is_exact() {
        let mut w = Welder::default();
        let a = w.index(glam::DVec3::new(0.0, 1.0, 2.0));
        let b = w.index(glam::DVec3::new(-0.0, 1.0, 2.0));
        let c = w.index(glam::DVec3::new(0.0, 1.0, 2.0 + 1e-12));
        assert_eq!((a, b, c), (0, 0, 1));
        assert_eq!(w.vertices.len(), 2);
    }

    #[test]
    fn read_mesh_io_errors() {
        let e = read_mesh(Path::new("/nonexistent/dir/x.obj")).unwrap_err();
        assert_eq!(e.kind, ErrorKind::Io);
        assert!(e.to_string().starts_with("/nonexistent/dir/x.obj: cannot read the file: "), "{e}");
        let e = read_mesh(Path::new("/")).unwrap_err();
        assert_eq!(e.kind, ErrorKind::Io);
    }
}
