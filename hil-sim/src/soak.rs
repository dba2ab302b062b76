//! The soak (`hil-sim soak --minutes M --out DIR`): the closed loop in lockstep over
//! iceoryx2 for `M` simulated minutes (an hour is 3.6 M control cycles), a task every
//! 10 s on a new scene, and each minute one fault of the campaign (`crate::faults`),
//! restarts of the runtime and of the simulator included. It checks every command's
//! stamp (exactly `t + dt`), counts derivative-checked limit violations, and samples
//! the process's resident memory and, when the binary's pool allocator is armed, its
//! system-allocator calls and carved bytes each minute; `soak.json` holds the figures.
//! A fault's own start-up (a restarted runtime or simulator opens nodes and ports) is
//! start-up, not steady state: the allocator calls during those minutes are counted
//! apart.

use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use runtime::{FaultInjection, PoolHealth};
use serde::Serialize;
use shared::dataset::RobotTask;

use crate::closed_loop::{RuntimeThread, lockstep_config, trial_setup};
use crate::error::SimError;
use crate::faults::{FAULTS, Rig};
use crate::hil::{Hil, HilError};

/// Periods per task window (10 s at 1 kHz).
const WINDOW: u64 = 10_000;

/// One minute's sample.
#[derive(Clone, Debug, Serialize)]
pub struct Minute {
    /// Minute index (0: the first).
    pub minute: u64,
    /// The fault injected at its start (none in minute 0).
    pub fault: Option<String>,
    /// Resident memory at its end (KiB).
    pub rss_kib: u64,
    /// System-allocator calls during the minute (pool armed only).
    pub system_calls: Option<u64>,
    /// Pool bytes carved at its end (pool armed only).
    pub carved: Option<u64>,
    /// Derivative-checked limit violations during the minute.
    pub violations: u64,
}

/// What a soak saw.
#[derive(Clone, Debug, Default, Serialize)]
pub struct SoakReport {
    /// Simulated seconds.
    pub simulated_s: f64,
    /// Periods simulated (one control cycle each).
    pub periods: u64,
    /// Commands whose stamp was not exactly the end of their period.
    pub stamp_errors: u64,
    /// Derivative-checked limit violations.
    pub violations: u64,
    /// The first of them.
    pub first_violation: Option<String>,
    /// Task requests sent.
    pub tasks: u64,
    /// Per-minute samples.
    pub minutes: Vec<Minute>,
    /// Resident memory growth from the end of minute 1 to the end (KiB).
    pub rss_growth_kib: i64,
    /// Pool bytes carved from the end of minute 1 to the end (pool armed only).
    pub carved_growth: Option<i64>,
    /// System-allocator calls after minute 1, outside the minutes whose fault restarts
    /// something (pool armed only).
    pub steady_system_calls: Option<u64>,
    /// Resident-memory growth (KiB) summed over the steady minutes: after every fault
    /// has run once (its first run may take a path for the first time), outside the
    /// minutes whose fault restarts something (new nodes, ports and model buffers).
    pub steady_rss_growth_kib: i64,
    /// Pool bytes carved over the same minutes (pool armed only).
    pub steady_carved_growth: Option<i64>,
    /// Pool bytes carved in the restart minutes after the first of each kind; the live
    /// heap across restarts is flat (`tests/tests/restarts.rs`), so this is the pool's
    /// size classes refilled, not a leak.
    pub restart_carved_growth: Option<i64>,
}

/// Whether a minute's fault starts something anew (its allocations are start-up).
fn restarts(fault: Option<&str>) -> bool {
    fault.is_some_and(|f| f.starts_with("restart/") || f.starts_with("stop/"))
}

/// `value`'s growth summed over the minutes after `after` that `keep` selects.
fn growth(minutes: &[Minute], after: u64, keep: impl Fn(&Minute) -> bool, value: impl Fn(&Minute) -> i64) -> i64 {
    minutes.windows(2).filter(|w| w[1].minute > after && keep(&w[1])).map(|w| value(&w[1]) - value(&w[0])).sum()
}

fn rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| s.split_whitespace().nth(1).and_then(|p| p.parse::<u64>().ok()))
        .map_or(0, |pages| pages * 4)
}

