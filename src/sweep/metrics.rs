//! The metrics row of one sweep run, its CSV form, and the merging of shard files.

use std::io::Write;
use std::path::Path;

use crate::scenario::{RobotConfig, Scenario};
use crate::sim::{Divergence, ICR_MIN_YAW_RATE, Row, Summary};

use super::{Grid, Provenance, Shard};

/// What a sweep records of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// The combination's index in the grid.
    pub index: usize,
    /// The varied values, in axis order.
    pub values: Vec<f64>,
    /// RMS position error over t ≥ `metric_from` [m].
    pub rms_e_pos: f64,
    /// Largest position error over t ≥ `metric_from` [m].
    pub max_e_pos: f64,
    /// Position error at the end [m].
    pub final_e_pos: f64,
    /// Percentage of steps with a torque at its limit (torque plants only).
    pub saturation: Option<f64>,
    /// Largest |v_x ω| [m/s²].
    pub max_v_omega: f64,
    /// Fraction of turning time (|ω| ≥ 0.05 rad/s) with x_ICR in (−a, b) (skid-steer only).
    pub icr_in_band: Option<f64>,
    /// Time of a divergence, if the run diverged [s].
    pub diverged_at: Option<f64>,
}

/// A metric of a sweep run: its CSV column, unit and value, defined once for the table, the
/// chart and `--metric`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Metric {
    /// RMS position error over t ≥ `metric_from` [m].
    #[value(name = "rms_e_pos")]
    RmsEPos,
    /// Largest position error over t ≥ `metric_from` [m].
    #[value(name = "max_e_pos")]
    MaxEPos,
    /// Position error at the end [m].
    #[value(name = "final_e_pos")]
    FinalEPos,
    /// Percentage of steps with a torque at its limit.
    #[value(name = "saturation_pct")]
    Saturation,
    /// Largest |v_x ω| [m/s²].
    #[value(name = "max_v_omega")]
    MaxVOmega,
    /// Fraction of turning time with x_ICR between the axles.
    #[value(name = "icr_in_band")]
    IcrInBand,
}

impl Metric {
    /// Every metric, in the table's column order.
    pub const ALL: [Metric; 6] = [
        Self::RmsEPos,
        Self::MaxEPos,
        Self::FinalEPos,
        Self::Saturation,
        Self::MaxVOmega,
        Self::IcrInBand,
    ];

    /// The CSV column name.
    pub fn name(self) -> &'static str {
        match self {
            Self::RmsEPos => "rms_e_pos",
            Self::MaxEPos => "max_e_pos",
            Self::FinalEPos => "final_e_pos",
            Self::Saturation => "saturation_pct",
            Self::MaxVOmega => "max_v_omega",
            Self::IcrInBand => "icr_in_band",
        }
    }

    /// The unit, for axis labels.
    pub fn unit(self) -> &'static str {
        match self {
            Self::RmsEPos | Self::MaxEPos | Self::FinalEPos => "[m]",
            Self::Saturation => "[%]",
            Self::MaxVOmega => "[m/s²]",
            Self::IcrInBand => "[fraction of turning time]",
        }
    }

    /// Its value in a row; `None` where it does not apply.
    pub fn of(self, r: &SweepRow) -> Option<f64> {
        match self {
            Self::RmsEPos => Some(r.rms_e_pos),
            Self::MaxEPos => Some(r.max_e_pos),
            Self::FinalEPos => Some(r.final_e_pos),
            Self::Saturation => r.saturation,
            Self::MaxVOmega => Some(r.max_v_omega),
            Self::IcrInBand => r.icr_in_band,
        }
    }
}

/// Collects the metrics while a run streams its rows.
#[derive(Debug, Clone)]
pub struct Accumulator {
    summary: Summary,
    band: Option<(f64, f64)>,
    turning: u64,
    inside: u64,
}

