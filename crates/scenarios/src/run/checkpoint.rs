//! Checkpoints: the whole state of a run between two of its states, written into its
//! folder as `checkpoint.bin`, from which `talus run --resume` continues it bit for bit
//! (docs/checkpoints.md).
//!
//! A checkpoint is written every `[output] checkpoint_interval` seconds of wall time and
//! when the run is interrupted (SIGINT, SIGTERM), always between two states of the
//! campaign, through a temporary file and a rename: a run killed at any moment leaves the
//! previous checkpoint or the new one, whole. The file is the magic `TALUSCK1`, the FNV-1a
//! hash of the rest (little-endian, 8 bytes), then two CBOR items: the [`Header`] (what
//! the checkpoint belongs to, read first to refuse a wrong scene cheaply) and the body (the
//! simulation's state, the campaign with its parts, the outputs so far and the sink's
//! measurements). CBOR keeps every f64 exactly.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use talus_pfem::SimulationState;

use super::output::OutputState;
use super::{RunError, RunOptions};
use crate::output::write_atomic;
use crate::scene::Scene;

/// The checkpoint's file name in the run's folder.
pub const CHECKPOINT: &str = "checkpoint.bin";

/// The first bytes of a checkpoint file.
const MAGIC: &[u8; 8] = b"TALUSCK1";

/// The version of the checkpoint's layout.
const FORMAT: u32 = 3;

/// What a checkpoint belongs to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Header {
    /// The layout's version ([`FORMAT`]).
    pub format: u32,
    /// The talus version that wrote it.
    pub talus: String,
    /// The scene's name.
    pub scene: String,
    /// [`scene_hash`] of the scene.
    pub scene_hash: u64,
    /// The worker threads of the run (its numbers are bit for bit those of this count).
    pub threads: usize,
    /// Whether the run writes frames and plots.
    pub frames: bool,
    /// Whether the run writes plots.
    pub plots: bool,
    /// `front` or `plain`: which runner's body follows.
    pub kind: String,
    /// The wall time of the run when the checkpoint was written (s).
    pub wall_time: f64,
    /// The simulated time (s).
    pub time: f64,
}

/// A checkpoint's body: the simulation, the outputs, and the runner's own state `R` (its
/// campaign and sink).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct Body<R> {
    /// The simulation between two states.
    pub sim: SimulationState,
    /// The series and frames so far.
    pub output: OutputState,
    /// The runner's campaign and measurements.
    pub run: R,
}

/// A hash of the scene as read (every value at full precision, in its JSON form), less
/// `[output] checkpoint_interval`, which a resumed run may change: FNV-1a over 64 bits.
pub(crate) fn scene_hash(scene: &Scene) -> u64 {
    let mut s = scene.clone();
    s.output.checkpoint_interval = None;
    let text = serde_json::to_string(&s).expect("a scene serialises");
    fnv1a(text.as_bytes())
}

/// FNV-1a over 64 bits.
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The header of a checkpoint of `scene` run with `options`, written now.
pub(crate) fn header(
    scene: &Scene,
    options: &RunOptions,
    kind: &str,
    wall: f64,
    time: f64,
) -> Header {
    Header {
        format: FORMAT,
        talus: env!("CARGO_PKG_VERSION").to_owned(),
        scene: scene.info.name.clone(),
        scene_hash: scene_hash(scene),
        threads: threads(),
        frames: options.frames,
        plots: options.plots,
        kind: kind.to_owned(),
        wall_time: wall,
        time,
    }
}

/// The worker threads of the parallel parts of a step.
fn threads() -> usize {
    rayon::current_num_threads()
}

fn error(path: &Path, reason: impl Into<String>) -> RunError {
    RunError::Checkpoint {
        path: path.to_owned(),
        reason: reason.into(),
    }
}

/// Writes the checkpoint of `header` and `body` into `dir` atomically; gives its size in
/// bytes.
pub(crate) fn write<R: Serialize>(
    dir: &Path,
    header: &Header,
    body: &Body<R>,
) -> Result<u64, RunError> {
    let path = dir.join(CHECKPOINT);
    let mut payload = Vec::new();
    ciborium::into_writer(header, &mut payload)
        .and_then(|()| ciborium::into_writer(body, &mut payload))
        .map_err(|e| error(&path, format!("cannot be encoded: {e}")))?;
    let mut bytes = Vec::with_capacity(payload.len() + 16);
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&fnv1a(&payload).to_le_bytes());
    bytes.extend_from_slice(&payload);
    write_atomic(&path, &bytes)?;
    Ok(bytes.len() as u64)
}

