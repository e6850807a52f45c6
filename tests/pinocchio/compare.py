"""Agreement checks and the timing table of the Pinocchio benchmark (called by run.sh).

    python compare.py check ROBOT URDF PIN_VALUES GEN_VALUES STATES   exit 1 on disagreement
    python compare.py table OUT.md ROUNDS_DIR DATA_DIR ROBOT...   min over rounds, Markdown
                                   (DATA_DIR/ROBOT.agreement.txt: the output of check)

Agreement (relative to the largest entry of Pinocchio's value, worst state):
  harness model                 the C++ harness's M, τ, C vs Pinocchio's Python bindings on the
                                URDF itself (the harness rebuilds the model from prepare.py's file)
  M, τ − F, G, C q̇             generated (both modes) vs Pinocchio, ≤ TOL (the generated τ has
                                the URDF's joint friction F(q̇), Pinocchio's rnea none)
  C q̇ from each C matrix      C·q̇ vs Pinocchio's rnea(q, q̇, 0) without gravity, ≤ TOL
  skew                          Ṁ − 2C skew for the generated C and for Pinocchio's C, using the
                                generated Ṁ, itself checked against central differences of
                                Pinocchio's crba (≤ FD_TOL: a difference quotient, not exact)
  C entries                     reported, not required: C is not unique
  LDLᵀ                          ldlt_from_tip (M = Wᵀ D W) vs Pinocchio's M = U D Uᵀ (U = Wᵀ);
                                ldlt_from_base (M = L D Lᵀ) rebuilds Pinocchio's M
  regressor                     π (inertial part) vs Pinocchio's toDynamicParameters of every
                                body (same order, about the joint frame); Y's inertial columns
                                vs computeJointTorqueRegressor entry by entry (the friction
                                columns, if any, are not Pinocchio's); Y π = τ and Y_b π_b = τ
                                (generated τ, friction included)
"""

import glob
import os
import re
import sys

import numpy as np

TOL = 1e-12
FD_TOL = 1e-6


def read_values(path):
    """{name: [array per state]} and the joint names from a values file."""
    rows, joints = {}, []
    with open(path) as f:
        for line in f:
            w = line.split()
            if w[0] == "joints":
                joints = w[1:]
                continue
            rows.setdefault(w[0], []).append((int(w[1]), np.array([float(x) for x in w[2:]])))
    return {k: [a for _, a in sorted(v, key=lambda t: t[0])] for k, v in rows.items()}, joints


def read_states(path):
    with open(path) as f:
        n, k = map(int, f.readline().split())
        s = np.array([[float(x) for x in line.split()] for line in f])
    assert s.shape == (k, 3 * n), path
    return n, s[:, :n], s[:, n : 2 * n], s[:, 2 * n :]


def rel(a, b):
    """Worst-state max-norm difference relative to the largest entry of the reference b."""
    return max(np.max(np.abs(x - y)) / max(np.max(np.abs(y)), 1e-300) for x, y in zip(a, b))


def size(a, scale):
    """Worst-state max-norm of a relative to the largest entry of scale."""
    return max(np.max(np.abs(x)) / max(np.max(np.abs(y)), 1e-300) for x, y in zip(a, scale))


def ident(name):
    """The identifier iqv makes of a URDF joint name (for the ordering check)."""
    return re.sub(r"[^0-9a-z]+", "_", name.lower()).strip("_")


