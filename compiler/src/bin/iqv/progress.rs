//! Progress lines on stderr for the commands that can take a while: quiet for a short run,
//! every stage once the command has taken more than a second (or always with `--progress`).
//! A stage that began inside the quiet first second and is still running when it ends is
//! printed then, by a watcher thread ([`Late`]), so a long first stage (deriving a 100-DOF
//! tree takes half a minute) is never silent.

use std::sync::{Arc, Mutex, Weak};
use std::time::{Duration, Instant};

/// How long a command runs before its stages are reported.
pub const AFTER: Duration = Duration::from_secs(1);

/// Where progress lines go: stderr, or a test's buffer.
pub type Sink = Arc<dyn Fn(&str) + Send + Sync>;

fn stderr() -> Sink {
    Arc::new(|line: &str| eprintln!("{line}"))
}

/// A line held back because its stage began in the quiet time, and when to print it if
/// its stage is still the current one then.
struct Pending {
    due: Instant,
    line: String,
}

/// The stage line held back, printed by a watcher thread once due unless a later stage
/// replaced it first. The thread ends with the last clone of the owner.
#[derive(Clone)]
pub struct Late {
    pending: Arc<Mutex<Option<Pending>>>,
    sink: Sink,
}

impl std::fmt::Debug for Late {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Late")
    }
}

impl Late {
    /// A watcher printing to `sink`, checking every `tick`.
    pub fn new(sink: Sink, tick: Duration) -> Self {
        let pending: Arc<Mutex<Option<Pending>>> = Arc::new(Mutex::new(None));
        let watched: Weak<Mutex<Option<Pending>>> = Arc::downgrade(&pending);
        let out = sink.clone();
        // No thread (and so no late lines) if the system refuses one: progress is a courtesy.
        let _ = std::thread::Builder::new()
            .name("iqv-progress".into())
            .spawn(move || loop {
                std::thread::sleep(tick);
                let Some(pending) = watched.upgrade() else {
                    return;
                };
                let due = match pending.lock() {
                    Ok(mut p) => match p.as_ref() {
                        Some(q) if Instant::now() >= q.due => p.take(),
                        _ => None,
                    },
                    Err(_) => return,
                };
                if let Some(q) = due {
                    out(&q.line);
                }
            });
        Late { pending, sink }
    }

    /// Prints `line` now; a held-back line of an earlier stage is dropped (its stage is over).
    pub fn print(&self, line: &str) {
        self.hold(None);
        (self.sink)(line);
    }

    /// Prints `line` now, or holds it back until `due` (`None`: not at all).
    pub fn say(&self, line: String, now: bool, due: Option<Instant>) {
        if now {
            self.print(&line);
        } else {
            self.hold(due.map(|d| (d, line)));
        }
    }

    /// Holds `line` back until `due` (replacing a held-back earlier stage); `None` drops it.
    pub fn hold(&self, line: Option<(Instant, String)>) {
        if let Ok(mut p) = self.pending.lock() {
            *p = line.map(|(due, line)| Pending { due, line });
        }
    }
}

/// Reports the stages of one command.
#[derive(Debug)]
pub struct Stages {
    what: String,
    start: Instant,
    always: bool,
    quiet: bool,
    late: Late,
}