/// The checked payload of the checkpoint in `dir`.
fn payload(dir: &Path) -> Result<(PathBuf, Vec<u8>), RunError> {
    let path = dir.join(CHECKPOINT);
    let bytes = std::fs::read(&path).map_err(|source| RunError::Io {
        path: path.clone(),
        source,
    })?;
    if bytes.len() < 16 || &bytes[..8] != MAGIC {
        return Err(error(&path, "is not a talus checkpoint"));
    }
    let sum = u64::from_le_bytes(bytes[8..16].try_into().expect("eight bytes"));
    let payload = bytes[16..].to_vec();
    if fnv1a(&payload) != sum {
        return Err(error(&path, "is damaged (its checksum does not match)"));
    }
    Ok((path, payload))
}

/// The header of the checkpoint in `dir`.
pub(crate) fn read_header(dir: &Path) -> Result<Header, RunError> {
    let (path, payload) = payload(dir)?;
    ciborium::from_reader(payload.as_slice())
        .map_err(|e| error(&path, format!("cannot be read: {e}")))
}

/// The header and the body of the checkpoint in `dir`.
pub(crate) fn read<R: DeserializeOwned>(dir: &Path) -> Result<(Header, Body<R>), RunError> {
    let (path, payload) = payload(dir)?;
    let mut reader = payload.as_slice();
    let header: Header = ciborium::from_reader(&mut reader)
        .map_err(|e| error(&path, format!("cannot be read: {e}")))?;
    let body: Body<R> = ciborium::from_reader(&mut reader)
        .map_err(|e| error(&path, format!("cannot be read: {e}")))?;
    Ok((header, body))
}

/// The checkpoint in the folder of a `kind` run of `scene` (`front` or `plain`), resumed:
/// `sim` restored to it, the outputs with `columns` as they were, and the runner's part `R`
/// with the run's start, shifted back so that the wall clock goes on from the checkpoint's.
pub(crate) fn resume<R: DeserializeOwned>(
    scene: &Scene,
    options: &RunOptions,
    sim: &mut talus_pfem::Simulation,
    kind: &str,
    columns: &[&str],
) -> Result<(R, super::RunOutput, Instant), RunError> {
    let out = &options.out_dir;
    let (header, body): (Header, Body<R>) = read(out)?;
    let path = out.join(CHECKPOINT);
    if header.kind != kind {
        return Err(error(
            &path,
            format!("is of a {} run, not a {kind} run", header.kind),
        ));
    }
    sim.restore(body.sim)
        .map_err(|e| error(&path, format!("does not fit the scene: {e}")))?;
    let wall = Instant::now()
        .checked_sub(Duration::from_secs_f64(header.wall_time))
        .unwrap_or_else(Instant::now);
    let output = super::RunOutput::resume(
        options,
        columns,
        body.output,
        scene.output.frame_interval,
        scene.time.dt,
    )?;
    Ok((body.run, output, wall))
}

/// Why the checkpoint of `header` cannot resume a run of `scene` with `options` (`None`:
/// it can).
pub(crate) fn mismatch(header: &Header, scene: &Scene, options: &RunOptions) -> Option<String> {
    let now = self::header(scene, options, &header.kind, 0.0, 0.0);
    if header.format != now.format || header.talus != now.talus {
        Some(format!(
            "was written by talus {} (checkpoint format {}), this is {} (format {})",
            header.talus, header.format, now.talus, now.format
        ))
    } else if header.scene_hash != now.scene_hash {
        Some(format!(
            "belongs to another scene (`{}` as it was when the run started): resume with \
             the scene file unchanged",
            header.scene
        ))
    } else if header.threads != now.threads {
        Some(format!(
            "was written with {} worker threads and this run has {}: set \
             RAYON_NUM_THREADS={} to resume it bit for bit",
            header.threads, now.threads, header.threads
        ))
    } else if (header.frames, header.plots) != (now.frames, now.plots) {
        Some(format!(
            "was written by a run {} frames and {} plots: resume with the same --no-frames \
             and --no-plots",
            if header.frames { "with" } else { "without" },
            if header.plots { "with" } else { "without" },
        ))
    } else {
        None
    }
}

/// When a run writes checkpoints: every `interval` of wall time, and once it is
/// interrupted.
#[derive(Debug, Clone)]
pub(crate) struct Schedule {
    interval: Option<Duration>,
    last: Instant,
    interrupt: Option<Arc<AtomicBool>>,
}

