//! Small linear algebra for the importer: 3×3 matrices, URDF roll–pitch–yaw both ways, rigid
//! frames, and the tidying of rounding noise in computed values.

pub(super) type Vec3 = [f64; 3];
pub(super) type Mat3 = [[f64; 3]; 3];

pub(super) const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub(super) fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

pub(super) fn mat_vec(a: &Mat3, v: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

pub(super) fn transpose(a: &Mat3) -> Mat3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[j][i]))
}

/// `R·I·Rᵀ`: a tensor given in the axes of a frame with orientation `R`, in the outer axes.
pub(super) fn rotate_tensor(r: &Mat3, i: &Mat3) -> Mat3 {
    let mut m = mat_mul(&mat_mul(r, i), &transpose(r));
    // Symmetric by construction; make it exactly so.
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        let s = 0.5 * (m[a][b] + m[b][a]);
        m[a][b] = s;
        m[b][a] = s;
    }
    m
}

/// URDF roll–pitch–yaw (fixed axes X, Y, Z): `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
pub fn rpy_to_matrix([roll, pitch, yaw]: Vec3) -> Mat3 {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// Inverse of [`rpy_to_matrix`] for a rotation matrix, with `pitch ∈ [−π/2, π/2]`.
///
/// Yaw comes from the first column; the yaw is then undone (`M = Rz(−yaw)·R = Ry(p)·Rx(r)`) and
/// pitch and roll are read from `M`, whose second row `(0, cos r, −sin r)` stays well
/// conditioned even at gimbal lock. At (or within 1e-12 of) gimbal lock the first column gives
/// no yaw; it is set to 0 and the whole rotation about the vertical goes into the roll.
pub fn matrix_to_rpy(r: &Mat3) -> Vec3 {
    let h = r[0][0].hypot(r[1][0]);
    let yaw = if h < 1e-12 {
        0.0
    } else {
        r[1][0].atan2(r[0][0])
    };
    let (sy, cy) = yaw.sin_cos();
    let m00 = cy * r[0][0] + sy * r[1][0];
    let m11 = cy * r[1][1] - sy * r[0][1];
    let m12 = cy * r[1][2] - sy * r[0][2];
    let pitch = (-r[2][0]).atan2(m00);
    let roll = (-m12).atan2(m11);
    [roll, pitch, yaw]
}

/// Zeroes rounding noise in computed values: entries below `1e-14 ×` the largest one (and
/// below 1e-15 in absolute terms for vectors of lengths or angles).
pub(super) fn tidy_tensor(mut m: Mat3) -> Mat3 {
    let scale = m.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
    for x in m.iter_mut().flatten() {
        if x.abs() <= 1e-14 * scale {
            *x = 0.0;
        }
    }
    m
}

pub(super) fn tidy_vec(v: Vec3) -> Vec3 {
    v.map(|x| if x.abs() < 1e-15 { 0.0 } else { x })
}

/// A rigid transform: `rot` (columns: child axes in parent coordinates) and `pos`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Frame {
    pub(super) rot: Mat3,
    pub(super) pos: Vec3,
}

impl Frame {
    pub(super) const IDENTITY: Frame = Frame {
        rot: IDENTITY,
        pos: [0.0; 3],
    };

    pub(super) fn from_pose(p: &urdf_rs::Pose) -> Frame {
        Frame {
            rot: rpy_to_matrix(*p.rpy),
            pos: *p.xyz,
        }
    }

    pub(super) fn then(&self, other: &Frame) -> Frame {
        let t = mat_vec(&self.rot, &other.pos);
        Frame {
            rot: mat_mul(&self.rot, &other.rot),
            pos: [0, 1, 2].map(|i| self.pos[i] + t[i]),
        }
    }

    pub(super) fn apply(&self, v: &Vec3) -> Vec3 {
        let t = mat_vec(&self.rot, v);
        [0, 1, 2].map(|i| self.pos[i] + t[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Mat3, b: &Mat3, tol: f64) -> bool {
        a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn rpy_round_trips_including_gimbal_lock() {
        use std::f64::consts::FRAC_PI_2;
        let mut cases = vec![
            [0.0, 0.0, 0.0],
            [0.1, -0.2, 0.3],
            [3.0, 1.5, -3.0],
            [0.3, FRAC_PI_2, 0.0],
            [0.3, -FRAC_PI_2, 1.2],
            [-2.0, FRAC_PI_2 - 1e-9, 0.7],
            [1.0, -FRAC_PI_2 + 1e-13, -0.4],
            [std::f64::consts::PI, 0.0, std::f64::consts::PI],
        ];
        // A deterministic spread of angles.
        let mut s = 12345u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..500 {
            cases.push([
                (next() - 0.5) * 6.5,
                (next() - 0.5) * 3.2,
                (next() - 0.5) * 6.5,
            ]);
        }
        for rpy in cases {
            let r = rpy_to_matrix(rpy);
            let back = matrix_to_rpy(&r);
            assert!(
                close(&rpy_to_matrix(back), &r, 1e-12),
                "{rpy:?} -> {back:?}"
            );
            assert!(back[1].abs() <= FRAC_PI_2 + 1e-15);
        }
        // Composed rotations at exact gimbal lock come out canonical.
        let r = mat_mul(
            &rpy_to_matrix([0.0, FRAC_PI_2, 0.0]),
            &rpy_to_matrix([0.3, 0.0, 0.0]),
        );
        let back = matrix_to_rpy(&r);
        assert!((back[0] - 0.3).abs() < 1e-12 && back[2] == 0.0, "{back:?}");
    }
}
