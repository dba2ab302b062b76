//! `trainer compare --results DIR`: one markdown page over the committed results: each
//! model's training cost, the held-out latent quality of the four ablations, their
//! plan-segmentation accuracy beside the paper's, the essence edit distance and the
//! robot model's pose error. Reads what `train`, `train-pose` and `eval` wrote.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::EvalError;
use serde_json::Value;
use shared::artifact::Ablation;

use crate::evaluation::eval::{PAPER_CHAINED, PAPER_REPETITIVE};

fn read(path: &Path) -> Result<Value, EvalError> {
    let text = std::fs::read_to_string(path).map_err(EvalError::io(path))?;
    serde_json::from_str(&text).map_err(|source| EvalError::Json { path: path.to_path_buf(), source })
}

fn pairs(v: &Value) -> Vec<(String, f64)> {
    v.as_array()
        .map(|a| {
            a.iter()
                .filter_map(|p| Some((p.get(0)?.as_str()?.to_string(), p.get(1)?.as_f64().unwrap_or(f64::NAN))))
                .collect()
        })
        .unwrap_or_default()
}

fn cell(v: Option<f64>) -> String {
    v.filter(|x| x.is_finite()).map_or("-".into(), |x| format!("{x:.2}"))
}

/// The markdown page for `dir` (subfolders `blocksworld-<ablation>` and `robot-full`).
pub fn comparison_page(dir: &Path) -> Result<String, EvalError> {
    let mut s = String::new();
    let models: Vec<(Ablation, Value, Value)> = Ablation::ALL
        .iter()
        .filter_map(|a| {
            let d = dir.join(format!("blocksworld-{}", a.name()));
            let m = read(&d.join("metrics.json")).ok()?;
            let t = find_summary(&d).and_then(|p| read(&p)).ok()?;
            Some((*a, m, t))
        })
        .collect();
    if models.is_empty() {
        return Err(EvalError::Missing(dir.to_path_buf(), "blocksworld-<ablation>/metrics.json"));
    }
    let robot = read(&dir.join("robot-full").join("robot-full.xnr.summary.json")).ok();
    let pose = read(&dir.join("robot-full").join("robot-full.xnr.pose.json")).ok();

    let _ = writeln!(s, "# Results\n");
    let _ = writeln!(
        s,
        "Made by `scripts/train-cpu.sh` (training) and `scripts/eval-all.sh` (this page and every \
         folder here) on the 2-core CI machine. Each folder holds the evaluation \
         (`metrics.json`, `results.md`, plots), the training summary, loss curve and violin plot \
         of c, and `inspect.txt`.\n"
    );
    let header: Vec<String> = models.iter().map(|(a, _, _)| a.name().to_string()).collect();
    training_table(&mut s, &models, robot.as_ref());
    latent_tables(&mut s, &models, robot.as_ref(), &header);
    segmentation_tables(&mut s, &models, &header);
    essence_and_plans_tables(&mut s, &models, &header);
    seeds_table(&mut s, dir);
    if let Some(p) = &pose {
        pose_table(&mut s, p);
    }
    Ok(s)
}

/// The models found: each ablation's evaluation and training summary.
type Models = [(Ablation, Value, Value)];

/// Training time per model.
fn training_table(s: &mut String, models: &Models, robot: Option<&Value>) {
    let _ = writeln!(
        s,
        "## Training\n\n| model | profile | epochs | steps | minutes | ms/step |\n|---|---|---|---|---|---|"
    );
    let mut rows: Vec<(String, &Value)> =
        models.iter().map(|(a, _, t)| (format!("blocksworld {}", a.name()), t)).collect();
    if let Some(r) = robot {
        rows.push(("robot full".into(), r));
    }
    for (name, t) in &rows {
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {} | {:.1} | {:.0} |",
            t["profile"].as_str().unwrap_or("?"),
            t["epochs"],
            t["steps"],
            t["train_seconds"].as_f64().unwrap_or(f64::NAN) / 60.0,
            t["ms_per_step"].as_f64().unwrap_or(f64::NAN)
        );
    }
}

