//! The adaptive law has one source: `AdaptiveController::step` runs the fixed-rate
//! `control::step::adaptive` with `h = t − t_prev`, so at sample times whose differences are
//! exact both give the same torques, estimates and projection counts, bit for bit.

use iqv_models::puma560::Puma560;
use iqv_runtime::control::adaptive::{AdaptiveController, AdaptiveGains, Bounds};
use iqv_runtime::control::joint::Switching;
use iqv_runtime::control::step::{self, AdaptiveStep};
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::trajectory::{Quintic, Trajectory};
use iqv_runtime::BaseRegressor;

#[test]
fn the_controller_is_the_fixed_rate_step() {
    let puma = Puma560::default();
    let start = SVector::from([0.0, -0.6, 0.5, 0.0, 0.4, 0.0]);
    let traj = Quintic::new(start, start + SVector::repeat(0.5), 2.0).unwrap();
    let gains = AdaptiveGains::<6, 36> {
        slope: SVector::repeat(8.0),
        kd: SVector::from([40.0, 60.0, 15.0, 0.3, 0.3, 0.05]),
        gamma: SVector::repeat(0.5),
    };
    let base = puma.base_parameters();
    let bounds = Bounds::around(&base, &base.map(|p| 0.01 * p.abs() + 1e-3));
    let switching = Switching::Saturation {
        gain: SVector::repeat(0.5),
        width: SVector::repeat(0.05),
    };
    let mut ctl = AdaptiveController::new(&puma, traj, gains);
    ctl.bounds = Some(bounds);
    ctl.switching = switching;
    // h = 1/4: every t_k − t_{k−1} below is exactly the period.
    let mut st = AdaptiveStep::new(gains, base, 0.25);
    st.bounds = Some(bounds);
    st.switching = switching;
    for k in 0..8 {
        let t = f64::from(k) * 0.25;
        let q = traj.sample(t).q + SVector::repeat(0.05);
        let qd = SVector::repeat(0.1);
        let a = ctl.step(t, &q, &qd).unwrap();
        let b = step::adaptive(&puma, &mut st, &q, &qd, &traj.sample(t)).unwrap();
        assert_eq!(a, b, "step {k}");
        assert_eq!(ctl.estimate(), &st.estimate, "step {k}");
        assert_eq!(ctl.last().projected, st.last.projected, "step {k}");
        assert_eq!(ctl.last().s, st.last.s, "step {k}");
    }
    assert!(st.last.projected > 0, "the bounds were active");
    // A failed controller step (a non-finite velocity) changes nothing: the next one, at
    // t_prev + 1/4 again, is the fixed-rate step's.
    let before = *ctl.estimate();
    let bad = SVector::from([f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert!(ctl.step(2.25, &start, &bad).is_err());
    assert_eq!(*ctl.estimate(), before);
    let a = ctl.step(2.0, &start, &SVector::zeros()).unwrap();
    let b = step::adaptive(&puma, &mut st, &start, &SVector::zeros(), &traj.sample(2.0)).unwrap();
    assert_eq!(a, b);
    assert_eq!(ctl.estimate(), &st.estimate);
}
