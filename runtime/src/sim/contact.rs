//! A compliant planar environment: a circular obstacle that acts as a spring-damper along its
//! normal while a point penetrates it (the contact model of Šabanović & Uzunović's experiment,
//! mechanisms.md §8; `λ = D_e ė + K_e e` in the penetration `e`).

use nalgebra::Vector2;

/// A disc of radius `radius` about `centre` with contact stiffness `K_e` and damping `D_e`.
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::Vector2;
/// use iqv_runtime::sim::contact::CircularObstacle;
/// // A disc of radius 0.1 m at (0.5, 0): 5 kN/m, 50 N·s/m.
/// let wall = CircularObstacle { centre: Vector2::new(0.5, 0.0), radius: 0.1, stiffness: 5e3, damping: 50.0 };
/// let x = Vector2::new(0.401, 0.0); // 1 mm inside
/// assert!(wall.in_contact(&x));
/// assert!((wall.force(&x, &Vector2::zeros()) - Vector2::new(-5.0, 0.0)).norm() < 1e-9);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CircularObstacle {
    pub centre: Vector2<f64>,
    pub radius: f64,
    /// Contact stiffness `K_e` [N/m].
    pub stiffness: f64,
    /// Contact damping `D_e` [N s/m].
    pub damping: f64,
}

impl CircularObstacle {
    /// The signed distance `φ_e(x) = ‖x − c‖ − R`: negative while the point penetrates.
    #[must_use]
    pub fn distance(&self, x: &Vector2<f64>) -> f64 {
        (x - self.centre).norm() - self.radius
    }

    /// Whether the point penetrates the obstacle (contact only when penetrating).
    #[must_use]
    pub fn in_contact(&self, x: &Vector2<f64>) -> bool {
        self.distance(x) < 0.0
    }

    /// The outward unit normal at the point's direction from the centre (`None` at the centre,
    /// where it is undefined).
    #[must_use]
    pub fn normal(&self, x: &Vector2<f64>) -> Option<Vector2<f64>> {
        let d = x - self.centre;
        let n = d.norm();
        (n > 0.0).then(|| d / n)
    }

    /// The force the obstacle exerts on a point at `x` moving with `ẋ`: `(K_e p − D_e ṗ_out) n`
    /// with penetration `p = −φ_e` and outward normal `n`, while penetrating; zero outside. The
    /// magnitude is clipped at zero, so the damper never pulls the point in (no adhesion).
    #[must_use]
    pub fn force(&self, x: &Vector2<f64>, xd: &Vector2<f64>) -> Vector2<f64> {
        let p = -self.distance(x);
        match self.normal(x) {
            Some(n) if p > 0.0 => {
                // ṗ = −n·ẋ: the penetration grows while the point moves inwards.
                let p_dot = -n.dot(xd);
                n * (self.stiffness * p + self.damping * p_dot).max(0.0)
            }
            _ => Vector2::zeros(),
        }
    }
}

/// Counts the switches between free motion and contact along a sampled run.
///
/// # Example
/// ```
/// use iqv_runtime::sim::contact::ContactCounter;
/// let mut c = ContactCounter::default();
/// for in_contact in [false, true, true, false, true] {
///     c.record(in_contact);
/// }
/// assert_eq!((c.contacts_made, c.transitions), (2, 3));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ContactCounter {
    state: Option<bool>,
    /// Number of free → contact and contact → free switches seen.
    pub transitions: usize,
    /// Number of free → contact switches (contacts made).
    pub contacts_made: usize,
}

impl ContactCounter {
    /// Records the contact state of the next sample.
    pub fn record(&mut self, in_contact: bool) {
        if let Some(prev) = self.state {
            if prev != in_contact {
                self.transitions += 1;
                if in_contact {
                    self.contacts_made += 1;
                }
            }
        }
        self.state = Some(in_contact);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obstacle() -> CircularObstacle {
        CircularObstacle {
            centre: Vector2::new(0.55, 0.35),
            radius: 0.1,
            stiffness: 2000.0,
            damping: 20.0,
        }
    }

    #[test]
    fn pushes_out_along_the_normal_only_while_penetrating() {
        let o = obstacle();
        let outside = Vector2::new(0.44, 0.35);
        assert!(!o.in_contact(&outside));
        assert_eq!(o.force(&outside, &Vector2::new(1.0, 0.0)), Vector2::zeros());
        // 1 mm inside the leftmost point, at rest: K_e · 1 mm along −x.
        let inside = Vector2::new(0.451, 0.35);
        let f = o.force(&inside, &Vector2::zeros());
        assert!((f - Vector2::new(-2.0, 0.0)).norm() < 1e-9, "{f}");
        // Moving inwards at 0.1 m/s adds D_e · 0.1 = 2 N; moving out fast never pulls.
        let f = o.force(&inside, &Vector2::new(0.1, 0.0));
        assert!((f - Vector2::new(-4.0, 0.0)).norm() < 1e-9, "{f}");
        assert_eq!(o.force(&inside, &Vector2::new(-1.0, 0.0)), Vector2::zeros());
        // At the top of the disc the force points up.
        let top = Vector2::new(0.55, 0.449);
        let f = o.force(&top, &Vector2::zeros());
        assert!(f[1] > 1.9 && f[0].abs() < 1e-9, "{f}");
        assert!(o.force(&o.centre, &Vector2::zeros()) == Vector2::zeros());
    }

    #[test]
    fn counter_sees_every_switch() {
        let mut c = ContactCounter::default();
        for s in [false, false, true, true, false, true, false, false] {
            c.record(s);
        }
        assert_eq!((c.transitions, c.contacts_made), (4, 2));
    }
}