/// K's accuracy on held-out pairs per group, and the object heads'.
fn latent_tables(s: &mut String, models: &Models, robot: Option<&Value>, header: &[String]) {
    let _ = writeln!(
        s,
        "\n## Latent quality: K on labelled held-out pairs, per group\n\nAccuracy (unknown counts as \
         wrong) and, in brackets, the unknown rate; K refitted by `trainer refit-k` (half the held-out \
         scenes fit it, the other half measure it).\n"
    );
    let _ = writeln!(s, "| group | {} |\n|---|{}", header.join(" | "), "---|".repeat(header.len()));
    let groups: Vec<String> =
        models[0].1["k_accuracy"].as_object().map(|o| o.keys().cloned().collect()).unwrap_or_default();
    for g in &groups {
        let cells: Vec<String> = models
            .iter()
            .map(|(_, m, _)| format!("{} ({})", cell(m["k_accuracy"][g].as_f64()), cell(m["k_unknown"][g].as_f64())))
            .collect();
        let _ = writeln!(s, "| {g} | {} |", cells.join(" | "));
    }
    for (h, _) in pairs(&models[0].2["object_accuracy"]) {
        let cells: Vec<String> = models
            .iter()
            .map(|(_, _, t)| cell(pairs(&t["object_accuracy"]).iter().find(|p| p.0 == h).map(|p| p.1)))
            .collect();
        let _ = writeln!(s, "| object head: {h} | {} |", cells.join(" | "));
    }
    if let Some(r) = robot {
        let acc: Vec<String> =
            pairs(&r["group_accuracy"]).iter().map(|(g, a)| format!("{g} {}", cell(Some(*a)))).collect();
        let _ = writeln!(s, "\nRobot model (held-out demos): {}.", acc.join(", "));
    }
}

/// Table 2: Algorithm 1 and the project's segment rule.
fn segmentation_tables(s: &mut String, models: &Models, header: &[String]) {
    for (metric, title) in [
        ("segmentation_alg1", "the paper's Algorithm 1 per frame (`segmentation_alg1`)"),
        ("segmentation", "the project's segment rule (`segmentation`)"),
    ] {
        let _ = writeln!(s, "\n## Plan segmentation accuracy Acc(S, S^) (paper Table 2): {title}\n");
        let _ = writeln!(
            s,
            "| behaviour | {} | \"never moving\" | paper (full) |\n|---|{}---|---|",
            header.join(" | "),
            "---|".repeat(header.len())
        );
        for (key, paper) in [("repetitive", &PAPER_REPETITIVE[..]), ("chained", &PAPER_CHAINED[..])] {
            for (b, p) in paper {
                let cells: Vec<String> = models.iter().map(|(_, m, _)| cell(m[metric][key][*b].as_f64())).collect();
                let base = cell(models[0].1["segmentation_baseline"][key][*b].as_f64());
                let _ = writeln!(s, "| {b} | {} | {base} | {p:.2} |", cells.join(" | "));
            }
        }
    }
}

/// Figure 5's essence distance, and the robot demos explained exactly.
fn essence_and_plans_tables(s: &mut String, models: &Models, header: &[String]) {
    let _ = writeln!(
        s,
        "\n## Task essence distance after 1, 3 and all 8 demonstrations (figure 5 protocol)\n\nEq. 3 \
         (in brackets: normalised Levenshtein; in square brackets: `plan_exact` after all 8), the essence of the first n demonstrations filtering \
         each demonstration's plan, averaged over the demonstrations and 10 seeded orders.\n"
    );
    let _ = writeln!(s, "| behaviour | {} |\n|---|{}", header.join(" | "), "---|".repeat(header.len()));
    for (b, _) in PAPER_CHAINED {
        let cells: Vec<String> = models
            .iter()
            .map(|(_, m, _)| {
                let v = m["essence"][b].as_array().cloned().unwrap_or_default();
                let l = m["essence_levenshtein"][b].as_array().cloned().unwrap_or_default();
                let x = m["plan_exact"][b].as_array().cloned().unwrap_or_default();
                let f = |x: Option<&Value>| cell(x.and_then(Value::as_f64));
                format!(
                    "{} ({}) / {} ({}) / {} ({}) [{}]",
                    f(v.first()),
                    f(l.first()),
                    f(v.get(2)),
                    f(l.get(2)),
                    f(v.last()),
                    f(l.last()),
                    f(x.last())
                )
            })
            .collect();
        let _ = writeln!(s, "| {b} | {} |", cells.join(" | "));
    }
    let _ = writeln!(s, "\n## Robot demonstrations explained exactly (`robot_plans`, unseen test demos)\n");
    let _ = writeln!(s, "| task | {} |\n|---|{}", header.join(" | "), "---|".repeat(header.len()));
    for t in ["on", "facing", "in"] {
        let cells: Vec<String> = models.iter().map(|(_, m, _)| cell(m["robot_plans"][t].as_f64())).collect();
        let _ = writeln!(s, "| {t} | {} |", cells.join(" | "));
    }
}

