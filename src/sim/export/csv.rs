//! The telemetry table as CSV: a header of column names, one line per kept row, numbers in their
//! shortest round-trip form, empty cells where a quantity does not apply. Numeric cells never
//! need quoting, so lines are built by hand, byte for byte what the `csv` crate wrote before.

use std::io::{self, Write};

use super::{Selection, Thinning, number};
use crate::sim::Row;

/// Writes rows as CSV.
pub struct CsvWriter<W: Write> {
    out: W,
    selection: Selection,
    thinning: Thinning,
    line: Vec<u8>,
}

impl<W: Write> CsvWriter<W> {
    /// Starts a table of every column on `out` and writes the header.
    pub fn new(out: W) -> io::Result<Self> {
        Self::with_selection(out, Selection::default())
    }

    /// Starts a table of the selected columns and rows on `out` and writes the header.
    pub fn with_selection(mut out: W, selection: Selection) -> io::Result<Self> {
        let names: Vec<&str> = selection.columns.iter().map(|c| c.name()).collect();
        writeln!(out, "{}", names.join(","))?;
        Ok(Self {
            out,
            thinning: Thinning::new(selection.every),
            selection,
            line: Vec::with_capacity(512),
        })
    }

    /// Appends one row (if `--every` keeps it).
    pub fn write(&mut self, row: &Row) -> io::Result<()> {
        match self.thinning.offer(row) {
            Some(row) => self.write_line(&row),
            None => Ok(()),
        }
    }

    fn write_line(&mut self, row: &Row) -> io::Result<()> {
        let cells = row.cells();
        self.line.clear();
        for (i, column) in self.selection.columns.iter().enumerate() {
            if i > 0 {
                self.line.push(b',');
            }
            if let Some(v) = cells[*column as usize] {
                number::push(&mut self.line, v);
            }
        }
        self.line.push(b'\n');
        self.out.write_all(&self.line)
    }

    /// Writes the last row if `--every` held it back, and flushes. Call once, at the end.
    pub fn flush(&mut self) -> io::Result<()> {
        if let Some(row) = self.thinning.last() {
            self.write_line(&row)?;
        }
        self.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{COLUMNS, Column};

    fn table(rows: &[Row], selection: Selection) -> String {
        let mut out = Vec::new();
        let mut w = CsvWriter::with_selection(&mut out, selection).unwrap();
        for r in rows {
            w.write(r).unwrap();
        }
        w.flush().unwrap();
        drop(w);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn empty_cells_and_round_trip_numbers() {
        let row = Row {
            t: 0.1,
            pose: [1.0 / 3.0, -2.0, -0.0],
            torque: Some([250.0, -250.0]),
            ..Default::default()
        };
        let text = table(&[row], Selection::default());
        let line = text.lines().nth(1).unwrap();
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), COLUMNS.len());
        assert_eq!(
            cells[1].parse::<f64>().unwrap(),
            1.0 / 3.0,
            "exact round trip"
        );
        assert_eq!(cells[3], "0", "no -0");
        assert_eq!(cells[14], "", "no ICR at ω = 0");
        assert_eq!(cells[16], "250");
    }

    /// The same bytes as the `csv` crate with Rust's `{}`, as the writer produced before.
    #[test]
    fn the_same_bytes_as_the_csv_crate() {
        let rows: Vec<Row> = (0..50)
            .map(|k| Row {
                t: f64::from(k) * 0.25,
                pose: [f64::from(k).sin(), 1e-7 * f64::from(k), 12345.678],
                icr: (k % 3 == 0).then_some([0.1, -3.5e-3]),
                slips: [Some(f64::from(k) / 7.0), None, None, None],
                ..Default::default()
            })
            .collect();
        let mut reference = csv::Writer::from_writer(Vec::new());
        reference.write_record(crate::sim::COLUMNS).unwrap();
        for r in &rows {
            let cells: Vec<String> = r
                .cells()
                .iter()
                .map(|c| c.map(|v| format!("{v}")).unwrap_or_default())
                .collect();
            reference.write_record(&cells).unwrap();
        }
        let reference = String::from_utf8(reference.into_inner().unwrap()).unwrap();
        assert_eq!(table(&rows, Selection::default()), reference);
    }

    #[test]
    fn columns_and_every_select_what_they_say() {
        let rows: Vec<Row> = (0..10)
            .map(|k| Row {
                t: f64::from(k),
                e_pos: 2.0 * f64::from(k),
                ..Default::default()
            })
            .collect();
        let selection = Selection {
            columns: vec![Column::T, Column::EPos],
            every: 4,
        };
        assert_eq!(table(&rows, selection), "t,e_pos\n0,0\n4,8\n8,16\n9,18\n");
    }
}