def python_reference(urdf, q, qd, qdd):
    """M (symmetric), τ and C from Pinocchio's Python bindings on the URDF."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(urdf)
    data = model.createData()
    out = {"M": [], "tau": [], "C": [], "Y": []}
    for a, b, c in zip(q, qd, qdd):
        m = pin.crba(model, data, a).copy()
        out["M"].append(np.triu(m) + np.triu(m, 1).T)
        out["tau"].append(pin.rnea(model, data, a, b, c).copy())
        out["C"].append(pin.computeCoriolisMatrix(model, data, a, b).copy())
        out["Y"].append(pin.computeJointTorqueRegressor(model, data, a, b, c).copy())
    # π_i = inertias[i].toDynamicParameters(): [m, m c, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz] about
    # the joint frame's origin, the order of the regressor's columns.
    out["pi"] = np.concatenate([model.inertias[i].toDynamicParameters() for i in range(1, model.njoints)])
    return out


def check(robot, urdf, pin_path, gen_path, states_path):
    pin, pin_joints = read_values(pin_path)
    gen, gen_joints = read_values(gen_path)
    n, q, qd, qdd = read_states(states_path)
    sq = lambda rows: [r.reshape(n, n) for r in rows]  # noqa: E731
    ok = True
    lines = []

    def verdict(what, err, tol, required=True):
        nonlocal ok
        good = err <= tol
        ok &= good or not required
        mark = "ok" if good else ("FAIL" if required else "differ")
        lines.append(f"  {what:<44} {err:9.2e}  (tol {tol:.0e}) {mark}")

    same_order = [ident(j) for j in pin_joints] == [ident(j) for j in gen_joints]
    ok &= same_order
    lines.append(f"  joint order {'same' if same_order else 'DIFFERENT'}: {' '.join(pin_joints)}")
    if not same_order:
        lines.append(f"    generated: {' '.join(gen_joints)}")
    m_pin, c_pin, mdot_fd = sq(pin["M"]), sq(pin["C"]), sq(pin["Mdot_fd"])
    ref = python_reference(urdf, q, qd, qdd)
    verdict("harness model: M vs Python pinocchio on the URDF", rel(m_pin, ref["M"]), TOL)
    verdict("harness model: tau vs Python pinocchio", rel(pin["tau"], ref["tau"]), TOL)
    verdict("harness model: C vs Python pinocchio", rel(c_pin, ref["C"]), TOL)
    for mode in ("rt", "baked"):
        g = lambda name: gen[f"{mode}.{name}"]  # noqa: E731
        m, mdot, c = sq(g("M")), sq(g("Mdot")), sq(g("C"))
        verdict(f"{mode}: M", rel(m, m_pin), TOL)
        # The generated τ includes the URDF's joint friction (<dynamics damping friction>);
        # Pinocchio's rnea has none, so F(q̇) is taken off for the comparison (not the timing).
        tau = [t - f for t, f in zip(g("tau"), g("F"))]
        verdict(f"{mode}: tau - F(qd)", rel(tau, pin["tau"]), TOL)
        verdict(f"{mode}: G", rel(g("G"), pin["G"]), TOL)
        verdict(f"{mode}: C qd (coriolis_vector) vs rnea(q,qd,0)", rel(g("Cqd"), pin["Cqd"]), TOL)
        verdict(f"{mode}: C matrix . qd vs rnea(q,qd,0)", rel([a @ v for a, v in zip(c, qd)], pin["Cqd"]), TOL)
        verdict(f"{mode}: Mdot vs central differences of crba", rel(mdot, mdot_fd), FD_TOL)
        skew = [(md - 2 * a) + (md - 2 * a).T for md, a in zip(mdot, c)]
        verdict(f"{mode}: Mdot - 2C skew (generated C)", size(skew, mdot), TOL)
        if mode == "rt":
            skew = [(md - 2 * a) + (md - 2 * a).T for md, a in zip(mdot, c_pin)]
            verdict("Pinocchio: Mdot - 2C skew (its C, generated Mdot)", size(skew, mdot), TOL)
            verdict("Pinocchio: C matrix . qd vs rnea(q,qd,0)", rel([a @ v for a, v in zip(c_pin, qd)], pin["Cqd"]), TOL)
        verdict(f"{mode}: C entries vs computeCoriolisMatrix", rel(c, c_pin), TOL, required=False)
        u_pin = sq(pin["U"])
        verdict(f"{mode}: ldlt_from_tip W^T vs decompose U", rel([w.T for w in sq(g("Ltip"))], u_pin), TOL)
        verdict(f"{mode}: ldlt_from_tip D vs decompose D", rel(g("Dtip"), pin["D"]), TOL)
        rebuilt = [lb @ np.diag(d) @ lb.T for lb, d in zip(sq(g("Lbase")), g("Dbase"))]
        verdict(f"{mode}: ldlt_from_base L D L^T vs Pinocchio M", rel(rebuilt, m_pin), TOL)
        regressor_checks(mode, gen, pin, ref, n, verdict, lines)
    print(f"{robot}: {n} joints, {len(q)} states, agreement {'OK' if ok else 'FAILED'}")
    print("\n".join(lines))
    return ok


def regressor_checks(mode, gen, pin, ref, n, verdict, lines):
    """The standard regressor against Pinocchio's; both regressors against the generated τ."""
    g = lambda name: gen[f"{mode}.{name}"]  # noqa: E731
    pi, pib = g("pi")[0], g("pib")[0]
    p, b, inertial = len(pi), len(pib), len(ref["pi"])
    ys = [r.reshape(n, p) for r in g("Y")]
    ybs = [r.reshape(n, b) for r in g("Yb")]
    y_pin = [r.reshape(n, inertial) for r in pin["Y"]]
    if mode == "rt":
        lines.append(
            f"  regressor columns: Pinocchio Y {n}x{inertial}, generated Y {n}x{p} "
            f"({p - inertial} friction columns not compared), Y_b {n}x{b}"
        )
        verdict("harness Y vs Python pinocchio", rel(y_pin, ref["Y"]), TOL)
    if p < inertial:
        verdict(f"{mode}: Y has Pinocchio's {inertial} inertial columns", float("inf"), TOL)
        return
    verdict(f"{mode}: pi (inertial) vs toDynamicParameters", rel([pi[:inertial]], [ref["pi"]]), TOL)
    verdict(f"{mode}: Y inertial columns vs computeJointTorqueRegressor", rel([y[:, :inertial] for y in ys], y_pin), TOL)
    tau = g("tau")
    verdict(f"{mode}: Y pi vs generated tau", rel([y @ pi for y in ys], tau), TOL)
    verdict(f"{mode}: Y_b pi_b vs generated tau", rel([y @ pib for y in ybs], tau), TOL)


