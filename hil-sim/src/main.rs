//! `hil-sim`: the simulator's command line. `demo` is the project's main job.
//!
//! Until the closed-loop issue lands, `demo` runs the most complete chain that exists
//! and says so: it parses the robot tasks' instructions with `shared`'s grammar,
//! writes and re-reads a model artifact (random weights, correct shapes, clearly marked
//! as untrained), and reports what is not built yet.

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("demo") => match hil_sim::demo::Options::parse(&args[1..]).and_then(|o| hil_sim::demo::run(&o)) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
        Some("--help" | "-h") | None => {
            println!("usage: hil-sim demo [--out DIR]   (default out/demo)");
            ExitCode::SUCCESS
        }
        Some(other) => {
            eprintln!("error: unknown command {other:?}; try `hil-sim --help`");
            ExitCode::FAILURE
        }
    }
}
