//! The runtime's TOML configuration: every key has a default (so an empty file, or none,
//! is a valid configuration) and unknown keys are refused, so a misspelt key is an
//! error naming it rather than a silently ignored setting. `runtime --print-config`
//! writes the defaults; `docs/closed-loop.md` documents each key.

use shared::messages::JOINTS;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// Which clock paces the cycles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum ClockMode {
    /// The simulator's clock: one control cycle per joint state received, perception on
    /// each frame received, time read from the messages' stamps. Deterministic.
    Lockstep,
    /// The wall clock: the control cycle at `rates.control_hz` on its own thread, the
    /// perception cycle on the camera's frames on another.
    RealTime,
}

/// The whole configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// The trained model.
    pub model: ModelConfig,
    /// The arm.
    pub robot: RobotConfig,
    /// Pacing: "lockstep" (the simulator's clock, one control cycle per joint state) or
    /// "real-time" (the wall clock).
    pub clock: ClockMode,
    /// Cycle rates.
    pub rates: Rates,
    /// Motion limits and tolerances.
    pub limits: Limits,
    /// Watchdogs.
    pub timeouts: Timeouts,
    /// iceoryx2 service names.
    pub services: Services,
    /// Real-time hygiene.
    pub realtime: Realtime,
    /// `[explain]`: the explanation rule.
    pub explain: Explain,
    /// `[repeat]`: a task's attempts.
    pub repeat: Repeat,
    /// `[perception]`: where the objects come from.
    pub perception: PerceptionConfig,
}

/// Where the perception cycle's objects come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum PerceptionSource {
    /// The runtime's own segmenter and tracker on the frame's colour and depth, the
    /// objects named by the model's heads (what a real camera allows).
    Segmenter,
    /// The masks and labels an external segmenter sends in the frame's instance image
    /// and object table.
    Given,
}

/// `[perception]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerceptionConfig {
    /// `"segmenter"` or `"given"`.
    pub source: PerceptionSource,
}

impl Default for PerceptionConfig {
    /// `"segmenter"`: a real camera sends colour, depth and intrinsics, nothing else, so
    /// by default the runtime reads nothing more (`"given"` is for an external segmenter
    /// node; `hil-sim demo` runs both sources and reports them side by side).
    fn default() -> Self {
        PerceptionConfig { source: PerceptionSource::Segmenter }
    }
}

impl PerceptionSource {
    /// The configuration word (the name of the cycle's source it sets).
    pub fn word(&self) -> &'static str {
        PerceptionConfig { source: *self }.source().name()
    }
}

impl PerceptionConfig {
    /// The cycle's source (the robot's camera: lengths in metres).
    pub fn source(&self) -> runtime_core::Source {
        match self.source {
            PerceptionSource::Segmenter => runtime_core::Source::ROBOT,
            PerceptionSource::Given => runtime_core::Source::Given,
        }
    }
}

/// `[repeat]`: how a task request judges itself and retries (`runtime::attempt`), in
/// camera frames.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Repeat {
    /// Attempts per request, the first included (1: never retry).
    pub max_attempts: u8,
    /// Frames after a release before the relation is judged (>= explain.dwell_frames).
    pub settle_frames: u16,
    /// Frames after a regrasp before the goal is regressed again (>= 1).
    pub grasp_frames: u16,
    /// Whether the arm leaves the camera's view after a release, before judging.
    pub clear_view: bool,
    /// Where it goes: the tool pose x, y, z (m, base frame), roll, pitch, yaw (rad).
    /// The default, beside and above the right edge of the table, shows no pixel of
    /// the arm to the head camera (`the_clear_view_pose_is_out_of_the_cameras_view`).
    pub clear_view_pose: [f64; 6],
}

impl Default for Repeat {
    fn default() -> Self {
        let b = crate::perception::attempt::Budget::DEFAULT;
        Repeat {
            max_attempts: b.max_attempts,
            settle_frames: b.settle_frames,
            grasp_frames: b.grasp_frames,
            clear_view: b.clear,
            clear_view_pose: [0.25, -0.55, 1.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0],
        }
    }
}