def read_times(path):
    times = {}
    with open(path) as f:
        for line in f:
            w = line.split()
            if len(w) == 3 and w[0] == "time":
                times[w[1]] = float(w[2])
    return times


def min_times(rounds_dir, robot, side):
    """Minimum over the rounds of each timed quantity."""
    best = {}
    files = sorted(glob.glob(os.path.join(rounds_dir, f"{robot}.*.{side}.txt")))
    for path in files:
        for k, v in read_times(path).items():
            best[k] = min(v, best.get(k, float("inf")))
    return best, len(files)


def round_times(rounds_dir, robot, side):
    """{round: {quantity: time}} of one side."""
    out = {}
    for path in glob.glob(os.path.join(rounds_dir, f"{robot}.*.{side}.txt")):
        out[os.path.basename(path).split(".")[-3]] = read_times(path)
    return out


def spread(rounds_dir, robot, pq, gq):
    """Min and median over the rounds of the per-round ratio (faster Pinocchio build / generated)."""
    nat, so, gen = (round_times(rounds_dir, robot, s) for s in ("pin", "pinso", "gen"))
    ratios = sorted(
        min(nat[r][pq], so.get(r, {}).get(pq, float("inf"))) / gen[r][gq]
        for r in nat
        if pq in nat[r] and r in gen and gq in gen[r]
    )
    if not ratios:
        return "–"
    return f"{ratios[0]:.1f}/{float(np.median(ratios)):.1f}"


# (row label, Pinocchio quantity, generated quantity)
ROWS = [
    ("M (`crba`, upper triangle)", "M", "M"),
    ("M (`crba` + symmetrize)", "M_sym", "M"),
    ("τ (`rnea`)", "tau", "tau"),
    ("C matrix (`computeCoriolisMatrix`)", "C", "C"),
    ("C q̇ (`rnea(q, q̇, 0)`, g = 0)", "Cqd", "Cqd"),
    ("G (`computeGeneralizedGravity`)", "G", "G"),
    ("Y (`computeJointTorqueRegressor` vs `standard_regressor_into`)", "Y", "Y"),
    ("Y_b (`computeJointTorqueRegressor` vs `base_regressor_into`; not 1:1, see below)", "Y", "Yb"),
    ("LDLᵀ (`cholesky::decompose` vs `ldlt_from_tip`)", "LDLT", "LDLT_tip"),
    ("LDLᵀ (`cholesky::decompose` vs `ldlt_from_base`)", "LDLT", "LDLT_base"),
]


