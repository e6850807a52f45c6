//! Progress lines on stderr for the commands that can take a while: quiet for a short run,
//! every stage once the command has taken more than a second (or always with `--progress`).

use std::time::{Duration, Instant};

/// How long a command runs before its stages are reported.
pub const AFTER: Duration = Duration::from_secs(1);

/// Reports the stages of one command.
#[derive(Debug)]
pub struct Stages {
    what: String,
    start: Instant,
    always: bool,
    quiet: bool,
}

impl Stages {
    /// Stages of `what` (a command or file name shown on each line).
    pub fn new(what: impl Into<String>, always: bool, quiet: bool) -> Self {
        Stages {
            what: what.into(),
            start: Instant::now(),
            always,
            quiet,
        }
    }

    /// Reports that `stage` begins (or is done), with the time since the start.
    pub fn stage(&self, stage: &str) {
        self.report(stage, false);
    }

    /// As [`Stages::stage`], also before the first second when the caller knows the stage
    /// will be long (a big input file), so the user is not left waiting in silence.
    pub fn long_stage(&self, stage: &str, long: bool) {
        self.report(stage, long);
    }

    fn report(&self, stage: &str, now: bool) {
        let t = self.start.elapsed();
        if !self.quiet && (self.always || now || t >= AFTER) {
            eprintln!("{}: {:7.1} s  {stage}", self.what, t.as_secs_f64());
        }
    }
}

/// Progress of a command over many models (`stats`, `regenerate`), told stages as
/// `"<model>: <stage>"`: with `always` every stage; else, once the command has taken a second,
/// the first stage of each model, and every stage of a model that itself has taken a second
/// (so a run of many quick models prints a line per model, a slow model its stages).
pub fn per_model(what: &str, always: bool) -> iqv_compiler::Progress {
    let what = what.to_string();
    let start = Instant::now();
    let current: std::sync::Mutex<Option<(String, Instant)>> = std::sync::Mutex::new(None);
    iqv_compiler::Progress(std::sync::Arc::new(move |stage: &str| {
        let model = stage.split_once(": ").map_or("", |(m, _)| m);
        let now = Instant::now();
        // A poisoned lock only loses the per-model clock: report as for a new model.
        let (first, model_time) = match current.lock() {
            Ok(mut cur) => match cur.as_ref() {
                Some((m, t0)) if m == model => (false, now - *t0),
                _ => {
                    *cur = Some((model.to_string(), now));
                    (true, Duration::ZERO)
                }
            },
            Err(_) => (true, Duration::ZERO),
        };
        let t = now - start;
        if always || (first && t >= AFTER) || model_time >= AFTER {
            eprintln!("{what}: {:7.1} s  {stage}", t.as_secs_f64());
        }
    }))
}
