//! Telemetry text made a batch of rows at a time, on worker threads beside the simulation, and
//! handed out in row order. Formatting thirty shortest round-trip numbers a row costs more than
//! simulating the step, so a run that writes its CSV on one thread takes several times as long
//! as one that does not. The bytes never depend on the thread that made them: each batch is
//! formatted on its own, by the same function.
//!
//! The calling thread formats a batch itself when every worker is busy and the queue is full,
//! which shares the work out without tuning: the simulation thread helps when it has time to
//! spare and does not wait when it has none.

use std::collections::BTreeMap;
use std::io::{self, Write};
use std::sync::mpsc::{self, Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use crate::sim::Row;

/// Rows per batch: a hand-over costs a few µs, a full batch of seed-000 rows about 100 µs to
/// format. Tried on 2 cores (`cargo bench --bench writers`): 256 rows with two queued a worker
/// were slower, 64 rows with eight no faster.
const BATCH_ROWS: usize = 128;

/// Batches that may wait for each worker before the caller formats one itself.
const QUEUED_PER_WORKER: usize = 4;

/// Worker threads at most. The caller's thread still writes every byte, so more cannot help
/// much; only two cores were at hand to measure on.
const MAX_WORKERS: usize = 3;

/// What turns a batch of rows into text. The same rows must give the same bytes on any thread.
pub(super) trait Format: Send + Sync + 'static {
    /// Appends the text of `rows` to `text`.
    fn append(&self, rows: &[Row], text: &mut Vec<u8>);
}

/// One batch: its place in the output, its rows and the buffer its text goes into.
struct Job {
    seq: u64,
    rows: Vec<Row>,
    text: Vec<u8>,
    /// False if formatting panicked (a bug): the text is incomplete.
    formatted: bool,
}

impl Job {
    fn run(&mut self, format: &impl Format) {
        let (rows, text) = (&self.rows, &mut self.text);
        self.formatted =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| format.append(rows, text)))
                .is_ok();
    }
}

/// The worker threads and their two queues.
struct Workers {
    jobs: Option<SyncSender<Job>>,
    done: Receiver<Job>,
    threads: Vec<JoinHandle<()>>,
}

/// Text for rows, in order, from a format function that may run on any thread.
pub(super) struct Batches<F> {
    format: Arc<F>,
    filling: Vec<Row>,
    /// Sequence number of the batch being filled.
    next: u64,
    /// Sequence number of the next batch to write out.
    to_write: u64,
    /// Finished batches waiting for the ones before them.
    finished: BTreeMap<u64, Vec<u8>>,
    /// Set by the first failure; every call after it fails too, at once.
    failed: Option<String>,
    /// Emptied buffers, for the next batches.
    spare_rows: Vec<Vec<Row>>,
    spare_text: Vec<Vec<u8>>,
    /// Started with the first full batch, so that a short table spawns no thread.
    workers: Option<Workers>,
}

impl<F: Format> Batches<F> {
    /// A pipeline that turns rows into bytes with `format`.
    pub(super) fn new(format: F) -> Self {
        Self {
            format: Arc::new(format),
            filling: Vec::with_capacity(BATCH_ROWS),
            next: 0,
            to_write: 0,
            finished: BTreeMap::new(),
            failed: None,
            spare_rows: Vec::new(),
            spare_text: Vec::new(),
            workers: None,
        }
    }

    /// Adds a row, and writes to `out` whatever text is ready in order.
    pub(super) fn push(&mut self, row: &Row, out: &mut impl Write) -> io::Result<()> {
        self.check()?;
        self.filling.push(*row);
        if self.filling.len() == BATCH_ROWS {
            self.dispatch();
            self.collect();
            self.write_ready(out)?;
        }
        Ok(())
    }

    fn check(&self) -> io::Result<()> {
        match &self.failed {
            Some(why) => Err(io::Error::other(why.clone())),
            None => Ok(()),
        }
    }

    fn fail<T>(&mut self, error: io::Error) -> io::Result<T> {
        self.failed = Some(format!("an earlier telemetry write failed: {error}"));
        Err(error)
    }

    /// Formats what is left, waits for every batch and writes them all to `out`.
    pub(super) fn finish(&mut self, out: &mut impl Write) -> io::Result<()> {
        self.check()?;
        if !self.filling.is_empty() {
            self.dispatch();
        }
        loop {
            self.write_ready(out)?;
            if self.to_write == self.next {
                return Ok(());
            }
            // Every job sent comes back, formatted or not, while its worker lives.
            match self.workers.as_ref().map(|w| w.done.recv()) {
                Some(Ok(job)) => self.take(job),
                _ => return self.fail(io::Error::other("a telemetry worker thread stopped")),
            }
        }
    }

