//! The outputs every run writes, once for all campaigns: the output folder, the series (on
//! disk and in memory, for the plots), the ParaView frames with their schedule, the progress
//! bar, the last good state and the summary. A campaign brings its own columns.

use std::cell::Cell;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use talus_pfem::Simulation;

use super::{RunError, RunOptions, Summary, frame};
use crate::output::{CsvWriter, Frame, PvdWriter, SeriesTable};

/// What a checkpoint keeps of a run's outputs: the series so far, the frames written and
/// the next frame's time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct OutputState {
    /// The column names and, for each, its values so far.
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    /// (time, file name) of each frame written (empty without frames).
    frames: Vec<(f64, String)>,
    next_frame: f64,
}

/// A run's output sink.
pub(super) struct RunOutput {
    out: PathBuf,
    series: CsvWriter,
    table: SeriesTable,
    pvd: Option<PvdWriter>,
    frame_interval: f64,
    next_frame: f64,
    eps: f64,
    bar: Option<indicatif::ProgressBar>,
    /// Where standard error is not a terminal (a batch job's log), the bar is not drawn: its
    /// state is written as a line instead, at most every [`LOG_INTERVAL`].
    log: Option<ProgressLog>,
}

/// The progress lines of a log: the template of the bar's message, when the last line was
/// written, and when and at which position the bar was updated for the second time, for
/// the rate (the caller sets a resumed run's position after the first update).
struct ProgressLog {
    template: String,
    last: Cell<Instant>,
    updates: Cell<u64>,
    start: Cell<Option<(Instant, u64)>>,
}

/// The least wall time between two progress lines in a log.
const LOG_INTERVAL: Duration = Duration::from_secs(60);

/// One line of a log for the progress `bar` whose message fills `template`'s `{msg}`: its
/// name, the steps (when it counts them), the message, the wall time and the estimate left.
/// The estimate is the steps left at the mean rate since `start` (when, and at which
/// position, this process began to step: a resumed run starts at its checkpoint's step),
/// towards the steps' count, the run's longest (a front run to the end of its evolution
/// usually ends sooner, so the estimate is of the longest it may take at that rate); "not
/// yet known" before a step has been taken.
fn progress_line(
    bar: &indicatif::ProgressBar,
    template: &str,
    start: Option<(Instant, u64)>,
) -> String {
    let message = template.replace("{msg}", &bar.message());
    let elapsed = indicatif::HumanDuration(bar.elapsed());
    match bar.length() {
        Some(n) => {
            let pos = bar.position();
            let left =
                start
                    .filter(|&(_, p0)| pos > p0)
                    .map_or("not yet known".to_owned(), |(t0, p0)| {
                        let rate = (pos - p0) as f64 / t0.elapsed().as_secs_f64().max(1e-9);
                        let secs = n.saturating_sub(pos) as f64 / rate;
                        format!(
                            "about {}",
                            indicatif::HumanDuration(Duration::from_secs_f64(secs.min(1e9)))
                        )
                    });
            format!(
                "{}: {pos}/{n} steps, {message} ({elapsed} elapsed, {left} left at the longest)",
                bar.prefix(),
            )
        }
        None => format!("{}: {message} ({elapsed} elapsed)", bar.prefix()),
    }
}

impl ProgressLog {
    /// Notes an update of `bar` (the second one starts the rate) and gives the line to write,
    /// once [`LOG_INTERVAL`] has passed since the last.
    fn update(&self, bar: &indicatif::ProgressBar) -> Option<String> {
        self.updates.set(self.updates.get() + 1);
        if self.updates.get() == 2 {
            self.start.set(Some((Instant::now(), bar.position())));
        }
        (self.last.get().elapsed() >= LOG_INTERVAL).then(|| {
            self.last.set(Instant::now());
            progress_line(bar, &self.template, self.start.get())
        })
    }
}

impl OutputState {
    /// No series and no frames.
    #[cfg(test)]
    pub fn empty() -> Self {
        OutputState {
            names: Vec::new(),
            columns: Vec::new(),
            frames: Vec::new(),
            next_frame: 0.0,
        }
    }
}

