//! What a recording and the live view show a person, in Foxglove's well-known schemas,
//! made on the writer thread from the raw records: the camera's colour, depth and
//! instance mask as images with the object table drawn on them, the arm's link frames
//! from forward kinematics, joint states and commands, `c` per pair (one channel per
//! pair, for plots), plan steps and faults as log lines.

use std::collections::BTreeMap;
use std::sync::Arc;

use foxglove::messages::{
    Color, FrameTransform, FrameTransforms, ImageAnnotations, JointState as FgJoint, JointStates, Log, Point2,
    PointsAnnotation, Quaternion, RawImage, TextAnnotation, Timestamp, Vector3,
};
use foxglove::{Channel, ChannelBuilder, Context, PartialMetadata, RawChannel, Schema};
use nalgebra::Isometry3;
use shared::messages::{
    Explanation, FaultCode, Frame64, JOINTS, JointCommand, JointState, MAX_OBJECTS, ObjectTable, Plain, PlanStep,
    RuntimeStatus,
};
use shared::recording::{self, RecordHeader};
use shared::{Colour, Relation, Shape};

/// Joint states closer together than this draw no new link frames (a viewer redraws
/// at display rate; 1 kHz of transforms would only fill the file).
const TF_PERIOD_NS: u64 = 20_000_000;

/// The schema of a pair's `c` channel.
const C_SCHEMA: &str = r#"{"type":"object","properties":{"target":{"type":"integer"},"referent":{"type":"integer"},"moving":{"type":"boolean"},"c":{"type":"array","items":{"type":"number"}}}}"#;

/// The viewer channels and what they remember between records.
pub(crate) struct Viewer {
    ctx: Arc<Context>,
    rgb: Channel<RawImage>,
    depth: Channel<RawImage>,
    mask: Channel<RawImage>,
    objects: Channel<ImageAnnotations>,
    tf: Channel<FrameTransforms>,
    joints: Channel<JointStates>,
    commands: Channel<JointStates>,
    plan: Channel<Log>,
    faults: Channel<Log>,
    c: BTreeMap<(u8, u8), Arc<RawChannel>>,
    arm: Option<kinematics::Arm<JOINTS>>,
    groups: usize,
    last_tf_ns: Option<u64>,
    /// The plan steps logged so far (a step can be inserted before the last ones: a
    /// move's steps stand in group order, whichever committed first).
    plan_logged: Vec<PlanStep>,
    fault_seen: (u8, u8),
}

fn stamp(ns: u64) -> Option<Timestamp> {
    Some(Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32))
}

fn at(ns: u64) -> PartialMetadata {
    PartialMetadata { log_time: Some(ns) }
}

impl Viewer {
    /// Every fixed viewer channel on `ctx`, so a live client sees them advertised from
    /// the start; `arm` draws the link frames, `groups` is the model's `c` width.
    pub(crate) fn new(ctx: &Arc<Context>, arm: Option<kinematics::Arm<JOINTS>>, groups: usize) -> Viewer {
        fn ch<T: foxglove::Encode>(ctx: &Arc<Context>, topic: &str) -> Channel<T> {
            ctx.channel_builder(topic).build()
        }
        Viewer {
            ctx: ctx.clone(),
            rgb: ch(ctx, "/camera/rgb"),
            depth: ch(ctx, "/camera/depth"),
            mask: ch(ctx, "/camera/instance"),
            objects: ch(ctx, "/camera/objects"),
            tf: ch(ctx, "/tf"),
            joints: ch(ctx, "/joints/state"),
            commands: ch(ctx, "/joints/command"),
            plan: ch(ctx, "/explain/plan"),
            faults: ch(ctx, "/faults"),
            c: BTreeMap::new(),
            arm,
            groups,
            last_tf_ns: None,
            plan_logged: Vec::new(),
            fault_seen: (0, 0),
        }
    }

    /// Shows one raw record (`topic` one of [`recording::RAW_CHANNELS`]).
    pub(crate) fn show(&mut self, topic: &str, header: &RecordHeader, payload: &[u8]) {
        let now = header.now_ns;
        match topic {
            recording::FRAMES => self.frame(now, payload),
            recording::JOINT_STATES => {
                let mut s = JointState::default();
                if s.copy_from_bytes(payload).is_ok() {
                    self.joint_state(now, &s);
                }
            }
            recording::COMMANDS => {
                let mut c = JointCommand::default();
                if c.copy_from_bytes(payload).is_ok() {
                    let msg = joints_msg(c.stamp.timestamp_ns, &c.position, &c.velocity);
                    self.commands.log_with_meta(&msg, at(now));
                }
            }
            recording::EXPLANATIONS => {
                let mut e = Explanation::default();
                if e.copy_from_bytes(payload).is_ok() {
                    self.explanation(now, &e);
                }
            }
            recording::STATUS => {
                let mut s = RuntimeStatus::default();
                if s.copy_from_bytes(payload).is_ok() {
                    self.status(now, &s);
                }
            }
            _ => {}
        }
    }

