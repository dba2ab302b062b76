//! `kinematics fk|ik`: check a chain against other tools over JSON lines.
//!
//! `fk` reads `{"q": [..]}` per line (one value per movable joint, chain order, less
//! the joints held by `--fixed`) and writes `{"position": [x, y, z], "rotation":
//! [[..], [..], [..]]}` (row-major, p_base = R p_tip + position). `ik` reads
//! `{"position", "rotation", "q0"}` and writes `{"q", "status", "position_error",
//! "rotation_error"}`. A line that cannot be used gets `{"error": "..."}` and the
//! command exits with status 1 after the last line.

use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use kinematics::{IkSettings, IkSolver, JointVector, ReachSettings, SerialChain, pr2};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};

#[derive(Parser)]
#[command(name = "kinematics", version, about = "Forward and inverse kinematics of a URDF chain over JSON lines")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args)]
struct ChainArgs {
    /// URDF file (default: the project's own PR2 right-arm description).
    #[arg(long)]
    urdf: Option<PathBuf>,
    /// Base link.
    #[arg(long, default_value = pr2::BASE)]
    base: String,
    /// Tip link.
    #[arg(long, default_value = pr2::TIP)]
    tip: String,
    /// Hold a joint at a value, NAME=VALUE (repeatable), e.g. torso_lift_joint=0.1.
    #[arg(long = "fixed", value_parser = parse_fixed)]
    fixed: Vec<(String, f64)>,
}

#[derive(Subcommand)]
enum Command {
    /// Forward kinematics.
    Fk(ChainArgs),
    /// Inverse kinematics (QP IK steps with restarts until reached).
    Ik(ChainArgs),
}

fn parse_fixed(s: &str) -> Result<(String, f64), String> {
    let (name, value) = s.split_once('=').ok_or_else(|| format!("expected NAME=VALUE, got {s:?}"))?;
    let v: f64 = value.parse().map_err(|_| format!("{value:?} is not a number"))?;
    Ok((name.to_string(), v))
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FkIn {
    q: Vec<f64>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct IkIn {
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
    q0: Vec<f64>,
}

fn chain(args: &ChainArgs) -> Result<SerialChain, String> {
    let mut chain = match &args.urdf {
        Some(path) => SerialChain::from_urdf_file(path, &args.base, &args.tip),
        None => SerialChain::from_urdf_str(pr2::URDF, &args.base, &args.tip),
    }
    .map_err(|e| e.to_string())?;
    for (name, value) in &args.fixed {
        chain = chain.hold(name, *value).map_err(|e| e.to_string())?;
    }
    Ok(chain)
}

fn joints<const N: usize>(q: &[f64], what: &str) -> Result<JointVector<N>, String> {
    if q.len() != N {
        return Err(format!("{what} has {} values, the chain has {N} movable joints", q.len()));
    }
    if let Some(i) = q.iter().position(|v| !v.is_finite()) {
        return Err(format!("{what}[{i}] is not finite"));
    }
    Ok(JointVector::<N>::from_column_slice(q))
}

fn pose_json(t: &Isometry3<f64>) -> serde_json::Value {
    let r = t.rotation.to_rotation_matrix();
    let p = t.translation.vector;
    serde_json::json!({
        "position": [p.x, p.y, p.z],
        "rotation": (0..3).map(|i| (0..3).map(|j| r[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
    })
}

fn target(input: &IkIn) -> Result<Isometry3<f64>, String> {
    let m = Matrix3::from_fn(|i, j| input.rotation[i][j]);
    if !m.iter().chain(input.position.iter()).all(|v| v.is_finite()) {
        return Err("target is not finite".into());
    }
    let orthonormal = (m.transpose() * m - Matrix3::identity()).amax() < 1e-6 && (m.determinant() - 1.0).abs() < 1e-6;
    if !orthonormal {
        return Err("rotation is not a rotation matrix (orthonormal, det 1) to 1e-6".into());
    }
    let r = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
    let [x, y, z] = input.position;
    Ok(Isometry3::from_parts(Translation3::new(x, y, z), r))
}

fn run<const N: usize>(chain: SerialChain, ik_mode: bool) -> Result<bool, String> {
    let arm = chain.into_arm::<N>().map_err(|e| e.to_string())?;
    let mut ik = IkSolver::new(&arm, IkSettings::default());
    let reach = ReachSettings::default();
    let stdin = std::io::stdin();
    let mut out = std::io::stdout().lock();
    let mut all_ok = true;
    for (n, line) in stdin.lock().lines().enumerate() {
        let line = line.map_err(|e| format!("reading stdin: {e}"))?;
        if line.trim().is_empty() {
            continue;
        }
        let result = if ik_mode {
            serde_json::from_str::<IkIn>(&line).map_err(|e| e.to_string()).and_then(|input| {
                let t = target(&input)?;
                let q0 = joints::<N>(&input.q0, "q0")?;
                let r = ik.reach(&arm, &q0, &t, &reach);
                Ok(serde_json::json!({
                    "q": r.q.iter().collect::<Vec<_>>(),
                    "status": r.status.name(),
                    "position_error": r.position_error,
                    "rotation_error": r.rotation_error,
                }))
            })
        } else {
            serde_json::from_str::<FkIn>(&line)
                .map_err(|e| e.to_string())
                .and_then(|input| Ok(pose_json(&arm.fk(&joints::<N>(&input.q, "q")?))))
        };
        let value = result.unwrap_or_else(|e| {
            all_ok = false;
            serde_json::json!({ "error": format!("line {}: {e}", n + 1) })
        });
        writeln!(out, "{value}").map_err(|e| format!("writing stdout: {e}"))?;
    }
    Ok(all_ok)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let (args, ik_mode) = match &cli.command {
        Command::Fk(a) => (a, false),
        Command::Ik(a) => (a, true),
    };
    let result = chain(args).and_then(|c| match c.joints.len() {
        1 => run::<1>(c, ik_mode),
        2 => run::<2>(c, ik_mode),
        3 => run::<3>(c, ik_mode),
        4 => run::<4>(c, ik_mode),
        5 => run::<5>(c, ik_mode),
        6 => run::<6>(c, ik_mode),
        7 => run::<7>(c, ik_mode),
        8 => run::<8>(c, ik_mode),
        9 => run::<9>(c, ik_mode),
        n => Err(format!("chains of {n} movable joints are not supported by this tool (1..=9)")),
    });
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