/// Figure 6: the pose regressor's error per axis beside the mean-pose baseline's.
fn pose_table(s: &mut String, p: &Value) {
    let _ = writeln!(
        s,
        "\n## Pose regression on the unseen robot demos (figure 6)\n\nMAE per axis; in brackets, where \
         the regressor's report has it, the mean-pose baseline's.\n"
    );
    let _ = writeln!(s, "| task | x (m) | y (m) | z (m) | roll | pitch | yaw (rad) |\n|---|---|---|---|---|---|---|");
    let axes = |v: &Value| -> Vec<f64> {
        v.as_array().into_iter().flatten().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()
    };
    if let Some(obj) = p["test_mae"].as_object() {
        for (task, v) in obj {
            // In brackets: the mean-pose baseline (each task's mean training pose).
            let base = axes(&p["baseline_mae"][task]);
            let e: Vec<String> = axes(v)
                .iter()
                .enumerate()
                .map(|(a, x)| match base.get(a) {
                    Some(b) => format!("{x:.3} ({b:.3})"),
                    None => format!("{x:.3}"),
                })
                .collect();
            let _ = writeln!(s, "| {task} | {} |", e.join(" | "));
        }
    }
}

/// The full model on other demo sets: `blocksworld-full/sets/<name>/metrics.json`.
fn seeds_table(s: &mut String, dir: &Path) {
    let base = dir.join("blocksworld-full").join("sets");
    let Ok(entries) = std::fs::read_dir(&base) else { return };
    let mut sets: Vec<(String, Value)> = entries
        .filter_map(Result::ok)
        .filter_map(|e| {
            Some((e.file_name().to_string_lossy().into_owned(), read(&e.path().join("metrics.json")).ok()?))
        })
        .collect();
    sets.sort_by(|a, b| a.0.cmp(&b.0));
    if sets.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "\n## The full model on other demo sets\n\n\
         The rules were chosen on the seed-0 sets; seeds 101-105 were checked while choosing them, \
         seeds 106-120 never were (clean: the seed-0 sets without camera noise). Segmentation: \
         Acc(S, S^), in brackets with a move's edges forgiven (`segmentation_within_a_frame`); \
         edge errors: the chained segmentation errors on a move's first or last frame or the \
         still frame beside it, of all.\n\n\
         | set | seg c-shape | seg off-on-off | seg jump-over | edge errors | ed@3 c / o / j | ed@8 c / o / j | robot on / facing / in |\n\
         |---|---|---|---|---|---|---|---|"
    );
    for (name, m) in &sets {
        let seg = |b: &str| {
            let within = cell(m["segmentation_within_a_frame"]["chained"][b].as_f64());
            format!("{} ({within})", cell(m["segmentation"]["chained"][b].as_f64()))
        };
        let traces = &m["traces"]["chained"];
        let edges = format!(
            "{} / {}",
            traces["segmentation_errors_on_move_edges"].as_u64().unwrap_or(0),
            traces["segmentation_errors"].as_u64().unwrap_or(0)
        );
        let ed = |k: usize| -> String {
            ["c-shape", "off-on-off", "jump-over"]
                .iter()
                .map(|b| cell(m["essence"][*b].as_array().and_then(|v| v.get(k).or(v.last())).and_then(Value::as_f64)))
                .collect::<Vec<_>>()
                .join(" / ")
        };
        let robot: Vec<String> = ["on", "facing", "in"].iter().map(|t| cell(m["robot_plans"][*t].as_f64())).collect();
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {} | {edges} | {} | {} | {} |",
            seg("c-shape"),
            seg("off-on-off"),
            seg("jump-over"),
            ed(2),
            ed(7),
            robot.join(" / ")
        );
    }
}

fn find_summary(dir: &Path) -> Result<std::path::PathBuf, EvalError> {
    std::fs::read_dir(dir)
        .map_err(EvalError::io(dir))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .find(|p| p.to_string_lossy().ends_with(".summary.json"))
        .ok_or_else(|| EvalError::Missing(dir.to_path_buf(), "*.summary.json"))
}
