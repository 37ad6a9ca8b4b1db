//! Quad-mesh topology for the rationalisations: the quad check, the fan of faces around each
//! vertex in cyclic order (for the conical angle condition and the fairness polylines), and the
//! two edge families of a quad layout (for the strip refinement).

use crate::geom::Layout;
use crate::io::error::Error;

/// One face corner at a vertex: the face and the corners before and after the vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corner {
    pub face: usize,
    pub prev: usize,
    pub next: usize,
}

/// The faces around one vertex in cyclic (front-side counter-clockwise) order.
#[derive(Debug, Clone, Default)]
pub struct VertexFan {
    pub corners: Vec<Corner>,
    /// The fan closes on itself (an interior vertex).
    pub closed: bool,
    /// The corners form one chain (a manifold vertex).
    pub regular: bool,
}

impl VertexFan {
    /// An interior vertex of valence 4 (the conical condition applies).
    pub fn interior4(&self) -> bool {
        self.regular && self.closed && self.corners.len() == 4
    }

    /// Pairs of opposite neighbours: the discrete polylines through the vertex. Two pairs at
    /// an interior valence-4 vertex, one along the boundary at a boundary valence-3 vertex.
    pub fn opposite_pairs(&self) -> Vec<(usize, usize)> {
        if !self.regular {
            return vec![];
        }
        let c = &self.corners;
        if self.interior4() {
            vec![(c[0].next, c[2].next), (c[1].next, c[3].next)]
        } else if !self.closed && c.len() == 2 {
            vec![(c[0].prev, c[1].next)]
        } else {
            vec![]
        }
    }
}

/// The faces of a quad layout as corner arrays, or a usage error naming the first non-quad.
pub fn quads(layout: &Layout) -> Result<Vec<[usize; 4]>, Error> {
    layout
        .faces
        .iter()
        .enumerate()
        .map(|(f, face)| {
            if face.len() != 4 {
                return Err(Error::Usage(format!(
                    "planar-quad optimisation needs a quad layout, but face {f} has {} corners",
                    face.len()
                )));
            }
            Ok([face[0] as usize, face[1] as usize, face[2] as usize, face[3] as usize])
        })
        .collect()
}

/// The fan around every vertex (empty for vertices no face uses).
pub fn vertex_fans(nv: usize, faces: &[[usize; 4]]) -> Vec<VertexFan> {
    let mut around: Vec<Vec<Corner>> = vec![Vec::new(); nv];
    for (f, q) in faces.iter().enumerate() {
        for k in 0..4 {
            around[q[k]].push(Corner { face: f, prev: q[(k + 3) % 4], next: q[(k + 1) % 4] });
        }
    }
    around
        .into_iter()
        .map(|cs| {
            if cs.is_empty() {
                return VertexFan::default();
            }
            // Start at a corner no other corner leads to (a boundary), else anywhere.
            let start = (0..cs.len()).find(|&i| !cs.iter().any(|c| c.next == cs[i].prev)).unwrap_or(0);
            let mut chain = vec![cs[start]];
            let mut used = vec![false; cs.len()];
            used[start] = true;
            let mut closed = false;
            loop {
                let last = *chain.last().unwrap();
                if chain.len() > 1 && last.next == chain[0].prev {
                    closed = true;
                    break;
                }
                match (0..cs.len()).find(|&i| !used[i] && cs[i].prev == last.next) {
                    Some(i) => {
                        used[i] = true;
                        chain.push(cs[i]);
                    }
                    None => break,
                }
            }
            let regular = chain.len() == cs.len();
            // A one-face closed check: a single corner never closes.
            VertexFan { corners: chain, closed: closed && cs.len() > 1, regular }
        })
        .collect()
}

/// The edge family (0 or 1) of every layout edge of a quad layout: opposite edges of a quad
/// share a family, and family 0 holds edge 0 (corners 0 → 1) of face 0 and of every face
/// reached from it. Fails when the families cannot be assigned consistently (a layout with
/// singular vertices or a Möbius-like twist).
pub fn edge_families(layout: &Layout) -> Result<Vec<u8>, Error> {
    let nf = layout.faces.len();
    let mut off: Vec<Option<u8>> = vec![None; nf];
    let mut fam: Vec<Option<u8>> = vec![None; layout.edges.len()];
    for seed in 0..nf {
        if off[seed].is_some() {
            continue;
        }
        off[seed] = Some(0);
        let mut stack = vec![seed];
        while let Some(f) = stack.pop() {
            let o = off[f].unwrap();
            for (k, &e) in layout.face_edges[f].iter().enumerate() {
                let family = ((k as u8) + o) % 2;
                match fam[e as usize] {
                    Some(x) if x != family => {
                        return Err(Error::Usage(format!(
                            "the quad layout has no consistent edge families (at face {f}): strips need a regular grid-like layout"
                        )))
                    }
                    _ => fam[e as usize] = Some(family),
                }
                for &g in &layout.edges[e as usize].faces {
                    let g = g as usize;
                    if g == f || off[g].is_some() {
                        continue;
                    }
                    let kg = layout.face_edges[g].iter().position(|&x| x == e).unwrap() as u8;
                    off[g] = Some((family + 2 - kg % 2) % 2);
                    stack.push(g);
                }
            }
        }
    }
    Ok(fam.into_iter().map(|x| x.unwrap_or(0)).collect())
}