impl Repeat {
    /// The budget these keys set.
    pub fn budget(&self) -> crate::perception::attempt::Budget {
        crate::perception::attempt::Budget {
            max_attempts: self.max_attempts,
            settle_frames: self.settle_frames,
            grasp_frames: self.grasp_frames,
            clear: self.clear_view,
        }
    }

    /// The clear-view pose as an isometry.
    pub fn clear_view_isometry(&self) -> nalgebra::Isometry3<f64> {
        let p = self.clear_view_pose;
        nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(p[0], p[1], p[2]),
            nalgebra::UnitQuaternion::from_euler_angles(p[3], p[4], p[5]),
        )
    }
}

/// `[model]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelConfig {
    /// The model artifact (`.xnr`, made by `trainer train` + `train-pose`). Relative
    /// paths are taken from the configuration file's folder.
    pub artifact: PathBuf,
    /// The kernels' instruction set: `auto` (the best f32 set this processor has) or
    /// one by name (`portable`, `avx2`, `avx512`, `avx512-bf16`). `avx512-bf16` runs the
    /// convolutions in bf16; it is never chosen by `auto` (docs/runtime.md: its `c`
    /// is 2.6e-2 to 3.9e-2 off f32 and a demonstration's plan changes).
    pub isa: String,
}

impl ModelConfig {
    /// The instruction set `isa` names, if this processor has it.
    pub fn isa(&self) -> Result<runtime_core::Isa, ConfigError> {
        if self.isa == "auto" {
            return Ok(runtime_core::Isa::detect());
        }
        match runtime_core::Isa::named(&self.isa) {
            Some(isa) if isa.available() => Ok(isa),
            Some(_) => Err(ConfigError::Invalid("model.isa", format!("this processor has no {}", self.isa))),
            None => Err(ConfigError::Invalid(
                "model.isa",
                format!("`{}` is not auto or one of {}", self.isa, runtime_core::Isa::names()),
            )),
        }
    }
}

/// `[robot]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    /// A URDF file; empty means the project's own PR2 description (`kinematics::pr2`).
    pub description: PathBuf,
    /// Base link of the chain (poses are in this frame).
    pub base: String,
    /// Tool link.
    pub tip: String,
    /// Torso lift held fixed (m).
    pub torso: f64,
    /// The head camera's optical centre in the base frame (m), for locating objects
    /// from depth (a regrasp); the default is the simulator's head camera.
    pub camera_eye: [f64; 3],
    /// The point the head camera looks at, in the base frame (m); z is up.
    pub camera_target: [f64; 3],
}

impl RobotConfig {
    /// The head camera's pose.
    pub fn camera(&self) -> Result<runtime_core::CameraPose, ConfigError> {
        runtime_core::CameraPose::look_at(self.camera_eye, self.camera_target).ok_or_else(|| {
            ConfigError::Invalid(
                "robot.camera_target",
                format!(
                    "{:?} from robot.camera_eye {:?}: the camera must look at another point, not straight up or down",
                    self.camera_target, self.camera_eye
                ),
            )
        })
    }
}

/// `[rates]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Rates {
    /// The camera's rate (Hz): a perception cycle longer than its period is an overrun.
    pub perception_hz: f64,
    /// The control cycle's rate (Hz).
    pub control_hz: f64,
    /// How often the status is published (Hz).
    pub status_hz: f64,
}

/// `[limits]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Limits {
    /// Fraction of the URDF velocity limits Ruckig may use (0, 1].
    pub velocity_scale: f64,
    /// Acceleration limit per joint (rad/s^2).
    pub max_acceleration: f64,
    /// Jerk limit per joint (rad/s^3).
    pub max_jerk: f64,
    /// "Reached" within this distance of the goal (m).
    pub position_tolerance: f64,
    /// ... and this angle (rad).
    pub rotation_tolerance: f64,
    /// A goal that stops getting closer for this long (s) is unreachable: hold.
    pub stall_time: f64,
    /// How far (rad or m) a measured joint may be from its command before the command
    /// envelope brakes.
    pub following_error: f64,
}

