//! Mass properties: a URDF `<inertial>` in a chosen frame, and the rigid union of bodies
//! (parallel-axis theorem) for links merged through fixed joints.

use urdf_rs::Inertial;

use super::geometry::{rotate_tensor, rpy_to_matrix, tidy_tensor, tidy_vec, Frame, Mat3, Vec3};

/// Mass, centre of mass and inertia about the centre of mass, all in one frame.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct MassProps {
    pub(super) mass: f64,
    pub(super) com: Vec3,
    pub(super) inertia: Mat3,
}

/// A URDF link's `<inertial>`, in the frame `frame` (`None`: the link frame itself).
pub(super) fn mass_props(inertial: &Inertial, frame: Option<&Frame>) -> MassProps {
    let o = &inertial.origin;
    let i = &inertial.inertia;
    let mut inertia = [
        [i.ixx, i.ixy, i.ixz],
        [i.ixy, i.iyy, i.iyz],
        [i.ixz, i.iyz, i.izz],
    ];
    let mut com = *o.xyz;
    if *o.rpy != [0.0; 3] {
        inertia = tidy_tensor(rotate_tensor(&rpy_to_matrix(*o.rpy), &inertia));
    }
    if let Some(f) = frame {
        com = tidy_vec(f.apply(&com));
        inertia = tidy_tensor(rotate_tensor(&f.rot, &inertia));
    }
    MassProps {
        mass: inertial.mass.value,
        com,
        inertia,
    }
}

/// The rigid union of bodies given in one frame.
pub(super) fn combine(parts: &[MassProps]) -> MassProps {
    if let [one] = parts {
        return one.clone();
    }
    let mass: f64 = parts.iter().map(|p| p.mass).sum();
    let com = if mass > 0.0 {
        tidy_vec([0, 1, 2].map(|k| parts.iter().map(|p| p.mass * p.com[k]).sum::<f64>() / mass))
    } else {
        [0.0; 3]
    };
    let mut inertia = [[0.0; 3]; 3];
    for p in parts {
        let d = [0, 1, 2].map(|k| p.com[k] - com[k]);
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for a in 0..3 {
            for b in 0..3 {
                let delta = if a == b { d2 } else { 0.0 };
                inertia[a][b] += p.inertia[a][b] + p.mass * (delta - d[a] * d[b]);
            }
        }
    }
    MassProps {
        mass,
        com,
        inertia: tidy_tensor(inertia),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_axis_of_two_point_masses() {
        let p = |m: f64, x: f64| MassProps {
            mass: m,
            com: [x, 0.0, 0.0],
            inertia: [[0.0; 3]; 3],
        };
        let c = combine(&[p(1.0, 0.0), p(3.0, 2.0)]);
        assert_eq!(c.mass, 4.0);
        assert_eq!(c.com, [1.5, 0.0, 0.0]);
        // 1·1.5² + 3·0.5² = 3 about y and z
        assert_eq!(
            c.inertia,
            [[0.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 3.0]]
        );
    }
}