impl RunOutput {
    /// Creates the output folder and `series.csv` with `columns`, and writes the first frame
    /// of `sim` (if frames are asked for). Frames are then due every `frame_interval` of
    /// simulated time (0: only the last), to within a part in 10⁹ of the step `dt`.
    pub fn create(
        options: &RunOptions,
        columns: &[&str],
        sim: &Simulation,
        frame_interval: f64,
        dt: f64,
    ) -> Result<Self, RunError> {
        let out = options.out_dir.clone();
        std::fs::create_dir_all(&out).map_err(|source| RunError::Io {
            path: out.clone(),
            source,
        })?;
        let series = CsvWriter::create(out.join("series.csv"), columns)?;
        let pvd = if options.frames {
            let mut w = PvdWriter::new(&out, "frames")?;
            w.add_frame(0.0, &frame(sim))?;
            Some(w)
        } else {
            None
        };
        Ok(Self {
            out,
            series,
            table: SeriesTable {
                names: columns.iter().map(|c| c.to_string()).collect(),
                columns: vec![Vec::new(); columns.len()],
            },
            pvd,
            frame_interval,
            next_frame: frame_interval,
            eps: 1e-9 * dt,
            bar: None,
            log: None,
        })
    }

    /// The outputs' state, for a checkpoint.
    pub fn state(&self) -> OutputState {
        OutputState {
            names: self.table.names.clone(),
            columns: self.table.columns.clone(),
            frames: self
                .pvd
                .as_ref()
                .map_or(Vec::new(), |w| w.entries().to_vec()),
            next_frame: self.next_frame,
        }
    }

    /// The outputs of a resumed run, from a checkpoint's `state`: `series.csv` is written
    /// anew with the rows it holds (rows that a killed run wrote after the checkpoint are
    /// dropped, and the resumed run writes them again), and the frame collection lists the
    /// frames it holds (later frame files are written over). The columns must be the run's.
    pub fn resume(
        options: &RunOptions,
        columns: &[&str],
        state: OutputState,
        frame_interval: f64,
        dt: f64,
    ) -> Result<Self, RunError> {
        let out = options.out_dir.clone();
        if state
            .names
            .iter()
            .map(String::as_str)
            .ne(columns.iter().copied())
            || state.columns.len() != columns.len()
        {
            return Err(RunError::Checkpoint {
                path: out.join(super::checkpoint::CHECKPOINT),
                reason: "its series has other columns than this run's".into(),
            });
        }
        let mut series = CsvWriter::create(out.join("series.csv"), columns)?;
        let table = SeriesTable {
            names: state.names,
            columns: state.columns,
        };
        let mut row = Vec::with_capacity(columns.len());
        for i in 0..table.rows() {
            row.clear();
            row.extend(table.columns.iter().map(|c| c[i]));
            series.write_row(&row)?;
        }
        let pvd = if options.frames {
            Some(PvdWriter::resume(&out, "frames", state.frames)?)
        } else {
            None
        };
        Ok(Self {
            out,
            series,
            table,
            pvd,
            frame_interval,
            next_frame: state.next_frame,
            eps: 1e-9 * dt,
            bar: None,
            log: None,
        })
    }

    /// The output folder.
    pub fn dir(&self) -> &Path {
        &self.out
    }

    /// The series so far.
    pub fn series(&self) -> &SeriesTable {
        &self.table
    }

    /// Writes one row of the series (and keeps it).
    pub fn row(&mut self, row: &[f64]) -> Result<(), RunError> {
        self.series.write_row(row)?;
        for (c, &v) in self.table.columns.iter_mut().zip(row) {
            c.push(v);
        }
        Ok(())
    }

    /// Writes `frame` labelled `time`, if frames are asked for.
    pub fn frame(&mut self, time: f64, frame: &Frame) -> Result<(), RunError> {
        if let Some(w) = self.pvd.as_mut() {
            w.add_frame(time, frame)?;
        }
        Ok(())
    }

    /// Writes the frame of `sim` if one is due at its time, or if it is the `last` state.
    pub fn scheduled_frame(&mut self, sim: &Simulation, last: bool) -> Result<(), RunError> {
        let Some(w) = self.pvd.as_mut() else {
            return Ok(());
        };
        let (t, eps) = (sim.time(), self.eps);
        let due = self.frame_interval > 0.0 && t + eps >= self.next_frame;
        if due || last {
            w.add_frame(t, &frame(sim))?;
        }
        if self.frame_interval > 0.0 {
            while self.next_frame <= t + eps {
                self.next_frame += self.frame_interval;
            }
        }
        Ok(())
    }

    /// After a stop: the last good state `sim` as a final frame labelled `time`, unless a
    /// frame at or after that label was written already.
    pub fn last_good_state(&mut self, sim: &Simulation, time: f64) -> Result<(), RunError> {
        if let Some(w) = self.pvd.as_mut()
            && w.entries().last().is_none_or(|e| e.0 < time)
        {
            w.add_frame(time, &frame(sim))?;
        }
        Ok(())
    }

