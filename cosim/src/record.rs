//! Where the rows of a run go, as they are computed: the [`Recorder`]s the
//! stepping loop writes to. A CSV written through as the run goes
//! ([`CsvSink`]: flushed every few hundred rows and on the way out, so a
//! failed or interrupted run keeps every row it computed), the rows in
//! memory ([`Trace`], for the summary and the plots), or nothing
//! ([`NoRecord`], for the benchmark); a pair of recorders writes to both.

use crate::error::{Error, Result};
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
    path: std::path::PathBuf,
    out: BufWriter<File>,
    pending: usize,
}

const FLUSH_EVERY: usize = 500;

impl CsvSink {
    pub fn create(path: &Path, columns: &[String]) -> Result<Self> {
        let io = |what| move |source| Error::Results { path: path.to_path_buf(), what, source };
        let file = File::create(path).map_err(io("cannot create the results file"))?;
        let mut out = BufWriter::new(file);
        writeln!(out, "{}", columns.join(",")).map_err(io("write failed"))?;
        Ok(CsvSink { path: path.to_path_buf(), out, pending: 0 })
    }

    fn write_row(&mut self, values: &[f64]) -> Result<()> {
        let out = &mut self.out;
        let written = (|| -> std::io::Result<()> {
            for (i, v) in values.iter().enumerate() {
                if i > 0 {
                    out.write_all(b",")?;
                }
                write!(out, "{v:?}")?;
            }
            out.write_all(b"\n")
        })();
        written.map_err(|source| Error::Results { path: self.path.clone(), what: "write failed", source })?;
        self.pending += 1;
        if self.pending >= FLUSH_EVERY {
            self.flush_now()?;
        }
        Ok(())
    }

    fn flush_now(&mut self) -> Result<()> {
        self.pending = 0;
        self.out.flush().map_err(|source| Error::Results { path: self.path.clone(), what: "flushing failed", source })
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
