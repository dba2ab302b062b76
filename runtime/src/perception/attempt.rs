//! A task request's attempts (ours, beyond the paper): place the held target at the
//! regressed goal, open the gripper, take the arm out of the camera's view (where the
//! budget says so), look, and judge with the same model and K whether
//! the requested relation now holds; if not, and while the budget lasts, go back to the
//! target where the camera now shows it, close the gripper, regress the goal again from
//! this view and place again.
//!
//! Pure state: the perception side feeds it once per accepted frame with what the
//! control side reported (the goal reached and at rest, or dropped by a fault) and what
//! the explanation says of the task's pair, and carries out the [`Action`] it returns.

use shared::Relation;
use shared::messages::TaskOutcome;

/// The retry budget and the waits, in camera frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// Attempts per task request, the first included (>= 1; 1: never retry).
    pub max_attempts: u8,
    /// Frames after a release before the relation is judged (the dropped object settles
    /// and its symbol commits: at least the dwell).
    pub settle_frames: u16,
    /// Frames after closing the gripper before the goal is regressed again (the camera
    /// shows the target in the hand); also the frames the opened gripper waits before
    /// the arm leaves.
    pub grasp_frames: u16,
    /// Whether the arm leaves the camera's view after a release, before judging (the
    /// gripper and forearm otherwise hide the placed object and its referent).
    pub clear: bool,
}

impl Budget {
    /// Three attempts; 10 frames to settle and 3 to grasp (0.33 s and 0.1 s at the
    /// closed loop's 30 frames/s); the arm clears the view before judging.
    pub const DEFAULT: Budget = Budget { max_attempts: 3, settle_frames: 10, grasp_frames: 3, clear: true };
}

/// What the task is waiting for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Moving the held target to the goal (control's goal `goal`).
    Placing {
        /// The link's goal sequence of the placing goal.
        goal: u64,
    },
    /// Released; frames seen since, before the arm leaves.
    Opening(u16),
    /// Moving the open gripper out of the camera's view (control's goal `goal`).
    Clearing {
        /// The link's goal sequence of the clear-view goal.
        goal: u64,
    },
    /// Released (and the view cleared); frames seen since, and how many of them
    /// decided the relation.
    Settling(u16, u16),
    /// Moving the open gripper to the target where it lies (control's goal `goal`).
    Regrasping {
        /// The link's goal sequence of the regrasp goal.
        goal: u64,
    },
    /// Gripper closed on the target; frames seen since.
    Grasping(u16),
    /// Waiting for the caller to report the goal it was asked for ([`Attempts::moving`]).
    Sending {
        /// Which goal.
        next: Next,
    },
}

/// The goal a [`Phase::Sending`] waits to hear went out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Next {
    /// To the target where it lies, gripper open.
    Regrasp,
    /// The placing goal.
    Place,
    /// Out of the camera's view.
    Clear,
}

/// What the caller must do after a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Nothing new.
    Wait,
    /// Open the gripper.
    Release,
    /// Send the arm to hold the target where it lies now, gripper open, and report the
    /// goal's sequence with [`Attempts::moving`].
    Regrasp,
    /// Close the gripper.
    Grasp,
    /// Regress the goal from this frame and send it; report with [`Attempts::moving`].
    Place,
    /// Send the open gripper to the clear-view pose; report with [`Attempts::moving`].
    Clear,
    /// The task has ended so.
    Done(TaskOutcome),
}

/// One task request in progress.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Task {
    /// The object moved.
    pub target: u8,
    /// The object it is placed against.
    pub referent: u8,
    /// The relation requested.
    pub relation: Relation,
    /// What it waits for.
    pub phase: Phase,
}

/// The last task request's attempts and outcome.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Attempts {
    budget: Budget,
    task: Option<Task>,
    outcome: TaskOutcome,
    attempts: u8,
}

impl Attempts {
    /// No task yet.
    pub fn new(budget: Budget) -> Attempts {
        Attempts { budget, task: None, outcome: TaskOutcome::None, attempts: 0 }
    }

    /// A new request, whose first goal went out as sequence `goal` (a running one is
    /// replaced: the newest request is what the user wants).
    pub fn start(&mut self, target: u8, referent: u8, relation: Relation, goal: u64) {
        self.task = Some(Task { target, referent, relation, phase: Phase::Placing { goal } });
        self.outcome = TaskOutcome::Running;
        self.attempts = 1;
    }

    /// The task in progress.
    pub fn task(&self) -> Option<&Task> {
        self.task.as_ref()
    }

    /// The last request's outcome.
    pub fn outcome(&self) -> TaskOutcome {
        self.outcome
    }

