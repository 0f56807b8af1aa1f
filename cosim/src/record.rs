//! Where the rows of a run go, as they are computed: the [`Recorder`]s the
//! stepping loop writes to. A CSV written through as the run goes
//! ([`CsvSink`]: flushed every few hundred rows and on the way out, so a
//! failed or interrupted run keeps every row it computed), the rows in
//! memory ([`Trace`], for the summary and the plots), or nothing
//! ([`NoRecord`], for the benchmark); a pair of recorders writes to both.

use anyhow::{Context, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Receives every row of a run (time first, then the recorded variables).
pub trait Recorder {
    fn row(&mut self, values: &[f64]) -> Result<()>;
    /// The run ends (or stops at a fault): make what was written durable.
    fn flush(&mut self) -> Result<()> {
        Ok(())
    }
}

/// Records nothing.
pub struct NoRecord;

impl Recorder for NoRecord {
    #[inline]
    fn row(&mut self, _: &[f64]) -> Result<()> {
        Ok(())
    }
}

/// Both recorders, in turn.
impl<A: Recorder + ?Sized, B: Recorder + ?Sized> Recorder for (&mut A, &mut B) {
    fn row(&mut self, values: &[f64]) -> Result<()> {
        self.0.row(values)?;
        self.1.row(values)
    }
    fn flush(&mut self) -> Result<()> {
        self.0.flush()?;
        self.1.flush()
    }
}

pub struct Trace {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Trace {
    pub fn new(columns: Vec<String>) -> Self {
        Trace { columns, rows: Vec::new() }
    }

    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The column whose name ends in `.suffix` (e.g. `.x_d`).
    pub fn column_ending(&self, suffix: &str) -> Option<usize> {
        self.columns.iter().position(|c| c.rsplit('.').next() == Some(suffix) && c.contains('.'))
    }

    pub fn series(&self, col: usize) -> impl Iterator<Item = f64> + '_ {
        self.rows.iter().map(move |r| r[col])
    }
}

impl Recorder for Trace {
    fn row(&mut self, values: &[f64]) -> Result<()> {
        self.rows.push(values.to_vec());
        Ok(())
    }
}

pub struct CsvSink {
    out: BufWriter<File>,
    pending: usize,
}

const FLUSH_EVERY: usize = 500;

impl CsvSink {
    pub fn create(path: &Path, columns: &[String]) -> Result<Self> {
        let file = File::create(path).with_context(|| format!("{}: cannot create the results file", path.display()))?;
        let mut out = BufWriter::new(file);
        writeln!(out, "{}", columns.join(",")).with_context(|| format!("{}: write failed", path.display()))?;
        Ok(CsvSink { out, pending: 0 })
    }

    fn write_row(&mut self, values: &[f64]) -> Result<()> {
        let mut first = true;
        for v in values {
            if !first {
                self.out.write_all(b",")?;
            }
            first = false;
            write!(self.out, "{v:?}")?;
        }
        self.out.write_all(b"\n")?;
        self.pending += 1;
        if self.pending >= FLUSH_EVERY {
            self.flush_now()?;
        }
        Ok(())
    }

    fn flush_now(&mut self) -> Result<()> {
        self.pending = 0;
        self.out.flush().context("flushing the results file")
    }
}

impl Recorder for CsvSink {
    fn row(&mut self, values: &[f64]) -> Result<()> {
        self.write_row(values)
    }
    fn flush(&mut self) -> Result<()> {
        self.flush_now()
    }
}

impl Drop for CsvSink {
    fn drop(&mut self) {
        let _ = self.out.flush();
    }
}
