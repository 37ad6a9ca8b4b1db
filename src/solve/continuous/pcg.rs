//! The damped normal equations (JᵀWJ + λ diag(JᵀWJ)) x = −JᵀW r of the continuous step,
//! solved matrix-free by conjugate gradients preconditioned with the diagonal blocks (6×6 per
//! panel, the parameter block of each mold, a scalar per curve-network node).

use super::rows::Rows;
use super::unknowns::Unknowns;

/// Largest block (a panel's twist; molds have at most `MAX_PARAMS` = 6 parameters).
const B: usize = 6;

/// Most CG iterations per solve.
const MAX_CG: usize = 100;

/// Solves the damped normal equations of `rows` over `u`'s columns.
pub(super) fn solve(rows: &Rows, u: &Unknowns, lambda: f64) -> Vec<f64> {
    let n = u.n;
    let mut block_of = vec![0u32; n];
    for (b, &(start, size)) in u.blocks.iter().enumerate() {
        for c in start..start + size {
            block_of[c] = b as u32;
        }
    }
    let mut g = vec![0.0; n];
    let mut diag = vec![[0.0; B * B]; u.blocks.len()];
    for r in 0..rows.len() {
        let (a, z) = (rows.ptr[r] as usize, rows.ptr[r + 1] as usize);
        let (w, res) = (rows.w[r], rows.r[r]);
        // The entries of one block are adjacent in a row (`rows::build` adds them so).
        let mut s = a;
        while s < z {
            let b = block_of[rows.col[s] as usize] as usize;
            let mut e = s + 1;
            while e < z && block_of[rows.col[e] as usize] as usize == b {
                e += 1;
            }
            let start = u.blocks[b].0;
            for t in s..e {
                let ct = rows.col[t] as usize;
                g[ct] -= w * rows.val[t] * res;
                for v in s..e {
                    diag[b][(ct - start) * B + rows.col[v] as usize - start] += w * rows.val[t] * rows.val[v];
                }
            }
            s = e;
        }
    }
    let mut damp = vec![0.0; n];
    for (b, &(start, size)) in u.blocks.iter().enumerate() {
        let d = &mut diag[b];
        let scale = (0..size).map(|t| d[t * B + t]).fold(0.0, f64::max).max(1e-12);
        for t in 0..size {
            let add = lambda * d[t * B + t] + 1e-9 * scale;
            d[t * B + t] += add;
            damp[start + t] = add;
        }
    }
    let precond: Vec<[f64; B * B]> = u.blocks.iter().zip(&diag).map(|(&(_, size), d)| cholesky(d, size)).collect();
    let apply_a = |x: &[f64], out: &mut [f64]| {
        for (o, (d, xi)) in out.iter_mut().zip(damp.iter().zip(x)) {
            *o = d * xi;
        }
        for r in 0..rows.len() {
            let (a, z) = (rows.ptr[r] as usize, rows.ptr[r + 1] as usize);
            let s: f64 = (a..z).map(|t| rows.val[t] * x[rows.col[t] as usize]).sum::<f64>() * rows.w[r];
            for t in a..z {
                out[rows.col[t] as usize] += rows.val[t] * s;
            }
        }
    };
    let precondition = |r: &[f64], z: &mut [f64]| {
        for (&(start, size), l) in u.blocks.iter().zip(&precond) {
            chol_solve(l, size, &r[start..start + size], &mut z[start..start + size]);
        }
    };
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut x = vec![0.0; n];
    let mut r = g;
    let mut z = vec![0.0; n];
    precondition(&r, &mut z);
    let mut dir = z.clone();
    let mut rz = dot(&r, &z);
    let r0 = rz.abs().sqrt();
    let mut ad = vec![0.0; n];
    for _ in 0..MAX_CG {
        if r0 == 0.0 || !r0.is_finite() || rz.abs().sqrt() <= 1e-4 * r0 {
            break;
        }
        apply_a(&dir, &mut ad);
        let den = dot(&dir, &ad);
        if den <= 0.0 || !den.is_finite() {
            break;
        }
        let alpha = rz / den;
        for c in 0..n {
            x[c] += alpha * dir[c];
            r[c] -= alpha * ad[c];
        }
        precondition(&r, &mut z);
        let rz1 = dot(&r, &z);
        let beta = rz1 / rz;
        rz = rz1;
        for c in 0..n {
            dir[c] = z[c] + beta * dir[c];
        }
    }
    if x.iter().all(|v| v.is_finite()) {
        x
    } else {
        vec![0.0; n]
    }
}

/// Cholesky factor (lower, row-major with stride `B`) of the leading `size × size` block.
fn cholesky(a: &[f64; B * B], size: usize) -> [f64; B * B] {
    let mut l = [0.0; B * B];
    for i in 0..size {
        for j in 0..=i {
            let mut s = a[i * B + j];
            for k in 0..j {
                s -= l[i * B + k] * l[j * B + k];
            }
            if i == j {
                l[i * B + i] = s.max(1e-300).sqrt();
            } else {
                l[i * B + j] = s / l[j * B + j];
            }
        }
    }
    l
}

fn chol_solve(l: &[f64; B * B], size: usize, b: &[f64], x: &mut [f64]) {
    let mut y = [0.0; B];
    for i in 0..size {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * B + k] * y[k];
        }
        y[i] = s / l[i * B + i];
    }
    for i in (0..size).rev() {
        let mut s = y[i];
        for k in i + 1..size {
            s -= l[k * B + i] * x[k];
        }
        x[i] = s / l[i * B + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_cholesky_solves() {
        let a = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0];
        let mut m = [0.0; B * B];
        for i in 0..3 {
            for j in 0..3 {
                m[i * B + j] = a[i * 3 + j];
            }
        }
        let l = cholesky(&m, 3);
        let b = [1.0, 2.0, 3.0];
        let mut x = [0.0; 3];
        chol_solve(&l, 3, &b, &mut x);
        for i in 0..3 {
            let ax: f64 = (0..3).map(|j| a[i * 3 + j] * x[j]).sum();
            assert!((ax - b[i]).abs() < 1e-12);
        }
    }
}
