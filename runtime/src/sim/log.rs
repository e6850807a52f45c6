//! Column-oriented simulation log with CSV output.

use std::fmt::Write as _;
use std::io::{self, Write as _};
use std::path::Path;
use std::string::{String, ToString};
use std::vec::Vec;
use std::{format, fs};

use super::RESERVE_ROWS;
use nalgebra::SVector;

/// Integrator bookkeeping, stored with the [`Log`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SimStats {
    /// Accepted integration steps.
    pub steps: usize,
    /// Rejected (retried) steps of the adaptive integrator; always 0 for RK4.
    pub rejected: usize,
    /// Plant forward-dynamics evaluations.
    pub rhs_evaluations: usize,
    /// Controller torque calls.
    pub controller_calls: usize,
}

/// Sampled simulation output: one column per signal, all the same length.
///
/// Columns, in order: `t`, `q1..qN`, `qd1..qdN`, `tau1..tauN` (the torque applied at that
/// sample), `T` and `V` (the plant's kinetic and potential energy), then every `(name, value)`
/// pair the controller reports through [`crate::control::Controller::diagnostics`] (the set of
/// names is fixed by the first sample; a name missing later is logged as NaN, a new one is
/// dropped), then the user channels (same rule).
///
/// # Example
/// ```
/// use iqv_models::planar2::Planar2;
/// use iqv_runtime::control::gains::Design;
/// use iqv_runtime::control::joint::{JointController, Law};
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::sim::{simulate_rk4, Plant};
/// use iqv_runtime::trajectory::SetPoint;
/// let arm = Planar2::default();
/// let goal = SVector::from([0.4, 0.2]);
/// let mut ctl = JointController::from_design(&arm, SetPoint::new(goal), Law::Nqv, &goal, &Design::new(20.0, 1.0), None)?;
/// let log = simulate_rk4(&Plant::new(&arm), &mut ctl, SVector::zeros(), SVector::zeros(), 0.5, 1e-3, 0.01)?;
/// // Typed rows, named columns (the controller's diagnostics too), and CSV.
/// let q_end = log.q::<2>(log.len() - 1).unwrap();
/// let s1 = log.column("s1").unwrap();
/// assert_eq!(s1.len(), log.len());
/// assert!(log.names().iter().any(|n| n == "tau2"));
/// let csv = log.to_csv_string();
/// assert!(csv.starts_with("t,"));
/// # let _ = q_end;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Log {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    /// Number of fixed (state) columns: `1 + 3N + 2`.
    fixed: usize,
    /// Whether the dynamic (diagnostic and user) columns have been named yet.
    named: bool,
    stats: SimStats,
}

impl Log {
    /// An empty log with the fixed columns of an `N`-DOF simulation, room for `capacity` rows
    /// but never more than [`RESERVE_ROWS`] (the columns grow from there).
    pub(crate) fn new<const N: usize>(capacity: usize) -> Self {
        let capacity = capacity.min(RESERVE_ROWS);
        let mut names = Vec::with_capacity(3 * N + 3);
        names.push("t".to_string());
        for prefix in ["q", "qd", "tau"] {
            for i in 1..=N {
                names.push(format!("{prefix}{i}"));
            }
        }
        names.push("T".to_string());
        names.push("V".to_string());
        let fixed = names.len();
        // Not `vec![…; fixed]`: cloning an empty `Vec` does not keep its capacity.
        let columns = (0..fixed).map(|_| Vec::with_capacity(capacity)).collect();
        Self {
            names,
            columns,
            fixed,
            named: false,
            stats: SimStats::default(),
        }
    }

    /// Appends one row. `dynamic` is called with a sink for the `(name, value)` pairs of the
    /// diagnostic and user columns.
    pub(crate) fn push<const N: usize>(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
        energies: (f64, f64),
        dynamic: impl FnOnce(&mut dyn FnMut(&str, f64)),
    ) {
        let mut c = 0;
        let mut put = |columns: &mut Vec<Vec<f64>>, v: f64| {
            columns[c].push(v);
            c += 1;
        };
        put(&mut self.columns, t);
        for v in q.iter().chain(qd.iter()).chain(tau.iter()) {
            put(&mut self.columns, *v);
        }
        put(&mut self.columns, energies.0);
        put(&mut self.columns, energies.1);
        let rows = self.columns[0].len();
        if self.named {
            let (fixed, names, columns) = (self.fixed, &self.names, &mut self.columns);
            let mut next = fixed;
            dynamic(&mut |name: &str, value: f64| {
                // Usually the names come in the same order every time: try the expected slot
                // first, then search.
                let slot = if names.get(next).is_some_and(|n| n == name) {
                    Some(next)
                } else {
                    names[fixed..]
                        .iter()
                        .position(|n| n == name)
                        .map(|i| i + fixed)
                };
                if let Some(i) = slot {
                    if columns[i].len() < rows {
                        columns[i].push(value);
                    }
                    next = i + 1;
                }
            });
            for col in &mut self.columns[fixed..] {
                if col.len() < rows {
                    col.push(f64::NAN);
                }
            }
        } else {
            self.named = true;
            let capacity = self.columns[0].capacity();
            let (names, columns) = (&mut self.names, &mut self.columns);
            dynamic(&mut |name: &str, value: f64| {
                if !names.iter().any(|n| n == name) {
                    names.push(name.to_string());
                    let mut col = Vec::with_capacity(capacity);
                    col.push(value);
                    columns.push(col);
                }
            });
        }
    }

