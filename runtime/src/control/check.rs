//! The checks every controller and numeric kernel shares: a NaN, an infinity or a failed pivot
//! becomes a [`ControlError`] that names the quantity, the entry and the value, so a failure
//! deep inside a projection or the constrained dynamics says where it happened.

//!
//! Every check is generic over the scalar ([`Real`]); the error keeps the offending value
//! widened to `f64` (exact), so there is one error type for both precisions.

use super::{ControlError, Index};
use crate::factor::NotPositiveDefinite;
use crate::real::Real;
use nalgebra::{Cholesky, Const, SMatrix, SVector};

/// The first non-finite entry of `v`, as an error at `at(position)`.
fn first<S: Real>(
    quantity: &'static str,
    v: &[S],
    at: impl Fn(usize) -> Index,
) -> Result<(), ControlError> {
    match v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        None => Ok(()),
        Some((i, x)) => Err(ControlError::NonFiniteValue {
            quantity,
            index: at(i),
            value: x.wide(),
        }),
    }
}

/// A scalar (a time, a gain, a measured force).
pub(crate) fn scalar<S: Real>(quantity: &'static str, x: S) -> Result<(), ControlError> {
    first(quantity, &[x], |_| Index::Scalar)
}

/// A joint-space vector: the error names the joint.
pub(crate) fn joints<const N: usize, S: Real>(
    quantity: &'static str,
    v: &SVector<S, N>,
) -> Result<(), ControlError> {
    first(quantity, v.as_slice(), Index::Joint)
}

/// A task- or constraint-space vector: the error names the row.
pub(crate) fn rows<const R: usize, S: Real>(
    quantity: &'static str,
    v: &SVector<S, R>,
) -> Result<(), ControlError> {
    first(quantity, v.as_slice(), Index::Row)
}

/// A matrix: the error names the entry (the first in column-major order).
pub(crate) fn matrix<const R: usize, const C: usize, S: Real>(
    quantity: &'static str,
    m: &SMatrix<S, R, C>,
) -> Result<(), ControlError> {
    first(quantity, m.as_slice(), |i| Index::Entry(i % R, i / R))
}

/// `v` itself if it is finite (a joint-space result), else the error at its first bad joint.
pub(crate) fn checked_joints<const N: usize, S: Real>(
    quantity: &'static str,
    v: SVector<S, N>,
) -> Result<SVector<S, N>, ControlError> {
    joints(quantity, &v).map(|()| v)
}

/// `v` itself if it is finite (a task-space result), else the error at its first bad row.
pub(crate) fn checked_rows<const R: usize, S: Real>(
    quantity: &'static str,
    v: SVector<S, R>,
) -> Result<SVector<S, R>, ControlError> {
    rows(quantity, &v).map(|()| v)
}

/// The inputs of a control step: time, positions and velocities.
pub(crate) fn state<const N: usize, S: Real>(
    t: f64,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
) -> Result<(), ControlError> {
    scalar("t", t)?;
    joints("q", q)?;
    joints("qd", qd)
}

