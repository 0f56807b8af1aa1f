//! `runs.csv`, the one reader and writer of the campaign table: written as
//! runs complete, in run order (a run that finishes early waits for the
//! ones before it), flushed row by row, so a crash leaves complete rows and
//! at most one torn last row; read back by `--resume`, which keeps every
//! complete row, drops a torn last one, and appends the missing runs. The
//! finished file is byte for byte the one an uninterrupted campaign writes.
//!
//! Beside it, `fingerprint.json` names the campaign the folder belongs to
//! (the hash of the campaign file and its system file, and the range of
//! runs), so that `--resume` refuses a folder of another campaign.

use super::report::{header, Row, ESTIMATES};
use super::spec::Column;
use crate::write_atomic;
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Numbers in Rust's shortest round-trip form: the CSV holds the doubles,
/// and reading one back gives the same double (so a resumed summary is the
/// uninterrupted one).
fn num(x: Option<f64>) -> String {
    x.map(|v| format!("{v}")).unwrap_or_default()
}

/// A run's row as the table's fields.
pub fn record(r: &Row) -> Vec<String> {
    let mut rec = vec![r.run.to_string(), r.draw.to_string()];
    rec.extend(r.numbers.iter().map(|x| num(Some(*x))));
    rec.push(r.completed.to_string());
    rec.extend(
        [
            r.completion_time,
            Some(r.end_time),
            r.tracking_rms,
            r.tracking_max,
            r.heading_rms,
            r.heading_max,
            r.navigation_rms,
            r.position_sigma_rms,
        ]
        .map(num),
    );
    rec.extend(r.max_abs_tau.map(num));
    rec.extend(r.estimate_errors.map(num));
    rec.extend(r.relative_errors.map(num));
    rec.push(r.error.clone().unwrap_or_default());
    rec
}

/// A row of the table back into a run's row; `None` if it is not one (a
/// wrong number of fields, a field that does not read).
fn parse(rec: &csv::ByteRecord, drawn: usize) -> Option<Row> {
    let width = 2 + drawn + 9 + 3 + 2 * ESTIMATES.len() + 1;
    if rec.len() != width {
        return None;
    }
    let text = |i: usize| std::str::from_utf8(&rec[i]).ok();
    let opt = |i: usize| -> Option<Option<f64>> {
        let t = text(i)?;
        if t.is_empty() {
            Some(None)
        } else {
            t.parse().ok().map(Some)
        }
    };
    let at = 2 + drawn;
    let mut taus = [None; 3];
    for (k, t) in taus.iter_mut().enumerate() {
        *t = opt(at + 9 + k)?;
    }
    let mut estimates = [None; ESTIMATES.len()];
    for (k, e) in estimates.iter_mut().enumerate() {
        *e = opt(at + 12 + k)?;
    }
    let mut relative = [None; ESTIMATES.len()];
    for (k, e) in relative.iter_mut().enumerate() {
        *e = opt(at + 12 + ESTIMATES.len() + k)?;
    }
    let error = text(width - 1)?;
    Some(Row {
        run: text(0)?.parse().ok()?,
        draw: text(1)?.parse().ok()?,
        numbers: (2..at).map(|i| text(i)?.parse().ok()).collect::<Option<_>>()?,
        completed: text(at)?.parse().ok()?,
        completion_time: opt(at + 1)?,
        end_time: opt(at + 2)??,
        tracking_rms: opt(at + 3)?,
        tracking_max: opt(at + 4)?,
        heading_rms: opt(at + 5)?,
        heading_max: opt(at + 6)?,
        navigation_rms: opt(at + 7)?,
        position_sigma_rms: opt(at + 8)?,
        max_abs_tau: taus,
        estimate_errors: estimates,
        relative_errors: relative,
        error: (!error.is_empty()).then(|| error.to_string()),
    })
}

/// The complete rows of `path` for `runs`, in order from `runs.start`, and
/// the length in bytes of the file they fill (the header and those rows).
/// A last row that is torn (cut short, no line end, not a row) is left out;
/// a damaged row followed by others, or a row out of order, is refused.
pub fn read_complete(path: &Path, drawn: &[Column], runs: &Range<usize>) -> Result<(Vec<Row>, u64)> {
    let bytes = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let mut rdr = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(&bytes[..]);
    let mut rec = csv::ByteRecord::new();
    let expected = header(drawn);
    let head_ok = rdr.read_byte_record(&mut rec).unwrap_or(false)
        && rec.iter().map(|f| String::from_utf8_lossy(f).into_owned()).eq(expected.iter().cloned());
    if !head_ok {
        bail!(
            "{}: its header is not this campaign's columns; cannot resume (start again without --resume)",
            path.display()
        );
    }
    let mut good = rdr.position().byte();
    let mut rows = Vec::new();
    loop {
        let line = rdr.position().line();
        let read = rdr.read_byte_record(&mut rec);
        let end = rdr.position().byte();
        match read {
            Ok(false) => break,
            Ok(true) | Err(_) => {
                let terminated = end > 0 && bytes.get(end as usize - 1) == Some(&b'\n');
                let row = read.ok().and_then(|_| parse(&rec, drawn.len()));
                let in_order = row.as_ref().is_some_and(|r| r.run == runs.start + rows.len() && r.run < runs.end);
                if terminated && in_order {
                    rows.push(row.expect("checked"));
                    good = end;
                } else if (end as usize) >= bytes.len() {
                    break; // the torn last row of a crash
                } else {
                    bail!(
                        "{}: line {line} is not row {} of this campaign, and rows follow it; cannot resume (start again without --resume)",
                        path.display(),
                        runs.start + rows.len()
                    );
                }
            }
        }
    }
    Ok((rows, good))
}

