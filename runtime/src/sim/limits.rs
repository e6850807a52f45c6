//! Argument checks and allocation bounds shared by the simulators: every simulator validates its
//! step, end time and log interval with these before it integrates or allocates, and sizes its
//! log from what the caller asked for, never from a caller-controlled count without a bound.

use super::SimError;
use crate::constrained::valid_fixed_step;

/// Default of the `max_log_rows` option of every simulator: the most rows a log may hold. A row
/// costs 8 bytes per column (`1 + 3N + 2` state columns plus the diagnostics), so a full default
/// log of a 7-DOF arm with a few diagnostics is a few hundred megabytes.
pub const DEFAULT_MAX_LOG_ROWS: usize = 1_000_000;

/// The most rows a log reserves up front (per column); longer logs grow as they fill.
pub const RESERVE_ROWS: usize = 1 << 14;

/// Default step budget of the fixed-step simulators (`t_end / dt` above it is refused up front).
pub const DEFAULT_MAX_FIXED_STEPS: usize = 100_000_000;

/// The relative floor of an adaptive step: a step at or below `10 ε |t|` no longer advances
/// `t` meaningfully (Hairer's DOPRI5 uses the same test).
pub(crate) fn relative_step_floor(t: f64) -> f64 {
    10.0 * f64::EPSILON * t.abs()
}

pub(crate) fn check_step(dt: f64) -> Result<(), SimError> {
    if valid_fixed_step(dt) {
        Ok(())
    } else {
        Err(SimError::InvalidStep { dt })
    }
}

pub(crate) fn check_horizon(t_end: f64) -> Result<(), SimError> {
    if t_end.is_finite() && t_end >= 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidHorizon { t_end })
    }
}

pub(crate) fn check_log_interval(log_every: f64) -> Result<(), SimError> {
    if log_every.is_finite() && log_every >= 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidLogInterval { log_every })
    }
}

/// The number of steps of length `dt` from 0 to `t_end` (valid arguments), the last one
/// shortened to end at `t_end`; a remainder below `1e-9 dt` is absorbed into the last step
/// instead of becoming a step of its own. A float: it may be far beyond `usize`.
pub(crate) fn fixed_step_count(t_end: f64, dt: f64) -> f64 {
    let ratio = t_end / dt;
    let rounded = ratio.round();
    if (ratio - rounded).abs() <= 1e-9 * rounded.max(1.0) {
        rounded
    } else {
        ratio.ceil()
    }
}

/// The plan of a fixed-step run from 0 to `t_end`: its step count (checked against `max_steps`)
/// and the log rows to reserve (a row every `log_every`, or every step when it is 0, checked
/// against `max_log_rows`). Shared by the fixed-step simulators, so they size alike.
pub(crate) fn fixed_step_plan(
    t_end: f64,
    dt: f64,
    log_every: f64,
    max_steps: usize,
    max_log_rows: usize,
) -> Result<(usize, usize), SimError> {
    let steps = fixed_step_count(t_end, dt);
    check_budget(steps, max_steps, dt, t_end)?;
    // `steps ≤ max_steps` now, so it fits a `usize`.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n = steps as usize;
    let (rows, interval) = if log_every > 0.0 {
        (
            (t_end / log_every).ceil().min(steps) + 2.0,
            log_every.max(dt),
        )
    } else {
        (steps + 1.0, dt)
    };
    let reserve = check_rows(rows, max_log_rows, interval, t_end)?;
    Ok((n, reserve))
}

/// Refuses a run that needs at least `needed` steps of at most `h` each when the budget is
/// `max_steps`, reporting the time the budget would run out.
#[allow(clippy::cast_precision_loss)]
pub(crate) fn check_budget(
    needed: f64,
    max_steps: usize,
    h: f64,
    t_end: f64,
) -> Result<(), SimError> {
    if needed > max_steps as f64 {
        Err(SimError::StepBudgetExceeded {
            t: (max_steps as f64 * h).min(t_end),
            steps: max_steps,
        })
    } else {
        Ok(())
    }
}

/// Refuses a log that will have `rows` rows (an upper bound) when the limit is `max_rows`, rows
/// `interval` apart; otherwise returns how many rows to reserve.
#[allow(
    clippy::cast_precision_loss,
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss
)]
pub(crate) fn check_rows(
    rows: f64,
    max_rows: usize,
    interval: f64,
    t_end: f64,
) -> Result<usize, SimError> {
    if rows > max_rows as f64 {
        Err(SimError::LogTooLarge {
            t: (max_rows as f64 * interval).min(t_end),
            max_rows,
        })
    } else {
        // `rows <= max_rows` here, so the cast is exact enough and in range.
        Ok((rows as usize).min(RESERVE_ROWS))
    }
}
