//! The phases of a trial in the simulation: settle, close, lift, hold.

use grasp_sim::hand::runtime::Settling;
use grasp_sim::simulation::{SimFault, Simulation};
use nalgebra::{Isometry3, Vector3};

use crate::error::{CompetitionError, Result};
use crate::hand_shapes::ClosingSweep;
use crate::motion::min_jerk;
use crate::recorder::{Recorder, log_control_step};
use crate::trial::forces::ForceMeter;
use crate::trial::trace::{TrialTrace, links_touching, scenery_force};
use crate::trial::{Approach, GuardedMover, TrialParams, guarded_move};

/// What the phases measured, for the report.
#[derive(Default)]
pub(crate) struct PhaseRecord {
    /// The object's centre of mass at the end of settling.
    pub(crate) rest_com: Option<Vector3<f64>>,
    pub(crate) trace: TrialTrace,
    pub(crate) close_time: f64,
    /// The drawing of the grasp at the end of closing, when one was asked for.
    pub(crate) sketch: Option<String>,
    /// Contact forces and actuator effort, sampled every control step.
    pub(crate) forces: Option<ForceMeter>,
}

/// Why the agent stopped acting before the end: its time limit (a competition run has one, a
/// trial none), a fault of the simulation, or an error of its own.
pub(crate) enum Stop {
    TimeLimit,
    Fault(SimFault),
    Agent(CompetitionError),
}

impl From<SimFault> for Stop {
    fn from(e: SimFault) -> Self {
        Stop::Fault(e)
    }
}

impl From<CompetitionError> for Stop {
    fn from(e: CompetitionError) -> Self {
        Stop::Agent(e)
    }
}

/// The trial's simulation, logged, as a guarded move drives it.
struct TrialMover<'a> {
    sim: &'a mut Simulation,
    recorder: &'a mut Option<Recorder>,
    forces: &'a mut Option<ForceMeter>,
}

impl GuardedMover for TrialMover<'_> {
    type Error = SimFault;
    fn simulation(&self) -> &Simulation {
        self.sim
    }
    fn run_to(
        &mut self,
        until: f64,
        path: &dyn Fn(f64) -> Isometry3<f64>,
    ) -> std::result::Result<(), SimFault> {
        self.sim
            .run_until(until, path, &mut every_step(self.recorder, self.forces))
    }
}

/// Logs every control step and samples its forces; an error writing the log stops the
/// simulation.
fn every_step<'a>(
    recorder: &'a mut Option<Recorder>,
    forces: &'a mut Option<ForceMeter>,
) -> impl FnMut(&mut Simulation) -> std::result::Result<(), SimFault> + 'a {
    move |sim| {
        if let Some(meter) = forces.as_mut() {
            meter.sample(sim);
        }
        log_control_step(recorder, sim)
    }
}

