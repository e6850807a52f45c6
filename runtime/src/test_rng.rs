//! The unit tests' deterministic generator (xorshift64*); each test module adds the samplers it
//! needs as inherent methods.

/// xorshift64*, seeded by its state.
pub(crate) struct Rng(pub u64);

impl Rng {
    /// Uniform in `[-1, 1)`.
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        (x as f64) / (1u64 << 52) as f64 - 1.0
    }
}
