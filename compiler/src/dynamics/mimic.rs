//! Mimic joints by coordinate reduction. A mimic joint `j` follows coordinate `c`:
//! `q_j = a·q_c + b`, so `q̇_j = a·q̇_c`, `q̈_j = a·q̈_c`. The bodies stay per joint and see these
//! expressions as their joint inputs; the joint-level outputs are reduced with the constant
//! incidence `A` (`A_jc = a`, one nonzero per row): `M_r = AᵀMA`, `C_r = AᵀCA` (so
//! `Ṁ_r − 2C_r = Aᵀ(Ṁ − 2C)A` stays skew), `τ_r = Aᵀτ`, `G_r = AᵀG`, `F_r = AᵀF` (the mimic
//! joint's friction at `a·q̇_c`), `J_r = JA`. The energies need nothing: they are functions of
//! the joint inputs. Quantities obtained by differentiating in the coordinates (the
//! Christoffel forms of `Ṁ`, `C` from `M_r`, task Jacobians) are reduced already, because the
//! joint inputs are expressions of the coordinate symbols.
//!
//! A floating base's six velocity coordinates stay as they are: with them `A` is
//! `L = diag(I₆, A)` (`q = [base 7 | coordinates]`, `v = [base 6 | coordinate rates]`), the same
//! reduction of every vector and matrix over `v` (`M_r = LᵀML`, `C_r = LᵀCL`, `τ_r = Lᵀτ`,
//! frame Jacobians `J L`).

use super::bodies::Inputs;
use super::root::BASE_NV;
use crate::expr::{Graph, Id};
use crate::model::Model;

/// The incidence `A`: for each row of the full vectors (the base's six, then each joint), its
/// coordinate and the multiplier (`None`: 1, the coordinate's own joint or a base row).
pub(super) struct Reduction {
    of: Vec<(usize, Option<Id>)>,
    /// Rows of a floating base in front of the joints' (0 for a fixed base), kept as they are.
    base: usize,
    n: usize,
}

impl Reduction {
    /// `None` when the model has no mimic joint (every quantity is then built exactly as
    /// without this stage). A floating model's vectors and matrices are over `v`: its six base
    /// rows come first and map to themselves.
    pub(super) fn new(model: &Model, g: &mut Graph, params: &[Id]) -> Option<Reduction> {
        if !model.has_mimic() {
            return None;
        }
        let base = if model.floating.is_some() { BASE_NV } else { 0 };
        let coords = model.coordinate_joints();
        let coordinate = |j: usize| {
            base + coords.iter().position(|&k| k == j).expect(
                "internal compiler error: a mimic joint follows a joint that is no coordinate",
            )
        };
        let joints = (model.joints.iter().enumerate()).map(|(i, j)| match &j.mimic {
            None => (coordinate(i), None),
            Some(m) => (coordinate(m.joint), Some(m.multiplier.to_dag(g, params))),
        });
        let of = (0..base).map(|k| (k, None)).chain(joints).collect();
        Some(Reduction {
            of,
            base,
            n: base + coords.len(),
        })
    }

    /// The joint inputs from the coordinate inputs `coord` (the joints' parts only, without a
    /// floating base's): `a·q_c + b`, `a·q̇_c`, `a·q̈_c` for a mimic joint, the coordinate
    /// itself otherwise.
    pub(super) fn joint_inputs(&self, g: &mut Graph, model: &Model, coord: &Inputs) -> Inputs {
        let mut inp = Inputs {
            params: coord.params.clone(),
            q: Vec::new(),
            qd: Vec::new(),
            qdd: Vec::new(),
        };
        for (j, &(c, a)) in model.joints.iter().zip(&self.of[self.base..]) {
            let c = c - self.base;
            let (q, qd, qdd) = (coord.q[c], coord.qd[c], coord.qdd[c]);
            match (a, &j.mimic) {
                (Some(a), Some(m)) => {
                    let scaled = g.mul(a, q);
                    let b = m.offset.to_dag(g, &coord.params);
                    inp.q.push(g.add(scaled, b));
                    inp.qd.push(g.mul(a, qd));
                    inp.qdd.push(g.mul(a, qdd));
                }
                _ => {
                    inp.q.push(q);
                    inp.qd.push(qd);
                    inp.qdd.push(qdd);
                }
            }
        }
        inp
    }

    /// `Σ_j a_j x_j` over the joints of coordinate `c` (a single unscaled term is itself).
    fn combine(&self, g: &mut Graph, c: usize, x: &dyn Fn(usize) -> Id) -> Id {
        let joints: Vec<usize> = (0..self.of.len()).filter(|&j| self.of[j].0 == c).collect();
        if let [j] = joints[..] {
            if self.of[j].1.is_none() {
                return x(j);
            }
        }
        let terms: Vec<(Id, f64)> = joints
            .iter()
            .map(|&j| {
                let v = x(j);
                (self.of[j].1.map_or(v, |a| g.mul(a, v)), 1.0)
            })
            .collect();
        g.sum_terms(0.0, terms)
    }

    /// `Aᵀv` for a joint-level vector (over `v`: the base's rows first, on a floating base).
    pub(super) fn vector(&self, g: &mut Graph, v: &[Id]) -> Vec<Id> {
        (0..self.n).map(|c| self.combine(g, c, &|j| v[j])).collect()
    }

    /// `JA` for joint-level columns (rows of any length of joint-level entries, the base's
    /// first on a floating base).
    pub(super) fn columns(&self, g: &mut Graph, rows: &[Vec<Id>]) -> Vec<Vec<Id>> {
        rows.iter()
            .map(|r| (0..self.n).map(|c| self.combine(g, c, &|j| r[j])).collect())
            .collect()
    }

    /// `AᵀXA` for a joint-level square matrix; `symmetric`: build the upper triangle and share
    /// its nodes with the lower one (as `M` does).
    pub(super) fn matrix(&self, g: &mut Graph, x: &[Vec<Id>], symmetric: bool) -> Vec<Vec<Id>> {
        let xa = self.columns(g, x);
        let n = self.n;
        let mut out = vec![vec![g.zero(); n]; n];
        for c in 0..n {
            for d in 0..n {
                if symmetric && d < c {
                    out[c][d] = out[d][c];
                } else {
                    out[c][d] = self.combine(g, c, &|j| xa[j][d]);
                }
            }
        }
        out
    }
}
