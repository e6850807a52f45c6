//! Stage 3: symbolic dynamics on the shared expression DAG.
//!
//! The recursive algorithms run on symbolic values (as SYMORO's customised Newton–Euler does),
//! so every intermediate is a shared node and nothing is ever multiplied out. One file per
//! algorithm:
//! - `bodies`: the rigid bodies in their joint's motion frames (inertia moved there once, from
//!   parameters only); `spatial`: 6D inertia products and transforms;
//! - `newton_euler`: customised Newton–Euler (Khalil–Kleinfinger) for `τ` and `C q̇`, and `G`
//!   from composite first moments; `rnea`: the spatial (Featherstone) recursion, kept as the
//!   reference the tests compare them with (it measured more operations for every quantity);
//! - `crba`: the composite-rigid-body algorithm for `M`;
//! - `christoffel`: `Ṁ` and the skew form `C = ½(Ṁ + S)` from memoised partial derivatives
//!   `∂M/∂q_k` (`partials`) or one forward-mode rate pass (`rates`), or `C` by the recursion
//!   over the tree (`coriolis`) and `Ṁ = C + Cᵀ`, whichever costs less;
//! - `forward`: forward dynamics `q̈ = M⁻¹(τ − b)` by `M = LᵀDL` from the tips or by the
//!   articulated-body algorithm (`aba`), whichever costs less;
//! - `energy`: kinetic energy from classical origin velocities, potential energy;
//! - `frames`, `tasks`: link-frame poses, geometric Jacobians and task maps;
//! - `mechanism`, `pose_body`, `constraints`: closed chains from first principles.
//!
//! Each body is expressed in its joint's *motion frame* (the joint frame after the joint's own
//! motion), where the motion subspace is the constant axis `u`: for DH joints `u = z`, so `S`
//! selects one component and the projections cost nothing.

mod aba;
mod algebra;
mod bodies;
mod christoffel;
mod constraints;
mod coriolis;
#[cfg(test)]
mod coriolis_tests;
mod crba;
mod energy;
pub mod forward;
#[cfg(test)]
mod forward_floating_tests;
mod forward_mimic;
#[cfg(test)]
mod forward_mimic_tests;
mod frames;
pub mod grouping;
mod mechanism;
mod mimic;
#[cfg(test)]
mod mimic_tests;
mod newton_euler;
mod partials;
mod pose_body;
mod rates;
#[cfg(test)]
mod recursion_tests;
pub mod regressor;
#[cfg(test)]
mod regressor_floating_tests;
#[cfg(test)]
mod rnea;
mod root;
#[cfg(test)]
mod root_tests;
mod slotine_li;
#[cfg(test)]
mod slotine_li_tests;
mod spatial;
mod tasks;

use crate::expr::{Differentiator, Graph, Id, Sym};
use crate::model::Model;
use algebra::{M3, V3};
use bodies::{bodies, expr3, Inputs};

/// What to derive symbolically and how.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Replace parameters by their default values (constant folding then removes them).
    pub bake_parameters: bool,
    /// Keep the standard inertial parameters (no grouping into base parameters): for tests and
    /// measurements; every quantity is the same.
    pub standard_parameters: bool,
    /// Leave `Ṁ` and `C` empty (no `n³` partials) when nothing selected needs them.
    pub skip_christoffel: bool,
    /// Build the forward dynamics ([`Quantities::forward_dynamics`]).
    pub forward_dynamics: bool,
    /// Build only this forward-dynamics algorithm instead of the cheaper (for tests).
    pub forward_algorithm: Option<forward::Algorithm>,
}

/// The symbolic quantities of one mechanism, all nodes of one graph.
#[derive(Clone, Debug)]
pub struct Quantities {
    pub dof: usize,
    /// `M(q)`, full (symmetric entries share one node).
    pub mass_matrix: Vec<Vec<Id>>,
    /// `Ṁ(q, q̇)` (empty with [`Options::skip_christoffel`], as is `coriolis_matrix`).
    pub mass_matrix_dot: Vec<Vec<Id>>,
    /// Christoffel-form `C(q, q̇)`.
    pub coriolis_matrix: Vec<Vec<Id>>,
    /// `C(q, q̇) q̇` by Newton–Euler.
    pub coriolis_vector: Vec<Id>,
    pub gravity: Vec<Id>,
    pub friction: Vec<Id>,
    pub inverse_dynamics: Vec<Id>,
    pub kinetic_energy: Id,
    pub potential_energy: Id,
    /// World pose and geometric Jacobian of every link frame, in joint order, then of the
    /// named frames.
    pub frames: Vec<Frame>,
    /// Task maps, in model order.
    pub tasks: Vec<TaskQuantities>,
    /// Holonomic constraints of a closed-chain mechanism.
    pub constraints: Option<ConstraintQuantities>,
    /// `q̈(q, q̇, τ)` of a joint tree, if [`Options::forward_dynamics`].
    pub forward_dynamics: Option<forward::ForwardQuantities>,
}

