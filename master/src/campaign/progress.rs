//! A campaign's progress where stderr is no terminal (a log file, CI,
//! nohup): a line every few seconds, so that a long campaign is seen to
//! advance, and one at the end.

/// A campaign's progress on stderr when stderr is no terminal: a line at
/// most every [`ProgressLines::EVERY`] and one at the end.
pub struct ProgressLines {
    total: usize,
    done: usize,
    start: std::time::Instant,
    last: std::time::Instant,
}

impl ProgressLines {
    const EVERY: std::time::Duration = std::time::Duration::from_secs(5);

    pub fn new(total: usize) -> Self {
        let now = std::time::Instant::now();
        ProgressLines { total, done: 0, start: now, last: now }
    }

    pub fn one_more(&mut self) {
        self.done += 1;
        if self.last.elapsed() >= Self::EVERY && self.done < self.total {
            self.last = std::time::Instant::now();
            let elapsed = self.start.elapsed().as_secs_f64();
            let left = elapsed / self.done as f64 * (self.total - self.done) as f64;
            eprintln!(
                "campaign: {}/{} runs, {} elapsed, about {} left",
                self.done,
                self.total,
                duration(elapsed),
                duration(left)
            );
        }
    }

    pub fn finish(&self) {
        eprintln!("campaign: {}/{} runs in {}", self.done, self.total, duration(self.start.elapsed().as_secs_f64()));
    }
}

/// `12.3 s`, `4 min 05 s`, `1 h 02 min`.
fn duration(secs: f64) -> String {
    let s = secs.round() as u64;
    match s {
        _ if secs < 60.0 => format!("{secs:.1} s"),
        _ if s < 3600 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, s % 3600 / 60),
    }
}
