//! A tiny deterministic PRNG (splitmix64) for reproducible random states in tests and benches.

use nalgebra::SVector;

/// splitmix64 (Steele, Lea, Flood 2014): one 64-bit state, full period, good enough for tests.
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// A generator seeded with `seed`; the same seed always gives the same sequence.
    pub fn new(seed: u64) -> Self {
        Rng { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// A vector with independent components uniform in `[lo, hi)`.
    pub fn svector<const N: usize>(&mut self, lo: f64, hi: f64) -> SVector<f64, N> {
        SVector::<f64, N>::from_fn(|_, _| self.uniform(lo, hi))
    }

    /// A random state `(q, qd, qdd)`: positions in `[-π, π)`, velocities in `[-2, 2)`,
    /// accelerations in `[-5, 5)`.
    pub fn state<const N: usize>(&mut self) -> (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>) {
        let pi = std::f64::consts::PI;
        let q = self.svector(-pi, pi);
        let qd = self.svector(-2.0, 2.0);
        let qdd = self.svector(-5.0, 5.0);
        (q, qd, qdd)
    }

    /// A random free-flyer state `(q, v, w)`: `q` uniform in `[-1.5, 1.5)` with its quaternion
    /// `q[3..7]` normalized (Pinocchio's `[p, quat, joints]`), `v` in `±v_max`, the third vector
    /// (an acceleration or a generalized force) in `±w_max`.
    pub fn floating_state<const NQ: usize, const NV: usize>(
        &mut self,
        v_max: f64,
        w_max: f64,
    ) -> (SVector<f64, NQ>, SVector<f64, NV>, SVector<f64, NV>) {
        let mut q: SVector<f64, NQ> = self.svector(-1.5, 1.5);
        let n = q.fixed_rows::<4>(3).norm();
        for i in 3..7 {
            q[i] /= n;
        }
        (q, self.svector(-v_max, v_max), self.svector(-w_max, w_max))
    }
}