impl Schedule {
    /// The schedule of `scene` run with `options`, its interval counted from now.
    pub fn new(scene: &Scene, options: &RunOptions) -> Self {
        Self {
            interval: scene
                .output
                .checkpoint_interval
                .map(Duration::from_secs_f64),
            last: Instant::now(),
            interrupt: options.interrupt.clone(),
        }
    }

    /// Whether the run has been asked to stop.
    pub fn interrupted(&self) -> bool {
        self.interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::SeqCst))
    }

    /// Whether a checkpoint is due: the interval has passed, or the run is interrupted.
    pub fn due(&self) -> bool {
        self.interrupted() || self.interval.is_some_and(|i| self.last.elapsed() >= i)
    }

    /// A checkpoint was written now.
    pub fn written(&mut self) {
        self.last = Instant::now();
    }
}

/// Removes the checkpoint from `dir` (a run that ended has nothing to resume) and any
/// temporary file a killed run left.
pub(crate) fn remove(dir: &Path) {
    let _ = std::fs::remove_file(dir.join(CHECKPOINT));
    remove_temporaries(dir);
}

/// Removes the temporary files (`*.tmp`) of atomic writes that a killed run left in `dir`.
pub(crate) fn remove_temporaries(dir: &Path) {
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "tmp") && p.is_file() {
                let _ = std::fs::remove_file(p);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("talus-ck-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn scene() -> Scene {
        let text = include_str!("../../../../fixtures/scenes/sliding-block-45-c0.toml");
        Scene::from_toml_str(text).unwrap()
    }

    #[test]
    fn a_checkpoint_reads_back_bit_for_bit_and_leaves_no_temporary_file() {
        let d = dir("roundtrip");
        let scene = scene();
        let sim = scene.build().unwrap();
        let mut state = sim.state();
        // Values that a decimal form would not keep.
        state.time = 0.1 + 0.2;
        state.particles.velocity[0] = [f64::MIN_POSITIVE / 3.0, -1.0 / 3.0];
        state.particles.cohesion[0] = f64::NAN;
        let options = RunOptions::new(&d);
        let header = header(&scene, &options, "plain", 1.5, state.time);
        let body = Body {
            sim: state.clone(),
            output: OutputState::empty(),
            run: vec![ODD],
        };
        let size = write(&d, &header, &body).unwrap();
        assert_eq!(size, std::fs::metadata(d.join(CHECKPOINT)).unwrap().len());
        let entries: Vec<_> = std::fs::read_dir(&d).unwrap().flatten().collect();
        assert_eq!(entries.len(), 1, "only the checkpoint: {entries:?}");
        let (h, b): (Header, Body<Vec<f64>>) = read(&d).unwrap();
        assert_eq!(h, header);
        assert_eq!(read_header(&d).unwrap(), header);
        let bits = |s: &SimulationState| {
            let p = &s.particles;
            (
                s.time.to_bits(),
                p.velocity[0].map(f64::to_bits),
                p.cohesion[0].to_bits(),
            )
        };
        assert_eq!(bits(&b.sim), bits(&state));
        assert_eq!(b.run[0].to_bits(), ODD.to_bits());
        // Everything else is equal (the NaN compared by its bits above).
        let mut a = b.sim.clone();
        a.particles.cohesion[0] = 0.0;
        state.particles.cohesion[0] = 0.0;
        assert_eq!(a, state);
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// A value with all 52 mantissa bits in use.
    const ODD: f64 = std::f64::consts::PI / 7.0;

    #[test]
    fn a_damaged_or_foreign_file_is_refused() {
        let d = dir("damaged");
        let scene = scene();
        let options = RunOptions::new(&d);
        let header = header(&scene, &options, "plain", 0.0, 0.0);
        let body = Body {
            sim: scene.build().unwrap().state(),
            output: OutputState::empty(),
            run: (),
        };
        write(&d, &header, &body).unwrap();
        let path = d.join(CHECKPOINT);
        let mut bytes = std::fs::read(&path).unwrap();
        let last = bytes.len() - 1;
        bytes[last] ^= 1;
        std::fs::write(&path, &bytes).unwrap();
        let err = read_header(&d).unwrap_err().to_string();
        assert!(err.contains("damaged"), "{err}");
        std::fs::write(&path, b"not a checkpoint at all").unwrap();
        let err = read_header(&d).unwrap_err().to_string();
        assert!(err.contains("not a talus checkpoint"), "{err}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn another_scene_or_other_outputs_do_not_match() {
        let scene = scene();
        let options = RunOptions::new("unused");
        let h = header(&scene, &options, "plain", 0.0, 0.0);
        assert_eq!(mismatch(&h, &scene, &options), None);
        // The checkpoint interval may change on resume.
        let mut other = scene.clone();
        other.output.checkpoint_interval = Some(5.0);
        assert_eq!(mismatch(&h, &other, &options), None);
        let mut other = scene.clone();
        other.time.duration *= 2.0;
        let why = mismatch(&h, &other, &options).unwrap();
        assert!(why.contains("another scene"), "{why}");
        let mut no_frames = options.clone();
        no_frames.frames = false;
        let why = mismatch(&h, &scene, &no_frames).unwrap();
        assert!(why.contains("--no-frames"), "{why}");
        let mut h2 = h.clone();
        h2.threads += 1;
        let why = mismatch(&h2, &scene, &options).unwrap();
        assert!(why.contains("RAYON_NUM_THREADS"), "{why}");
    }

    #[test]
    fn a_checkpoint_that_does_not_fit_is_refused_and_kept() {
        let text =
            include_str!("../../../../fixtures/scenes/nonuniform-weathering-coarse-short.toml");
        let scene = Scene::from_toml_str(text).unwrap();
        let d = dir("unfit");
        std::fs::remove_dir_all(&d).unwrap();
        super::super::out_dir::prepare(&d, super::super::Existing::Refuse, &scene.info.name)
            .unwrap();
        let mut options = RunOptions::new(&d);
        options.progress = false;
        options.resume = true;
        // A checkpoint of the right scene whose body is a plain run's.
        let header = header(&scene, &options, "plain", 0.0, 0.0);
        let body = Body {
            sim: scene.build().unwrap().state(),
            output: OutputState::empty(),
            run: (),
        };
        write(&d, &header, &body).unwrap();
        let before = std::fs::read(d.join(CHECKPOINT)).unwrap();
        let err = super::super::run(&scene, &options).unwrap_err().to_string();
        assert!(
            err.contains("checkpoint") && err.contains("cannot be read"),
            "{err}"
        );
        assert_eq!(std::fs::read(d.join(CHECKPOINT)).unwrap(), before, "kept");
        let manifest = super::super::read_manifest(&d).unwrap();
        assert_eq!(manifest.status, "interrupted", "still resumable");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_bad_checkpoint_interval_is_refused_by_name() {
        let text = include_str!("../../../../fixtures/scenes/sliding-block-45-c0.toml");
        let with = |v: &str| {
            text.replace(
                "[output]\n",
                &format!("[output]\ncheckpoint_interval = {v}\n"),
            )
        };
        assert!(
            text.contains("[output]\n"),
            "the fixture has an [output] table"
        );
        let ok = Scene::from_toml_str(&with("2.5")).unwrap();
        assert_eq!(ok.output.checkpoint_interval, Some(2.5));
        for bad in ["0.0", "-1.0", "nan", "inf"] {
            let err = Scene::from_toml_str(&with(bad)).unwrap_err().to_string();
            assert!(err.contains("output.checkpoint_interval"), "{bad}: {err}");
        }
        let uniform = include_str!("../../../../fixtures/scenes/uniform-weathering-coarse.toml");
        let text = if uniform.contains("[output]") {
            uniform.replace("[output]", "[output]\ncheckpoint_interval = 60.0")
        } else {
            format!("{uniform}\n[output]\ncheckpoint_interval = 60.0\n")
        };
        let err = Scene::from_toml_str(&text).unwrap_err().to_string();
        assert!(
            err.contains("output.checkpoint_interval") && err.contains("uniform-weathering"),
            "{err}"
        );
    }

    #[test]
    fn the_schedule_is_due_after_its_interval_or_an_interrupt() {
        let mut scene = scene();
        let mut options = RunOptions::new("unused");
        let flag = Arc::new(AtomicBool::new(false));
        options.interrupt = Some(flag.clone());
        let s = Schedule::new(&scene, &options);
        assert!(!s.due(), "no interval, no interrupt");
        flag.store(true, Ordering::SeqCst);
        assert!(s.due() && s.interrupted());
        flag.store(false, Ordering::SeqCst);
        scene.output.checkpoint_interval = Some(1e-9);
        let mut s = Schedule::new(&scene, &options);
        std::thread::sleep(Duration::from_millis(2));
        assert!(s.due() && !s.interrupted());
        scene.output.checkpoint_interval = Some(3600.0);
        s = Schedule::new(&scene, &options);
        s.written();
        assert!(!s.due());
    }
}
