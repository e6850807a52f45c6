//! The runtime's model traits for [`FloatingOracle`], so the runtime's generic code (the
//! floating simulator, [`iqv_runtime::forward::numeric_forward_dynamics_into`]) runs on the
//! oracle exactly as on a generated floating model. Each method forwards to the oracle's own
//! algorithm; nothing is recomputed here.

use super::FloatingOracle;
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::{Dynamics, FloatingBase, ForwardDynamics, Mechanism};

/// The oracle is built from any model at run time, so its names are placeholders.
impl<const NV: usize, const NQ: usize> Mechanism<NV, NQ> for FloatingOracle<NV, NQ> {
    const NAME: &'static str = "floating_oracle";
    const JOINT_NAMES: [&'static str; NV] = ["v"; NV];
    const PARAMETER_NAMES: &'static [&'static str] = &[];
}

impl<const NV: usize, const NQ: usize> FloatingBase<NV, NQ> for FloatingOracle<NV, NQ> {
    const CONFIGURATION_NAMES: [&'static str; NQ] = ["q"; NQ];
    const ROOT_LINK: &'static str = "root";
}

impl<const NV: usize, const NQ: usize> Dynamics<NV, f64, NQ> for FloatingOracle<NV, NQ> {
    fn mass_matrix_into(&self, q: &SVector<f64, NQ>, out: &mut SMatrix<f64, NV, NV>) {
        *out = self.mass_matrix(q);
    }
    fn coriolis_vector_into(
        &self,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
        out: &mut SVector<f64, NV>,
    ) {
        *out = self.coriolis(q, v);
    }
    fn gravity_into(&self, q: &SVector<f64, NQ>, out: &mut SVector<f64, NV>) {
        *out = FloatingOracle::gravity(self, q);
    }
    fn friction_into(&self, v: &SVector<f64, NV>, out: &mut SVector<f64, NV>) {
        *out = FloatingOracle::friction(self, v);
    }
    /// The trait's `τ` includes friction; the oracle's `inverse_dynamics` does not.
    fn inverse_dynamics_into(
        &self,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
        vd: &SVector<f64, NV>,
        out: &mut SVector<f64, NV>,
    ) {
        *out = FloatingOracle::inverse_dynamics(self, q, v, vd) + FloatingOracle::friction(self, v);
    }
    fn kinetic_energy(&self, q: &SVector<f64, NQ>, v: &SVector<f64, NV>) -> f64 {
        FloatingOracle::kinetic_energy(self, q, v)
    }
    fn potential_energy(&self, q: &SVector<f64, NQ>) -> f64 {
        FloatingOracle::potential_energy(self, q)
    }
}

/// The runtime's numeric default: Cholesky of the oracle's `M` on `τ − C v − G − F`.
impl<const NV: usize, const NQ: usize> ForwardDynamics<NV, f64, NQ> for FloatingOracle<NV, NQ> {}
