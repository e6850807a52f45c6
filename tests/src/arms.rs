//! Arms built from the bundled models by changing parameters, shared by the tests.

use iqv_models::ur5::Ur5Params;

/// A UR10-like arm: the UR5 model (`models/ur5.yaml` makes its geometry and inertias parameters)
/// with the UR10's published lengths, masses and centres of mass, and approximate inertia
/// cylinders (radius `r`, height `h` per link). Not a separate model file: the UR10 differs from
/// the UR5 only in these values.
#[must_use]
pub fn ur10_like() -> Ur5Params {
    Ur5Params {
        d1: 0.1273,
        a2: -0.612,
        a3: -0.5723,
        d4: 0.163941,
        d5: 0.1157,
        d6: 0.0922,
        m1: 7.1,
        m2: 12.7,
        m3: 4.27,
        m4: 2.0,
        m5: 2.0,
        m6: 0.365,
        // UR's centres of mass for the UR10, DH frame {i}.
        c1x: 0.021,
        c1y: 0.0,
        c1z: 0.027,
        c2x: 0.38,
        c2y: 0.0,
        c2z: 0.158,
        c3x: 0.24,
        c3y: 0.0,
        c3z: 0.068,
        c4x: 0.0,
        c4y: 0.007,
        c4z: 0.018,
        c5x: 0.0,
        c5y: 0.007,
        c5z: 0.018,
        c6x: 0.0,
        c6y: 0.0,
        c6z: -0.026,
        // Cylinders: the UR10's link lengths, the UR5's radii.
        r1: 0.075,
        h1: 0.1273,
        r2: 0.075,
        h2: 0.612,
        r3: 0.06,
        h3: 0.5723,
        r4: 0.06,
        h4: 0.12,
        r5: 0.06,
        h5: 0.12,
        r6: 0.0375,
        h6: 0.045,
    }
}