impl Stages {
    /// Stages of `what` (a command or file name shown on each line).
    pub fn new(what: impl Into<String>, always: bool, quiet: bool) -> Self {
        Stages {
            what: what.into(),
            start: Instant::now(),
            always,
            quiet,
            late: Late::new(stderr(), TICK),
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
        if self.quiet {
            return;
        }
        let t = self.start.elapsed();
        let line = format!("{}: {:7.1} s  {stage}", self.what, t.as_secs_f64());
        let now = self.always || now || t >= AFTER;
        self.late.say(line, now, Some(self.start + AFTER));
    }
}

/// How often the watcher looks at a held-back line.
const TICK: Duration = Duration::from_millis(100);

/// Progress of one file's generation (`generate`): every stage once it has taken a second
/// (a stage begun before and still running then is printed at that second).
pub fn per_file(name: &str, always: bool) -> iqv_compiler::Progress {
    per_file_to(name, always, stderr(), TICK)
}

fn per_file_to(name: &str, always: bool, sink: Sink, tick: Duration) -> iqv_compiler::Progress {
    let start = Instant::now();
    let name = name.to_string();
    let late = Late::new(sink, tick);
    iqv_compiler::Progress(Arc::new(move |stage: &str| {
        let t = start.elapsed();
        let line = format!("{name}: {:7.1} s  {stage}", t.as_secs_f64());
        let due = (!is_done(stage)).then_some(start + AFTER);
        late.say(line, always || t >= AFTER, due);
    }))
}

/// The compiler's last stage of a model: it is never held back (nothing is running after it).
fn is_done(stage: &str) -> bool {
    stage == iqv_compiler::DONE || stage.ends_with(&format!(": {}", iqv_compiler::DONE))
}

/// Progress of a command over many models (`stats`, `regenerate`), told stages as
/// `"<model>: <stage>"`: with `always` every stage; else, once the command has taken a second,
/// the first stage of each model, and every stage of a model that itself has taken a second
/// (so a run of many quick models prints a line per model, a slow model its stages).
pub fn per_model(what: &str, always: bool) -> iqv_compiler::Progress {
    per_model_to(what, always, stderr(), TICK)
}

fn per_model_to(what: &str, always: bool, sink: Sink, tick: Duration) -> iqv_compiler::Progress {
    let what = what.to_string();
    let start = Instant::now();
    let late = Late::new(sink, tick);
    let current: Mutex<Option<(String, Instant)>> = Mutex::new(None);
    iqv_compiler::Progress(Arc::new(move |stage: &str| {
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
        let line = format!("{what}: {:7.1} s  {stage}", t.as_secs_f64());
        // Held until the quiet time of the command (a first stage) or of its model ends.
        let due = if first {
            start + AFTER
        } else {
            now - model_time + AFTER
        };
        let print = always || (first && t >= AFTER) || model_time >= AFTER;
        late.say(line, print, (!is_done(stage)).then_some(due));
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn buffer() -> (Sink, Arc<Mutex<Vec<String>>>) {
        let lines = Arc::new(Mutex::new(Vec::new()));
        let l = lines.clone();
        let sink: Sink = Arc::new(move |s: &str| l.lock().unwrap().push(s.to_string()));
        (sink, lines)
    }

    /// Waits (up to 10 s, the machine may be loaded) until `n` lines are there.
    fn wait_for(lines: &Arc<Mutex<Vec<String>>>, n: usize) -> Vec<String> {
        let t0 = Instant::now();
        while lines.lock().unwrap().len() < n && t0.elapsed() < Duration::from_secs(10) {
            std::thread::sleep(Duration::from_millis(20));
        }
        lines.lock().unwrap().clone()
    }

    #[test]
    fn a_long_first_stage_is_printed_when_the_quiet_second_ends() {
        let (sink, lines) = buffer();
        let p = per_file_to("big.yaml", false, sink, Duration::from_millis(10));
        p.stage("deriving");
        assert!(
            lines.lock().unwrap().is_empty(),
            "printed inside the quiet second"
        );
        let got = wait_for(&lines, 1);
        assert_eq!(got.len(), 1, "{got:?}");
        assert!(
            got[0].starts_with("big.yaml:") && got[0].ends_with("deriving"),
            "{got:?}"
        );
        // Printed once: the watcher took it.
        std::thread::sleep(Duration::from_millis(100));
        assert_eq!(lines.lock().unwrap().len(), 1);
    }

    #[test]
    fn a_short_stage_replaced_in_the_quiet_second_is_never_printed() {
        let (sink, lines) = buffer();
        let l = Late::new(sink, Duration::from_millis(10));
        let soon = Instant::now() + Duration::from_secs(60);
        l.hold(Some((soon, "first".into())));
        l.hold(None);
        l.print("second");
        std::thread::sleep(Duration::from_millis(100));
        assert_eq!(*lines.lock().unwrap(), vec!["second".to_string()]);
    }

    #[test]
    fn per_model_holds_the_first_stage_of_a_quiet_command() {
        let (sink, lines) = buffer();
        let p = per_model_to("stats", false, sink, Duration::from_millis(10));
        p.stage("a.yaml: deriving");
        let got = wait_for(&lines, 1);
        assert_eq!(got.len(), 1, "{got:?}");
        assert!(got[0].ends_with("a.yaml: deriving"), "{got:?}");
    }

    #[test]
    fn nothing_is_held_after_a_quick_model_is_done() {
        let (sink, lines) = buffer();
        let p = per_model_to("stats", false, sink, Duration::from_millis(10));
        p.stage("a.yaml: deriving");
        p.stage(&format!("a.yaml: {}", iqv_compiler::DONE));
        std::thread::sleep(AFTER + Duration::from_millis(300));
        assert!(
            lines.lock().unwrap().is_empty(),
            "{:?}",
            lines.lock().unwrap()
        );
    }
}