def c_entries(data_dir, robots):
    """The C-entry comparison lines of the check outputs, as one sentence."""
    parts = []
    for robot in robots:
        try:
            lines = open(os.path.join(data_dir, f"{robot}.agreement.txt")).read().splitlines()
        except FileNotFoundError:
            continue
        errs = [float(line.split()[-4]) for line in lines if "C entries" in line]
        if errs:
            parts.append(f"{robot} {max(errs):.0e}")
    if not parts:
        return []
    return [
        "",
        "C matrix entries, generated vs `computeCoriolisMatrix` (worst relative difference over "
        f"states and both modes): {', '.join(parts)}; both sides' C give Ṁ − 2C skew to 1e-12.",
    ]


def regressor_columns(data_dir, robots):
    """The regressor sizes from the check outputs, with why the Y_b row is not a like-for-like."""
    parts = []
    for robot in robots:
        try:
            lines = open(os.path.join(data_dir, f"{robot}.agreement.txt")).read().splitlines()
        except FileNotFoundError:
            continue
        for line in lines:
            if line.strip().startswith("regressor columns:"):
                parts.append(f"{robot}: {line.split(':', 1)[1].strip()}")
    if not parts:
        return []
    return [
        "",
        "Regressor sizes (" + "; ".join(parts) + "). The Y row compares like with like "
        "(the generated Y also fills the friction columns). The Y_b row is not a 1:1 comparison: "
        "Pinocchio has no base regressor, and Y_b(q, q̇, q̇_r, q̈_r) has fewer columns (the "
        "identifiable combinations) but is the one an adaptive controller calls every cycle; it "
        "is timed with q̇_r = q̇, q̈_r = q̈.",
    ]


def table(out_path, rounds_dir, data_dir, robots, header):
    md = [
        header,
        "",
        "| robot | quantity | Pinocchio ns (-march=native) | Pinocchio ns (wheel .so) "
        "| generated ns (run-time / baked) | ratio run-time | ratio baked |",
        "|---|---|--:|--:|--:|--:|--:|",
    ]
    rounds = 0
    for robot in robots:
        nat, rounds = min_times(rounds_dir, robot, "pin")
        so, _ = min_times(rounds_dir, robot, "pinso")
        gen, _ = min_times(rounds_dir, robot, "gen")
        for label, pq, gq in ROWS:
            if pq not in nat or f"rt.{gq}" not in gen:
                continue
            # The ratio is taken against the faster of the two Pinocchio builds.
            p = min(nat[pq], so.get(pq, float("inf")))
            rt, bk = gen[f"rt.{gq}"], gen[f"baked.{gq}"]
            md.append(
                f"| {robot} | {label} | {nat[pq]:.0f} | {so.get(pq, float('nan')):.0f} "
                f"| {rt:.0f} / {bk:.0f} | {p / rt:.1f}× ({spread(rounds_dir, robot, pq, f'rt.{gq}')}) "
                f"| {p / bk:.1f}× ({spread(rounds_dir, robot, pq, f'baked.{gq}')}) |"
            )
    md += [
        "",
        f"Thread CPU time per call, mean over the random states, minimum over {rounds} "
        "interleaved rounds (Pinocchio -march=native, Pinocchio .so, generated, repeated) on a "
        "shared machine. Ratio = the faster Pinocchio build's time / the generated time (of the "
        "minima); in brackets the minimum/median over the rounds of the same ratio per round.",
    ] + c_entries(data_dir, robots) + regressor_columns(data_dir, robots)
    text = "\n".join(md) + "\n"
    with open(out_path, "w") as f:
        f.write(text)
    print(text)


def main():
    if sys.argv[1] == "check":
        sys.exit(0 if check(*sys.argv[2:7]) else 1)
    elif sys.argv[1] == "table":
        header = os.environ.get("BENCH_HEADER", "")
        table(sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5:], header)
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
