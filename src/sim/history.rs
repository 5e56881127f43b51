//! The telemetry history a window plots: one column of f64 per CSV column (NaN where a cell is
//! empty), so that a plot reads only the columns it draws, with min/max decimation per pixel
//! column. Its memory is bounded: beyond the most recent rows, old rows are folded into an
//! [`Archive`] of per-block extremes, which keeps every spike a plot can show.

use super::Row;
use super::archive::{ARCHIVE_BLOCK, Archive};
use super::telemetry::{COLUMNS, Column};

/// Rows kept at full resolution (about 2 minutes at 1 kHz).
pub const RECENT_ROWS: usize = 131_072;
/// Rows folded into the archive at a time.
const COMPACT_ROWS: usize = 16_384;

/// A plotted quantity: a telemetry column, or |a · b| of two columns (such as |v ω|).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Series {
    /// One telemetry column.
    Column(Column),
    /// |a · b| of two columns.
    AbsProduct(Column, Column),
    /// −a of one column (such as −v_lat, the skid d2 of (I1)).
    Negated(Column),
}

/// Rows per block of the per-column extremes that speed up decimation.
const BLOCK: usize = 8;
const _: () =
    assert!(COMPACT_ROWS.is_multiple_of(BLOCK) && COMPACT_ROWS.is_multiple_of(ARCHIVE_BLOCK));

/// The smallest and largest value of a run of rows, with their row indices.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Extremes {
    lo: (f64, usize),
    hi: (f64, usize),
}

impl Extremes {
    const EMPTY: Self = Self {
        lo: (f64::INFINITY, 0),
        hi: (f64::NEG_INFINITY, 0),
    };

    /// Takes value `v` of row `i`; NaN compares false both ways and is never an extreme.
    fn add(&mut self, v: f64, i: usize) {
        if v < self.lo.0 {
            self.lo = (v, i);
        }
        if v > self.hi.0 {
            self.hi = (v, i);
        }
    }

    fn merge(&mut self, other: &Self) {
        if other.lo.0 < self.lo.0 {
            self.lo = other.lo;
        }
        if other.hi.0 > self.hi.0 {
            self.hi = other.hi;
        }
    }
}

/// Every row of a run so far, in time order, stored by column, with the extremes of every
/// block of [`BLOCK`] rows.
#[derive(Debug, Clone)]
pub struct History {
    columns: Vec<Vec<f64>>,
    blocks: Vec<Vec<Extremes>>,
    /// Older rows at block resolution: the CSV columns, then |v ω|.
    archive: Archive,
    /// Full-resolution rows to keep before folding old ones into the archive.
    recent: usize,
}

impl Default for History {
    fn default() -> Self {
        Self::with_recent(RECENT_ROWS)
    }
}

impl History {
    /// An empty history.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty history keeping `recent` rows at full resolution (at least one compaction's).
    pub fn with_recent(recent: usize) -> Self {
        Self {
            columns: vec![Vec::new(); COLUMNS.len()],
            blocks: vec![Vec::new(); COLUMNS.len()],
            archive: Archive::new(COLUMNS.len() + 1),
            recent: recent.max(COMPACT_ROWS),
        }
    }

    /// Bytes held by the columns, their block extremes and the archive.
    pub fn bytes(&self) -> usize {
        let columns: usize = self.columns.iter().map(|c| c.capacity() * 8).sum();
        let blocks: usize = self
            .blocks
            .iter()
            .map(|b| b.capacity() * std::mem::size_of::<Extremes>())
            .sum();
        columns + blocks + self.archive.bytes()
    }

    /// Simulated time of the oldest full-resolution row [s] (older rows live in the archive).
    pub fn first_full_time(&self) -> Option<f64> {
        self.columns[0].first().copied()
    }

    /// Folds the oldest `COMPACT_ROWS` rows into the archive.
    fn compact(&mut self) {
        let n = COMPACT_ROWS;
        let t = self.columns[0][..n].to_vec();
        let (v, w) = (Column::V as usize, Column::Omega as usize);
        let columns = &self.columns;
        self.archive.append(&t, |c| {
            if c < COLUMNS.len() {
                columns[c][..n].to_vec()
            } else {
                (0..n)
                    .map(|i| (columns[v][i] * columns[w][i]).abs())
                    .collect()
            }
        });
        for column in &mut self.columns {
            column.drain(..n);
        }
        for blocks in &mut self.blocks {
            blocks.drain(..n / BLOCK);
            for b in blocks.iter_mut() {
                b.lo.1 = b.lo.1.saturating_sub(n);
                b.hi.1 = b.hi.1.saturating_sub(n);
            }
        }
    }

