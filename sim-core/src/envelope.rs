//! Decimation of a sampled series for plotting: in each bucket the first, smallest, largest
//! and last sample, in their order (the "M4" envelope). Drawn as one line, the envelope covers
//! exactly the pixels the full series would, with at most four points per bucket, so a plot of
//! 20,000 samples costs what a plot of its pixel columns costs.

/// Indices of the samples `0..len` to keep: for each run of consecutive samples with the same
/// `bucket_of(i)`, the first, the one of smallest and the one of largest `key(i)`, and the last,
/// in increasing index order without repeats. Non-finite keys are never chosen as extremes.
pub fn envelope_indices(
    len: usize,
    bucket_of: impl Fn(usize) -> i64,
    key: impl Fn(usize) -> f64,
) -> Vec<usize> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < len {
        let b = bucket_of(i);
        let start = i;
        let (mut lo, mut hi) = (None::<usize>, None::<usize>);
        while i < len && bucket_of(i) == b {
            let k = key(i);
            if k.is_finite() {
                if lo.is_none_or(|j| k < key(j)) {
                    lo = Some(i);
                }
                if hi.is_none_or(|j| k > key(j)) {
                    hi = Some(i);
                }
            }
            i += 1;
        }
        let mut keep = [Some(start), lo, hi, Some(i - 1)].map(|x| x.unwrap_or(start));
        keep.sort_unstable();
        for k in keep {
            if out.last() != Some(&k) {
                out.push(k);
            }
        }
    }
    out
}

/// The points `[x, y]` (x increasing) decimated to columns of width `column_width` (in x units)
/// counted from `x_origin`: at most four points per column ([`envelope_indices`] on y). A
/// non-positive or non-finite width keeps every point.
pub fn envelope_points(points: &[[f64; 2]], x_origin: f64, column_width: f64) -> Vec<[f64; 2]> {
    if !(column_width.is_finite() && column_width > 0.0) {
        return points.to_vec();
    }
    let column = |i: usize| {
        let c = ((points[i][0] - x_origin) / column_width).floor();
        if c.is_finite() {
            c.clamp(-1e15, 1e15) as i64
        } else {
            i64::MIN
        }
    };
    envelope_indices(points.len(), column, |i| points[i][1])
        .into_iter()
        .map(|i| points[i])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_first_min_max_last_of_each_bucket_in_order() {
        // Bucket 0: 0..4 with min at 2 and max at 1; bucket 1: 4..6.
        let y = [0.5, 3.0, -2.0, 1.0, 7.0, 7.5];
        let idx = envelope_indices(y.len(), |i| (i / 4) as i64, |i| y[i]);
        assert_eq!(idx, vec![0, 1, 2, 3, 4, 5]);
        let y = [0.5, 0.7, 3.0, 0.1, -2.0, 1.0, 0.9, 0.8];
        let idx = envelope_indices(y.len(), |_| 0, |i| y[i]);
        assert_eq!(idx, vec![0, 2, 4, 7]);
    }

    #[test]
    fn the_envelope_spans_each_column_as_the_full_series_does() {
        let pts: Vec<[f64; 2]> = (0..20_000)
            .map(|i| {
                let t = i as f64 * 5e-4;
                [
                    t,
                    (2.0 * std::f64::consts::PI * 8.0 * t).sin() + 0.3 * (977.0 * t).sin(),
                ]
            })
            .collect();
        let width = 10.0 / 800.0;
        let env = envelope_points(&pts, 0.0, width);
        assert!(env.len() <= 4 * 801, "{} points", env.len());
        assert!(env.len() >= 2 * 800, "{} points", env.len());
        for c in 0..800 {
            let range = |p: &[[f64; 2]]| {
                p.iter()
                    .filter(|q| (q[0] / width).floor() == c as f64)
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
                        (lo.min(q[1]), hi.max(q[1]))
                    })
            };
            assert_eq!(range(&pts), range(&env), "column {c}");
        }
        assert_eq!(env.first(), pts.first());
        assert_eq!(env.last(), pts.last());
    }

    #[test]
    fn a_bad_width_keeps_everything_and_nan_is_never_an_extreme() {
        let pts = [[0.0, 1.0], [0.1, f64::NAN], [0.2, 2.0]];
        assert_eq!(envelope_points(&pts, 0.0, 0.0).len(), 3);
        assert_eq!(envelope_points(&pts, 0.0, f64::NAN).len(), 3);
        let idx = envelope_indices(3, |_| 0, |i| pts[i][1]);
        assert_eq!(idx, vec![0, 2]);
    }
}