    pub(crate) fn stats_mut(&mut self) -> &mut SimStats {
        &mut self.stats
    }

    /// Column names, in order.
    #[must_use]
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The column called `name`.
    #[must_use]
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }

    /// The sample times (the `t` column).
    #[must_use]
    pub fn t(&self) -> &[f64] {
        self.columns.first().map_or(&[], Vec::as_slice)
    }

    /// Number of rows (samples).
    #[must_use]
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// The rows the columns have room for without reallocating (at most [`RESERVE_ROWS`] until
    /// the log grows past it).
    #[must_use]
    pub fn capacity(&self) -> usize {
        self.columns.first().map_or(0, Vec::capacity)
    }

    /// Whether the log has no rows.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row `i`, one value per column in [`Log::names`] order.
    #[must_use]
    pub fn row(&self, i: usize) -> Option<Vec<f64>> {
        (i < self.len()).then(|| self.columns.iter().map(|c| c[i]).collect())
    }

    /// Positions `q` at row `i` (`N` must be the simulation's DOF).
    #[must_use]
    pub fn q<const N: usize>(&self, i: usize) -> Option<SVector<f64, N>> {
        self.vector(1, i)
    }

    /// Velocities `q̇` at row `i`.
    #[must_use]
    pub fn qd<const N: usize>(&self, i: usize) -> Option<SVector<f64, N>> {
        self.vector(1 + N, i)
    }

    /// Torques `τ` at row `i`.
    #[must_use]
    pub fn tau<const N: usize>(&self, i: usize) -> Option<SVector<f64, N>> {
        self.vector(1 + 2 * N, i)
    }

    fn vector<const N: usize>(&self, first: usize, i: usize) -> Option<SVector<f64, N>> {
        if 3 * N + 3 != self.fixed || i >= self.len() {
            return None;
        }
        Some(SVector::from_fn(|j, _| self.columns[first + j][i]))
    }

    /// Integrator statistics of the run that produced this log.
    #[must_use]
    pub fn stats(&self) -> &SimStats {
        &self.stats
    }

    /// The log as CSV: a header row of column names, then one row per sample, floats in Rust's
    /// shortest round-trip form (`{:?}`: `0.1`, `1e-7`, `NaN`, `inf`), so `str::parse::<f64>`
    /// recovers every value bit for bit.
    #[must_use]
    pub fn to_csv_string(&self) -> String {
        csv(
            &self.names,
            (0..self.len()).map(|i| self.columns.iter().map(|c| c[i]).collect()),
        )
    }

    /// Writes [`Log::to_csv_string`] to `path` atomically: the data goes to a new temporary file
    /// in the same directory, which is synced and then renamed over `path`, so a reader never
    /// sees a half-written file. The temporary file is created exclusively (`create_new`: it
    /// never opens an existing file and never follows a symlink planted under its name) with a
    /// name made unique by the process id, a counter and the clock.
    ///
    /// # Errors
    /// Any I/O error; the temporary file is removed on failure.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> io::Result<()> {
        write_atomically(path.as_ref(), self.to_csv_string().as_bytes())
    }
}

/// CSV text: a header of `names` (quoted where needed), then the rows in `{:?}` form.
pub(crate) fn csv(names: &[String], rows: impl Iterator<Item = Vec<f64>>) -> String {
    let mut s = String::with_capacity(64 + names.len() * 8);
    for (k, name) in names.iter().enumerate() {
        if k > 0 {
            s.push(',');
        }
        if name.contains([',', '"', '\n', '\r']) {
            s.push('"');
            s.push_str(&name.replace('"', "\"\""));
            s.push('"');
        } else {
            s.push_str(name);
        }
    }
    s.push('\n');
    for row in rows {
        for (k, v) in row.iter().enumerate() {
            if k > 0 {
                s.push(',');
            }
            let _ = write!(s, "{v:?}");
        }
        s.push('\n');
    }
    s
}

/// Writes `bytes` to `path` through an exclusively created temporary file in the same
/// directory, synced and renamed over `path` (see [`Log::write_csv`]).
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let file_name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "CSV path has no file name"))?;
    let mut attempt = 0;
    let (tmp, mut f) = loop {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(file_name);
        tmp_name.push(format!(
            ".{}.{}.{nanos:08x}.tmp",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let tmp = path.with_file_name(tmp_name);
        match fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
        {
            Ok(f) => break (tmp, f),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && attempt < 16 => {
                attempt += 1;
            }
            Err(e) => return Err(e),
        }
    };
    let written = f.write_all(bytes).and_then(|()| f.sync_all());
    drop(f);
    let result = written.and_then(|()| fs::rename(&tmp, path));
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}