impl Accumulator {
    /// An empty accumulator for a run of `s`.
    pub fn new(s: &Scenario) -> Self {
        let band = match &s.robot {
            RobotConfig::DiffDrive(_) => None,
            RobotConfig::SkidSteer(r) => Some((-r.a, r.b)),
        };
        Self {
            summary: Summary::for_scenario(s),
            band,
            turning: 0,
            inside: 0,
        }
    }

    /// Adds one row of the run.
    pub fn add(&mut self, row: &Row) {
        self.summary.add(row);
        if let (Some((lo, hi)), Some([x, _])) = (self.band, row.icr)
            && row.omega.abs() >= ICR_MIN_YAW_RATE
        {
            self.turning += 1;
            if x > lo && x < hi {
                self.inside += 1;
            }
        }
    }

    /// The run summary so far.
    pub fn summary(&self) -> &Summary {
        &self.summary
    }

    /// The metrics row of the run, as combination `index` with `values`.
    pub fn finish(
        self,
        index: usize,
        values: Vec<f64>,
        divergence: Option<Divergence>,
    ) -> SweepRow {
        SweepRow {
            index,
            values,
            rms_e_pos: self.summary.rms_position_error(),
            max_e_pos: self.summary.max_position_error(),
            final_e_pos: self.summary.final_position_error(),
            saturation: self.summary.saturation_percent(),
            max_v_omega: self.summary.max_velocity_product(),
            icr_in_band: self
                .band
                .map(|_| self.inside as f64 / self.turning.max(1) as f64),
            diverged_at: divergence.map(|d| d.t),
        }
    }
}

/// The header of a sweep CSV for `grid`.
fn header(grid: &Grid) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    h.extend(grid.axes.iter().map(|a| a.key.clone()));
    h.extend(Metric::ALL.map(|m| m.name().to_string()));
    h.extend(["diverged", "diverged_at"].map(String::from));
    h
}

/// Writes a sweep table row by row: the provenance line, the header, then each row as it
/// comes (so that a killed run keeps what it finished).
pub struct TableWriter<W: Write> {
    csv: csv::Writer<W>,
}

impl<W: Write> TableWriter<W> {
    /// Starts a table of `grid` on `out`; `provenance` becomes its first line, and `header`
    /// false continues a table (`--resume`).
    pub fn new(
        mut out: W,
        grid: &Grid,
        provenance: &Provenance,
        header: bool,
    ) -> csv::Result<Self> {
        let mut csv = if header {
            writeln!(out, "{}", provenance.line())?;
            let mut csv = csv::Writer::from_writer(out);
            csv.write_record(self::header(grid))?;
            csv
        } else {
            csv::WriterBuilder::new()
                .has_headers(false)
                .from_writer(out)
        };
        csv.flush()?;
        Ok(Self { csv })
    }

    /// Appends one row and flushes it to the file.
    pub fn row(&mut self, r: &SweepRow) -> csv::Result<()> {
        let opt = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
        let mut record = vec![r.index.to_string()];
        record.extend(r.values.iter().map(f64::to_string));
        record.extend(Metric::ALL.map(|m| opt(m.of(r))));
        record.extend([r.diverged_at.is_some().to_string(), opt(r.diverged_at)]);
        self.csv.write_record(record)?;
        self.csv.flush()?;
        Ok(())
    }
}

/// Writes a whole table.
pub fn write_rows(
    out: impl Write,
    grid: &Grid,
    provenance: &Provenance,
    rows: &[SweepRow],
) -> csv::Result<()> {
    let mut w = TableWriter::new(out, grid, provenance, true)?;
    for r in rows {
        w.row(r)?;
    }
    Ok(())
}

/// A sweep table read back: its provenance (if it has the line), header and records.
pub struct Table {
    /// Where it came from.
    pub provenance: Option<Provenance>,
    /// Column names.
    pub header: Vec<String>,
    /// Records, as text.
    pub records: Vec<Vec<String>>,
}