/// `[explain]`: the explanation rule's parameters, in camera frames
/// (`runtime::Rules`; the defaults are for 10 frames/s demonstrations).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Explain {
    /// Consecutive frames a label must be decided to be committed (>= 1).
    pub dwell_frames: u8,
    /// Frames without a movement fire that close a moving segment (>= `dwell_frames`).
    pub close_frames: u8,
    /// Frames before a segment opens and after it closes that still belong to it.
    pub reach_frames: u8,
    /// The change of `c` between frames that extends a moving segment next to it.
    pub creep: f32,
    /// The weight of a frame's own `c` in the smoothed one, in (0, 1] (1: no smoothing).
    pub smoothing: f32,
}

impl Default for Explain {
    fn default() -> Self {
        let r = runtime_core::Rules::DEFAULT;
        Explain {
            dwell_frames: r.dwell,
            close_frames: r.close_after,
            reach_frames: r.reach,
            creep: r.creep,
            smoothing: r.smoothing,
        }
    }
}

impl Explain {
    /// The rule these keys set.
    pub fn rules(&self) -> runtime_core::Rules {
        runtime_core::Rules {
            dwell: self.dwell_frames,
            close_after: self.close_frames,
            reach: self.reach_frames,
            creep: self.creep,
            smoothing: self.smoothing,
        }
    }
}

/// The longest timeout accepted (ms): an hour.
pub const MAX_TIMEOUT_MS: u64 = 3_600_000;

/// `[timeouts]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Timeouts {
    /// No valid frame for this long (ms) while repeating: bring the arm to rest and hold
    /// until frames return; a new frame stream starts a new demonstration.
    pub frame_ms: u64,
    /// No valid joint state for this long (ms): hold; the next state re-synchronises.
    pub joint_state_ms: u64,
}

/// `[services]`: iceoryx2 service names, each under `prefix/`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Services {
    /// The iceoryx2 domain: the prefix of every file and shared-memory segment iceoryx2
    /// makes, so two robots, or a stray simulator, on one PC never see each other's
    /// services ("iox2_" is iceoryx2's own, which its tools use too).
    pub domain: String,
    /// iceoryx2's root folder for its service and node files (an absolute path; empty:
    /// iceoryx2's own, `/tmp/iceoryx2/`).
    pub root: String,
    /// Prepended to every name (several robots or tests side by side).
    pub prefix: String,
    /// In: camera frames (`CameraFrame<side, side>` of the model's side).
    pub camera: String,
    /// In: the arm's joint state.
    pub joint_state: String,
    /// In: task requests (instruction text).
    pub task: String,
    /// Out: joint commands.
    pub command: String,
    /// Out: the live explanation.
    pub explanation: String,
    /// Out: the runtime's status.
    pub status: String,
}

/// The longest iceoryx2 domain: it is the start of file names that iceoryx2 lengthens.
pub const MAX_DOMAIN: usize = 32;

impl Services {
    fn check_domain(&self) -> Result<(), ConfigError> {
        let d = &self.domain;
        let name_char = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.');
        if d.is_empty() || d.len() > MAX_DOMAIN || !d.chars().all(name_char) || d.starts_with('.') {
            return Err(ConfigError::Invalid(
                "services.domain",
                format!("{d:?} is not 1 to {MAX_DOMAIN} of A-Z a-z 0-9 _ - . (not starting with .)"),
            ));
        }
        let r = &self.root;
        if !r.is_empty() && (!r.starts_with('/') || r.len() > 200 || r.contains(['\0', '\n'])) {
            return Err(ConfigError::Invalid(
                "services.root",
                format!("{r:?} is not an absolute path of at most 200 bytes"),
            ));
        }
        Ok(())
    }
}

