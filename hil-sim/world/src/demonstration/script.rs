//! Scripted motion: a demonstration is an initial scene and a list of steps (hold, or
//! move one object along a line, an arc through a high point, or a turn), played out
//! frame by frame with a timing law (minimum jerk, or constant speed as the authors'
//! chained generator moves objects) and optional hand-like noise.

use crate::geometry::random::Rng;
use crate::geometry::scene::Scene;
use crate::sensing::camera::V3;

/// How an object moves in one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Motion {
    /// Straight to a centre.
    Line(V3),
    /// To a centre over a quadratic Bezier whose control point is `lift` above the
    /// higher end (docs/method.md section 4: arc moves for on and in).
    Arc(V3, f32),
    /// To a centre while turning a cup's opening to a direction.
    Turn(V3, V3),
}

impl Motion {
    /// The centre at path fraction `s` (0 at `start`, 1 at the end).
    pub(crate) fn point(&self, start: V3, s: f32) -> V3 {
        match *self {
            Motion::Line(to) | Motion::Turn(to, _) => start + (to - start) * s,
            Motion::Arc(to, lift) => {
                let top = start.z.max(to.z) + lift;
                let c = V3::new((start.x + to.x) / 2.0, (start.y + to.y) / 2.0, top);
                start * (1.0 - s) * (1.0 - s) + c * 2.0 * s * (1.0 - s) + to * s * s
            }
        }
    }

    /// Where the motion ends.
    pub(crate) fn end(&self) -> V3 {
        match *self {
            Motion::Line(to) | Motion::Arc(to, _) | Motion::Turn(to, _) => to,
        }
    }
}

/// How a move's progress runs over its frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Timing {
    /// [`min_jerk`]: a hand's reach, slow at both ends.
    MinJerk,
    /// The same distance every frame.
    Constant,
}

impl Timing {
    /// The fraction of the path covered at fraction `t` of the move's time.
    fn progress(self, t: f32) -> f32 {
        match self {
            Timing::MinJerk => min_jerk(t),
            Timing::Constant => t.clamp(0.0, 1.0),
        }
    }
}

/// One step of a script.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Step {
    /// Nothing moves for this many frames.
    Hold(usize),
    /// Object (index into the scene's objects) moves over this many frames.
    Move(usize, Motion, usize, Timing),
}

/// Minimum-jerk timing: 0 -> 1 with zero velocity and acceleration at both ends.
pub(crate) fn min_jerk(t: f32) -> f32 {
    let t = t.clamp(0.0, 1.0);
    t * t * t * (10.0 - 15.0 * t + 6.0 * t * t)
}

/// The scenes of a script, one per frame: the initial scene, then every step's frames.
/// `noise` is the standard deviation of hand tremor added to a moving object (0 for
/// none); it fades in and out with the motion so start and end poses are exact.
pub(crate) fn play(initial: &Scene, steps: &[Step], noise: f32, rng: &mut Rng) -> Vec<Scene> {
    let mut frames = vec![initial.clone()];
    let mut current = initial.clone();
    for step in steps {
        match *step {
            Step::Hold(n) => {
                for _ in 0..n {
                    frames.push(current.clone());
                }
            }
            Step::Move(k, motion, n, timing) => {
                let start = V3::from(current.objects[k].centre);
                let start_facing = V3::from(current.objects[k].facing);
                for f in 1..=n {
                    let tau = f as f32 / n as f32;
                    let s = timing.progress(tau);
                    let o = &mut current.objects[k];
                    let mut p = motion.point(start, s);
                    if let Motion::Turn(_, facing) = motion {
                        let a = (start_facing * (1.0 - s) + facing * s).normalize();
                        o.facing = [a.x, a.y, a.z];
                    }
                    if noise > 0.0 && f < n {
                        let fade = (std::f32::consts::PI * tau).sin();
                        p += V3::new(rng.normal(), rng.normal(), rng.normal()) * (noise * fade);
                    }
                    o.centre = [p.x, p.y, p.z];
                    frames.push(current.clone());
                }
            }
        }
    }
    frames
}

/// Bit k set when object k's pose differs between two consecutive scenes.
pub(crate) fn moving_mask(a: &Scene, b: &Scene) -> u8 {
    let mut mask = 0u8;
    for (k, (x, y)) in a.objects.iter().zip(&b.objects).enumerate() {
        if x.centre != y.centre || x.facing != y.facing || x.yaw != y.yaw {
            mask |= 1 << k;
        }
    }
    mask
}