    /// Appends a row (rows arrive in time order).
    pub fn push(&mut self, row: Row) {
        if self.len() >= self.recent + COMPACT_ROWS {
            self.compact();
        }
        let i = self.len();
        for ((column, blocks), cell) in self
            .columns
            .iter_mut()
            .zip(&mut self.blocks)
            .zip(row.cells())
        {
            let v = cell.unwrap_or(f64::NAN);
            column.push(v);
            if i.is_multiple_of(BLOCK) {
                blocks.push(Extremes::EMPTY);
            }
            if let Some(block) = blocks.last_mut() {
                block.add(v, i);
            }
        }
    }

    /// Number of full-resolution rows (the archive holds the older ones).
    pub fn len(&self) -> usize {
        self.columns[0].len()
    }

    /// True before the first row.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> Row {
        Row::from_cells(std::array::from_fn(|c| {
            let v = self.columns[c][i];
            (!v.is_nan()).then_some(v)
        }))
    }

    /// The last row, if any.
    pub fn last(&self) -> Option<Row> {
        self.len().checked_sub(1).map(|i| self.row(i))
    }

    /// Every full-resolution row, in order.
    pub fn rows(&self) -> impl Iterator<Item = Row> + '_ {
        (0..self.len()).map(|i| self.row(i))
    }

    /// Index range of the rows with `t` in [from, to].
    fn window(&self, from: f64, to: f64) -> std::ops::Range<usize> {
        let t = &self.columns[0];
        let start = t.partition_point(|&x| x < from);
        let end = t.partition_point(|&x| x <= to);
        start..end.max(start)
    }

    /// `series` over [from, to] reduced to at most two points per column of `columns`: each
    /// column keeps its minimum and its maximum, in the order they occur, so that spikes survive
    /// any zoom. Empty cells are skipped.
    pub fn decimate(&self, from: f64, to: f64, columns: usize, series: Series) -> Vec<[f64; 2]> {
        if let Series::Negated(column) = series {
            // The extremes of −a are those of a, negated.
            let mut points = self.decimate(from, to, columns, Series::Column(column));
            for p in &mut points {
                p[1] = -p[1];
            }
            return points;
        }
        let mut out = Vec::new();
        let archived_until = self.first_full_time().unwrap_or(f64::INFINITY);
        if !self.archive.is_empty() && from < archived_until {
            let c = match series {
                Series::Column(column) | Series::Negated(column) => column as usize,
                Series::AbsProduct(..) => COLUMNS.len(),
            };
            out = self.archive.decimate(c, from, to, columns, archived_until);
        }
        out.extend(self.decimate_full(from, to, columns, series));
        out
    }

    /// Decimation of the full-resolution rows only.
    fn decimate_full(&self, from: f64, to: f64, columns: usize, series: Series) -> Vec<[f64; 2]> {
        let range = self.window(from, to);
        let t = &self.columns[0][range.clone()];
        match series {
            Series::Column(column) | Series::Negated(column) => {
                let c = column as usize;
                self.decimate_column(&self.columns[c], &self.blocks[c], range, from, to, columns)
            }
            Series::AbsProduct(a, b) => {
                let (a, b) = (
                    &self.columns[a as usize][range.clone()],
                    &self.columns[b as usize][range],
                );
                decimate(t, |i| (a[i] * b[i]).abs(), from, to, columns)
            }
        }
    }
}

impl History {
    /// Like [`decimate`] for one stored column, but whole blocks inside a bucket are read from
    /// their extremes instead of row by row.
    fn decimate_column(
        &self,
        values: &[f64],
        blocks: &[Extremes],
        range: std::ops::Range<usize>,
        from: f64,
        to: f64,
        columns: usize,
    ) -> Vec<[f64; 2]> {
        let t = &self.columns[0];
        let columns = columns.max(1);
        if range.len() <= 2 * columns {
            return decimate(
                &t[range.clone()],
                |i| values[range.start + i],
                from,
                to,
                columns,
            );
        }
        let width = (to - from).max(f64::MIN_POSITIVE) / columns as f64;
        let mut out = Vec::with_capacity(2 * columns);
        let mut start = range.start;
        for bucket in 0..columns {
            let end = if bucket + 1 == columns {
                range.end
            } else {
                let edge = from + (bucket + 1) as f64 * width;
                start + t[start..range.end].partition_point(|&x| x < edge)
            };
            let mut acc = Extremes::EMPTY;
            let mut i = start;
            while i < end && !i.is_multiple_of(BLOCK) {
                acc.add(values[i], i);
                i += 1;
            }
            while i + BLOCK <= end {
                acc.merge(&blocks[i / BLOCK]);
                i += BLOCK;
            }
            while i < end {
                acc.add(values[i], i);
                i += 1;
            }
            push_extremes(&mut out, t, acc);
            start = end;
        }
        out
    }
}

/// Appends a bucket's extremes in the order they occur (one point if they are the same row).
fn push_extremes(out: &mut Vec<[f64; 2]>, t: &[f64], e: Extremes) {
    if !e.lo.0.is_finite() && !e.hi.0.is_finite() {
        return;
    }
    let (first, second) = if e.lo.1 <= e.hi.1 {
        (e.lo, e.hi)
    } else {
        (e.hi, e.lo)
    };
    out.push([t[first.1], first.0]);
    if second.1 != first.1 {
        out.push([t[second.1], second.0]);
    }
}

