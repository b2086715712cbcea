//! Progress on stderr while a long command works: a bar on a terminal, else, for a sweep,
//! a line every few seconds (a cluster's log file has no terminal).

use indicatif::{ProgressBar, ProgressStyle};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// A bar of `len` steps drawn with `template` (indicatif's), hidden off a terminal.
pub fn bar(len: u64, template: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    bar.set_style(ProgressStyle::with_template(template).expect("a valid template"));
    bar
}

/// A sweep's progress: a bar on a terminal, else a line every few seconds.
pub struct SweepProgress {
    name: String,
    bar: Option<ProgressBar>,
    /// Runs to do, runs done, the start and the last line's time.
    plain: Mutex<(u64, u64, Instant, Instant)>,
}

impl SweepProgress {
    const EVERY: Duration = Duration::from_secs(5);

    pub fn new(name: &str) -> Self {
        use std::io::IsTerminal;
        let now = Instant::now();
        Self {
            name: name.to_string(),
            bar: std::io::stderr()
                .is_terminal()
                .then(|| bar(0, "{bar:40} {pos}/{len} runs, {per_sec}, {eta} left")),
            plain: Mutex::new((0, 0, now, now)),
        }
    }

    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

impl oaca_sweep::Progress for SweepProgress {
    fn checking(&self, runs: u64) {
        // Checking takes a while only for many runs.
        if runs >= 100_000 {
            eprintln!("sweep {}: checking {runs} runs", self.name);
        }
    }

    fn started(&self, runs: u64, done: u64) {
        if let Some(bar) = &self.bar {
            bar.set_length(runs);
            bar.set_position(done);
            bar.reset_eta();
        }
        let mut p = self.plain.lock().expect("progress");
        let now = Instant::now();
        *p = (runs - done, 0, now, now);
        if done > 0 {
            eprintln!(
                "sweep {}: {done} of {runs} runs were done before",
                self.name
            );
        }
    }

    fn run_finished(&self) {
        if let Some(bar) = &self.bar {
            bar.inc(1);
            return;
        }
        let mut p = self.plain.lock().expect("progress");
        p.1 += 1;
        let (todo, done, start, last) = *p;
        if last.elapsed() >= Self::EVERY {
            p.3 = Instant::now();
            let rate = done as f64 / start.elapsed().as_secs_f64();
            eprintln!(
                "sweep {}: {done}/{todo} runs, {rate:.0} runs/s, about {:.0} s left",
                self.name,
                (todo - done) as f64 / rate
            );
        }
    }
}
