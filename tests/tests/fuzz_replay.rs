//! The fuzz targets on stable: every file of each committed corpus
//! (`tests/fuzz/corpus/<target>/`, grown by `cargo +nightly fuzz run`), then a
//! property-test mirror of 10^4 seeded mutations per target of seeds made here (a
//! real artifact, instructions, messages, a small dataset and demo set, the default
//! configuration, a small URDF). The properties are `fuzz_checks`' own; a panic is a
//! failure, with the input written to the system temp dir for replay.

use std::path::{Path, PathBuf};

use fuzz_checks::TARGETS;
use shared::SplitMix64;
use shared::dataset::SetKind;
use tests::TempDir;
use world::{LabelConfig, SensorNoise, SetOptions, write_blocksworld, write_set};

/// Cases per target in the mirror (the issue asks for 10^4).
const CASES: usize = 10_000;

fn corpus_dir(target: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target)
}

/// The models the repository ships: the artifact target's seeds (too large to copy).
fn shipped_models() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../results/models")
}

const URDF: &str = r#"<robot name="two">
  <link name="torso_lift_link"/><link name="a"/><link name="r_wrist_roll_link"/>
  <joint name="j1" type="revolute"><parent link="torso_lift_link"/><child link="a"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="r_wrist_roll_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;

/// The seeds of one target: inputs that get past its first checks.
fn seeds(target: &str, dir: &Path) -> Vec<Vec<u8>> {
    let read = |p: PathBuf| std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    match target {
        "artifact" => vec![read(shipped_models().join("robot-full.xnr"))],
        // A small random model (32 x 32): a payload the mutations can
        // afford to decode 10^4 times.
        "artifact_sealed" => {
            let file = shared::artifact::OwnedArtifact::random(32, &shared::ROBOT_GROUPS, true, 3)
                .view()
                .encode_to_vec()
                .unwrap();
            vec![fuzz_checks::payload_of(&file).to_vec()]
        }
        "instruction" => [
            "[pick the red cube on the blue cup]",
            "put the small rubber sphere left of the cube",
            "the cube is on the cup",
        ]
        .iter()
        .map(|s| s.as_bytes().to_vec())
        .collect(),
        "messages" => vec![vec![0; 4096], (0..4096u32).map(|i| (i * 7) as u8).collect()],
        "frames" => {
            write_blocksworld(&dir.join("bw"), 2, 1, 32, &LabelConfig::default(), SensorNoise::CLEAN, false).unwrap();
            vec![read(dir.join("bw/frames.bin"))]
        }
        "demo_index" => {
            write_set(&dir.join("demos"), &SetOptions::new(SetKind::Robot, 0, 32).with_noise(SensorNoise::CLEAN))
                .unwrap();
            // One demo of the set keeps every field kind and the mutations fast.
            let mut index: shared::dataset::DemoIndex =
                serde_json::from_slice(&read(dir.join("demos/demos.json"))).unwrap();
            index.demos.truncate(1);
            vec![serde_json::to_vec(&index).unwrap()]
        }
        "config" => vec![runtime::config::Config::default_toml().into_bytes()],
        "urdf_chain" => vec![URDF.as_bytes().to_vec()],
        other => panic!("no seeds for {other}"),
    }
}

/// One to four edits: a bit flipped, a byte set, inserted or removed, or the tail cut.
fn mutate(seed: &[u8], rng: &mut SplitMix64) -> Vec<u8> {
    let mut v = seed.to_vec();
    let below = |rng: &mut SplitMix64, n: usize| (rng.next_u64() % n.max(1) as u64) as usize;
    for _ in 0..1 + below(rng, 4) {
        let at = below(rng, v.len());
        let byte = rng.next_u64() as u8;
        match below(rng, 5) {
            0 if !v.is_empty() => v[at] ^= 1 << (byte % 8),
            1 if !v.is_empty() => v[at] = byte,
            2 => v.insert(at.min(v.len()), byte),
            3 if !v.is_empty() => {
                v.remove(at);
            }
            _ => v.truncate(at),
        }
    }
    v
}

/// Runs one check; an input that breaks it is written to the system's temp dir.
fn run_guarded(target: &str, check: fn(&[u8]), input: &[u8]) {
    if std::panic::catch_unwind(|| check(input)).is_err() {
        let path = std::env::temp_dir().join(format!("fuzz-replay-crash-{target}"));
        std::fs::write(&path, input).unwrap();
        panic!("{target}: the input at {} broke a property", path.display());
    }
}

#[test]
fn every_committed_corpus_input_holds() {
    for (target, check) in TARGETS {
        let dir = corpus_dir(target);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            panic!("{}: no corpus for target {target}", dir.display());
        };
        let mut files: Vec<PathBuf> = entries.map(|e| e.unwrap().path()).collect();
        if target == "artifact" {
            files.extend(std::fs::read_dir(shipped_models()).unwrap().map(|e| e.unwrap().path()));
        }
        let mut n = 0;
        for path in files {
            let input = std::fs::read(path).unwrap();
            run_guarded(target, check, &input);
            n += 1;
        }
        assert!(n > 0, "{target}: empty corpus");
        println!("{target}: {n} corpus inputs hold");
    }
}

#[test]
fn ten_thousand_mutations_per_target_hold() {
    let dir = TempDir::new("fuzz-seeds");
    for (i, (target, check)) in TARGETS.into_iter().enumerate() {
        let seeds = seeds(target, dir.path());
        for s in &seeds {
            run_guarded(target, check, s);
        }
        let started = std::time::Instant::now();
        let mut rng = SplitMix64::new(0xF022 + i as u64);
        for k in 0..CASES {
            let input = mutate(&seeds[k % seeds.len()], &mut rng);
            run_guarded(target, check, &input);
        }
        println!("{target}: {CASES} mutations hold ({:.1} s)", started.elapsed().as_secs_f64());
    }
}

/// Writes the seeds as the starting corpus for cargo-fuzz (run once, by hand:
/// `cargo test -p tests --test fuzz_replay -- --ignored write_seed_corpus`).
#[test]
#[ignore]
fn write_seed_corpus() {
    let dir = TempDir::new("fuzz-seed-corpus");
    // FUZZ_SEED_TARGET=<name> writes that target's seeds only.
    let only = std::env::var("FUZZ_SEED_TARGET").ok();
    for (target, _) in TARGETS {
        if only.as_deref().is_some_and(|o| o != target) {
            continue;
        }
        let out = corpus_dir(target);
        if target == "artifact" {
            // cargo-fuzz takes the shipped models as a second, read-only corpus; the
            // directory holds what fuzzing adds (a header alone, to start).
            std::fs::create_dir_all(&out).unwrap();
            std::fs::write(out.join("seed-header"), b"XNRMODEL\x04\x00").unwrap();
            continue;
        }
        std::fs::create_dir_all(&out).unwrap();
        for (k, s) in seeds(target, dir.path()).iter().enumerate() {
            std::fs::write(out.join(format!("seed-{k}")), s).unwrap();
        }
    }
}
