//! iceoryx2's logs go through `tracing`, gated by the process's filter: with its target
//! let through at trace, creating a node logs; with the default directives, nothing of
//! iceoryx2's below an error reaches the subscriber.

use std::io::Write;
use std::sync::{Arc, Mutex};

use runtime::config::Config;

#[derive(Clone, Default)]
struct Captured(Arc<Mutex<Vec<u8>>>);

impl Write for Captured {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(b);
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// What creating a node logs under `directives`.
fn logs_of_a_node(directives: &str, name: &str) -> String {
    let out = Captured::default();
    let writer = out.clone();
    let subscriber = tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::new(directives))
        .with_writer(move || writer.clone())
        .with_ansi(false)
        .finish();
    let mut config = Config::default();
    config.services.domain = format!("xnr-logs-{}", std::process::id());
    tracing::subscriber::with_default(subscriber, || {
        runtime::ipc::node(name, &config.services).expect("a node");
    });
    String::from_utf8(out.0.lock().unwrap().clone()).unwrap()
}

#[test]
fn iceoryx2_logs_through_tracing_as_far_as_the_filter_lets_it() {
    // SAFETY: no other thread of this test binary reads the environment.
    unsafe { std::env::remove_var("IOX2_LOG_LEVEL") };
    let traced = logs_of_a_node("off,iceoryx2=trace", "logs-trace");
    assert!(traced.contains("iceoryx2_bb_loggers"), "no iceoryx2 event at trace:\n{traced}");
    let quiet = logs_of_a_node(&logging::directives(Some("info"), 0, 0), "logs-quiet");
    assert!(!quiet.contains("iceoryx2_bb_loggers"), "iceoryx2 below errors by default:\n{quiet}");
}