/// Reads a sweep CSV.
pub fn read_rows(path: &Path) -> Result<Table, String> {
    let name = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {name}: {e}"))?;
    let provenance = text.lines().next().and_then(Provenance::parse);
    let mut r = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let header: Vec<String> = r
        .headers()
        .map_err(|e| format!("{name}: {e}"))?
        .iter()
        .map(String::from)
        .collect();
    if header.first().map(String::as_str) != Some("index") {
        return Err(format!(
            "{name} is not a sweep CSV: its first column is not `index`"
        ));
    }
    let records = r
        .records()
        .map(|rec| rec.map(|rec| rec.iter().map(String::from).collect()))
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{name}: {e}"))?;
    Ok(Table {
        provenance,
        header,
        records,
    })
}

/// What a merge joined.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Merged {
    /// Rows written.
    pub rows: usize,
    /// Combination indices that no shard holds (empty unless `allow_partial`).
    pub missing: Vec<usize>,
}

/// Joins shard files into one table sorted by index. They must be shards of one sweep (same
/// scenario, grid and shard count, by their provenance lines), not overlap, and together hold
/// every combination unless `allow_partial`.
pub fn merge(inputs: &[&Path], mut out: impl Write, allow_partial: bool) -> Result<Merged, String> {
    let mut first: Option<(Provenance, Vec<String>, String)> = None;
    let mut all: Vec<(usize, Vec<String>)> = Vec::new();
    for path in inputs {
        let shown = path.display().to_string();
        let table = read_rows(path)?;
        let provenance = table.provenance.ok_or_else(|| {
            format!("{shown} has no provenance line (# skidpad sweep …): it was not written by skidpad sweep, or by an older version; run that shard again")
        })?;
        match &first {
            None => first = Some((provenance, table.header, shown.clone())),
            Some((p, h, from)) => {
                provenance.same_sweep(p).map_err(|why| {
                    format!("{shown} is not a shard of the sweep in {from}: {why}")
                })?;
                if *h != table.header {
                    return Err(format!(
                        "{shown} has other columns than {from}: shards of one sweep share a header"
                    ));
                }
            }
        }
        for rec in table.records {
            let index = rec[0]
                .parse::<usize>()
                .map_err(|_| format!("{shown}: index {:?} is not a number", rec[0]))?;
            all.push((index, rec));
        }
    }
    let Some((provenance, header, _)) = first else {
        return Err("nothing to merge: give the shard CSV files".into());
    };
    all.sort_by_key(|(i, _)| *i);
    if let Some(w) = all.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(format!("combination {} appears in two shards", w[0].0));
    }
    let present: std::collections::BTreeSet<usize> = all.iter().map(|(i, _)| *i).collect();
    let missing: Vec<usize> = (0..provenance.total)
        .filter(|i| !present.contains(i))
        .collect();
    if !missing.is_empty() && !allow_partial {
        let shards: std::collections::BTreeSet<usize> =
            missing.iter().map(|i| i % provenance.shard.n + 1).collect();
        let shards: Vec<String> = shards
            .iter()
            .map(|k| format!("{k}/{}", provenance.shard.n))
            .collect();
        return Err(format!(
            "{} of {} combinations are missing (shards {}): merge every shard, or pass \
             --allow-partial to merge what is there",
            missing.len(),
            provenance.total,
            shards.join(", ")
        ));
    }
    let whole = Provenance {
        shard: Shard::ALL,
        shard_from: None,
        ..provenance
    };
    writeln!(out, "{}", whole.line()).map_err(|e| e.to_string())?;
    let mut w = csv::Writer::from_writer(out);
    w.write_record(&header).map_err(|e| e.to_string())?;
    for (_, rec) in &all {
        w.write_record(rec).map_err(|e| e.to_string())?;
    }
    w.flush().map_err(|e| e.to_string())?;
    Ok(Merged {
        rows: all.len(),
        missing,
    })
}