/// `[realtime]`: applied where the OS allows, a warning where not.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Realtime {
    /// `mlockall` the process (no page faults on the cycle).
    pub lock_memory: bool,
    /// SCHED_FIFO priority of the control thread, 1..=99; 0 leaves the normal scheduler.
    pub control_priority: i32,
    /// SCHED_FIFO priority of the perception thread; 0 leaves the normal scheduler.
    pub perception_priority: i32,
    /// CPU the control thread is pinned to; -1 leaves it free.
    pub control_cpu: i32,
    /// CPU the perception thread is pinned to; -1 leaves it free.
    pub perception_cpu: i32,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            model: ModelConfig::default(),
            robot: RobotConfig::default(),
            clock: ClockMode::RealTime,
            rates: Rates::default(),
            limits: Limits::default(),
            timeouts: Timeouts::default(),
            services: Services::default(),
            realtime: Realtime::default(),
            explain: Explain::default(),
            repeat: Repeat::default(),
            perception: PerceptionConfig::default(),
        }
    }
}

impl Default for ModelConfig {
    fn default() -> Self {
        ModelConfig { artifact: PathBuf::from("results/models/robot-full.xnr"), isa: "auto".into() }
    }
}

impl Default for RobotConfig {
    fn default() -> Self {
        RobotConfig {
            description: PathBuf::new(),
            base: kinematics::pr2::BASE.into(),
            tip: kinematics::pr2::TIP.into(),
            torso: kinematics::pr2::DEFAULT_TORSO,
            camera_eye: [0.05, -0.1, 1.45],
            camera_target: [0.58, -0.18, 0.72],
        }
    }
}

impl Default for Rates {
    fn default() -> Self {
        Rates { perception_hz: 30.0, control_hz: 1000.0, status_hz: 10.0 }
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            velocity_scale: 1.0,
            max_acceleration: 4.0,
            max_jerk: 40.0,
            position_tolerance: 2e-3,
            rotation_tolerance: 2e-2,
            stall_time: 0.5,
            following_error: 0.2,
        }
    }
}

impl Default for Timeouts {
    fn default() -> Self {
        Timeouts { frame_ms: 100, joint_state_ms: 20 }
    }
}

impl Default for Services {
    fn default() -> Self {
        Services {
            domain: "iox2_".into(),
            root: String::new(),
            prefix: "xnr".into(),
            camera: "camera/frames".into(),
            joint_state: "arm/joint-state".into(),
            task: "runtime/task".into(),
            command: "arm/command".into(),
            explanation: "runtime/explanation".into(),
            status: "runtime/status".into(),
        }
    }
}

impl Default for Realtime {
    fn default() -> Self {
        Realtime { lock_memory: true, control_priority: 0, perception_priority: 0, control_cpu: -1, perception_cpu: -1 }
    }
}

/// Why a configuration was refused.
#[derive(Debug)]
pub enum ConfigError {
    /// The file could not be read.
    Read(PathBuf, std::io::Error),
    /// Not TOML, an unknown key, or a value of the wrong type (toml's message names it).
    Parse(PathBuf, String),
    /// A value out of range.
    Invalid(&'static str, String),
    /// The robot description does not give the arm (`robot.description`, `robot.base`,
    /// `robot.tip`).
    Description(kinematics::ChainError),
}

impl std::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ConfigError::Read(p, e) => write!(f, "{}: {e}", p.display()),
            ConfigError::Parse(p, e) => write!(f, "{}: {e}", p.display()),
            ConfigError::Invalid(key, why) => write!(f, "configuration key `{key}`: {why}"),
            ConfigError::Description(e) => write!(f, "robot description: {e}"),
        }
    }
}

impl std::error::Error for ConfigError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ConfigError::Read(_, e) => Some(e),
            ConfigError::Description(e) => Some(e),
            _ => None,
        }
    }
}

impl Config {
    /// Parses `text` (from `origin`, for messages) and checks every value.
    pub fn parse(text: &str, origin: &Path) -> Result<Config, ConfigError> {
        let c: Config = toml::from_str(text).map_err(|e| ConfigError::Parse(origin.into(), e.to_string()))?;
        c.check()?;
        Ok(c)
    }