/// The faults the soak cycles through, one a minute (the campaign's, less those that
/// need a broken artifact or an unreachable target).
type Fault = (&'static str, bool, crate::faults::Inject);

/// The counters kept across minutes.
#[derive(Default)]
struct Tally {
    calls_before: Option<u64>,
    steady_calls: u64,
    violations_before: u64,
    fault_this_minute: Option<String>,
}

/// Runs the soak on the scenes of streams `stream`, `stream + 10`, ... (one a window);
/// `pool` is the process's armed pool allocator, if any.
pub fn run_soak(
    minutes: f64,
    stream: u64,
    model: &Path,
    out: &Path,
    prefix: &str,
    pool: Option<&dyn PoolHealth>,
) -> Result<SoakReport, SimError> {
    std::fs::create_dir_all(out).map_err(|source| SimError::Io { path: out.into(), source })?;
    let config = lockstep_config(prefix);
    let arm = config.arm().map_err(SimError::Config)?;
    let inject = Arc::new(FaultInjection::new());
    let runtime = RuntimeThread::start_with(&config, crate::robot_model::load_model(model)?, inject.clone())?;
    let first = trial_setup(&arm, RobotTask::On, stream, 0)?;
    let mut hil = Hil::new(&config, first.scene.clone(), first.q0)?;
    hil.stop_on_violation = false;
    hil.reply_timeout = Duration::from_millis(500);
    let mut rig = Rig { config: config.clone(), hil, runtime: Some(runtime), inject, model: model.into() };
    let total = (minutes * 60_000.0).round() as u64;
    let faults: Vec<Fault> = FAULTS
        .iter()
        .copied()
        .filter(|(n, _, _)| !matches!(*n, "artifact/corrupt" | "ik/target-out-of-reach"))
        .collect();
    let mut report = SoakReport::default();
    let bar = logging::progress(total / 1000, "simulated seconds");
    let mut tally = Tally { calls_before: pool.map(|p| p.system_calls()), ..Tally::default() };
    let soak = Soak { faults: &faults, pool, bar: &bar };
    let mut window = 0u64;
    while rig.hil.tick < total {
        // A new task window: a fresh scene at rest, the task requested.
        let tasks = RobotTask::ALL;
        let task = tasks[(window % tasks.len() as u64) as usize];
        let setup = (0..20)
            .find_map(|k| trial_setup(&arm, task, stream + 10 * window + k, 0).ok())
            .ok_or_else(|| SimError::Trial(format!("no reachable {task} trial near {}", stream + 10 * window)))?;
        rig.hil.frames_stopped = false;
        rig.hil.next_fault = None;
        rig.hil.close_stray_joint_publisher();
        rig.hil.reset_world(setup.scene.clone(), setup.q0)?;
        rig.hil.held = Some(setup.target);
        let end = (rig.hil.tick + WINDOW).min(total);
        soak.window(&mut rig, &mut report, &mut tally, &setup.instruction, end)?;
        window += 1;
    }
    bar.finish_and_clear();
    if let Some(mut rt) = rig.runtime.take() {
        rt.request_stop();
        crate::faults::step_until_silent(&mut rig.hil)?;
        let _ = rt.join();
    }
    report.close(&rig, pool, tally.steady_calls, faults.len() as u64);
    let path = out.join("soak.json");
    let json = serde_json::to_string_pretty(&report).map_err(SimError::Json)?;
    std::fs::write(&path, json).map_err(|source| SimError::Io { path: path.clone(), source })?;
    Ok(report)
}

/// What every window of one soak shares.
struct Soak<'a> {
    faults: &'a [Fault],
    pool: Option<&'a dyn PoolHealth>,
    bar: &'a indicatif::ProgressBar,
}