/// Min/max decimation of `value(i)` at times `t[i]` over [from, to] into `columns` buckets;
/// NaN values are skipped.
pub fn decimate(
    t: &[f64],
    value: impl Fn(usize) -> f64,
    from: f64,
    to: f64,
    columns: usize,
) -> Vec<[f64; 2]> {
    let columns = columns.max(1);
    if t.len() <= 2 * columns {
        return (0..t.len())
            .map(|i| [t[i], value(i)])
            .filter(|p| !p[1].is_nan())
            .collect();
    }
    let width = (to - from).max(f64::MIN_POSITIVE) / columns as f64;
    let mut out = Vec::with_capacity(2 * columns);
    let mut start = 0;
    for bucket in 0..columns {
        let end = if bucket + 1 == columns {
            t.len()
        } else {
            let edge = from + (bucket + 1) as f64 * width;
            start + t[start..].partition_point(|&x| x < edge)
        };
        let mut acc = Extremes::EMPTY;
        for i in start..end {
            acc.add(value(i), i);
        }
        push_extremes(&mut out, t, acc);
        start = end;
    }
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
                v: 2.0,
                omega: -t,
                ..Default::default()
            });
        }
        h
    }

    const E_POS: Series = Series::Column(Column::EPos);

    #[test]
    fn decimation_keeps_every_columns_min_and_max() {
        let h = history(60_000);
        let columns = 500;
        let points = h.decimate(0.0, 60.0, columns, E_POS);
        assert!(points.len() <= 2 * columns, "{} points", points.len());
        // Each column's true extremes appear among the points.
        let width = 60.0 / columns as f64;
        for c in [0, 36, 250, 499] {
            let (from, to) = (c as f64 * width, (c + 1) as f64 * width);
            let values: Vec<f64> = h
                .rows()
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
        // The one-sample spike survives, and points stay in time order.
        assert!(points.iter().any(|p| p[1] > 5.0));
        assert!(points.windows(2).all(|w| w[0][0] <= w[1][0]));
    }

    #[test]
    fn short_series_pass_through_and_empty_cells_are_skipped() {
        let h = history(100);
        assert_eq!(h.decimate(0.0, 1.0, 500, E_POS).len(), 100);
        assert_eq!(h.decimate(0.010, 0.020, 500, E_POS).len(), 11);
        assert!(h.decimate(5.0, 6.0, 500, E_POS).is_empty());
        assert!(
            h.decimate(0.0, 1.0, 500, Series::Column(Column::XIcr))
                .is_empty(),
            "no ICR at ω = 0"
        );
        let product = h.decimate(0.0, 1.0, 500, Series::AbsProduct(Column::V, Column::Omega));
        assert!((product[50][1] - 2.0 * 0.05).abs() < 1e-12);
    }

    #[test]
    fn old_rows_fold_into_the_archive_and_their_spikes_survive() {
        let mut h = History::with_recent(COMPACT_ROWS);
        let n = 5 * COMPACT_ROWS;
        for i in 0..n {
            let t = i as f64 * 1e-3;
            h.push(Row {
                t,
                e_pos: if i == 777 { 9.0 } else { (t * 3.0).sin() },
                v: 1.0,
                omega: if i == 900 { -7.0 } else { 0.5 },
                ..Default::default()
            });
        }
        assert!(h.len() <= 2 * COMPACT_ROWS, "{} full rows kept", h.len());
        assert!(
            h.first_full_time().unwrap() > 1.0,
            "the first rows are archived"
        );
        let points = h.decimate(0.0, n as f64 * 1e-3, 400, E_POS);
        assert!(points.len() <= 2 * 400 + 4, "{} points", points.len());
        assert!(
            points.iter().any(|p| p[1] == 9.0),
            "the archived spike survives"
        );
        assert!(points.windows(2).all(|w| w[0][0] <= w[1][0]), "time order");
        let product = h.decimate(0.0, 1.0, 100, Series::AbsProduct(Column::V, Column::Omega));
        assert!(product.iter().any(|p| p[1] == 7.0), "|v ω| is archived too");
        assert_eq!(h.last().unwrap().t, (n - 1) as f64 * 1e-3);
    }

    #[test]
    fn rows_come_back_as_they_went_in() {
        let row = Row {
            t: 0.5,
            pose: [1.0, 2.0, 3.0],
            icr: Some([0.1, -0.2]),
            torque: Some([250.0, -1.0]),
            slips: [Some(1.0), Some(-2.0), None, None],
            gamma_used: Some(8.0),
            ..Default::default()
        };
        let mut h = History::new();
        h.push(row);
        assert_eq!(h.last(), Some(row));
        assert_eq!(h.len(), 1);
    }
}