    /// Attempts made at the last request.
    pub fn attempts(&self) -> u8 {
        self.attempts
    }

    /// The goal asked for by [`Action::Regrasp`], [`Action::Place`] or [`Action::Clear`]
    /// went out as `goal`.
    pub fn moving(&mut self, goal: u64) {
        if let Some(t) = &mut self.task
            && let Phase::Sending { next } = t.phase
        {
            t.phase = match next {
                Next::Regrasp => Phase::Regrasping { goal },
                Next::Place => Phase::Placing { goal },
                Next::Clear => Phase::Clearing { goal },
            };
        }
    }

    /// Ends the task (a goal could not be regressed, a fault): the outcome stays.
    pub fn end(&mut self, outcome: TaskOutcome) -> Action {
        self.task = None;
        self.outcome = outcome;
        Action::Done(outcome)
    }

    /// One accepted frame. `reached`: the sequence of the last goal the arm reached and
    /// rests at; `dropped`: of the last goal a fault dropped; `holds`: whether K decides
    /// the requested relation for the task's pair in this frame.
    pub fn on_frame(&mut self, reached: u64, dropped: u64, holds: bool) -> Action {
        let Some(t) = &mut self.task else { return Action::Wait };
        let b = self.budget;
        match t.phase {
            Phase::Placing { goal } | Phase::Regrasping { goal } | Phase::Clearing { goal } if dropped == goal => {
                self.end(TaskOutcome::Aborted)
            }
            Phase::Placing { goal } if reached == goal => {
                t.phase = if b.clear { Phase::Opening(0) } else { Phase::Settling(0, 0) };
                Action::Release
            }
            Phase::Opening(n) if n + 1 >= b.grasp_frames => {
                t.phase = Phase::Sending { next: Next::Clear };
                Action::Clear
            }
            Phase::Opening(n) => {
                t.phase = Phase::Opening(n + 1);
                Action::Wait
            }
            Phase::Clearing { goal } if reached == goal => {
                t.phase = Phase::Settling(0, 0);
                Action::Wait
            }
            Phase::Regrasping { goal } if reached == goal => {
                t.phase = Phase::Grasping(0);
                Action::Grasp
            }
            Phase::Settling(n, yes) if n + 1 >= b.settle_frames => {
                // The relation holds when most frames of the window decided it (one
                // frame's noise, or a label committed before the drop, decides nothing).
                let yes = yes + u16::from(holds);
                if 2 * yes > b.settle_frames {
                    self.end(TaskOutcome::Holds)
                } else if self.attempts >= b.max_attempts {
                    self.end(TaskOutcome::Failed)
                } else {
                    self.attempts += 1;
                    t.phase = Phase::Sending { next: Next::Regrasp };
                    Action::Regrasp
                }
            }
            Phase::Settling(n, yes) => {
                t.phase = Phase::Settling(n + 1, yes + u16::from(holds));
                Action::Wait
            }
            Phase::Grasping(n) if n + 1 >= b.grasp_frames => {
                t.phase = Phase::Sending { next: Next::Place };
                Action::Place
            }
            Phase::Grasping(n) => {
                t.phase = Phase::Grasping(n + 1);
                Action::Wait
            }
            Phase::Placing { .. } | Phase::Regrasping { .. } | Phase::Clearing { .. } | Phase::Sending { .. } => {
                Action::Wait
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const B: Budget = Budget { max_attempts: 2, settle_frames: 3, grasp_frames: 2, clear: false };

    #[test]
    fn with_clearing_the_arm_leaves_the_view_before_the_relation_is_judged() {
        let mut a = Attempts::new(Budget { clear: true, ..B });
        a.start(1, 2, Relation::On, 7);
        assert_eq!(until(&mut a, 7, 0, true), (Action::Release, 1));
        assert_eq!(until(&mut a, 7, 0, true), (Action::Clear, B.grasp_frames as usize), "the fingers open first");
        assert_eq!(a.on_frame(7, 0, true), Action::Wait, "nothing is judged while the clear goal is not sent");
        a.moving(8);
        assert_eq!(a.task().unwrap().phase, Phase::Clearing { goal: 8 });
        for _ in 0..10 {
            assert_eq!(a.on_frame(7, 0, true), Action::Wait, "nor while the arm is on its way");
        }
        assert_eq!(a.on_frame(8, 0, false), Action::Wait);
        assert_eq!(a.task().unwrap().phase, Phase::Settling(0, 0), "judged from the cleared view only");
        assert_eq!(until(&mut a, 8, 0, true), (Action::Done(TaskOutcome::Holds), B.settle_frames as usize));
        // A fault on the way out aborts.
        a.start(1, 2, Relation::On, 9);
        until(&mut a, 9, 0, true);
        until(&mut a, 9, 0, true);
        a.moving(10);
        assert_eq!(a.on_frame(9, 10, true), Action::Done(TaskOutcome::Aborted));
    }

    /// Frames until an action other than `Wait`.
    fn until(a: &mut Attempts, reached: u64, dropped: u64, holds: bool) -> (Action, usize) {
        for n in 1..100 {
            let act = a.on_frame(reached, dropped, holds);
            if act != Action::Wait {
                return (act, n);
            }
        }
        panic!("no action in 100 frames");
    }

    #[test]
    fn a_relation_that_holds_after_the_first_release_ends_the_task() {
        let mut a = Attempts::new(B);
        a.start(1, 2, Relation::On, 7);
        assert_eq!(a.on_frame(6, 0, false), Action::Wait, "an older goal's arrival is not this one's");
        assert_eq!(until(&mut a, 7, 0, false), (Action::Release, 1));
        assert_eq!(until(&mut a, 7, 0, true), (Action::Done(TaskOutcome::Holds), B.settle_frames as usize));
        assert_eq!((a.outcome(), a.attempts(), a.task()), (TaskOutcome::Holds, 1, None));
        assert_eq!(a.on_frame(7, 0, true), Action::Wait);
    }

    #[test]
    fn a_miss_regrasps_and_places_again_until_the_budget_is_spent() {
        let mut a = Attempts::new(B);
        a.start(1, 2, Relation::On, 1);
        assert_eq!(until(&mut a, 1, 0, false).0, Action::Release);
        assert_eq!(until(&mut a, 1, 0, false), (Action::Regrasp, B.settle_frames as usize));
        assert_eq!(a.attempts(), 2);
        assert_eq!(a.on_frame(1, 0, false), Action::Wait, "no second verdict while the goal is not sent");
        a.moving(2);
        assert_eq!(a.task().unwrap().phase, Phase::Regrasping { goal: 2 });
        assert_eq!(until(&mut a, 2, 0, false), (Action::Grasp, 1));
        assert_eq!(until(&mut a, 2, 0, false), (Action::Place, B.grasp_frames as usize));
        a.moving(3);
        assert_eq!(a.task().unwrap().phase, Phase::Placing { goal: 3 });
        assert_eq!(until(&mut a, 3, 0, false).0, Action::Release);
        // The second miss spends the budget of two.
        assert_eq!(until(&mut a, 3, 0, false).0, Action::Done(TaskOutcome::Failed));
        assert_eq!((a.outcome(), a.attempts()), (TaskOutcome::Failed, 2));
    }

    #[test]
    fn a_dropped_goal_aborts_and_a_new_request_replaces_the_old() {
        let mut a = Attempts::new(B);
        a.start(1, 2, Relation::In, 4);
        assert_eq!(a.on_frame(0, 4, false), Action::Done(TaskOutcome::Aborted));
        a.start(1, 2, Relation::In, 5);
        assert_eq!((a.outcome(), a.attempts()), (TaskOutcome::Running, 1));
        a.start(2, 1, Relation::Facing, 6);
        assert_eq!(a.task().unwrap().relation, Relation::Facing);
        assert_eq!(until(&mut a, 6, 4, false).0, Action::Release, "the old goal's fault is not this goal's");
    }

    #[test]
    fn the_relation_must_be_decided_in_most_frames_of_the_window() {
        let mut a = Attempts::new(Budget { max_attempts: 1, settle_frames: 4, grasp_frames: 1, clear: false });
        a.start(1, 2, Relation::On, 1);
        assert_eq!(a.on_frame(1, 0, true), Action::Release);
        // Decided in 2 of 4 frames: not most.
        let acts: Vec<Action> = [true, false, true, false].iter().map(|&h| a.on_frame(1, 0, h)).collect();
        assert_eq!(acts.last(), Some(&Action::Done(TaskOutcome::Failed)));
        a.start(1, 2, Relation::On, 2);
        a.on_frame(2, 0, true);
        let acts: Vec<Action> = [true, false, true, true].iter().map(|&h| a.on_frame(2, 0, h)).collect();
        assert_eq!(acts.last(), Some(&Action::Done(TaskOutcome::Holds)));
    }

    #[test]
    fn one_attempt_never_retries() {
        let mut a = Attempts::new(Budget { max_attempts: 1, ..B });
        a.start(1, 2, Relation::On, 1);
        until(&mut a, 1, 0, false);
        assert_eq!(until(&mut a, 1, 0, false).0, Action::Done(TaskOutcome::Failed));
    }
}