/// Checks a sum of named terms (the torque of a law): the first term with a non-finite entry
/// is reported with its joint, or `"torque (sum)"` if every term is finite but the sum is not.
pub(crate) fn terms<const N: usize, S: Real>(
    terms: &[(&'static str, &SVector<S, N>)],
    sum: &SVector<S, N>,
) -> Result<(), ControlError> {
    if sum.iter().all(|x| x.is_finite()) {
        return Ok(());
    }
    for (name, v) in terms {
        joints(name, v)?;
    }
    joints("torque (sum)", sum)
}

/// `Σ x` in iteration order, from `−0`: the same additions as `Iterator::sum` of `f64`.
pub(crate) fn sum<S: Real>(terms: impl Iterator<Item = S>) -> S {
    terms.fold(-S::zero(), |a, b| a + b)
}

/// The pivots of `m = L D Lᵀ` (only the lower triangle is read) up to the first that is not
/// positive and finite: `Err((index, pivot))` there, else `Ok` with the smallest pivot.
fn ldlt_pivots<const K: usize, S: Real>(
    m: &SMatrix<S, K, K>,
) -> Result<(usize, f64), (usize, f64)> {
    let mut l = SMatrix::<S, K, K>::identity();
    let mut d = SVector::<S, K>::zeros();
    let mut smallest = (0, S::of(f64::INFINITY));
    for j in 0..K {
        d[j] = m[(j, j)] - sum((0..j).map(|k| l[(j, k)] * l[(j, k)] * d[k]));
        if !(d[j] > S::zero() && d[j].is_finite()) {
            return Err((j, d[j].wide()));
        }
        if d[j] < smallest.1 {
            smallest = (j, d[j]);
        }
        for i in j + 1..K {
            l[(i, j)] = (m[(i, j)] - sum((0..j).map(|k| l[(i, k)] * l[(j, k)] * d[k]))) / d[j];
        }
    }
    Ok((smallest.0, smallest.1.wide()))
}

/// The Cholesky factor of a symmetric matrix that must be positive definite for an inverse
/// (a Schur complement `J M⁻¹ Jᵀ`, normal equations): a non-finite entry is
/// [`ControlError::NonFiniteValue`], a failed factorization [`ControlError::Singular`] at the
/// first non-positive `LDLᵀ` pivot (or the smallest one, if only rounding made Cholesky fail).
pub(crate) fn cholesky<const K: usize, S: Real>(
    quantity: &'static str,
    m: SMatrix<S, K, K>,
) -> Result<Cholesky<S, Const<K>>, ControlError> {
    matrix(quantity, &m)?;
    m.cholesky().ok_or_else(|| {
        let (pivot, value) = ldlt_pivots(&m).unwrap_or_else(|bad| bad);
        ControlError::Singular {
            quantity,
            index: Index::Pivot(pivot),
            value,
        }
    })
}

/// The Cholesky factor of an inertia matrix `M`: a non-finite entry is
/// [`ControlError::NonFiniteValue`], a failed factorization
/// [`ControlError::NotPositiveDefinite`] at the joint of the first bad `LDLᵀ` pivot (the
/// smallest pivot if only rounding made Cholesky fail).
pub(crate) fn inertia_cholesky<const N: usize, S: Real>(
    quantity: &'static str,
    m: &SMatrix<S, N, N>,
) -> Result<Cholesky<S, Const<N>>, ControlError> {
    matrix(quantity, m)?;
    m.cholesky().ok_or_else(|| {
        let (joint, value) = ldlt_pivots(m).unwrap_or_else(|bad| bad);
        ControlError::NotPositiveDefinite(NotPositiveDefinite { joint, value })
    })
}

/// The inverse of a square matrix: a non-finite entry is [`ControlError::NonFiniteValue`], a
/// singular matrix [`ControlError::Singular`] at the smallest pivot of Gaussian elimination
/// with partial pivoting.
pub(crate) fn inverse<const K: usize, S: Real>(
    quantity: &'static str,
    m: SMatrix<S, K, K>,
) -> Result<SMatrix<S, K, K>, ControlError> {
    matrix(quantity, &m)?;
    m.try_inverse().ok_or_else(|| {
        let (pivot, value) = smallest_lu_pivot(m);
        ControlError::Singular {
            quantity,
            index: Index::Pivot(pivot),
            value,
        }
    })
}

/// The pivot of smallest magnitude of `P m = L U` (partial pivoting), with its index.
fn smallest_lu_pivot<const K: usize, S: Real>(mut a: SMatrix<S, K, K>) -> (usize, f64) {
    let mut smallest = (0, S::of(f64::INFINITY));
    for c in 0..K {
        // `wide` is exact, so the order is that of the scalar's magnitudes.
        let p = (c..K)
            .max_by(|&i, &j| a[(i, c)].abs().wide().total_cmp(&a[(j, c)].abs().wide()))
            .unwrap_or(c);
        a.swap_rows(c, p);
        let pivot = a[(c, c)];
        if pivot.abs() < smallest.1.abs() {
            smallest = (c, pivot);
        }
        if pivot == S::zero() {
            continue;
        }
        for r in c + 1..K {
            let f = a[(r, c)] / pivot;
            for k in c..K {
                let v = f * a[(c, k)];
                a[(r, k)] -= v;
            }
        }
    }
    (smallest.0, smallest.1.wide())
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix3, Vector3};
    use std::string::ToString;

    #[test]
    fn each_check_names_the_entry_and_keeps_the_value() {
        let v = Vector3::new(1.0, 2.0, f64::NAN);
        let e = rows("task force", &v).unwrap_err();
        assert!(matches!(
            e,
            ControlError::NonFiniteValue { quantity: "task force", index: Index::Row(2), value }
                if value.is_nan()
        ));
        assert_eq!(e.to_string(), "non-finite task force at row 2 (NaN)");
        assert_eq!(
            joints("q", &Vector3::new(0.0, f64::INFINITY, 0.0))
                .unwrap_err()
                .to_string(),
            "non-finite q at joint 1 (inf)"
        );
        let mut m = Matrix3::<f64>::zeros();
        m[(2, 1)] = f64::NEG_INFINITY;
        assert_eq!(
            matrix("task Jacobian", &m).unwrap_err(),
            ControlError::NonFiniteValue {
                quantity: "task Jacobian",
                index: Index::Entry(2, 1),
                value: f64::NEG_INFINITY
            }
        );
        assert_eq!(
            scalar("t", f64::NAN).unwrap_err().to_string(),
            "non-finite t (NaN)"
        );
        assert!(state(0.0, &v, &v).is_err() && checked_rows("x", Vector3::<f64>::zeros()).is_ok());
    }

    #[test]
    fn a_failed_factorization_names_its_pivot() {
        // Rows 0 and 1 equal: the second LDLᵀ pivot is 0.
        let s = Matrix2::new(1.0, 1.0, 1.0, 1.0);
        let e = cholesky("J M⁻¹ Jᵀ", s).unwrap_err();
        assert_eq!(
            e,
            ControlError::Singular {
                quantity: "J M⁻¹ Jᵀ",
                index: Index::Pivot(1),
                value: 0.0
            }
        );
        assert_eq!(e.to_string(), "singular J M⁻¹ Jᵀ: pivot 1 is 0e0");
        let e = inverse("Φ", Matrix2::new(2.0, 4.0, 1.0, 2.0)).unwrap_err();
        assert!(matches!(
            e,
            ControlError::Singular { quantity: "Φ", index: Index::Pivot(1), value } if value == 0.0
        ));
        let mut indefinite = Matrix3::<f64>::identity();
        indefinite[(2, 2)] = -3.0;
        assert_eq!(
            inertia_cholesky("M", &indefinite).unwrap_err(),
            ControlError::NotPositiveDefinite(NotPositiveDefinite {
                joint: 2,
                value: -3.0
            })
        );
        assert!(inverse("I", Matrix3::<f64>::identity()).is_ok());
    }
}
