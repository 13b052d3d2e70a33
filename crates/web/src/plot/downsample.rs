//! Downsampling a series to a plot's width without losing its peaks: per pixel column, keep the
//! minimum and the maximum sample (in the order they occur), so a spike one sample wide survives,
//! and the last sample, so a scrolling plot ends where the loop is now.

/// Reduces `(xs[i], ys[i])` to at most two points per column of `columns` equal columns spanning
/// `[x0, x1]`. Each kept point is an original sample (peaks keep their exact position and value).
/// Non-finite samples are skipped. Short series (at most two points per column) are returned whole;
/// a longer one ends with its last finite sample.
pub fn min_max(xs: &[f64], ys: &[f64], x0: f64, x1: f64, columns: usize) -> Vec<(f64, f64)> {
    let n = xs.len().min(ys.len());
    min_max_by(n, |i| xs[i], |i| ys[i], x0, x1, columns)
}

/// [`min_max`] over `n` points given by accessors, so a caller need not copy its samples into
/// two vectors first.
pub fn min_max_by(
    n: usize,
    x: impl Fn(usize) -> f64,
    y: impl Fn(usize) -> f64,
    x0: f64,
    x1: f64,
    columns: usize,
) -> Vec<(f64, f64)> {
    let finite = |i: usize| x(i).is_finite() && y(i).is_finite();
    if n <= 2 * columns.max(1)
        || columns == 0
        || x1.partial_cmp(&x0) != Some(std::cmp::Ordering::Greater)
    {
        return (0..n)
            .filter(|&i| finite(i))
            .map(|i| (x(i), y(i)))
            .collect();
    }
    let width = (x1 - x0) / columns as f64;
    let mut out = Vec::with_capacity(2 * columns + 2);
    let flush = |out: &mut Vec<(f64, f64)>, lo: usize, hi: usize| {
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push((x(a), y(a)));
        if b != a {
            out.push((x(b), y(b)));
        }
    };
    // The current column, the indices of its minimum and maximum and their values.
    let mut cur: Option<(i64, usize, usize, f64, f64)> = None;
    for i in 0..n {
        let (xi, yi) = (x(i), y(i));
        if !(xi.is_finite() && yi.is_finite()) {
            continue;
        }
        let col = ((xi - x0) / width).floor() as i64;
        cur = match cur {
            Some((c, lo, hi, ylo, yhi)) if c == col => {
                let (lo, ylo) = if yi < ylo { (i, yi) } else { (lo, ylo) };
                let (hi, yhi) = if yi > yhi { (i, yi) } else { (hi, yhi) };
                Some((c, lo, hi, ylo, yhi))
            }
            Some((_, lo, hi, _, _)) => {
                flush(&mut out, lo, hi);
                Some((col, i, i, yi, yi))
            }
            None => Some((col, i, i, yi, yi)),
        };
    }
    let current = cur.map(|(c, lo, hi, _, _)| (c, lo, hi));
    if let Some((_, lo, hi)) = current {
        flush(&mut out, lo, hi);
        // The last column's extremes may come before its last sample: end where the data ends.
        if let Some(last) = (0..n)
            .rev()
            .find(|&i| finite(i))
            .filter(|&i| i > lo.max(hi))
        {
            out.push((x(last), y(last)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_series_are_kept_whole() {
        let xs = [0.0, 1.0, 2.0];
        let ys = [1.0, 2.0, 3.0];
        assert_eq!(min_max(&xs, &ys, 0.0, 2.0, 10).len(), 3);
    }

    #[test]
    fn keeps_a_one_sample_spike() {
        let n = 10_001;
        let xs: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let mut ys = vec![0.0; n];
        ys[4321] = 1234.5;
        ys[777] = -99.0;
        let out = min_max(&xs, &ys, 0.0, 10.0, 300);
        assert!(out.len() <= 600);
        assert!(out.iter().any(|&(x, y)| y == 1234.5 && x == xs[4321]));
        assert!(out.iter().any(|&(_, y)| y == -99.0));
    }

    #[test]
    fn points_stay_in_time_order() {
        let n = 5000;
        let xs: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let ys: Vec<f64> = (0..n).map(|i| ((i * 7919) % 113) as f64).collect();
        let out = min_max(&xs, &ys, 0.0, n as f64, 100);
        assert!(out.windows(2).all(|w| w[0].0 < w[1].0));
        let max = ys.iter().cloned().fold(f64::MIN, f64::max);
        assert!(out.iter().any(|&(_, y)| y == max));
    }

    #[test]
    fn ends_with_the_last_sample() {
        let n = 5000;
        let xs: Vec<f64> = (0..n).map(|i| i as f64).collect();
        // A rise then a fall within the last column: its extremes come before its last sample.
        let ys: Vec<f64> = (0..n).map(|i| -(((i as f64) - 4990.0).abs())).collect();
        let out = min_max(&xs, &ys, 0.0, n as f64, 100);
        assert_eq!(out.last(), Some(&(4999.0, -9.0)));
        assert!(out.windows(2).all(|w| w[0].0 < w[1].0));
        assert!(out.len() <= 2 * 100 + 1);
    }

    #[test]
    fn skips_non_finite() {
        let xs: Vec<f64> = (0..1000).map(|i| i as f64).collect();
        let mut ys = vec![1.0; 1000];
        ys[10] = f64::NAN;
        let out = min_max(&xs, &ys, 0.0, 1000.0, 10);
        assert!(out.iter().all(|p| p.1.is_finite()));
    }
}
