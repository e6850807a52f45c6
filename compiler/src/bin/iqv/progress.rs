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
        let t = self.start.elapsed();
        if !self.quiet && (self.always || t >= AFTER) {
            eprintln!("{}: {:7.1} s  {stage}", self.what, t.as_secs_f64());
        }
    }
}
