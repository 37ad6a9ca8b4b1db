//! Developable strips (Pottmann et al. 2008): a quad layout refined in one parameter direction.
//!
//! Refining `k` times halves the edges of one edge family `k` times, so every quad becomes
//! **2^k** quads (not k + 1) stacked along that family; the new vertices are the chord points
//! projected onto F (lifted onto its smooth interpolation). After PQ optimisation each *strip*
//! — the chain of thin planar quads between two consecutive polylines of the refined family,
//! connected through the edges of the other family (the rulings) — is a discrete developable
//! surface; in the limit k → ∞ the refined polylines are smooth curves and the strips are
//! developable surfaces joined along them.

use super::mesh::{edge_families, quads};
use crate::geom::{Layout, Surface};
use crate::io::error::Error;
use crate::io::project::Project;
use crate::problem::MAX_SEGMENTS;

/// Most refinement steps (2^8 = 256 quads per layout quad).
pub const MAX_REFINE: usize = 8;

/// The layout refined `k` times (each quad into 2^k strips) in the direction chosen
/// automatically: the edge family with the longer mean edge (so the thin quads stay as close
/// to square as possible). New vertices are on F.
pub fn refine_strips(project: &Project, k: usize) -> Result<Project, Error> {
    refine_strips_along(project, k, None).map(|(p, _)| p)
}

/// The layout refined `k` times along edge `family` (0: the family of face 0's first edge,
/// corners 0 → 1; 1: the other; `None`: automatic), and the strips of the refined layout:
/// per strip its faces in chain order.
pub fn refine_strips_along(project: &Project, k: usize, family: Option<u8>) -> Result<(Project, Vec<Vec<usize>>), Error> {
    refine(project, k, family, true)
}

