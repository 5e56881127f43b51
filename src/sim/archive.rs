//! The old part of a long history, kept at low resolution: the minimum and maximum of every
//! column over blocks of [`ARCHIVE_BLOCK`] rows, which is all a plot needs of it.

/// Rows per archived block.
pub const ARCHIVE_BLOCK: usize = 64;

/// Min/max per column per block of old rows, plus |v ω| (which cannot be derived from the
/// extremes of v and ω).
#[derive(Debug, Clone, Default)]
pub struct Archive {
    /// Time of each block's first and last row [s].
    pub spans: Vec<(f64, f64)>,
    /// Per column: (min, max) per block; NaN where the column was empty throughout.
    pub extremes: Vec<Vec<(f64, f64)>>,
}

impl Archive {
    /// An archive for `columns` columns.
    pub fn new(columns: usize) -> Self {
        Self {
            spans: Vec::new(),
            extremes: vec![Vec::new(); columns],
        }
    }

    /// Appends the blocks of `rows` rows of `column(c)` values, with times `t`.
    pub fn append(&mut self, t: &[f64], column: impl Fn(usize) -> Vec<f64>) {
        for block in t.chunks(ARCHIVE_BLOCK) {
            self.spans.push((block[0], block[block.len() - 1]));
        }
        for (c, extremes) in self.extremes.iter_mut().enumerate() {
            let values = column(c);
            for block in values.chunks(ARCHIVE_BLOCK) {
                let lo = block.iter().copied().fold(f64::NAN, f64::min);
                let hi = block.iter().copied().fold(f64::NAN, f64::max);
                extremes.push((lo, hi));
            }
        }
    }

    /// True when nothing is archived.
    pub fn is_empty(&self) -> bool {
        self.spans.is_empty()
    }

    /// Min/max points of column `c` over [from, min(to, until)], on the grid of `columns`
    /// buckets over [from, to] (at most two points a bucket).
    pub fn decimate(
        &self,
        c: usize,
        from: f64,
        to: f64,
        columns: usize,
        until: f64,
    ) -> Vec<[f64; 2]> {
        let columns = columns.max(1);
        let width = (to - from).max(f64::MIN_POSITIVE) / columns as f64;
        let mut out = Vec::new();
        // The open bucket: its index and its (time, value) minimum and maximum.
        let mut current: Option<(usize, Point, Point)> = None;
        let start = self.spans.partition_point(|s| s.1 < from);
        for (span, &(lo, hi)) in self.spans[start..].iter().zip(&self.extremes[c][start..]) {
            if span.0 > to || span.0 >= until {
                break;
            }
            if lo.is_nan() {
                continue;
            }
            let bucket = (((span.0 - from) / width).max(0.0) as usize).min(columns - 1);
            match &mut current {
                Some((b, l, h)) if *b == bucket => {
                    if lo < l.1 {
                        *l = (span.0, lo);
                    }
                    if hi > h.1 {
                        *h = (span.1, hi);
                    }
                }
                _ => {
                    if let Some((_, l, h)) = current.take() {
                        push_in_order(&mut out, l, h);
                    }
                    current = Some((bucket, (span.0, lo), (span.1, hi)));
                }
            }
        }
        if let Some((_, l, h)) = current {
            push_in_order(&mut out, l, h);
        }
        out
    }

    /// Bytes held (capacity, as allocated).
    pub fn bytes(&self) -> usize {
        self.spans.capacity() * 16
            + self
                .extremes
                .iter()
                .map(|e| e.capacity() * 16)
                .sum::<usize>()
    }
}

/// A (time, value) pair.
type Point = (f64, f64);

/// Appends a bucket's two extremes, earlier first.
fn push_in_order(out: &mut Vec<[f64; 2]>, a: Point, b: Point) {
    let (first, second) = if a.0 <= b.0 { (a, b) } else { (b, a) };
    out.extend([[first.0, first.1], [second.0, second.1]]);
}