    /// Shows a progress bar over `n_steps` steps, its message through `message` (a template
    /// part such as `"t = {msg}"`), if progress is asked for.
    pub fn step_progress(&mut self, options: &RunOptions, n_steps: u64, name: &str, message: &str) {
        self.log_progress(options, message);
        self.bar = options.progress.then(|| {
            let bar = indicatif::ProgressBar::new(n_steps);
            bar.set_style(
                indicatif::ProgressStyle::with_template(&format!(
                    "{{prefix}} [{{bar:30}}] {{pos}}/{{len}} steps, {message} ({{elapsed}} elapsed, eta {{eta}})"
                ))
                .expect("a valid template")
                .progress_chars("=> "),
            );
            bar.set_prefix(name.to_string());
            bar
        });
    }

    /// Shows a spinner (for a run of unknown length), if progress is asked for.
    pub fn spinner(&mut self, options: &RunOptions, name: &str) {
        self.log_progress(options, "{msg}");
        self.bar = options.progress.then(|| {
            let bar = indicatif::ProgressBar::new_spinner();
            bar.set_style(
                indicatif::ProgressStyle::with_template("{prefix} {spinner} {msg} ({elapsed})")
                    .expect("a valid template"),
            );
            bar.set_prefix(name.to_string());
            bar
        });
    }

    /// Progress lines in place of the bar, where standard error is not a terminal.
    fn log_progress(&mut self, options: &RunOptions, message: &str) {
        self.log = (options.progress && !std::io::stderr().is_terminal()).then(|| ProgressLog {
            template: message.to_string(),
            last: Cell::new(Instant::now()),
            updates: Cell::new(0),
            start: Cell::new(None),
        });
    }

    /// The progress bar, if progress is asked for, to be updated. Where standard error is not
    /// a terminal, the bar's state so far is also written as a line, once [`LOG_INTERVAL`]
    /// has passed since the last.
    pub fn progress(&self) -> Option<&indicatif::ProgressBar> {
        let bar = self.bar.as_ref()?;
        if let Some(line) = self.log.as_ref().and_then(|log| log.update(bar)) {
            eprintln!("{line}");
        }
        Some(bar)
    }

    /// Clears the progress bar.
    pub fn finish_progress(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }

    /// Writes `summary.json`.
    pub fn summary(&self, summary: &Summary) -> Result<(), RunError> {
        let path = self.out.join("summary.json");
        let text = serde_json::to_string_pretty(summary).expect("a summary serialises");
        std::fs::write(&path, text + "\n").map_err(|source| RunError::Io { path, source })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_progress_line_gives_the_steps_the_message_and_the_times() {
        let bar = indicatif::ProgressBar::hidden();
        bar.set_length(1200);
        bar.set_position(300);
        bar.set_prefix("cliff");
        bar.set_message("3.000 s");
        let line = progress_line(&bar, "t = {msg}", None);
        assert!(
            line.starts_with("cliff: 300/1200 steps, t = 3.000 s ("),
            "{line}"
        );
        assert!(
            line.ends_with("elapsed, not yet known left at the longest)"),
            "{line}"
        );
        // 100 steps in (about) 10 s since the start at step 200: 900 left, about 90 s.
        let t0 = Instant::now() - Duration::from_secs(10);
        let line = progress_line(&bar, "t = {msg}", Some((t0, 200)));
        assert!(
            line.contains("elapsed, about 1 minute left at the longest)")
                || line.contains("elapsed, about 2 minutes left at the longest)"),
            "{line}"
        );
        // A resumed run that has not stepped since: no rate yet.
        let line = progress_line(&bar, "t = {msg}", Some((t0, 300)));
        assert!(
            line.ends_with("not yet known left at the longest)"),
            "{line}"
        );
        // A resumed run: the bar is set to the checkpoint's step after its first update, and
        // the rate counts only the steps taken since.
        let log = ProgressLog {
            template: "{msg}".into(),
            last: Cell::new(Instant::now() - LOG_INTERVAL),
            updates: Cell::new(0),
            start: Cell::new(None),
        };
        bar.set_position(0);
        assert!(log.update(&bar).is_some());
        bar.set_position(1000);
        assert!(log.update(&bar).is_none());
        assert_eq!(log.start.get().map(|s| s.1), Some(1000));
        let spinner = indicatif::ProgressBar::hidden();
        spinner.set_prefix("walls");
        spinner.set_message("case 2 of 6");
        let line = progress_line(&spinner, "{msg}", None);
        assert!(line.starts_with("walls: case 2 of 6 ("), "{line}");
        assert!(line.ends_with(" elapsed)"), "{line}");
    }
}
