//! Telemetry writers: rows per second and bytes per row of the CSV (against the writer before
//! it, the `csv` crate with Rust's `{}`, kept here as the baseline) and of MCAP; and a 20 s
//! seed-000 run and the `ellipse_ice` run on rapier, each with and without its CSV.
//!
//! `cargo bench --bench writers`. The rows are those of a real run (seed000_s1, 20 001 rows).

use std::fmt::Write as _;
use std::hint::black_box;
use std::io::Cursor;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

use skidpad::scenario;
use skidpad::sim::{COLUMNS, CsvWriter, McapWriter, Row, Selection, Sim};

fn rows_of(name: &str) -> (scenario::Scenario, Vec<Row>) {
    let s = scenario::load(name, &[]).expect("built-in scenario");
    let mut rows = Vec::new();
    Sim::new(&s).run(|r| rows.push(*r)).expect("no divergence");
    (s, rows)
}

/// The writer before this one, for comparison.
fn csv_before(rows: &[Row], out: &mut Vec<u8>) {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(COLUMNS).unwrap();
    let mut text = String::new();
    for row in rows {
        for cell in row.cells() {
            text.clear();
            if let Some(v) = cell {
                write!(text, "{v}").unwrap();
            }
            w.write_field(&text).unwrap();
        }
        w.write_record(None::<&[u8]>).unwrap();
    }
    w.flush().unwrap();
}

fn csv_now(rows: &[Row], out: &mut Vec<u8>) {
    let mut w = CsvWriter::new(out).unwrap();
    for row in rows {
        w.write(row).unwrap();
    }
    w.flush().unwrap();
}

fn mcap_now(s: &scenario::Scenario, rows: &[Row], out: &mut Vec<u8>) {
    let mut w = McapWriter::new(Cursor::new(out), s, &Selection::default()).unwrap();
    for row in rows {
        w.write(row).unwrap();
    }
    w.finish().unwrap();
}

fn writers(c: &mut Criterion) {
    let (s, rows) = rows_of("seed000_s1");
    let mut sizes = Vec::new();
    let mut group = c.benchmark_group("telemetry_writers");
    group.throughput(Throughput::Elements(rows.len() as u64));
    group.sample_size(20);
    let mut out = Vec::with_capacity(16 << 20);
    group.bench_function("csv_before", |b| {
        b.iter(|| {
            out.clear();
            csv_before(&rows, &mut out);
            black_box(out.len())
        })
    });
    sizes.push(("csv_before", out.len()));
    group.bench_function("csv", |b| {
        b.iter(|| {
            out.clear();
            csv_now(&rows, &mut out);
            black_box(out.len())
        })
    });
    sizes.push(("csv", out.len()));
    group.bench_function("mcap_zstd", |b| {
        b.iter(|| {
            out.clear();
            mcap_now(&s, &rows, &mut out);
            black_box(out.len())
        })
    });
    sizes.push(("mcap_zstd", out.len()));
    group.finish();
    for (name, bytes) in sizes {
        println!(
            "{name}: {bytes} bytes for {} rows, {:.0} bytes per row",
            rows.len(),
            bytes as f64 / rows.len() as f64
        );
    }
}

/// A whole run, with its CSV written to memory, against the run alone: the 20 s `seed000_s1`
/// on the ideal plant and the 25 s `ellipse_ice` on rapier.
fn run_with_csv(c: &mut Criterion) {
    for name in ["seed000_s1", "ellipse_ice"] {
        run_with_csv_of(c, name);
    }
}

fn run_with_csv_of(c: &mut Criterion, name: &str) {
    let s = scenario::load(name, &[]).expect("built-in scenario");
    let mut group = c.benchmark_group(format!("{name}_run"));
    group.sample_size(20);
    group.bench_function("run", |b| {
        b.iter(|| {
            let mut last = 0.0;
            Sim::new(&s).run(|r| last = r.e_pos).unwrap();
            black_box(last)
        })
    });
    let mut out = Vec::with_capacity(16 << 20);
    group.bench_function("run_with_csv", |b| {
        b.iter(|| {
            out.clear();
            let mut w = CsvWriter::new(&mut out).unwrap();
            Sim::new(&s).run(|r| w.write(r).unwrap()).unwrap();
            w.flush().unwrap();
            drop(w);
            black_box(out.len())
        })
    });
    group.finish();
}

criterion_group!(benches, writers, run_with_csv);
criterion_main!(benches);
