//! A small sparse direct solver for the Gauss–Newton normal equations of [`super::pq`]:
//! reverse Cuthill–McKee ordering of the vertex graph, then an envelope (skyline) Cholesky
//! factorisation of the 3n × 3n symmetric positive definite matrix.
//!
//! Quad meshes are grid-like, so after RCM the envelope is a band about two mesh rows wide
//! (the shorter grid direction is picked automatically): for the façade (441 vertices) a
//! factorisation is a few tens of millions of flops. No new dependency is needed.

use glam::{DMat3, DVec3};

/// Reverse Cuthill–McKee order of a graph given by adjacency lists: `perm[v]` is the new
/// position of vertex `v`. Each connected component starts at a pseudo-peripheral vertex.
pub fn rcm(adj: &[Vec<usize>]) -> Vec<usize> {
    let n = adj.len();
    let deg = |v: usize| adj[v].len();
    let mut order = Vec::with_capacity(n);
    let mut seen = vec![false; n];
    let bfs = |start: usize, seen: &mut Vec<bool>, out: &mut Vec<usize>| -> usize {
        // Returns the last vertex reached (the farthest level); appends the visit order.
        let first = out.len();
        out.push(start);
        seen[start] = true;
        let mut head = first;
        while head < out.len() {
            let v = out[head];
            head += 1;
            let mut nb: Vec<usize> = adj[v].iter().copied().filter(|&w| !seen[w]).collect();
            nb.sort_by_key(|&w| (deg(w), w));
            nb.dedup();
            for w in nb {
                if !seen[w] {
                    seen[w] = true;
                    out.push(w);
                }
            }
        }
        *out.last().unwrap()
    };
    for s in 0..n {
        if seen[s] {
            continue;
        }
        // Pseudo-peripheral start: a few BFS sweeps from the farthest vertex found.
        let mut start = s;
        for _ in 0..3 {
            let mut tmp_seen = seen.clone();
            let mut tmp = Vec::new();
            let far = bfs(start, &mut tmp_seen, &mut tmp);
            if far == start {
                break;
            }
            start = far;
        }
        bfs(start, &mut seen, &mut order);
    }
    order.reverse();
    let mut perm = vec![0; n];
    for (pos, &v) in order.iter().enumerate() {
        perm[v] = pos;
    }
    perm
}

/// A symmetric matrix over 3-vector blocks, stored as the lower envelope of its scalar rows in
/// the RCM order, and factorised in place.
#[derive(Clone)]
pub struct Envelope {
    n: usize,
    /// Per scalar row: first stored column.
    first: Vec<usize>,
    /// Per scalar row: offset of column `first[row]` in `data`.
    start: Vec<usize>,
    data: Vec<f64>,
    /// Vertex → block position.
    perm: Vec<usize>,
}

impl Envelope {
    /// The envelope for vertices coupled as `adj` says (each list holds the vertex's neighbours).
    pub fn new(adj: &[Vec<usize>]) -> Envelope {
        let perm = rcm(adj);
        let nv = adj.len();
        let n = 3 * nv;
        let mut first_block = vec![0usize; nv];
        for v in 0..nv {
            let p = perm[v];
            first_block[p] = adj[v].iter().map(|&w| perm[w]).filter(|&q| q < p).min().unwrap_or(p).min(p);
        }
        let mut first = vec![0; n];
        let mut start = vec![0; n + 1];
        for r in 0..n {
            first[r] = 3 * first_block[r / 3];
            start[r + 1] = start[r] + (r - first[r] + 1);
        }
        let data = vec![0.0; start[n]];
        Envelope { n, first, start: start[..n].to_vec(), data, perm }
    }

    /// Scalar size and stored entries (for diagnostics).
    pub fn size(&self) -> (usize, usize) {
        (self.n, self.data.len())
    }

    pub fn clear(&mut self) {
        self.data.iter_mut().for_each(|x| *x = 0.0);
    }

    #[inline]
    fn at(&mut self, r: usize, c: usize) -> &mut f64 {
        debug_assert!(c <= r && c >= self.first[r]);
        let i = self.start[r] + c - self.first[r];
        &mut self.data[i]
    }

    /// Adds `g_a g_bᵀ` for every pair of the entries of one residual row (vertex, gradient).
    pub fn add_outer(&mut self, row: &[(usize, DVec3)]) {
        for &(va, ga) in row {
            let pa = self.perm[va];
            for &(vb, gb) in row {
                let pb = self.perm[vb];
                if pb > pa {
                    continue;
                }
                let (a, b) = (ga.to_array(), gb.to_array());
                for i in 0..3 {
                    let jmax = if pa == pb { i + 1 } else { 3 };
                    for j in 0..jmax {
                        *self.at(3 * pa + i, 3 * pb + j) += a[i] * b[j];
                    }
                }
            }
        }
    }

