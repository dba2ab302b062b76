//! A trial of a robot task and what a set of them says: per task, success on the first
//! attempt and after retries, and how often the runtime's own judgement after a release
//! agreed with the ground truth. The loop that runs them is [`crate::closed_loop`].

use shared::dataset::RobotTask;

/// One trial's outcome.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Trial {
    /// Task key.
    pub task: RobotTask,
    /// Random stream of the scene.
    pub stream: u64,
    /// The regressed goal pose (in-process runs; over IPC the runtime keeps it).
    pub goal: Option<[f32; 6]>,
    /// How the control cycle ended.
    pub control: String,
    /// Simulated seconds the arm moved.
    pub seconds: f64,
    /// Commands checked against the limits (all passed, or the trial failed).
    pub commands: u64,
    /// The relation held at the end (the labeller on the simulated world).
    pub success: bool,
    /// It held after the first release.
    pub first_try: bool,
    /// After each release, whether it held (the ground truth the runtime's judgement
    /// is scored against).
    pub truth_after_release: Vec<bool>,
    /// Attempts the runtime made (1 + regrasps).
    pub attempts: u8,
    /// The runtime's last word on the task (`holds`, `failed`, `aborted`, ...).
    pub outcome: String,
    /// What the runtime judged from its own view: Some(true) holds, Some(false) failed,
    /// None when it did not judge (aborted, timed out).
    pub self_judged: Option<bool>,
    /// Why it failed, if it did.
    pub failure: Option<String>,
}

impl Trial {
    /// A trial of `task` on stream `stream` that has not run yet.
    pub fn new(task: RobotTask, stream: u64) -> Trial {
        Trial {
            task,
            stream,
            goal: None,
            control: String::new(),
            seconds: 0.0,
            commands: 0,
            success: false,
            first_try: false,
            truth_after_release: Vec::new(),
            attempts: 0,
            outcome: String::new(),
            self_judged: None,
            failure: None,
        }
    }
}

/// Per task: success on the first attempt and after retries, and mean attempts.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TaskRates {
    /// Task key.
    pub task: RobotTask,
    /// Trials.
    pub trials: usize,
    /// The relation held after the first release.
    pub first_try: f64,
    /// The relation held at the end (after any retries).
    pub after_retries: f64,
    /// Mean attempts per trial.
    pub mean_attempts: f64,
}

/// What a set of trials says: the rates per task and how often the runtime's own
/// judgement after a release agreed with the ground truth.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RepeatSummary {
    /// Per task, in [`RobotTask::ALL`] order.
    pub tasks: Vec<TaskRates>,
    /// Releases the runtime judged (a retry means it judged "does not hold").
    pub judgements: usize,
    /// Of those, the ones the labeller agreed with.
    pub agreed: usize,
}

impl RepeatSummary {
    /// The summary of `trials`.
    pub fn of(trials: &[Trial]) -> RepeatSummary {
        let rate =
            |v: &[&Trial], f: &dyn Fn(&Trial) -> f64| v.iter().map(|t| f(t)).sum::<f64>() / v.len().max(1) as f64;
        let tasks = RobotTask::ALL
            .iter()
            .map(|&task| {
                let v: Vec<&Trial> = trials.iter().filter(|t| t.task == task).collect();
                TaskRates {
                    task,
                    trials: v.len(),
                    first_try: rate(&v, &|t| f64::from(u8::from(t.first_try))),
                    after_retries: rate(&v, &|t| f64::from(u8::from(t.success))),
                    mean_attempts: rate(&v, &|t| f64::from(t.attempts)),
                }
            })
            .collect();
        let (mut judgements, mut agreed) = (0, 0);
        for t in trials {
            let n = t.truth_after_release.len();
            for (k, &truth) in t.truth_after_release.iter().enumerate() {
                // Every release but the last was judged "does not hold" (it retried).
                let judged = if k + 1 < n { Some(false) } else { t.self_judged };
                if let Some(j) = judged {
                    judgements += 1;
                    agreed += usize::from(j == truth);
                }
            }
        }
        RepeatSummary { tasks, judgements, agreed }
    }

    /// The share of judgements the ground truth agrees with.
    pub fn agreement(&self) -> f64 {
        self.agreed as f64 / self.judgements.max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(task: RobotTask, truths: &[bool], judged: Option<bool>) -> Trial {
        Trial {
            success: truths.last().copied().unwrap_or(false),
            first_try: truths.first().copied().unwrap_or(false),
            truth_after_release: truths.to_vec(),
            attempts: truths.len() as u8,
            self_judged: judged,
            ..Trial::new(task, 0)
        }
    }

    #[test]
    fn rates_and_agreement_count_every_release() {
        let trials = [
            trial(RobotTask::On, &[true], Some(true)),
            // Missed, retried (judged right), then held.
            trial(RobotTask::On, &[false, true], Some(true)),
            // Held at once but judged failed: a wrong retry, then right.
            trial(RobotTask::In, &[true, true], Some(true)),
        ];
        let s = RepeatSummary::of(&trials);
        let on = &s.tasks[0];
        assert_eq!((on.trials, on.first_try, on.after_retries, on.mean_attempts), (2, 0.5, 1.0, 1.5));
        assert_eq!(s.tasks[2].first_try, 1.0);
        assert_eq!((s.judgements, s.agreed), (5, 4));
        assert_eq!(s.tasks[1].trials, 0);
    }
}