/// One step of a closed-form dependent solution: constraint `A sin p + B cos p + C = 0` (or
/// `a p + C = 0`) in the single coordinate `p` still unknown, its other terms known.
#[derive(Clone, Debug)]
pub struct ClosedFormStage {
    pub coordinate: usize,
    /// The two solutions `δ ± acos(−C/R)` (`δ = atan2(A, B)`, `R = √(A² + B²)`), or the linear
    /// solution twice.
    pub candidates: [Id; 2],
    /// Must lie in [−1, 1] for a real solution (0 for a linear stage).
    pub ratio: Id,
    /// Must be non-zero (`R`, or the linear coefficient).
    pub scale: Id,
}

/// `Φ(Q)`, `Φ_Q = ∂Φ/∂Q` and the acceleration bias `Φ̇_Q Q̇` of a closed-chain mechanism.
#[derive(Clone, Debug)]
pub struct ConstraintQuantities {
    pub phi: Vec<Id>,
    /// m×n, row-major.
    pub jacobian: Vec<Vec<Id>>,
    pub bias: Vec<Id>,
    pub independent: Vec<usize>,
    /// `L(q) = ∂Q/∂q` (n×d, rows of the dependent coordinates `−Φ_p⁻¹Φ_q`, of the independent
    /// ones unit rows) and `L̇ = Σ_k ∂L/∂Q_k Q̇_k`.
    pub reduced_map: Vec<Vec<Id>>,
    pub reduced_map_dot: Vec<Vec<Id>>,
    /// `det Φ_p` and the product of the row norms of `Φ_Q`: the map is singular (a dead point)
    /// where `|det Φ_p|` is negligible against that scale.
    pub det: Id,
    pub det_scale: Id,
    /// Named outputs: (name, value, rate).
    pub outputs: Vec<(String, Id, Id)>,
    /// Generalized applied forces `Q_A(Q, Q̇) = Σ J_Pᵀ F + J_ωᵀ τ`.
    pub applied: Vec<Id>,
    /// A closed-form solution of the dependent coordinates, one at a time, if the compiler
    /// found one (empty otherwise).
    pub closed_form: Vec<ClosedFormStage>,
    pub actuated: Vec<usize>,
    /// The reduced model in the independent coordinates: `A = LᵀML` (d×d), `N1 = ML̇ + CL`
    /// (n×d) and `LᵀG` (d).
    pub reduced_inertia: Vec<Vec<Id>>,
    pub n1: Vec<Vec<Id>>,
    pub reduced_gravity: Vec<Id>,
}

/// A link frame or named frame in base coordinates.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The link's name (or the joint's, for a joint without a link), or the named frame's.
    pub name: String,
    /// Columns are the frame's axes in base coordinates.
    pub rotation: [[Id; 3]; 3],
    pub position: [Id; 3],
    /// Geometric Jacobian, 6×n row-major: rows 0–2 the origin's linear velocity, rows 3–5 the
    /// angular velocity, both in base coordinates.
    pub jacobian: Vec<Vec<Id>>,
}

/// `x(q)`, `J = ∂x/∂q`, `J̇` and `J̇ q̇` of one task.
#[derive(Clone, Debug)]
pub struct TaskQuantities {
    pub name: String,
    /// The plain coordinates' values (the orientation rows are not among them).
    pub value: Vec<Id>,
    /// `(k, R)`: the rows `k..k+3` are the rotation vector of the link frame's rotation `R`
    /// (row-major entries), their Jacobian rows its angular-velocity rows.
    pub orientation: Option<(usize, [[Id; 3]; 3])>,
    pub jacobian: Vec<Vec<Id>>,
    pub jacobian_dot: Vec<Vec<Id>>,
    pub jacobian_dot_qd: Vec<Id>,
}