    /// Adds a symmetric 3×3 block on vertex `v`'s diagonal.
    pub fn add_diag_block(&mut self, v: usize, m: DMat3) {
        let p = self.perm[v];
        for i in 0..3 {
            for j in 0..=i {
                *self.at(3 * p + i, 3 * p + j) += m.col(j)[i];
            }
        }
    }

    /// The scalar diagonal, in vertex order (`[v][axis]`).
    pub fn diagonal(&self) -> Vec<[f64; 3]> {
        let mut d = vec![[0.0; 3]; self.perm.len()];
        for (v, &p) in self.perm.iter().enumerate() {
            for i in 0..3 {
                let r = 3 * p + i;
                d[v][i] = self.data[self.start[r] + r - self.first[r]];
            }
        }
        d
    }

    /// Adds to the scalar diagonal (vertex order).
    pub fn add_diagonal(&mut self, d: &[[f64; 3]]) {
        for v in 0..self.perm.len() {
            let p = self.perm[v];
            for i in 0..3 {
                *self.at(3 * p + i, 3 * p + i) += d[v][i];
            }
        }
    }

    /// Cholesky factorisation in place; false when the matrix is not (numerically) positive
    /// definite or has non-finite entries.
    pub fn factor(&mut self) -> bool {
        for i in 0..self.n {
            let fi = self.first[i];
            let si = self.start[i];
            for j in fi..=i {
                let fj = self.first[j];
                let sj = self.start[j];
                let k0 = fi.max(fj);
                let li = &self.data[si + k0 - fi..si + j - fi];
                let lj = &self.data[sj + k0 - fj..sj + j - fj];
                let dot: f64 = li.iter().zip(lj).map(|(a, b)| a * b).sum();
                let s = self.data[si + j - fi] - dot;
                if j < i {
                    let d = self.data[sj + j - fj];
                    self.data[si + j - fi] = s / d;
                } else {
                    if !(s > 0.0) || !s.is_finite() {
                        return false;
                    }
                    self.data[si + i - fi] = s.sqrt();
                }
            }
        }
        true
    }

    /// Solves with the factor: `b` (vertex order) in, `x` (vertex order) out.
    pub fn solve(&self, b: &[DVec3]) -> Vec<DVec3> {
        let mut y = vec![0.0; self.n];
        for (v, &p) in self.perm.iter().enumerate() {
            let a = b[v].to_array();
            y[3 * p..3 * p + 3].copy_from_slice(&a);
        }
        for i in 0..self.n {
            let (fi, si) = (self.first[i], self.start[i]);
            let row = &self.data[si..si + i - fi];
            let s: f64 = row.iter().zip(&y[fi..i]).map(|(a, b)| a * b).sum();
            y[i] = (y[i] - s) / self.data[si + i - fi];
        }
        for i in (0..self.n).rev() {
            let (fi, si) = (self.first[i], self.start[i]);
            y[i] /= self.data[si + i - fi];
            let xi = y[i];
            for (k, l) in (fi..i).zip(&self.data[si..si + i - fi]) {
                y[k] -= l * xi;
            }
        }
        self.perm.iter().map(|&p| DVec3::new(y[3 * p], y[3 * p + 1], y[3 * p + 2])).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rational_envelope_solves_a_grid_laplacian() {
        // 5 × 4 grid of vertices, H = L + I (L the graph Laplacian, per axis).
        let (w, h) = (5, 4);
        let id = |i: usize, j: usize| j * w + i;
        let mut adj = vec![Vec::new(); w * h];
        let mut edges = Vec::new();
        for j in 0..h {
            for i in 0..w {
                if i + 1 < w {
                    edges.push((id(i, j), id(i + 1, j)));
                }
                if j + 1 < h {
                    edges.push((id(i, j), id(i, j + 1)));
                }
            }
        }
        for &(a, b) in &edges {
            adj[a].push(b);
            adj[b].push(a);
        }
        let mut m = Envelope::new(&adj);
        for &(a, b) in &edges {
            for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
                m.add_outer(&[(a, axis), (b, -axis)]);
            }
        }
        for v in 0..w * h {
            m.add_diag_block(v, DMat3::IDENTITY);
        }
        let x: Vec<DVec3> = (0..w * h).map(|v| DVec3::new(v as f64, (v * v) as f64 * 0.1, 1.0)).collect();
        // b = (L + I) x
        let mut b = x.clone();
        for &(a, c) in &edges {
            let d = x[a] - x[c];
            b[a] += d;
            b[c] -= d;
        }
        assert!(m.factor());
        let y = m.solve(&b);
        let err = x.iter().zip(&y).map(|(a, b)| (*a - *b).length()).fold(0.0, f64::max);
        assert!(err < 1e-10, "err {err}");
    }
}
