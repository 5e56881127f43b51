//! The telemetry table in memory, column by column: what Python's `skidpad.run` returns as
//! numpy arrays. The same selection and thinning as the CSV; an empty cell is NaN.

use super::{Selection, Thinning};
use crate::sim::{Column, Row};

/// Collects the selected columns of the kept rows.
#[derive(Debug, Clone)]
pub struct ColumnTable {
    columns: Vec<Column>,
    thinning: Thinning,
    values: Vec<Vec<f64>>,
}

/// A place in a [`ColumnTable`]: its row count and where its thinning stood.
#[derive(Debug, Clone)]
pub struct TableMark {
    rows: usize,
    thinning: Thinning,
}

impl ColumnTable {
    /// An empty table of `selection`'s columns and rows.
    pub fn new(selection: &Selection) -> Self {
        Self {
            columns: selection.columns.clone(),
            thinning: Thinning::new(selection.every),
            values: vec![Vec::new(); selection.columns.len()],
        }
    }

    /// Appends one row (if the thinning keeps it).
    pub fn push(&mut self, row: &Row) {
        if let Some(row) = self.thinning.offer(row) {
            let cells = row.cells();
            for (column, values) in self.columns.iter().zip(&mut self.values) {
                values.push(cells[*column as usize].unwrap_or(f64::NAN));
            }
        }
    }

    /// Where the table is now, to come back to with [`Self::rewind`].
    pub fn mark(&self) -> TableMark {
        TableMark {
            rows: self.values.first().map_or(0, Vec::len),
            thinning: self.thinning.clone(),
        }
    }

    /// Drops the rows pushed since `mark`; false (and nothing changed) where the table holds
    /// fewer rows than the mark, because an earlier rewind dropped them.
    pub fn rewind(&mut self, mark: &TableMark) -> bool {
        if self.values.first().map_or(0, Vec::len) < mark.rows {
            return false;
        }
        self.values.iter_mut().for_each(|v| v.truncate(mark.rows));
        self.thinning = mark.thinning.clone();
        true
    }

    /// The columns and the values kept so far (without a last row the thinning holds back).
    pub fn so_far(&self) -> impl Iterator<Item = (Column, &[f64])> {
        self.columns
            .iter()
            .copied()
            .zip(self.values.iter().map(Vec::as_slice))
    }

    /// The columns, each with its values, after the last row held back by the thinning.
    pub fn finish(mut self) -> Vec<(Column, Vec<f64>)> {
        if let Some(row) = self.thinning.last() {
            self.thinning = Thinning::new(1);
            self.push(&row);
        }
        self.columns.into_iter().zip(self.values).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_keeps_the_csv_rows_with_nan_for_empty_cells() {
        let selection = Selection::parse(Some("t,x_icr"), 3).unwrap();
        let mut table = ColumnTable::new(&selection);
        for k in 0..8 {
            table.push(&Row {
                t: f64::from(k),
                icr: (k % 2 == 0).then_some([0.5, 1.0]),
                ..Row::default()
            });
        }
        let columns = table.finish();
        assert_eq!(columns[0], (Column::T, vec![0.0, 3.0, 6.0, 7.0]));
        assert_eq!(columns[1].0, Column::XIcr);
        let x_icr = &columns[1].1;
        assert_eq!(x_icr[0], 0.5);
        assert!(x_icr[1].is_nan() && x_icr[3].is_nan());
        assert_eq!(x_icr[2], 0.5);
    }
}