/// Each joint's friction `F_i = f_v q̇_i + f_c sign(q̇_i)`, with the rate `qd[i]` of joint `i`.
fn joint_friction(model: &Model, g: &mut Graph, inp: &Inputs, qd: &[Id]) -> Vec<Id> {
    (model.joints.iter().enumerate())
        .map(|(i, j)| {
            let fv = j.viscous.to_dag(g, &inp.params);
            let fc = j.coulomb.to_dag(g, &inp.params);
            let visc = g.mul(fv, qd[i]);
            let sgn = g.call(crate::expr::Func::Sign, qd[i]);
            let coul = g.mul(fc, sgn);
            g.add(visc, coul)
        })
        .collect()
}

/// [`derive`] for a floating base (a joint tree, `select::resolve` checks): the root body in
/// every recursion, the six base rows and columns first, `C` by the recursion only, the frames
/// in the world, tasks over `v` (`J_v`, `J̇ v` along `q̇ = G v`), forward dynamics over `v`
/// (`LᵀDL` or ABA, the cheaper). Mimic joints: the fixed base's reduction (`mimic`) with the
/// base rows kept, `L = diag(I₆, A)`, and forward dynamics by `forward_mimic` (as on a fixed base).
fn derive_floating(model: &Model, g: &mut Graph, opts: &Options, inp: &Inputs) -> Quantities {
    let n = model.joints.len();
    let mut rt = root::root(model, g, &inp.params)
        .expect("internal compiler error: a floating model without its root");
    let reduction = mimic::Reduction::new(model, g, &inp.params);
    let joint_inputs = reduction.as_ref().map(|r| r.joint_inputs(g, model, inp));
    let jinp = joint_inputs.as_ref().unwrap_or(inp);
    let reduce = |g: &mut Graph, v: Vec<Id>| match &reduction {
        Some(r) => r.vector(g, &v),
        None => v,
    };
    let (bs, afters) = bodies(model, g, jinp);
    let order = &model.order;
    let (bs, _) = grouping::group_root(g, bs, order, !opts.standard_parameters, Some(&mut rt));
    let gravity = expr3(g, &model.gravity, &inp.params);
    let zeros = vec![g.zero(); n];
    let mass_matrix = crba::crba_root(g, &bs, order, Some(&rt));
    let mass_matrix = match &reduction {
        Some(r) => r.matrix(g, &mass_matrix, true),
        None => mass_matrix,
    };
    let gravity_torque = newton_euler::gravity_torques_root(g, &bs, order, gravity, Some(&rt));
    let gravity_torque = reduce(g, gravity_torque);
    let moving = rt.without(g, false);
    let coriolis_vector =
        newton_euler::newton_euler_root(g, &bs, order, &jinp.qd, &zeros, None, Some(&moving));
    let coriolis_vector = reduce(g, coriolis_vector);
    let rigid = newton_euler::newton_euler_root(
        g,
        &bs,
        order,
        &jinp.qd,
        &jinp.qdd,
        Some(gravity),
        Some(&rt),
    );
    let rigid = reduce(g, rigid);
    // No friction on the base's six rows.
    let mut friction = vec![g.zero(); root::BASE_NV];
    friction.extend(joint_friction(model, g, inp, &jinp.qd));
    let friction = reduce(g, friction);
    let inverse_dynamics: Vec<Id> = rigid
        .iter()
        .zip(&friction)
        .map(|(&t, &f)| g.add(t, f))
        .collect();
    let kinetic_energy = energy::kinetic_root(g, &bs, order, &jinp.qd, Some(&rt));
    let potential_energy = energy::potential_root(g, &bs, order, gravity, Some(&rt));
    let mut dm = Differentiator::new();
    let (mass_matrix_dot, coriolis_matrix) = if opts.skip_christoffel {
        (Vec::new(), Vec::new())
    } else {
        let tree = christoffel::Tree {
            bs: &bs,
            order,
            joint_qd: &jinp.qd,
            reduction: reduction.as_ref(),
        };
        christoffel::christoffel_floating(g, &mass_matrix, &tree, &inp.qd, &rt, &mut dm)
    };
    let relative = frames::frames(model, g, &bs, &afters, order, &inp.params);
    let mut frames = frames::in_world(g, relative, &rt);
    if let Some(r) = &reduction {
        for f in &mut frames {
            f.jacobian = r.columns(g, &f.jacobian);
        }
    }
    let tasks = tasks::tasks(model, g, inp, &jinp.q, &frames, &mut dm, Some(&rt.rot));
    // Last, as for a fixed base: its trial candidates cannot reorder any other quantity's sums.
    // With mimic joints `M_r` has not the tree's sparsity: `LᵀDL` on its elimination tree.
    let mut mimic_forward = None;
    if let (true, Some(r)) = (opts.forward_dynamics, &reduction) {
        let ne = |g: &mut Graph| {
            let rigid = newton_euler::newton_euler_root(
                g,
                &bs,
                order,
                &jinp.qd,
                &zeros,
                Some(gravity),
                Some(&moving),
            );
            r.vector(g, &rigid)
        };
        let terms = forward_mimic::MimicTerms {
            mass_matrix: &mass_matrix,
            coriolis_vector: &coriolis_vector,
            gravity_torque: &gravity_torque,
            friction: &friction,
            newton_euler: &ne,
        };
        let order = forward_mimic::coordinate_order(model);
        mimic_forward = Some(forward_mimic::forward_dynamics_mimic(g, &terms, &order));
    }
    let forward_dynamics = (opts.forward_dynamics && reduction.is_none()).then(|| {
        let terms = forward::FloatingTerms {
            bs: &bs,
            order,
            inp,
            gravity,
            moving: &moving,
            mass_matrix: &mass_matrix,
            coriolis_vector: &coriolis_vector,
            gravity_torque: &gravity_torque,
            friction: &friction,
        };
        forward::forward_dynamics_floating(g, &terms, opts.forward_algorithm)
    });
    Quantities {
        dof: model.dof() + root::BASE_NV,
        mass_matrix,
        mass_matrix_dot,
        coriolis_matrix,
        coriolis_vector,
        gravity: gravity_torque,
        friction,
        inverse_dynamics,
        kinetic_energy,
        potential_energy,
        frames,
        tasks,
        constraints: None,
        forward_dynamics: forward_dynamics.or(mimic_forward),
    }
}

