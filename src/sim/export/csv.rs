//! The telemetry table as CSV: a header of column names, one line per kept row, numbers in their
//! shortest round-trip form, empty cells where a quantity does not apply. Numeric cells never
//! need quoting, so lines are built by hand, byte for byte what the `csv` crate wrote before.
//! The lines are made on worker threads ([`super::batches`]).

use std::io::{self, Write};

use super::batches::{Batches, Format};
use super::{Selection, Thinning, number};
use crate::sim::{Column, Row};

/// Writes rows as CSV.
pub struct CsvWriter<W: Write> {
    out: W,
    thinning: Thinning,
    lines: Batches<Lines>,
    flushed: bool,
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
            lines: Batches::new(Lines::new(selection.columns)),
            flushed: false,
        })
    }

    /// Appends one row (if `--every` keeps it).
    pub fn write(&mut self, row: &Row) -> io::Result<()> {
        self.flushed = false;
        match self.thinning.offer(row) {
            Some(row) => self.lines.push(row, &mut self.out),
            None => Ok(()),
        }
    }

    /// Writes the last row if `--every` held it back, and every line still being made, and
    /// flushes. Call once, at the end.
    pub fn flush(&mut self) -> io::Result<()> {
        if let Some(row) = self.thinning.last() {
            self.lines.push(&row, &mut self.out)?;
        }
        self.lines.finish(&mut self.out)?;
        self.flushed = true;
        self.out.flush()
    }
}

impl<W: Write> Drop for CsvWriter<W> {
    /// A writer dropped without [`CsvWriter::flush`] (an error elsewhere) still writes what it
    /// has, as a `BufWriter` does; errors here have nobody to go to.
    fn drop(&mut self) {
        if !self.flushed {
            let _ = self.flush();
        }
    }
}

/// CSV lines of the selected columns.
struct Lines {
    columns: Vec<Column>,
    /// For each column, the earlier selected column whose text it may repeat.
    twins: Vec<Option<usize>>,
}

impl Lines {
    fn new(columns: Vec<Column>) -> Self {
        let twins = columns
            .iter()
            .map(|c| ideal_twin(*c).and_then(|t| columns.iter().position(|s| *s == t)))
            .collect();
        Self { columns, twins }
    }
}

impl Format for Lines {
    /// One line per row.
    fn append(&self, rows: &[Row], text: &mut Vec<u8>) {
        let (columns, twins) = (&self.columns, &self.twins);
        // Where each column's text sits in the current line.
        let mut spans = vec![(0, 0); columns.len()];
        for row in rows {
            let cells = row.cells();
            for (i, column) in columns.iter().enumerate() {
                if i > 0 {
                    text.push(b',');
                }
                let Some(v) = cells[*column as usize] else {
                    spans[i] = (0, 0);
                    continue;
                };
                let start = text.len();
                match twins[i] {
                    Some(t)
                        if cells[columns[t] as usize].map(f64::to_bits) == Some(v.to_bits()) =>
                    {
                        text.extend_from_within(spans[t].0..spans[t].1);
                    }
                    _ => number::push(text, v),
                }
                spans[i] = (start, text.len());
            }
            text.push(b'\n');
        }
    }
}

/// The true quantity that a measured one equals under ideal sensing (H6), whose text can be
/// copied instead of formatted again: a sixth of the numbers of a row.
fn ideal_twin(column: Column) -> Option<Column> {
    match column {
        Column::XMeas => Some(Column::X),
        Column::YMeas => Some(Column::Y),
        Column::ThetaMeas => Some(Column::Theta),
        Column::VMeas => Some(Column::V),
        Column::OmegaMeas => Some(Column::Omega),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::COLUMNS;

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

    /// Output that takes `room` bytes and then fails.
    struct Full {
        room: usize,
    }

    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            if self.room == 0 {
                return Err(io::Error::new(io::ErrorKind::StorageFull, "disk full"));
            }
            let n = buf.len().min(self.room);
            self.room -= n;
            Ok(n)
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    /// A full disk is an error, from `write` or at the latest from `flush`, and neither hangs
    /// nor panics, however many rows are still being formatted.
    #[test]
    fn a_failing_output_is_an_error_not_a_hang() {
        let mut w = CsvWriter::new(Full { room: 100_000 }).unwrap();
        let row = Row {
            t: 0.1,
            pose: [1.0 / 3.0, 2.0 / 3.0, 0.5],
            ..Default::default()
        };
        let first_error = (0..20_000).find_map(|_| w.write(&row).err());
        let error = first_error.or_else(|| w.flush().err()).expect("an error");
        assert_eq!(error.kind(), io::ErrorKind::StorageFull, "{error}");
        assert!(w.flush().is_err(), "and every call after it fails too");
    }

    /// A measured cell equal to its true twin is copied from it, and written in full where the
    /// twin is not selected or differs.
    #[test]
    fn measured_cells_equal_to_the_truth_read_the_same() {
        let row = Row {
            pose: [1.0 / 3.0, 2.0, 0.1],
            measured_pose: [1.0 / 3.0, 2.5, 0.1],
            ..Default::default()
        };
        let all = table(&[row], Selection::default());
        let cells: Vec<&str> = all.lines().nth(1).unwrap().split(',').collect();
        let at = |c: Column| cells[c as usize];
        assert_eq!(at(Column::XMeas), format!("{}", 1.0 / 3.0));
        assert_eq!(at(Column::YMeas), "2.5");
        assert_eq!(at(Column::ThetaMeas), "0.1");
        let alone = Selection {
            columns: vec![Column::XMeas],
            every: 1,
        };
        assert_eq!(table(&[row], alone), format!("x_meas\n{}\n", 1.0 / 3.0));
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
