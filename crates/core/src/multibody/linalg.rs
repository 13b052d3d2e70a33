//! Small dense solves on row-major slices, in place, allocating nothing: Cholesky for the
//! symmetric positive-definite `M` and `J J^T`, LU with partial pivoting for a square `J`.
//! Square roots are `f64::sqrt` (IEEE 754, correctly rounded on every target).

/// Factors the symmetric positive-definite `a` (n x n, row-major) in place into its lower
/// Cholesky factor `L` (the upper triangle is left as it was). `false` when `a` is not positive
/// definite.
pub fn cholesky(a: &mut [f64], n: usize) -> bool {
    // The arms' sizes (J J^T of a pose task, the Panda's M) as copies whose loops the compiler
    // unrolls for the constant `n`: the same operations in the same order, the same bits.
    match n {
        6 => cholesky_of(a, 6),
        7 => cholesky_of(a, 7),
        _ => cholesky_of(a, n),
    }
}

#[inline(always)]
fn cholesky_of(a: &mut [f64], n: usize) -> bool {
    if a.len() < n * n {
        return false;
    }
    // Row by row over slices (so that the products need no index checks), every entry the
    // same operations in the same order: `a_ij - sum_k l_ik l_jk`, `k` ascending.
    for j in 0..n {
        let (row_j, below) = a[j * n..n * n].split_at_mut(n);
        let lj = &row_j[..j];
        let d = lj.iter().fold(row_j[j], |d, x| d - x * x);
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        row_j[j] = d;
        let lj = &row_j[..j];
        for row_i in below.chunks_exact_mut(n) {
            let s = row_i[..j]
                .iter()
                .zip(lj)
                .fold(row_i[j], |s, (x, y)| s - x * y);
            row_i[j] = s / d;
        }
    }
    true
}

/// Solves `L L^T x = b` in place with the factor of [`cholesky`].
pub fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    // As in `cholesky`: copies for the arms' sizes, the same bits.
    match n {
        6 => cholesky_solve_of(l, 6, b),
        7 => cholesky_solve_of(l, 7, b),
        _ => cholesky_solve_of(l, n, b),
    }
}

#[inline(always)]
fn cholesky_solve_of(l: &[f64], n: usize, b: &mut [f64]) {
    if n == 0 {
        return;
    }
    let (l, b) = (&l[..n * n], &mut b[..n]);
    // Forward: `b_i = (b_i - sum_(k < i) l_ik b_k) / l_ii`, `k` ascending.
    for (i, row) in l.chunks_exact(n).enumerate() {
        let (done, rest) = b.split_at_mut(i);
        let s = row[..i]
            .iter()
            .zip(done.iter())
            .fold(rest[0], |s, (x, y)| s - x * y);
        rest[0] = s / row[i];
    }
    // Backward: `b_i = (b_i - sum_(k > i) l_ki b_k) / l_ii`, `k` ascending.
    for i in (0..n).rev() {
        let (head, tail) = b.split_at_mut(i + 1);
        let mut s = head[i];
        for (k, bk) in tail.iter().enumerate() {
            s -= l[(i + 1 + k) * n + i] * bk;
        }
        head[i] = s / l[i * n + i];
    }
}

/// Factors the square `a` (n x n, n <= 6, row-major) in place by LU with partial pivoting.
/// Returns the pivots, or `None` when a pivot is zero.
pub fn lu(a: &mut [f64], n: usize) -> Option<[usize; 6]> {
    let mut piv = [0usize; 6];
    for k in 0..n {
        let mut best = k;
        for i in k + 1..n {
            if a[i * n + k].abs() > a[best * n + k].abs() {
                best = i;
            }
        }
        piv[k] = best;
        if a[best * n + k] == 0.0 {
            return None;
        }
        if best != k {
            for c in 0..n {
                a.swap(k * n + c, best * n + c);
            }
        }
        for i in k + 1..n {
            let f = a[i * n + k] / a[k * n + k];
            a[i * n + k] = f;
            for c in k + 1..n {
                a[i * n + c] -= f * a[k * n + c];
            }
        }
    }
    Some(piv)
}

/// Solves `A x = b` in place with the factors of [`lu`].
pub fn lu_solve(a: &[f64], n: usize, piv: &[usize; 6], b: &mut [f64]) {
    for (k, &p) in piv.iter().enumerate().take(n) {
        b.swap(k, p);
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * n + k] * b[k];
        }
        b[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
}
