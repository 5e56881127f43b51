//! Telemetry out: the rows of a run as CSV or MCAP, with a choice of columns (`--columns`) and
//! of rows (`--every N`, the first and last rows always kept).

mod batches;
mod csv;
mod mcap;
pub mod number;
mod table;

pub use self::csv::CsvWriter;
pub use self::mcap::McapWriter;
pub use self::table::{ColumnTable, TableMark};

use super::{COLUMNS, Column, Row};

/// Which columns and rows an export keeps.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Selection {
    /// The columns, in table order.
    pub columns: Vec<Column>,
    /// Keep every N-th row (1: all).
    pub every: u64,
}

impl Default for Selection {
    fn default() -> Self {
        Self {
            columns: Column::ALL.to_vec(),
            every: 1,
        }
    }
}

impl Selection {
    /// From `--columns a,b,c` (every column if `None`) and `--every N`; an unknown name or N = 0
    /// is an error that lists what is allowed.
    pub fn parse(columns: Option<&str>, every: u64) -> Result<Self, String> {
        if every == 0 {
            return Err("--every must be at least 1 (1 keeps every row)".into());
        }
        let columns = match columns {
            None => Column::ALL.to_vec(),
            Some(list) => {
                let mut picked = Vec::new();
                for name in list.split(',').map(str::trim).filter(|n| !n.is_empty()) {
                    let column = Column::from_name(name).ok_or_else(|| {
                        format!(
                            "--columns: no column `{name}`; the columns are {}",
                            COLUMNS.join(", ")
                        )
                    })?;
                    if !picked.contains(&column) {
                        picked.push(column);
                    }
                }
                if picked.is_empty() {
                    return Err(format!(
                        "--columns names no column; the columns are {}",
                        COLUMNS.join(", ")
                    ));
                }
                picked.sort_by_key(|c| *c as usize);
                picked
            }
        };
        Ok(Self { columns, every })
    }

    /// How many of a run's `rows` rows the selection writes: every N-th, and the last.
    pub fn rows_kept(&self, rows: u64) -> u64 {
        let every = self.every.max(1);
        let nth = rows.div_ceil(every);
        let last_held = rows > 0 && !(rows - 1).is_multiple_of(every);
        nth + u64::from(last_held)
    }
}

/// Passes every N-th row and holds back the latest other one, so that the last row of a run is
/// written too.
#[derive(Debug, Clone)]
struct Thinning {
    every: u64,
    seen: u64,
    held: Option<Row>,
}

impl Thinning {
    fn new(every: u64) -> Self {
        Self {
            every: every.max(1),
            seen: 0,
            held: None,
        }
    }

    /// The row to write now, if any.
    fn offer<'a>(&mut self, row: &'a Row) -> Option<&'a Row> {
        let keep = self.seen.is_multiple_of(self.every);
        self.seen += 1;
        if keep {
            self.held = None;
            Some(row)
        } else {
            self.held = Some(*row);
            None
        }
    }

    /// The last row, if it was held back.
    fn last(&mut self) -> Option<Row> {
        self.held.take()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_every_nth_and_the_last_row() {
        let mut thin = Thinning::new(3);
        let kept: Vec<u64> = (0..8u64)
            .filter_map(|k| {
                let row = Row {
                    t: k as f64,
                    ..Row::default()
                };
                thin.offer(&row).map(|r| r.t as u64)
            })
            .collect();
        assert_eq!(kept, [0, 3, 6]);
        assert_eq!(thin.last().map(|r| r.t), Some(7.0));
        let mut thin = Thinning::new(3);
        (0..7).for_each(|k| {
            thin.offer(&Row {
                t: f64::from(k),
                ..Row::default()
            });
        });
        assert_eq!(thin.last(), None, "row 6 was written: nothing held");
    }

    #[test]
    fn selections_name_what_they_keep_or_list_the_columns() {
        let s = Selection::parse(Some("e_pos, t,x"), 10).unwrap();
        assert_eq!(s.columns, [Column::T, Column::X, Column::EPos]);
        let e = Selection::parse(Some("t,e_poss"), 1).unwrap_err();
        assert!(e.contains("e_poss") && e.contains("gamma_used"), "{e}");
        assert!(Selection::parse(None, 0).is_err());
    }

    #[test]
    fn rows_kept_counts_what_thinning_writes() {
        for every in 1..6u64 {
            for rows in 0..20u64 {
                let mut thin = Thinning::new(every);
                let passed = (0..rows)
                    .filter(|&k| {
                        let row = Row {
                            t: k as f64,
                            ..Row::default()
                        };
                        thin.offer(&row).is_some()
                    })
                    .count() as u64;
                let kept = passed + u64::from(thin.last().is_some());
                let selection = Selection::parse(None, every).unwrap();
                assert_eq!(
                    selection.rows_kept(rows),
                    kept,
                    "every {every}, {rows} rows"
                );
            }
        }
    }
}
