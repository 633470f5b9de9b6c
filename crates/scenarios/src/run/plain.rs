//! Checkpoints of a plain run (no weathering, time steps): what its sink keeps, the loop
//! that writes a checkpoint at each pause, and the resume.

use serde::{Deserialize, Serialize};
use talus_pfem::campaign::{Campaign, CampaignError, End, Keep, NoWeathering};
use talus_pfem::{PfemError, Simulation};

use super::checkpoint::{self, Body};
use super::{Probe, RunError, RunOptions, StepSink};
use crate::scene::Scene;

/// A plain run's campaign.
pub(super) type PlainCampaign = Campaign<NoWeathering, (), Keep>;

/// What a checkpoint keeps of a plain run's sink.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct PlainSinkState {
    /// The benchmark probe's start and deepest penetration so far (a sliding block).
    probe: Option<([f64; 2], f64)>,
    next_row: f64,
    last_row_time: f64,
    step: u64,
    /// The mesh area at the start (m² per metre).
    area0: f64,
    /// The retaining wall's peaks so far.
    #[serde(default)]
    wall: super::WallTracker,
}

/// The runner's part of a plain run's checkpoint (the campaign a reference when written).
#[derive(Debug, Serialize, Deserialize)]
struct PlainRun<C> {
    campaign: C,
    sink: PlainSinkState,
}

impl Probe {
    /// The probe's memory: the sliding block's start and deepest penetration.
    fn memory(&self) -> Option<([f64; 2], f64)> {
        match self {
            Probe::None => None,
            Probe::SlidingBlock {
                start,
                max_penetration,
                ..
            } => Some((*start, *max_penetration)),
        }
    }

    /// Takes the memory of a checkpoint.
    fn remember(&mut self, memory: Option<([f64; 2], f64)>) {
        if let (
            Probe::SlidingBlock {
                start,
                max_penetration,
                ..
            },
            Some((s, m)),
        ) = (self, memory)
        {
            *start = s;
            *max_penetration = m;
        }
    }
}

/// Writes the checkpoint of a plain run between two states.
fn write(
    sink: &mut StepSink,
    sim: &Simulation,
    campaign: &PlainCampaign,
    area0: f64,
) -> Result<(), RunError> {
    sink.header.wall_time = sink.wall.elapsed().as_secs_f64();
    sink.header.time = sim.time();
    let body = Body {
        sim: sim.state(),
        output: sink.output.state(),
        run: PlainRun {
            campaign,
            sink: PlainSinkState {
                probe: sink.probe.memory(),
                next_row: sink.next_row,
                last_row_time: sink.last_row_time,
                step: sink.step,
                area0,
                wall: sink.wall_tracker.clone(),
            },
        },
    };
    checkpoint::write(sink.output.dir(), &sink.header, &body)?;
    sink.schedule.written();
    Ok(())
}

/// Runs `campaign` on `sim` into `sink` until it ends, writing a checkpoint at each pause
/// the sink asks for; [`End::Paused`] if the run was interrupted (its checkpoint written).
pub(super) fn run_campaign(
    campaign: &mut PlainCampaign,
    sim: &mut Simulation,
    sink: &mut StepSink,
    area0: f64,
) -> Result<Result<End, PfemError>, RunError> {
    loop {
        match campaign.run(sim, sink) {
            Ok(End::Paused) => {
                write(sink, sim, campaign, area0)?;
                if sink.schedule.interrupted() {
                    return Ok(Ok(End::Paused));
                }
            }
            Ok(end) => return Ok(Ok(end)),
            Err(CampaignError::Pfem(e)) => return Ok(Err(e)),
            Err(CampaignError::Sink(e)) => return Err(e),
        }
    }
}

/// A plain run from the checkpoint in its folder: restores `sim` and gives the campaign,
/// the sink (its outputs and `probe` restored) and the area at the start.
pub(super) fn resume(
    scene: &Scene,
    options: &RunOptions,
    sim: &mut Simulation,
    columns: &[&str],
    probe: Probe,
) -> Result<(PlainCampaign, StepSink, f64), RunError> {
    let (run, output, wall) = checkpoint::resume(scene, options, sim, "plain", columns)?;
    let PlainRun { campaign, sink: s }: PlainRun<PlainCampaign> = run;
    let mut sink = StepSink::new(scene, options, output, probe, columns.len(), wall);
    sink.probe.remember(s.probe);
    sink.next_row = s.next_row;
    sink.last_row_time = s.last_row_time;
    sink.step = s.step;
    sink.wall_tracker = s.wall;
    Ok((campaign, sink, s.area0))
}