impl Soak<'_> {
    /// One task window up to period `end`: a fault at each minute's start, a sample at
    /// each minute's end, the task requested 150 ms in, every command's stamp checked.
    fn window(
        &self,
        rig: &mut Rig,
        report: &mut SoakReport,
        tally: &mut Tally,
        instruction: &str,
        end: u64,
    ) -> Result<(), SimError> {
        let start_tick = rig.hil.tick;
        let mut requested = false;
        while rig.hil.tick < end {
            let t = rig.hil.tick;
            if t.is_multiple_of(60_000) && t > 0 && tally.fault_this_minute.is_none() {
                let (name, _, inject) = self.faults[(t / 60_000 - 1) as usize % self.faults.len()];
                tally.fault_this_minute = Some(name.to_string());
                inject(rig).map_err(SimError::Hil)?;
                if rig.runtime.is_none() {
                    // A stop ends the runtime: start the next one, as an operator would.
                    restart(rig)?;
                }
                continue;
            }
            if t % 60_000 == 59_999 {
                let f = tally.fault_this_minute.take();
                let counters = (&mut tally.calls_before, &mut tally.steady_calls, &mut tally.violations_before);
                minute_sample(report, rig, self.pool, counters, f);
            }
            if !requested && t >= start_tick + 150 {
                rig.hil.request(instruction)?;
                report.tasks += 1;
                requested = true;
            }
            match rig.hil.step() {
                Ok(cmd) => {
                    if cmd.stamp.timestamp_ns != (rig.hil.tick + 1) * 1_000_000 {
                        report.stamp_errors += 1;
                    }
                }
                Err(HilError::RuntimeSilent { .. }) => restart(rig)?,
                Err(e) => return Err(e.into()),
            }
            if rig.hil.tick.is_multiple_of(1000) {
                self.bar.set_position(rig.hil.tick / 1000);
            }
        }
        Ok(())
    }
}

impl SoakReport {
    /// The whole run's figures, from the rig at its end and the minutes sampled;
    /// `cycle` is the number of faults (each has run once after that many minutes).
    fn close(&mut self, rig: &Rig, pool: Option<&dyn PoolHealth>, steady_calls: u64, cycle: u64) {
        self.simulated_s = rig.hil.tick as f64 * 1e-3;
        self.periods = rig.hil.tick;
        self.violations = rig.hil.violations;
        self.first_violation = rig.hil.first_violation.clone();
        if let (Some(m1), Some(last)) = (self.minutes.get(1), self.minutes.last()) {
            self.rss_growth_kib = last.rss_kib as i64 - m1.rss_kib as i64;
            self.carved_growth = m1.carved.zip(last.carved).map(|(a, b)| b as i64 - a as i64);
        }
        self.steady_system_calls = pool.map(|_| steady_calls);
        let steady = |m: &Minute| !restarts(m.fault.as_deref());
        let carved = |m: &Minute| m.carved.unwrap_or(0) as i64;
        self.steady_rss_growth_kib = growth(&self.minutes, cycle, steady, |m| m.rss_kib as i64);
        self.steady_carved_growth = pool.map(|_| growth(&self.minutes, cycle, steady, carved));
        self.restart_carved_growth = pool.map(|_| growth(&self.minutes, cycle, |m| !steady(m), carved));
    }
}

/// A runtime that ended (a stop fault) or went silent: a new one, reconnected.
fn restart(rig: &mut Rig) -> Result<(), SimError> {
    if let Some(mut rt) = rig.runtime.take() {
        rt.request_stop();
        let _ = rt.join();
    }
    let model = crate::robot_model::load_model(&rig.model)?;
    rig.runtime = Some(RuntimeThread::start_with(&rig.config, model, rig.inject.clone())?);
    rig.hil.reconnect(50, Duration::from_millis(100))?;
    Ok(())
}

fn minute_sample(
    report: &mut SoakReport,
    rig: &mut Rig,
    pool: Option<&dyn PoolHealth>,
    (calls_before, steady_calls, violations_before): (&mut Option<u64>, &mut u64, &mut u64),
    fault: Option<String>,
) {
    let minute = rig.hil.tick / 60_000;
    if report.minutes.iter().any(|m| m.minute == minute) {
        return;
    }
    let calls = pool.map(|p| p.system_calls());
    let during = calls.zip(*calls_before).map(|(c, b)| c.saturating_sub(b));
    *calls_before = calls;
    if minute >= 1 && !restarts(fault.as_deref()) {
        *steady_calls += during.unwrap_or(0);
    }
    report.minutes.push(Minute {
        minute,
        fault,
        rss_kib: rss_kib(),
        system_calls: during,
        carved: pool.map(|p| p.carved() as u64),
        violations: rig.hil.violations - *violations_before,
    });
    *violations_before = rig.hil.violations;
}
