//! Bounded memory: one hour of simulated time at 1 kHz through the window's recorder.

use skidpad::sim::Session;

/// Resident set size of this process [bytes], from /proc/self/status.
fn rss() -> usize {
    let status = std::fs::read_to_string("/proc/self/status").expect("Linux /proc");
    let kb: usize = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/self/status");
    kb * 1024
}

#[test]
fn an_hour_of_history_stays_below_300_mb() {
    let s = skidpad::scenario::load("seed001_gamma8", &["duration=3600".into()]).unwrap();
    let before = rss();
    let mut session = Session::new(s);
    session.run_until(3600.0);
    assert!(
        (session.time() - 3600.0).abs() < 1e-6,
        "ran the whole hour: {}",
        session.time()
    );
    let held = session.history().bytes();
    let grown = rss().saturating_sub(before);
    eprintln!(
        "one hour at 1 kHz: history {:.1} MB, resident growth {:.1} MB, {} full-resolution rows",
        held as f64 / 1e6,
        grown as f64 / 1e6,
        session.history().len()
    );
    assert!(held < 300_000_000, "the history holds {held} bytes");
    assert!(grown < 300_000_000, "the process grew by {grown} bytes");
    // The archive still shows the whole hour in a plot.
    let points = session.history().decimate(
        0.0,
        3600.0,
        500,
        skidpad::sim::Series::Column(skidpad::sim::Column::EPos),
    );
    assert!(points.first().unwrap()[0] < 1.0 && points.last().unwrap()[0] > 3599.0);
}