/// Derives every quantity of [`Quantities`] for `model` into `g`.
pub fn derive(model: &Model, g: &mut Graph, opts: &Options) -> Quantities {
    let n = model.dof();
    let params: Vec<Id> = model
        .params
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if opts.bake_parameters {
                g.num(p.default)
            } else {
                g.sym(Sym::Param(i as u32))
            }
        })
        .collect();
    let idx = |i: usize| u32::try_from(i).expect("internal compiler error: too many joints");
    // A floating base's pose and twist come first: joint `j` is `q[7 + j]`, `v[6 + j]`.
    let (oq, ov) = match model.floating {
        Some(_) => (root::BASE_NQ, root::BASE_NV),
        None => (0, 0),
    };
    let inp = Inputs {
        q: (0..n).map(|i| g.sym(Sym::Q(idx(oq + i)))).collect(),
        qd: (0..n).map(|i| g.sym(Sym::Qd(idx(ov + i)))).collect(),
        qdd: (0..n).map(|i| g.sym(Sym::Qdd(idx(ov + i)))).collect(),
        params,
    };
    if model.floating.is_some() {
        return derive_floating(model, g, opts, &inp);
    }
    if let Some(mech) = model.mechanism.as_ref().filter(|_| model.joints.is_empty()) {
        return mechanism::derive_mechanism(model, mech, g, &inp);
    }
    // Mimic joints: the bodies see joint inputs that are expressions of the coordinates, and
    // the joint-level outputs are reduced (`mimic`). Without them `jinp` is `inp`.
    let reduction = mimic::Reduction::new(model, g, &inp.params);
    let joint_inputs = reduction.as_ref().map(|r| r.joint_inputs(g, model, &inp));
    let jinp = joint_inputs.as_ref().unwrap_or(&inp);
    let reduce = |g: &mut Graph, v: Vec<Id>| match &reduction {
        Some(r) => r.vector(g, &v),
        None => v,
    };
    let (bs, afters) = bodies(model, g, jinp);
    let order = &model.order;
    let (bs, grounded) = grouping::group(g, bs, order, !opts.standard_parameters);
    let gravity = expr3(g, &model.gravity, &inp.params);
    let zeros = vec![g.zero(); model.joints.len()];

    let mass_matrix = crba::crba(g, &bs, order);
    let mass_matrix = match &reduction {
        Some(r) => r.matrix(g, &mass_matrix, true),
        None => mass_matrix,
    };
    let gravity_torque = newton_euler::gravity_torques(g, &bs, order, gravity);
    let gravity_torque = reduce(g, gravity_torque);
    let coriolis_vector = newton_euler::newton_euler(g, &bs, order, &jinp.qd, &zeros, None);
    let coriolis_vector = reduce(g, coriolis_vector);
    let rigid = newton_euler::newton_euler(g, &bs, order, &jinp.qd, &jinp.qdd, Some(gravity));
    let rigid = reduce(g, rigid);

    let friction = joint_friction(model, g, &inp, &jinp.qd);
    let friction = reduce(g, friction);
    let inverse_dynamics: Vec<Id> = rigid
        .iter()
        .zip(&friction)
        .map(|(&t, &f)| g.add(t, f))
        .collect();

    let kinetic_energy = energy::kinetic(g, &bs, order, &jinp.qd);
    let potential_energy = energy::potential(g, &bs, order, gravity);
    let potential_energy = grounded.potential(g, potential_energy, gravity);

    // Ṁ and C after every `Dynamics` quantity: their candidates intern nodes (the recursive C's
    // velocities) that would otherwise order the energies' sums differently with and without
    // `coriolis_matrix` selected.
    let mut dm = Differentiator::new();
    let (mass_matrix_dot, coriolis_matrix) = if opts.skip_christoffel {
        (Vec::new(), Vec::new())
    } else {
        let tree = christoffel::Tree {
            bs: &bs,
            order,
            joint_qd: &jinp.qd,
            reduction: reduction.as_ref(),
        };
        christoffel::christoffel_tree(g, &mass_matrix, &tree, &inp, &mut dm)
    };

    let mut frames = frames::frames(model, g, &bs, &afters, order, &inp.params);
    if let Some(r) = &reduction {
        for f in &mut frames {
            f.jacobian = r.columns(g, &f.jacobian);
        }
    }
    let tasks = tasks::tasks(model, g, &inp, &jinp.q, &frames, &mut dm, None);
    // A joint tree closed by loops: constraints from the link frames' kinematics.
    let constraints = model.mechanism.as_ref().map(|mech| {
        let placed: Vec<(M3, V3)> = frames.iter().map(|f| (f.rotation, f.position)).collect();
        let phi = constraints::constraint_rows(g, &inp, mech, &placed);
        let mut cq = constraints::constraint_quantities(g, &mut dm, &inp, mech, phi, &[]);
        constraints::reduced_dynamics(g, &mut cq, &mass_matrix, &coriolis_matrix, &gravity_torque);
        cq
    });
    // Last, so that its trial candidates and nodes cannot reorder any other quantity's sums.
    // With mimic joints `M_r` has not the tree's sparsity: `LᵀDL` on its elimination tree.
    let mut mimic_forward = None;
    if let (true, Some(r)) = (opts.forward_dynamics, &reduction) {
        let ne = |g: &mut Graph| {
            let rigid = newton_euler::newton_euler(g, &bs, order, &jinp.qd, &zeros, Some(gravity));
            r.vector(g, &rigid)
        };
        let terms = forward_mimic::MimicTerms {
            mass_matrix: &mass_matrix,
            coriolis_vector: &coriolis_vector,
            gravity_torque: &gravity_torque,
            friction: &friction,
            newton_euler: &ne,
        };
        let order = forward_mimic::coordinate_order(model);
        mimic_forward = Some(forward_mimic::forward_dynamics_mimic(g, &terms, &order));
    }
    let forward_dynamics = (opts.forward_dynamics && reduction.is_none()).then(|| {
        let terms = forward::Terms {
            bs: &bs,
            order,
            inp: &inp,
            gravity,
            mass_matrix: &mass_matrix,
            coriolis_vector: &coriolis_vector,
            gravity_torque: &gravity_torque,
            friction: &friction,
        };
        forward::forward_dynamics(g, &terms, opts.forward_algorithm)
    });

    Quantities {
        dof: n,
        mass_matrix,
        mass_matrix_dot,
        coriolis_matrix,
        coriolis_vector,
        gravity: gravity_torque,
        friction,
        inverse_dynamics,
        kinetic_energy,
        potential_energy,
        frames,
        tasks,
        constraints,
        forward_dynamics: forward_dynamics.or(mimic_forward),
    }
}