pub(crate) fn run_phases(
    sim: &mut Simulation,
    params: &TrialParams,
    (open, close): (&[f64], &[f64]),
    recorder: &mut Option<Recorder>,
    draw_sketch: bool,
    approach: (&ClosingSweep, Option<f64>),
    record: &mut PhaseRecord,
) -> std::result::Result<(), Stop> {
    // The hand starts at the grasp pose and stays there until the approach.
    let (sweep, support) = approach;
    let start_wrist = *sim.world.wrist();
    let event =
        |recorder: &mut Option<Recorder>, t: f64, name: &str, message: &str| -> Result<()> {
            match recorder {
                Some(r) => r.event(t, name, message),
                None => Ok(()),
            }
        };

    // 1. Settle.
    sim.hand.as_mut().expect("hand").set_command(open);
    event(recorder, 0.0, "settle", "object settles, hand open")?;
    sim.run_until(
        params.settle_time,
        &move |_t| start_wrist,
        &mut every_step(recorder, &mut record.forces),
    )?;
    if !sim.world.objects.is_empty() {
        record.rest_com = Some(sim.world.object_com(0));
    }

    // 1b. A guarded approach along the grasp frame's z.
    if params.approach == Approach::Guarded {
        event(
            recorder,
            sim.world.time(),
            "approach",
            "guarded, along the grasp frame's z",
        )?;
        let mut mover = TrialMover {
            sim,
            recorder,
            forces: &mut record.forces,
        };
        let (stop, travel) = guarded_move(&mut mover, sweep, support)?;
        record.trace.approach_stop = Some(stop);
        record.trace.approach_travel = travel;
    }
    // From here the wrist holds where the approach left it until the lift.
    let grasp_wrist = *sim.world.wrist();
    let hold_still = move |_t: f64| grasp_wrist;

    // 2. Close until the hand settles.
    let close_start = sim.world.time();
    event(
        recorder,
        close_start,
        "close",
        &format!("command {close:?}"),
    )?;
    sim.hand.as_mut().expect("hand").set_command(close);
    let mut settling = Settling::new(sim.hand.as_ref().expect("hand"));
    let mut at_rest_for = None;
    loop {
        let elapsed = sim.world.time() - close_start;
        if elapsed >= params.close_max_time - 1e-9 {
            break;
        }
        if at_rest_for.is_some_and(|d| d >= 0.1) && elapsed >= params.close_min_time {
            break;
        }
        let step_end = sim.world.time() + sim.world.config.control_step;
        sim.run_until(
            step_end,
            &hold_still,
            &mut every_step(recorder, &mut record.forces),
        )?;
        at_rest_for = settling.update(sim.hand.as_ref().expect("hand"), sim.world.time());
    }
    record.close_time = sim.world.time() - close_start;
    if let Some(rest) = record.rest_com {
        let shift = sim.world.object_com(0) - rest;
        record.trace.object_shift_closed = [shift.x, shift.y, shift.z];
        record.trace.links_touching_closed = links_touching(sim);
        record.trace.scenery_force_closed = scenery_force(sim);
    }
    if draw_sketch {
        record.sketch = Some(
            sim.sketch(&format!(
                "{} at the end of closing, t = {:.2} s",
                sim.hand.as_ref().expect("hand").name(),
                sim.world.time()
            ))
            .render(),
        );
    }

    // 3. Lift.
    let lift_start = sim.world.time();
    event(
        recorder,
        lift_start,
        "lift",
        &format!(
            "wrist up {:.3} m over {:.2} s",
            params.lift_height, params.lift_time
        ),
    )?;
    let (height, duration) = (params.lift_height, params.lift_time);
    let lifted = move |t: f64| {
        let s = min_jerk((t - lift_start) / duration);
        Isometry3::translation(0.0, 0.0, height * s) * grasp_wrist
    };
    // The object's rise beyond the wrist's from where closing left it (closing fingers may
    // draw an object up against the palm), tracked every control step of lift and hold.
    let closed_com = (!sim.world.objects.is_empty()).then(|| sim.world.object_com(0).z);
    let tracking = |recorder: &mut Option<Recorder>,
                    (trace, forces): (&mut TrialTrace, &mut Option<ForceMeter>),
                    sim: &mut Simulation| {
        every_step(recorder, forces)(sim)?;
        if let Some(z0) = closed_com {
            let wrist_rise = height * min_jerk((sim.world.time() - lift_start) / duration);
            trace.track_lift(sim.world.object_com(0).z - z0, wrist_rise);
        }
        Ok(())
    };
    sim.run_until(lift_start + duration, &lifted, &mut |sim| {
        tracking(recorder, (&mut record.trace, &mut record.forces), sim)
    })?;

    // 4. Hold.
    let hold_start = sim.world.time();
    event(recorder, hold_start, "hold", "wrist still")?;
    sim.run_until(hold_start + params.hold_time, &lifted, &mut |sim| {
        tracking(recorder, (&mut record.trace, &mut record.forces), sim)
    })?;
    record.trace.links_touching_end = links_touching(sim);
    let t = sim.world.time();
    event(recorder, t, "result", "scored")?;
    Ok(())
}