/// The refinement; `on_surface`: new vertices on F, else on the edges' chords.
pub(crate) fn refine(project: &Project, k: usize, family: Option<u8>, on_surface: bool) -> Result<(Project, Vec<Vec<usize>>), Error> {
    if k > MAX_REFINE {
        return Err(Error::Usage(format!("--refine {k} is more than {MAX_REFINE} (each quad would become 2^{k} quads)")));
    }
    if matches!(family, Some(f) if f > 1) {
        return Err(Error::Usage("the strip family is 0 or 1".into()));
    }
    let verts = project.layout_vertices();
    let layout = Layout::new("layout", verts.clone(), project.layout.faces.clone(), &project.layout.sharp_edges)?;
    let faces = quads(&layout)?;
    let fams = edge_families(&layout)?;
    let m = 1usize << k;
    if faces.len() * m > MAX_SEGMENTS {
        return Err(Error::Usage(format!("refining {} quads {k} times gives {} quads, over the limit of {MAX_SEGMENTS}", faces.len(), faces.len() * m)));
    }
    let fam = family.unwrap_or_else(|| {
        let mut len = [0.0f64; 2];
        let mut cnt = [0usize; 2];
        for (e, edge) in layout.edges.iter().enumerate() {
            let [a, b] = edge.vertices.map(|i| verts[i as usize]);
            len[fams[e] as usize] += (a - b).length();
            cnt[fams[e] as usize] += 1;
        }
        let mean = |i: usize| len[i] / cnt[i].max(1) as f64;
        if mean(1) > mean(0) * (1.0 + 1e-9) { 1 } else { 0 }
    });
    let surface = Surface::new("surface", project.surface_vertices(), project.surface.triangles.clone())?;
    // New vertices on every edge of the refined family, in the edge's stored direction.
    let mut out_verts: Vec<[f64; 3]> = project.layout.vertices.clone();
    let mut importance: Vec<Option<Vec<f64>>> = vec![
        project.importance_values.clone(),
        project.importance.as_ref().and_then(|i| i.importance_values.clone()),
    ];
    let mut inner: Vec<Vec<u32>> = vec![Vec::new(); layout.edges.len()];
    for (e, edge) in layout.edges.iter().enumerate() {
        if fams[e] != fam {
            continue;
        }
        let [a, b] = edge.vertices.map(|i| verts[i as usize]);
        for t in 1..m {
            let s = t as f64 / m as f64;
            inner[e].push(out_verts.len() as u32);
            let c = a.lerp(b, s);
            out_verts.push(if on_surface { surface.closest_smooth(c).point } else { c }.to_array());
            for vals in importance.iter_mut().flatten() {
                let [ia, ib] = edge.vertices.map(|i| vals.get(i as usize).copied().unwrap_or(0.0));
                vals.push(ia + (ib - ia) * s);
            }
        }
    }
    // The m + 1 vertices of edge e from `from` to its other end.
    let chain = |e: usize, from: u32| -> Vec<u32> {
        let ev = layout.edges[e].vertices;
        let mut c = vec![ev[0]];
        c.extend(&inner[e]);
        c.push(ev[1]);
        if ev[0] != from {
            c.reverse();
        }
        c
    };
    let mut out_faces = Vec::with_capacity(faces.len() * m);
    // Per layout face: its sub-faces' first index and which local edges (0..4) were split.
    let mut first_sub = Vec::with_capacity(faces.len());
    let mut rot = Vec::with_capacity(faces.len());
    for (f, q) in faces.iter().enumerate() {
        let fe = &layout.face_edges[f];
        // Rotate so that local edges 0 and 2 are the split ones.
        let r = if fams[fe[0] as usize] == fam { 0 } else { 1 };
        let c: Vec<u32> = (0..4).map(|i| q[(i + r) % 4] as u32).collect();
        let e0 = fe[r] as usize;
        let e2 = fe[(r + 2) % 4] as usize;
        let p = chain(e0, c[0]);
        let s = chain(e2, c[3]);
        first_sub.push(out_faces.len());
        rot.push(r);
        for t in 0..m {
            out_faces.push(vec![p[t], p[t + 1], s[t + 1], s[t]]);
        }
    }
    // Sharp edges: a split edge's pieces are all sharp.
    let mut sharp = Vec::new();
    for &[a, b] in &project.layout.sharp_edges {
        match layout.edge(a, b) {
            Some(e) if fams[e] == fam => {
                let c = chain(e, a);
                sharp.extend(c.windows(2).map(|w| [w[0], w[1]]));
            }
            _ => sharp.push([a, b]),
        }
    }
    // Strips: sub-faces chained within a layout face, and across the unsplit (ruling) edges.
    let nsub = out_faces.len();
    let mut link: Vec<Vec<usize>> = vec![Vec::new(); nsub];
    for f in 0..faces.len() {
        for t in 0..m - 1 {
            link[first_sub[f] + t].push(first_sub[f] + t + 1);
            link[first_sub[f] + t + 1].push(first_sub[f] + t);
        }
    }
    for (e, edge) in layout.edges.iter().enumerate() {
        if fams[e] == fam || edge.faces.len() != 2 {
            continue;
        }
        // Local edge 1 (corners 1 → 2) borders the last sub-face, local edge 3 the first.
        let side = |f: usize| -> usize {
            let local = (layout.face_edges[f].iter().position(|&x| x as usize == e).unwrap() + 4 - rot[f]) % 4;
            first_sub[f] + if local == 1 { m - 1 } else { 0 }
        };
        let (a, b) = (side(edge.faces[0] as usize), side(edge.faces[1] as usize));
        link[a].push(b);
        link[b].push(a);
    }
    let strips = chains(&link);
    let mut out = project.clone();
    out.layout.vertices = out_verts;
    out.layout.faces = out_faces;
    out.layout.sharp_edges = sharp;
    out.importance_values = importance[0].take();
    if let Some(imp) = out.importance.as_mut() {
        imp.importance_values = importance[1].take();
    }
    Ok((out, strips))
}

/// Connected components of a graph of degree ≤ 2, each in chain order (from an end when open).
fn chains(link: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let n = link.len();
    let mut seen = vec![false; n];
    let mut out = Vec::new();
    let starts = (0..n).filter(|&i| link[i].len() < 2).chain(0..n);
    for s in starts.collect::<Vec<_>>() {
        if seen[s] {
            continue;
        }
        let mut strip = vec![s];
        seen[s] = true;
        let mut cur = s;
        while let Some(&nx) = link[cur].iter().find(|&&j| !seen[j]) {
            seen[nx] = true;
            strip.push(nx);
            cur = nx;
        }
        out.push(strip);
    }
    out.sort_by_key(|s| s.iter().copied().min());
    out
}
