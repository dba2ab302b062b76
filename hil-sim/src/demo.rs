//! The main job, `hil-sim demo`. Until the closed loop exists it runs what does and
//! writes a `report.json` that says which stages ran and which are not built yet.

use std::fmt::Write as _;
use std::path::PathBuf;

use shared::artifact::{Artifact, OwnedArtifact};
use shared::{Instruction, ROBOT_GROUPS};

/// The robot tasks of the paper, as a user would ask for them.
pub const ROBOT_TASKS: [(&str, &str); 3] = [
    ("on", "put the red cube on the purple cup"),
    ("facing", "turn the blue cup to face the purple cup"),
    ("in", "put the yellow cube in the purple bowl"),
];

/// Command-line options of `demo`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Where plots and `report.json` go.
    pub out: PathBuf,
}

impl Options {
    /// Parses `[--out DIR]`.
    pub fn parse(args: &[String]) -> Result<Options, String> {
        let mut out = PathBuf::from("out/demo");
        let mut it = args.iter();
        while let Some(a) = it.next() {
            match a.as_str() {
                "--out" => out = it.next().ok_or("--out needs a directory")?.into(),
                other => return Err(format!("unknown option {other:?} for demo (expected --out DIR)")),
            }
        }
        Ok(Options { out })
    }
}

/// Runs the demo.
pub fn run(o: &Options) -> Result<(), String> {
    println!("explain-n-repeat demo (partial: the closed loop is not built yet)");
    let mut report = String::from("{\n  \"complete\": false,\n  \"tasks\": {");
    println!("\n[1/2] instructions (shared::instruction)");
    for (i, (key, text)) in ROBOT_TASKS.iter().enumerate() {
        let parsed = Instruction::parse(text).map_err(|e| format!("{text:?}: {e}"))?;
        let rels: Vec<String> = parsed.relations.iter().map(|r| r.name().to_string()).collect();
        println!(
            "  {key:<7} {text:?}\n          -> target {:?}, relations {rels:?}, referent {:?}",
            parsed.target, parsed.referent
        );
        let sep = if i == 0 { "" } else { "," };
        let _ = write!(report, "{sep}\n    \"{key}\": {{\"instruction\": \"{parsed}\", \"relations\": {rels:?}}}");
    }
    report.push_str("\n  },\n");

    println!("\n[2/2] model artifact round trip (shared::artifact; random weights, NOT a trained model)");
    let owned = OwnedArtifact::random(64, &ROBOT_GROUPS, true, 0);
    let bytes = owned.view().encode_to_vec().map_err(|e| e.to_string())?;
    let back = Artifact::decode(&bytes).map_err(|e| e.to_string())?;
    if back != owned.view() {
        return Err("artifact did not round-trip".into());
    }
    println!(
        "  {} bytes, shapes {:?}, groups {:?}: decoded and validated",
        bytes.len(),
        back.shape,
        back.vocabulary.groups
    );
    let _ = writeln!(report, "  \"artifact_round_trip_bytes\": {},", bytes.len());

    let missing = ["world and renderer", "trainer", "runtime core", "closed loop over iceoryx2"];
    println!("\nnot built yet: {}", missing.join(", "));
    println!("success rates: none (no closed loop yet)");
    let _ = writeln!(report, "  \"not_built\": {missing:?},\n  \"success\": null\n}}");

    std::fs::create_dir_all(&o.out).map_err(|e| format!("creating {}: {e}", o.out.display()))?;
    let path = o.out.join("report.json");
    std::fs::write(&path, report).map_err(|e| format!("writing {}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}