    /// Reads and checks a file; relative paths in it are made relative to its folder.
    pub fn load(path: &Path) -> Result<Config, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Read(path.into(), e))?;
        let mut c = Config::parse(&text, path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        if c.model.artifact.is_relative() {
            c.model.artifact = dir.join(&c.model.artifact);
        }
        if !c.robot.description.as_os_str().is_empty() && c.robot.description.is_relative() {
            c.robot.description = dir.join(&c.robot.description);
        }
        Ok(c)
    }

    /// The defaults as TOML.
    pub fn default_toml() -> String {
        toml::to_string_pretty(&Config::default()).expect("the default configuration serialises")
    }

    /// Refuses values the cycles cannot run with, naming the key.
    pub fn check(&self) -> Result<(), ConfigError> {
        self.model.isa()?;
        self.check_motion()?;
        self.check_timing()?;
        self.check_explain()?;
        self.robot.camera()?;
        self.check_repeat()?;
        self.check_services()
    }

    /// Rates and motion limits.
    fn check_motion(&self) -> Result<(), ConfigError> {
        let positive = |key, v: f64| {
            if v.is_finite() && v > 0.0 { Ok(()) } else { Err(ConfigError::Invalid(key, format!("{v} is not > 0"))) }
        };
        positive("rates.perception_hz", self.rates.perception_hz)?;
        positive("rates.control_hz", self.rates.control_hz)?;
        positive("rates.status_hz", self.rates.status_hz)?;
        positive("limits.max_acceleration", self.limits.max_acceleration)?;
        positive("limits.max_jerk", self.limits.max_jerk)?;
        positive("limits.position_tolerance", self.limits.position_tolerance)?;
        positive("limits.rotation_tolerance", self.limits.rotation_tolerance)?;
        positive("limits.stall_time", self.limits.stall_time)?;
        positive("limits.following_error", self.limits.following_error)?;
        // Above these the period or the timeouts in nanoseconds stop meaning anything
        // (a period under 10 us, or a timeout past u64 nanoseconds).
        if self.rates.control_hz > 100_000.0 {
            return Err(ConfigError::Invalid("rates.control_hz", format!("{} is above 100000", self.rates.control_hz)));
        }
        if self.rates.perception_hz > self.rates.control_hz || self.rates.status_hz > self.rates.control_hz {
            return Err(ConfigError::Invalid("rates", "perception_hz and status_hz may not exceed control_hz".into()));
        }
        if !(self.limits.velocity_scale > 0.0 && self.limits.velocity_scale <= 1.0) {
            return Err(ConfigError::Invalid(
                "limits.velocity_scale",
                format!("{} is not in (0, 1]", self.limits.velocity_scale),
            ));
        }
        Ok(())
    }

    /// Timeouts and thread priorities.
    fn check_timing(&self) -> Result<(), ConfigError> {
        for (key, ms) in
            [("timeouts.frame_ms", self.timeouts.frame_ms), ("timeouts.joint_state_ms", self.timeouts.joint_state_ms)]
        {
            if !(1..=MAX_TIMEOUT_MS).contains(&ms) {
                return Err(ConfigError::Invalid(key, format!("{ms} is not in 1..={MAX_TIMEOUT_MS}")));
            }
        }
        for (key, p) in [
            ("realtime.control_priority", self.realtime.control_priority),
            ("realtime.perception_priority", self.realtime.perception_priority),
        ] {
            if !(0..=99).contains(&p) {
                return Err(ConfigError::Invalid(key, format!("{p} is not in 0..=99")));
            }
        }
        Ok(())
    }

    /// The explanation rule's parameters.
    fn check_explain(&self) -> Result<(), ConfigError> {
        if !(self.explain.creep.is_finite() && self.explain.creep > 0.0) {
            return Err(ConfigError::Invalid(
                "explain.creep",
                format!("{} is not a positive number", self.explain.creep),
            ));
        }
        let w = self.explain.smoothing;
        if !(w > 0.0 && w <= 1.0) {
            return Err(ConfigError::Invalid("explain.smoothing", format!("{w} is not in (0, 1]")));
        }
        if self.explain.dwell_frames == 0 {
            return Err(ConfigError::Invalid("explain.dwell_frames", "0 is not >= 1".into()));
        }
        if self.explain.close_frames < self.explain.dwell_frames {
            return Err(ConfigError::Invalid(
                "explain.close_frames",
                format!("{} is below explain.dwell_frames ({})", self.explain.close_frames, self.explain.dwell_frames),
            ));
        }
        Ok(())
    }

    /// The repeat attempts' settings.
    fn check_repeat(&self) -> Result<(), ConfigError> {
        if self.repeat.max_attempts == 0 {
            return Err(ConfigError::Invalid("repeat.max_attempts", "0 is not >= 1".into()));
        }
        if self.repeat.settle_frames < u16::from(self.explain.dwell_frames) {
            return Err(ConfigError::Invalid(
                "repeat.settle_frames",
                format!(
                    "{} is below explain.dwell_frames ({}): the relation is judged before its symbol can commit",
                    self.repeat.settle_frames, self.explain.dwell_frames
                ),
            ));
        }
        if !self.repeat.clear_view_pose.iter().all(|v| v.is_finite()) {
            return Err(ConfigError::Invalid("repeat.clear_view_pose", "every value must be finite".into()));
        }
        if self.repeat.grasp_frames == 0 {
            return Err(ConfigError::Invalid("repeat.grasp_frames", "0 is not >= 1".into()));
        }
        Ok(())
    }

    /// Service names and the domain.
    fn check_services(&self) -> Result<(), ConfigError> {
        let s = &self.services;
        for (key, name) in [
            ("services.camera", &s.camera),
            ("services.joint_state", &s.joint_state),
            ("services.task", &s.task),
            ("services.command", &s.command),
            ("services.explanation", &s.explanation),
            ("services.status", &s.status),
        ] {
            if name.is_empty() {
                return Err(ConfigError::Invalid(key, "empty service name".into()));
            }
        }
        s.check_domain()
    }

    /// FNV-1a (64 bit) of the configuration as TOML: equal for equal configurations,
    /// carried in every status so a client can tell whether a file is what runs.
    pub fn fingerprint(&self) -> u64 {
        let text = toml::to_string(self).unwrap_or_default();
        shared::recording::fnv1a64(text.as_bytes())
    }

    /// The full iceoryx2 name of a service.
    pub fn service_name(&self, name: &str) -> String {
        if self.services.prefix.is_empty() { name.to_string() } else { format!("{}/{name}", self.services.prefix) }
    }

    /// The arm the configuration names.
    pub fn arm(&self) -> Result<kinematics::Arm<JOINTS>, ConfigError> {
        let r = &self.robot;
        let chain = if r.description.as_os_str().is_empty() {
            kinematics::SerialChain::from_urdf_str(kinematics::pr2::URDF, &r.base, &r.tip)
        } else {
            kinematics::SerialChain::from_urdf_file(&r.description, &r.base, &r.tip)
        }
        .map_err(ConfigError::Description)?;
        let chain = if chain.joint_names().contains(&kinematics::pr2::TORSO_JOINT) {
            chain.hold(kinematics::pr2::TORSO_JOINT, r.torso).map_err(ConfigError::Description)?
        } else {
            chain
        };
        chain.into_arm().map_err(ConfigError::Description)
    }

    /// The control cycle's limits for `arm`.
    pub fn control(&self, arm: &kinematics::Arm<JOINTS>) -> crate::arm::control::ControlConfig {
        let mut c = crate::arm::control::ControlConfig::for_arm(arm);
        let l = &self.limits;
        c.dt = 1.0 / self.rates.control_hz;
        for v in &mut c.max_velocity {
            *v *= l.velocity_scale;
        }
        c.max_acceleration = [l.max_acceleration; JOINTS];
        c.max_jerk = [l.max_jerk; JOINTS];
        c.position_tolerance = l.position_tolerance;
        c.rotation_tolerance = l.rotation_tolerance;
        c.stall_time = l.stall_time;
        c.following_error = l.following_error;
        c
    }

    /// The safe-stop bound (s, `docs/closed-loop.md`): the frame timeout, then the
    /// longest brake from any state within these limits, then `settle` for the arm's
    /// own lag to die out.
    pub fn safe_stop_bound(&self, arm: &kinematics::Arm<JOINTS>, settle: f64) -> f64 {
        let c = self.control(arm);
        let brake = (0..JOINTS)
            .map(|d| crate::arm::brake::worst_stop_time(c.max_velocity[d], c.max_acceleration[d], c.max_jerk[d]))
            .fold(0.0, f64::max);
        self.timeouts.frame_ms as f64 * 1e-3 + brake + settle
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_file_is_the_defaults_and_the_defaults_round_trip() {
        assert_eq!(Config::parse("", Path::new("x.toml")).unwrap(), Config::default());
        assert_eq!(Config::parse(&Config::default_toml(), Path::new("x.toml")).unwrap(), Config::default());
    }

    #[test]
    fn the_perception_source_is_a_word_and_sets_the_cycles_source() {
        let parse = |text: &str| Config::parse(text, Path::new("x.toml"));
        let c = parse("[perception]\nsource = \"segmenter\"\n").unwrap();
        assert_eq!(c.perception.source(), runtime_core::Source::ROBOT);
        let c = parse("[perception]\nsource = \"given\"\n").unwrap();
        assert_eq!(c.perception.source(), runtime_core::Source::Given);
        let e = parse("[perception]\nsource = \"oracle\"\n").unwrap_err().to_string();
        assert!(e.contains("oracle") && e.contains("segmenter"), "{e}");
        assert!(Config::default_toml().contains("[perception]"));
        assert_eq!(Config::default().perception.source, PerceptionSource::Segmenter, "a real camera's frames only");
    }

    #[test]
    fn a_misspelt_key_is_refused_by_name() {
        let e = Config::parse("[timeouts]\nframe_msec = 50\n", Path::new("x.toml")).unwrap_err().to_string();
        assert!(e.contains("frame_msec"), "{e}");
    }

    #[test]
    fn out_of_range_values_are_refused_by_key() {
        let e = Config::parse("[rates]\ncontrol_hz = 0.0\n", Path::new("x.toml")).unwrap_err().to_string();
        assert!(e.contains("rates.control_hz"), "{e}");
        let e = Config::parse("[realtime]\ncontrol_priority = 120\n", Path::new("x.toml")).unwrap_err().to_string();
        assert!(e.contains("realtime.control_priority"), "{e}");
        let e = Config::parse("clock = \"sometimes\"\n", Path::new("x.toml")).unwrap_err().to_string();
        assert!(e.contains("sometimes") || e.contains("clock"), "{e}");
        let e = Config::parse("[explain]\ndwell_frames = 5\n", Path::new("x.toml")).unwrap_err().to_string();
        assert!(e.contains("explain.close_frames"), "{e}");
        let e = Config::parse("[explain]\ndwell_frames = 0\n", Path::new("x.toml")).unwrap_err().to_string();
        assert!(e.contains("explain.dwell_frames"), "{e}");
    }

    #[test]
    fn the_instruction_set_is_auto_or_one_this_processor_has() {
        let parse = |isa: &str| Config::parse(&format!("[model]\nisa = \"{isa}\"\n"), Path::new("x.toml"));
        assert_eq!(Config::default().model.isa().unwrap(), runtime_core::Isa::detect());
        assert_eq!(parse("portable").unwrap().model.isa().unwrap(), runtime_core::Isa::Portable);
        let e = parse("sse9").unwrap_err().to_string();
        assert!(e.contains("model.isa") && e.contains("avx512-bf16"), "{e}");
        let bf16 = parse("avx512-bf16");
        if runtime_core::Isa::Avx512Bf16.available() {
            assert_eq!(bf16.unwrap().model.isa().unwrap(), runtime_core::Isa::Avx512Bf16);
        } else {
            assert!(bf16.unwrap_err().to_string().contains("this processor has no avx512-bf16"));
        }
    }

    #[test]
    fn values_that_would_overflow_the_cycles_are_refused_by_key() {
        // These used to panic on overflow in the driver (period and timeouts in ns).
        let e = Config::parse("[rates]\ncontrol_hz = 1e300\n", Path::new("x.toml")).unwrap_err().to_string();
        assert!(e.contains("rates.control_hz"), "{e}");
        let e = Config::parse("[timeouts]\nframe_ms = 100000000000000\n", Path::new("x.toml")).unwrap_err().to_string();
        assert!(e.contains("frame_ms"), "{e}");
        let e = Config::parse("[timeouts]\njoint_state_ms = 3600001\n", Path::new("x.toml")).unwrap_err().to_string();
        assert!(e.contains("timeouts.joint_state_ms"), "{e}");
        let e = Config::parse("[limits]\nfollowing_error = -1.0\n", Path::new("x.toml")).unwrap_err().to_string();
        assert!(e.contains("limits.following_error"), "{e}");
    }

    #[test]
    fn the_safe_stop_bound_with_the_defaults_is_the_frame_timeout_and_the_longest_brake() {
        let c = Config::default();
        let arm = c.arm().unwrap();
        // Fastest joint 3.6 rad/s at 4 rad/s^2 and 40 rad/s^3: 1.1 s of brake.
        let t = c.safe_stop_bound(&arm, 0.0);
        assert!((t - 1.2).abs() < 2e-3, "{t}");
    }

    #[test]
    fn the_explain_keys_set_the_rule() {
        let text = "[explain]\ndwell_frames = 9\nclose_frames = 9\nreach_frames = 6\ncreep = 0.15\nsmoothing = 0.7\n";
        let c = Config::parse(text, Path::new("x.toml")).unwrap();
        assert_eq!(
            c.explain.rules(),
            runtime_core::Rules { dwell: 9, close_after: 9, reach: 6, creep: 0.15, smoothing: 0.7 }
        );
        for bad in ["0.0", "1.5", "nan"] {
            let e =
                Config::parse(&format!("[explain]\nsmoothing = {bad}\n"), Path::new("x.toml")).unwrap_err().to_string();
            assert!(e.contains("explain.smoothing"), "{bad}: {e}");
        }
        let e = Config::parse("[explain]\ncreep = -1.0\n", Path::new("x.toml")).unwrap_err().to_string();
        assert!(e.contains("explain.creep"), "{e}");
        assert_eq!(Config::default().explain.rules(), runtime_core::Rules::DEFAULT);
    }

    #[test]
    fn the_repeat_keys_set_the_budget_and_bad_ones_are_named() {
        let c = Config::parse("[repeat]\nmax_attempts = 5\nsettle_frames = 12\n", Path::new("x.toml")).unwrap();
        assert_eq!(
            c.repeat.budget(),
            crate::perception::attempt::Budget { max_attempts: 5, settle_frames: 12, grasp_frames: 3, clear: true }
        );
        assert_eq!(Config::default().repeat.budget(), crate::perception::attempt::Budget::DEFAULT);
        for (text, key) in [
            ("[repeat]\nmax_attempts = 0\n", "repeat.max_attempts"),
            ("[repeat]\nsettle_frames = 2\n", "repeat.settle_frames"),
            ("[repeat]\ngrasp_frames = 0\n", "repeat.grasp_frames"),
            ("[repeat]\nclear_view_pose = [0.2, 0.0, nan, 0.0, 0.0, 0.0]\n", "repeat.clear_view_pose"),
        ] {
            let e = Config::parse(text, Path::new("x.toml")).unwrap_err().to_string();
            assert!(e.contains(key), "{text}: {e}");
        }
    }

    #[test]
    fn values_reach_the_control_cycle() {
        let c = Config::parse(
            "[rates]\ncontrol_hz = 500.0\n[limits]\nmax_jerk = 20.0\nvelocity_scale = 0.5\n",
            Path::new("x.toml"),
        )
        .unwrap();
        let arm = c.arm().unwrap();
        let cc = c.control(&arm);
        assert_eq!(cc.dt, 2e-3);
        assert_eq!(cc.max_jerk, [20.0; 7]);
        assert_eq!(cc.max_velocity[0], arm.joints()[0].limits.velocity * 0.5);
    }
}
