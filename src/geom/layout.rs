//! The layout (curve network): segments (polygon faces), seams (edges) with their adjacency,
//! boundary edges and sharp flags, validated against SPEC section 1.

use std::collections::HashMap;

use glam::DVec3;

use crate::io::error::{ErrorKind, InputError};

/// Where a sharp flag came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SharpSource {
    Marked,
    Auto,
}

impl SharpSource {
    pub fn name(self) -> &'static str {
        match self {
            SharpSource::Marked => "marked",
            SharpSource::Auto => "auto",
        }
    }
}

/// One layout edge.
#[derive(Debug, Clone)]
pub struct Edge {
    /// Layout vertices, in the direction of the first face that uses the edge.
    pub vertices: [u32; 2],
    /// The one or two faces on either side (first = the face that traverses `vertices` in order).
    pub faces: Vec<u32>,
    pub sharp: Option<SharpSource>,
}

impl Edge {
    pub fn is_seam(&self) -> bool {
        self.faces.len() == 2
    }
}

/// The validated layout.
#[derive(Debug, Clone)]
pub struct Layout {
    pub vertices: Vec<DVec3>,
    pub faces: Vec<Vec<u32>>,
    pub edges: Vec<Edge>,
    /// Per face, its edge indices in face order (edge k joins corners k and k+1).
    pub face_edges: Vec<Vec<u32>>,
    edge_index: HashMap<(u32, u32), u32>,
}

fn key(a: u32, b: u32) -> (u32, u32) {
    if a < b { (a, b) } else { (b, a) }
}

/// Vector area of a polygon (half the sum of cross products around its centroid).
pub fn polygon_area_vector(pts: &[DVec3]) -> DVec3 {
    let c = pts.iter().copied().sum::<DVec3>() / pts.len() as f64;
    let mut s = DVec3::ZERO;
    for k in 0..pts.len() {
        s += (pts[k] - c).cross(pts[(k + 1) % pts.len()] - c);
    }
    0.5 * s
}

impl Layout {
    /// Validates faces and builds adjacency. `sharp` lists marked sharp edges as vertex pairs.
    pub fn new(file: &str, vertices: Vec<DVec3>, faces: Vec<Vec<u32>>, sharp: &[[u32; 2]]) -> Result<Layout, InputError> {
        if faces.is_empty() {
            return Err(InputError::file(file, ErrorKind::Empty, "the layout has no faces"));
        }
        let nv = vertices.len();
        for (i, v) in vertices.iter().enumerate() {
            if !v.is_finite() {
                return Err(InputError::element(file, format!("vertex {i}"), ErrorKind::NonFinite, "coordinate is NaN or infinite"));
            }
        }
        let mut edges: Vec<Edge> = Vec::new();
        let mut edge_index = HashMap::new();
        let mut face_edges = Vec::with_capacity(faces.len());
        for (f, face) in faces.iter().enumerate() {
            let el = || format!("face {f}");
            if face.len() < 3 {
                return Err(InputError::element(file, el(), ErrorKind::ShortFace, format!("has {} vertices, a segment needs at least 3", face.len())));
            }
            for &i in face {
                if i as usize >= nv {
                    return Err(InputError::element(file, el(), ErrorKind::BadIndex, format!("refers to vertex {i}, layout has {nv}")));
                }
            }
            let mut distinct = face.clone();
            distinct.sort_unstable();
            distinct.dedup();
            if distinct.len() < face.len() {
                return Err(InputError::element(file, el(), ErrorKind::ShortFace, "repeats a vertex (a segment needs distinct corners)"));
            }
            let pts: Vec<DVec3> = face.iter().map(|&i| vertices[i as usize]).collect();
            let area = polygon_area_vector(&pts).length();
            let scale = pts.iter().map(|p| (*p - pts[0]).length_squared()).fold(0.0, f64::max);
            if !(area > 1e-9 * scale) || area == 0.0 {
                return Err(InputError::element(file, el(), ErrorKind::Degenerate, "has zero area"));
            }
            let mut fe = Vec::with_capacity(face.len());
            for k in 0..face.len() {
                let (a, b) = (face[k], face[(k + 1) % face.len()]);
                let e = *edge_index.entry(key(a, b)).or_insert_with(|| {
                    edges.push(Edge { vertices: [a, b], faces: Vec::new(), sharp: None });
                    (edges.len() - 1) as u32
                });
                let edge = &mut edges[e as usize];
                if edge.faces.len() == 2 {
                    return Err(InputError::element(file, format!("edge ({a}, {b})"), ErrorKind::NonManifold,
                        format!("is shared by more than two faces ({}, {} and {f})", edge.faces[0], edge.faces[1])));
                }
                edge.faces.push(f as u32);
                fe.push(e);
            }
            face_edges.push(fe);
        }
        let mut layout = Layout { vertices, faces, edges, face_edges, edge_index };
        for &[a, b] in sharp {
            if a as usize >= nv || b as usize >= nv {
                return Err(InputError::element(file, format!("sharp edge ({a}, {b})"), ErrorKind::BadIndex, format!("refers to a vertex beyond the layout's {nv}")));
            }
            match layout.edge(a, b) {
                Some(e) => layout.edges[e].sharp = Some(SharpSource::Marked),
                None => return Err(InputError::element(file, format!("sharp edge ({a}, {b})"), ErrorKind::BadIndex, "is not an edge of the layout")),
            }
        }
        Ok(layout)
    }