    /// Hands the filled batch to a worker, or formats it here if all are busy.
    fn dispatch(&mut self) {
        let rows = std::mem::replace(
            &mut self.filling,
            self.spare_rows
                .pop()
                .unwrap_or_else(|| Vec::with_capacity(BATCH_ROWS)),
        );
        let mut job = Job {
            seq: self.next,
            rows,
            text: self.spare_text.pop().unwrap_or_default(),
            formatted: false,
        };
        self.next += 1;
        if self.workers.is_none() {
            self.workers = spawn(&self.format);
        }
        if let Some(jobs) = self.workers.as_ref().and_then(|w| w.jobs.as_ref()) {
            match jobs.try_send(job) {
                Ok(()) => return,
                Err(TrySendError::Full(j) | TrySendError::Disconnected(j)) => job = j,
            }
        }
        job.run(&*self.format);
        self.take(job);
    }

    /// Files a formatted job's text for writing and keeps its row buffer.
    fn take(&mut self, mut job: Job) {
        if !job.formatted {
            self.failed = Some("formatting telemetry rows panicked".into());
        }
        self.finished.insert(job.seq, job.text);
        job.rows.clear();
        self.spare_rows.push(job.rows);
    }

    /// Takes in the batches the workers have finished.
    fn collect(&mut self) {
        while let Some(job) = self.workers.as_ref().and_then(|w| w.done.try_recv().ok()) {
            self.take(job);
        }
    }

    fn write_ready(&mut self, out: &mut impl Write) -> io::Result<()> {
        self.check()?;
        while let Some(mut text) = self.finished.remove(&self.to_write) {
            if let Err(e) = out.write_all(&text) {
                return self.fail(e);
            }
            self.to_write += 1;
            text.clear();
            self.spare_text.push(text);
        }
        Ok(())
    }
}

/// Starts the worker threads: one fewer than the cores (the caller's thread is the other), at
/// least one, at most [`MAX_WORKERS`]. `None` if the system cannot start a thread.
fn spawn<F: Format>(format: &Arc<F>) -> Option<Workers> {
    // A browser page has no threads (docs/web.md).
    if cfg!(target_arch = "wasm32") {
        return None;
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let count = cores.saturating_sub(1).clamp(1, MAX_WORKERS);
    let (jobs, queue) = mpsc::sync_channel::<Job>(QUEUED_PER_WORKER * count);
    let queue = Arc::new(Mutex::new(queue));
    let (done_tx, done) = mpsc::channel();
    let mut threads = Vec::with_capacity(count);
    for i in 0..count {
        let (queue, done_tx, format) = (queue.clone(), done_tx.clone(), format.clone());
        let thread = std::thread::Builder::new()
            .name(format!("telemetry-{i}"))
            .spawn(move || {
                loop {
                    // The lock is held only while taking a job off the queue.
                    let next = queue.lock().map(|q| q.recv());
                    let Ok(Ok(mut job)) = next else { break };
                    job.run(&*format);
                    if done_tx.send(job).is_err() {
                        break;
                    }
                }
            });
        match thread {
            Ok(t) => threads.push(t),
            Err(e) => log::warn!("no telemetry worker thread ({e}): formatting on one thread"),
        }
    }
    (!threads.is_empty()).then_some(Workers {
        jobs: Some(jobs),
        done,
        threads,
    })
}

impl Drop for Workers {
    fn drop(&mut self) {
        // Closing the queue ends each worker after its current job.
        self.jobs = None;
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One line per row: its time.
    struct Times;

    impl Format for Times {
        fn append(&self, rows: &[Row], text: &mut Vec<u8>) {
            for r in rows {
                writeln!(text, "{}", r.t).unwrap();
            }
        }
    }

    fn text_of(rows: usize) -> Vec<u8> {
        let mut batches = Batches::new(Times);
        let mut out = Vec::new();
        for k in 0..rows {
            let row = Row {
                t: k as f64,
                ..Row::default()
            };
            batches.push(&row, &mut out).unwrap();
        }
        batches.finish(&mut out).unwrap();
        out
    }

    /// Whichever thread formats a batch, the rows come out once each and in order.
    #[test]
    fn rows_come_out_once_and_in_order() {
        for rows in [0, 1, BATCH_ROWS - 1, BATCH_ROWS, 10 * BATCH_ROWS + 7] {
            let expected: String = (0..rows).map(|k| format!("{k}\n")).collect();
            assert_eq!(String::from_utf8(text_of(rows)).unwrap(), expected);
        }
    }
}
