//! The telemetry history a window plots, with min/max decimation per pixel column.

use super::Row;

/// Every row of a run so far, in time order.
#[derive(Debug, Clone, Default)]
pub struct History {
    rows: Vec<Row>,
}

impl History {
    /// An empty history.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends a row (rows arrive in time order).
    pub fn push(&mut self, row: Row) {
        self.rows.push(row);
    }

    /// All rows.
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// The last row, if any.
    pub fn last(&self) -> Option<&Row> {
        self.rows.last()
    }

    /// Rows with `t` in [from, to].
    pub fn window(&self, from: f64, to: f64) -> &[Row] {
        let start = self.rows.partition_point(|r| r.t < from);
        let end = self.rows.partition_point(|r| r.t <= to);
        &self.rows[start..end.max(start)]
    }

    /// `value` over [from, to] reduced to at most two points per column of `columns`: each
    /// column keeps its minimum and its maximum, in the order they occur, so that spikes survive
    /// any zoom. Rows where `value` is `None` are skipped.
    pub fn decimate(
        &self,
        from: f64,
        to: f64,
        columns: usize,
        value: impl Fn(&Row) -> Option<f64>,
    ) -> Vec<[f64; 2]> {
        decimate(self.window(from, to), from, to, columns, value)
    }
}

/// Min/max decimation of `rows` over [from, to] into `columns` buckets.
pub fn decimate(
    rows: &[Row],
    from: f64,
    to: f64,
    columns: usize,
    value: impl Fn(&Row) -> Option<f64>,
) -> Vec<[f64; 2]> {
    let columns = columns.max(1);
    if rows.len() <= 2 * columns {
        return rows
            .iter()
            .filter_map(|r| value(r).map(|v| [r.t, v]))
            .collect();
    }
    let width = (to - from).max(f64::MIN_POSITIVE) / columns as f64;
    let mut out = Vec::with_capacity(2 * columns);
    let mut bucket = usize::MAX;
    let (mut lo, mut hi): ([f64; 2], [f64; 2]) = ([0.0, f64::INFINITY], [0.0, f64::NEG_INFINITY]);
    let flush = |out: &mut Vec<[f64; 2]>, lo: [f64; 2], hi: [f64; 2]| {
        if lo[1].is_finite() {
            if lo[0] <= hi[0] {
                out.push(lo);
                if hi != lo {
                    out.push(hi);
                }
            } else {
                out.push(hi);
                out.push(lo);
            }
        }
    };
    for r in rows {
        let Some(v) = value(r) else { continue };
        let b = (((r.t - from) / width) as usize).min(columns - 1);
        if b != bucket {
            flush(&mut out, lo, hi);
            bucket = b;
            lo = [r.t, v];
            hi = [r.t, v];
        } else {
            if v < lo[1] {
                lo = [r.t, v];
            }
            if v > hi[1] {
                hi = [r.t, v];
            }
        }
    }
    flush(&mut out, lo, hi);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn history(n: usize) -> History {
        let mut h = History::new();
        for i in 0..n {
            let t = i as f64 * 1e-3;
            h.push(Row {
                t,
                e_pos: (t * 37.0).sin() + if i == 4321 { 5.0 } else { 0.0 },
                ..Default::default()
            });
        }
        h
    }

    #[test]
    fn decimation_keeps_every_columns_min_and_max() {
        let h = history(60_000);
        let columns = 500;
        let points = h.decimate(0.0, 60.0, columns, |r| Some(r.e_pos));
        assert!(points.len() <= 2 * columns, "{} points", points.len());
        // Each column's true extremes appear among the points.
        let width = 60.0 / columns as f64;
        for c in [0, 36, 250, 499] {
            let (from, to) = (c as f64 * width, (c + 1) as f64 * width);
            let values: Vec<f64> = h
                .rows()
                .iter()
                .filter(|r| r.t >= from && r.t < to)
                .map(|r| r.e_pos)
                .collect();
            let max = values.iter().cloned().fold(f64::MIN, f64::max);
            let min = values.iter().cloned().fold(f64::MAX, f64::min);
            let kept: Vec<f64> = points
                .iter()
                .filter(|p| p[0] >= from && p[0] < to)
                .map(|p| p[1])
                .collect();
            assert!(kept.contains(&max) && kept.contains(&min), "column {c}");
        }
        // The one-sample spike survives.
        assert!(points.iter().any(|p| p[1] > 5.0));
        // Points stay in time order.
        assert!(points.windows(2).all(|w| w[0][0] <= w[1][0]));
    }

    #[test]
    fn short_series_pass_through_and_windows_select_by_time() {
        let h = history(100);
        assert_eq!(h.decimate(0.0, 1.0, 500, |r| Some(r.e_pos)).len(), 100);
        assert_eq!(h.window(0.010, 0.020).len(), 11);
        assert!(h.window(5.0, 6.0).is_empty());
    }
}