    /// The edge joining two vertices, if any.
    pub fn edge(&self, a: u32, b: u32) -> Option<usize> {
        self.edge_index.get(&key(a, b)).map(|&e| e as usize)
    }

    /// Corner positions of a face.
    pub fn face_points(&self, f: usize) -> Vec<DVec3> {
        self.faces[f].iter().map(|&i| self.vertices[i as usize]).collect()
    }

    /// Centroid of a face's corners.
    pub fn face_centroid(&self, f: usize) -> DVec3 {
        let p = self.face_points(f);
        p.iter().copied().sum::<DVec3>() / p.len() as f64
    }

    /// Edges with a face on each side.
    pub fn seams(&self) -> impl Iterator<Item = (usize, &Edge)> {
        self.edges.iter().enumerate().filter(|(_, e)| e.is_seam())
    }

    /// The faces next to a sharp edge (each once, ascending).
    pub fn faces_along_sharp_edges(&self) -> std::collections::BTreeSet<usize> {
        self.edges.iter().filter(|e| e.sharp.is_some()).flat_map(|e| e.faces.iter().map(|&f| f as usize)).collect()
    }

    /// Faces adjacent to face `f` across a seam.
    pub fn neighbours(&self, f: usize) -> impl Iterator<Item = usize> + '_ {
        self.face_edges[f].iter().filter_map(move |&e| {
            let e = &self.edges[e as usize];
            if e.faces.len() == 2 {
                Some(if e.faces[0] as usize == f { e.faces[1] as usize } else { e.faces[0] as usize })
            } else {
                None
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> DVec3 {
        DVec3::new(x, y, 0.0)
    }

    #[test]
    fn adjacency_and_errors() {
        let verts = vec![v(0., 0.), v(1., 0.), v(2., 0.), v(0., 1.), v(1., 1.), v(2., 1.)];
        let l = Layout::new("l.obj", verts.clone(), vec![vec![0, 1, 4, 3], vec![1, 2, 5, 4]], &[[1, 4]]).unwrap();
        assert_eq!(l.edges.len(), 7);
        assert_eq!(l.seams().count(), 1);
        assert_eq!(l.edges[l.edge(4, 1).unwrap()].sharp, Some(SharpSource::Marked));
        assert_eq!(l.neighbours(0).collect::<Vec<_>>(), vec![1]);
        let e = Layout::new("l.obj", verts.clone(), vec![vec![0, 1, 9]], &[]).unwrap_err();
        assert_eq!(e.to_string(), "l.obj: face 0: refers to vertex 9, layout has 6");
        let e = Layout::new("l.obj", verts.clone(), vec![vec![0, 1, 2]], &[]).unwrap_err();
        assert_eq!(e.to_string(), "l.obj: face 0: has zero area");
        let e = Layout::new("l.obj", verts.clone(), vec![vec![0, 1]], &[]).unwrap_err();
        assert!(e.to_string().contains("needs at least 3"));
        let e = Layout::new("l.obj", verts.clone(), vec![vec![0, 1, 4], vec![1, 0, 3], vec![0, 1, 5]], &[]).unwrap_err();
        assert_eq!(e.kind, ErrorKind::NonManifold);
        assert!(e.to_string().starts_with("l.obj: edge (0, 1): is shared by more than two faces"));
        let e = Layout::new("l.obj", verts, vec![vec![0, 1, 4]], &[[0, 5]]).unwrap_err();
        assert!(e.to_string().contains("is not an edge"));
    }
}