    fn frame(&mut self, now: u64, bytes: &[u8]) {
        // Stamp, intrinsics, table, then depth (f32), rgb (3 x u8), instance: the same
        // offsets for every side.
        let head = Frame64::PIXELS_AT;
        let pixels = bytes.len().saturating_sub(head) / 8;
        let side = (pixels as f64).sqrt() as usize;
        if side == 0 || side * side * 8 + head != bytes.len() {
            return;
        }
        let ts = u64::from_le_bytes(bytes[8..16].try_into().unwrap_or_default());
        let (depth, rest) = bytes[head..].split_at(4 * pixels);
        let (rgb, instance) = rest.split_at(3 * pixels);
        let image = |encoding: &str, step: usize, data: Vec<u8>| RawImage {
            timestamp: stamp(ts),
            frame_id: "camera".into(),
            width: side as u32,
            height: side as u32,
            encoding: encoding.into(),
            step: (step * side) as u32,
            data: data.into(),
        };
        self.rgb.log_with_meta(&image("rgb8", 3, rgb.to_vec()), at(now));
        self.depth.log_with_meta(&image("32FC1", 4, depth.to_vec()), at(now));
        // Ids scaled so that the few objects of a scene are told apart by eye.
        let ids = instance.iter().map(|&i| i.saturating_mul(32)).collect();
        self.mask.log_with_meta(&image("mono8", 1, ids), at(now));
        // The table's bytes sit after the stamp and intrinsics.
        let table = table_from(&bytes[Frame64::TABLE_AT..head]).unwrap_or_default();
        self.objects.log_with_meta(&annotations(ts, side, instance, &table), at(now));
    }

    fn joint_state(&mut self, now: u64, s: &JointState) {
        self.joints.log_with_meta(&joints_msg(s.stamp.timestamp_ns, &s.position, &s.velocity), at(now));
        let due = self.last_tf_ns.is_none_or(|t| now.saturating_sub(t) >= TF_PERIOD_NS || now < t);
        if let (Some(arm), true) = (&self.arm, due) {
            self.last_tf_ns = Some(now);
            self.tf.log_with_meta(&link_frames(arm, s.stamp.timestamp_ns, &s.position), at(now));
        }
    }

    fn explanation(&mut self, now: u64, e: &Explanation) {
        for p in e.pairs() {
            let channel = self.c.entry((p.target, p.referent)).or_insert_with(|| {
                let schema = Schema::new("xnr.PairLatent", "jsonschema", C_SCHEMA.as_bytes().to_vec());
                ChannelBuilder::new(format!("/explain/c/{}-{}", p.target, p.referent))
                    .context(&self.ctx)
                    .message_encoding("json")
                    .schema(schema)
                    .build_raw()
                    .expect("a fresh topic on our own context")
            });
            let c: Vec<String> = p.c[..self.groups.min(p.c.len())].iter().map(|v| format!("{v}")).collect();
            let json = format!(
                r#"{{"target":{},"referent":{},"moving":{},"c":[{}]}}"#,
                p.target,
                p.referent,
                p.moving == 1,
                c.join(",")
            );
            channel.log_with_meta(json.as_bytes(), at(now));
        }
        let plan = e.plan();
        if plan.len() < self.plan_logged.len() {
            // A new demonstration: its plan starts afresh.
            self.plan_logged.clear();
        }
        for s in plan.iter().filter(|s| !self.plan_logged.contains(s)) {
            let name = |code: u8| Relation::from_code(code).map_or("unknown".to_string(), |r| r.to_string());
            let message = format!(
                "frame {}: object {} is now {} object {} (was {})",
                s.frame_sequence,
                s.target,
                name(s.to),
                s.referent,
                name(s.from)
            );
            self.plan.log_with_meta(&log(now, 2, "plan", message), at(now));
        }
        self.plan_logged.clear();
        self.plan_logged.extend_from_slice(plan);
    }

