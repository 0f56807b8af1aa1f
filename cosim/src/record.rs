//! Results as they are computed: a CSV written through as the run goes
//! (flushed every few hundred rows and on the way out, so a failed or
//! interrupted run keeps every row it computed), and the same rows in
//! memory for the summary and the plots.

use anyhow::{Context, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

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

    pub fn row(&mut self, values: &[f64]) -> Result<()> {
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
            self.flush()?;
        }
        Ok(())
    }

    pub fn flush(&mut self) -> Result<()> {
        self.pending = 0;
        self.out.flush().context("flushing the results file")
    }
}

impl Drop for CsvSink {
    fn drop(&mut self) {
        let _ = self.out.flush();
    }
}
