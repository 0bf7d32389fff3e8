//! Min/max envelope decimation per pixel column ("M4"): of the samples that fall into one
//! pixel column, the first, the smallest, the largest and the last are kept, in time order.
//! A polyline through them draws exactly the pixels the full-rate polyline would (the
//! vertical extent of every column and the joins between columns), so nothing is dropped:
//! a single-sample spike still reaches its full height. Cost: one pass, O(samples).

/// Decimates the samples `(x[i], y[i])` (x ascending) inside `[x0, x1]` to at most four points
/// per column of `columns` equal columns. Non-finite values are skipped (they break the line
/// there, as a gap, since the surrounding columns join directly).
pub fn m4(x: &[f64], y: &[f64], x0: f64, x1: f64, columns: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    let columns = columns.max(1);
    let mut out = Vec::with_capacity((4 * columns).min(4 * n));
    if n == 0 || !(x1 > x0) {
        return out;
    }
    // Samples per column are contiguous because x ascends: find the range of x in [x0, x1].
    let start = x[..n].partition_point(|&v| v < x0);
    let end = x[..n].partition_point(|&v| v <= x1);
    if start >= end {
        return out;
    }
    if end - start <= 4 * columns {
        out.extend(
            (start..end)
                .filter(|&i| y[i].is_finite())
                .map(|i| (x[i], y[i])),
        );
        return out;
    }
    let scale = columns as f64 / (x1 - x0);
    let mut col = usize::MAX;
    // Indices of first, min, max, last in the current column.
    let (mut first, mut lo, mut hi, mut last) = (0usize, 0usize, 0usize, 0usize);
    let flush = |out: &mut Vec<(f64, f64)>, first: usize, lo: usize, hi: usize, last: usize| {
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        for i in [first, a, b, last] {
            if out.last() != Some(&(x[i], y[i])) {
                out.push((x[i], y[i]));
            }
        }
    };
    for i in start..end {
        let v = y[i];
        if !v.is_finite() {
            continue;
        }
        let c = (((x[i] - x0) * scale) as usize).min(columns - 1);
        if c != col {
            if col != usize::MAX {
                flush(&mut out, first, lo, hi, last);
            }
            col = c;
            (first, lo, hi, last) = (i, i, i, i);
        } else {
            if v < y[lo] {
                lo = i;
            }
            if v > y[hi] {
                hi = i;
            }
            last = i;
        }
    }
    if col != usize::MAX {
        flush(&mut out, first, lo, hi, last);
    }
    out
}

/// Smallest and largest finite value of `points` (`None` without any).
pub fn y_bounds(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    points
        .iter()
        .map(|p| p.1)
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((a, b)) => Some((a.min(v), b.max(v))),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_extremes_of_every_column() {
        let n = 100_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut y: Vec<f64> = (0..n).map(|i| (i as f64 * 0.01).sin()).collect();
        y[54_321] = 10.0; // a one-sample spike
        y[77_777] = -7.0;
        let d = m4(&x, &y, 0.0, (n - 1) as f64, 500);
        assert!(d.len() <= 2000);
        let (lo, hi) = y_bounds(&d).unwrap();
        assert_eq!(hi, 10.0);
        assert_eq!(lo, -7.0);
        assert!(d.windows(2).all(|w| w[0].0 <= w[1].0));
    }

    #[test]
    fn short_series_pass_through() {
        let x = [0.0, 1.0, 2.0];
        let y = [1.0, f64::NAN, 3.0];
        assert_eq!(m4(&x, &y, 0.0, 2.0, 100), vec![(0.0, 1.0), (2.0, 3.0)]);
    }
}