    fn status(&mut self, now: u64, s: &RuntimeStatus) {
        let seen = (s.last_fault, s.latched);
        if seen == self.fault_seen {
            return;
        }
        self.fault_seen = seen;
        let word = |code: u8| FaultCode::from_code(code).map_or("none", FaultCode::word);
        let (level, message) = if s.latched != 0 {
            (4, format!("latched: {}, braking to rest (last fault: {})", word(s.latched), word(s.last_fault)))
        } else {
            (3, format!("fault: {} (not latched)", word(s.last_fault)))
        };
        self.faults.log_with_meta(&log(now, level, "faults", message), at(now));
    }
}

fn log(now: u64, level: i32, name: &str, message: String) -> Log {
    Log { timestamp: stamp(now), level, message, name: name.into(), file: String::new(), line: 0 }
}

fn table_from(bytes: &[u8]) -> Option<ObjectTable> {
    let mut t = ObjectTable::default();
    t.copy_from_bytes(bytes).ok()?;
    (usize::from(t.count) <= MAX_OBJECTS).then_some(t)
}

fn joints_msg(ts: u64, position: &[f64; JOINTS], velocity: &[f64; JOINTS]) -> JointStates {
    JointStates {
        timestamp: stamp(ts),
        joints: (0..JOINTS)
            .map(|j| FgJoint {
                name: format!("joint{j}"),
                position: Some(position[j]),
                velocity: Some(velocity[j]),
                acceleration: None,
                effort: None,
            })
            .collect(),
    }
}

fn transform(ts: u64, parent: &str, child: &str, t: &Isometry3<f64>) -> FrameTransform {
    let (v, q) = (t.translation.vector, t.rotation.quaternion());
    FrameTransform {
        timestamp: stamp(ts),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: Some(Vector3 { x: v.x, y: v.y, z: v.z }),
        rotation: Some(Quaternion { x: q.i, y: q.j, z: q.k, w: q.w }),
    }
}

/// Each joint's frame relative to the one before it (from the base), then the tip.
fn link_frames(arm: &kinematics::Arm<JOINTS>, ts: u64, q: &[f64; JOINTS]) -> FrameTransforms {
    let mut parent = "base".to_string();
    let mut transforms = Vec::with_capacity(JOINTS + 1);
    for (j, &qj) in arm.joints().iter().zip(q) {
        transforms.push(transform(ts, &parent, &j.name, &j.transform(qj)));
        parent = j.name.clone();
    }
    transforms.push(transform(ts, &parent, "tip", arm.tip_offset()));
    FrameTransforms { transforms }
}

/// Each listed object's bounding box in the instance mask, with its description.
fn annotations(ts: u64, side: usize, instance: &[u8], table: &ObjectTable) -> ImageAnnotations {
    let mut points = Vec::new();
    let mut texts = Vec::new();
    let colour = Color { r: 1.0, g: 0.9, b: 0.1, a: 1.0 };
    for e in table.as_slice() {
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        for (i, _) in instance.iter().enumerate().filter(|(_, id)| **id == e.id) {
            let (x, y) = (i % side, i / side);
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x + 1), y1.max(y + 1));
        }
        if x0 == usize::MAX {
            continue;
        }
        let p = |x: usize, y: usize| Point2 { x: x as f64, y: y as f64 };
        points.push(PointsAnnotation {
            timestamp: stamp(ts),
            r#type: 2,
            points: vec![p(x0, y0), p(x1, y0), p(x1, y1), p(x0, y1)],
            outline_color: Some(colour),
            outline_colors: Vec::new(),
            fill_color: None,
            thickness: 1.0,
            metadata: Vec::new(),
        });
        let what = match e.attributes() {
            Some(a) => {
                let name = |v: Option<String>| v.unwrap_or_else(|| "?".into());
                let colour = name(a.colour.map(|c: Colour| format!("{c:?}").to_lowercase()));
                let shape = name(a.shape.map(|s: Shape| format!("{s:?}").to_lowercase()));
                format!("{} {colour} {shape}", e.id)
            }
            None => format!("{}", e.id),
        };
        texts.push(TextAnnotation {
            timestamp: stamp(ts),
            position: Some(p(x0, y0)),
            text: what,
            font_size: 8.0,
            text_color: Some(colour),
            background_color: None,
            metadata: Vec::new(),
        });
    }
    ImageAnnotations { timestamp: stamp(ts), circles: Vec::new(), points, texts, metadata: Vec::new() }
}