/// `runs.csv` as it is written: rows in run order, each flushed.
pub struct Writer {
    path: PathBuf,
    w: csv::Writer<File>,
    next: usize,
    waiting: BTreeMap<usize, Row>,
}

impl Writer {
    /// A new table with its header, for runs from `first`.
    pub fn create(path: &Path, drawn: &[Column], first: usize) -> Result<Writer> {
        let file = File::create(path).with_context(|| format!("{}: cannot create", path.display()))?;
        let mut w = Writer {
            path: path.to_path_buf(),
            w: csv::Writer::from_writer(file),
            next: first,
            waiting: BTreeMap::new(),
        };
        let head = header(drawn);
        w.write(|w| w.write_record(&head))?;
        Ok(w)
    }

    /// Keep the first `len` bytes of the table (the header and its complete
    /// rows) and append from run `next`.
    pub fn resume(path: &Path, len: u64, next: usize) -> Result<Writer> {
        let file =
            OpenOptions::new().write(true).open(path).with_context(|| format!("{}: cannot open", path.display()))?;
        file.set_len(len).with_context(|| format!("{}: cannot cut the torn row", path.display()))?;
        let mut file = file;
        std::io::Seek::seek(&mut file, std::io::SeekFrom::End(0))
            .with_context(|| format!("{}: cannot seek", path.display()))?;
        Ok(Writer { path: path.to_path_buf(), w: csv::Writer::from_writer(file), next, waiting: BTreeMap::new() })
    }

    fn write(&mut self, f: impl FnOnce(&mut csv::Writer<File>) -> csv::Result<()>) -> Result<()> {
        let path = &self.path;
        f(&mut self.w)
            .map_err(anyhow::Error::from)
            .and_then(|()| self.w.flush().map_err(anyhow::Error::from))
            .with_context(|| format!("{}: cannot write", path.display()))
    }

    /// The next run to write: every run before it is in the file.
    pub fn next(&self) -> usize {
        self.next
    }

    /// Take a finished run; write it and every waiting run that follows.
    pub fn push(&mut self, row: Row) -> Result<()> {
        self.waiting.insert(row.run, row);
        while let Some(row) = self.waiting.remove(&self.next) {
            let rec = record(&row);
            self.write(|w| w.write_record(&rec))?;
            self.next += 1;
        }
        Ok(())
    }
}

/// What a folder's campaign is: the hash of the campaign file and of its
/// system file, and the range of runs.
#[derive(Debug, Serialize, Deserialize, PartialEq)]
pub struct Fingerprint {
    pub campaign: String,
    pub sha256: String,
    pub first: usize,
    pub count: usize,
}

impl Fingerprint {
    pub fn of(campaign: &Path, system: &Path, runs: &Range<usize>) -> Result<Fingerprint> {
        let mut h = Sha256::new();
        for p in [campaign, system] {
            let bytes = std::fs::read(p).with_context(|| format!("{}: cannot read", p.display()))?;
            h.update((bytes.len() as u64).to_le_bytes());
            h.update(&bytes);
        }
        let sha256 = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
        Ok(Fingerprint { campaign: campaign.display().to_string(), sha256, first: runs.start, count: runs.len() })
    }

    pub fn path(out: &Path) -> PathBuf {
        out.join("fingerprint.json")
    }

    pub fn write(&self, out: &Path) -> Result<()> {
        write_atomic(&Self::path(out), (serde_json::to_string_pretty(self)? + "\n").as_bytes())
    }

    /// Refuse to resume in `out` unless it holds this campaign.
    pub fn check(&self, out: &Path) -> Result<()> {
        let path = Self::path(out);
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!("{}: cannot read; --resume needs the folder of a campaign started by this version", path.display())
        })?;
        let theirs: Fingerprint =
            serde_json::from_str(&text).with_context(|| format!("{}: not a fingerprint", path.display()))?;
        if theirs.sha256 != self.sha256 {
            let which = if theirs.campaign == self.campaign {
                format!("{}, whose campaign or system file has changed since", theirs.campaign)
            } else {
                format!("{}, not {}", theirs.campaign, self.campaign)
            };
            bail!(
                "{} holds another campaign ({which}): cannot resume; use another --out, \
                 or start again without --resume",
                out.display()
            );
        }
        if (theirs.first, theirs.count) != (self.first, self.count) {
            bail!(
                "{} holds runs {}..{} of this campaign, not {}..{}: cannot resume",
                out.display(),
                theirs.first,
                theirs.first + theirs.count,
                self.first,
                self.first + self.count
            );
        }
        Ok(())
    }
}
