#!/usr/bin/env bash
# Side-by-side benchmark: iqv-generated dynamics vs Pinocchio on the same URDFs and states.
#
# Not part of CI and not run by `cargo test`: it downloads Pinocchio from PyPI, takes minutes and
# its numbers depend on the machine. Run it by hand from anywhere:
#
#   tests/pinocchio/run.sh            # ROBOTS="ur5 panda xarm7 xarm7_snap talos_arm" ROUNDS=5 MS=40
#
# Needs only the Rust toolchain, python3 (with venv) and g++. Steps:
#   1. a Python venv with `pin` and `example-robot-data` (reused when present);
#   2. the C++ harness (harness.cpp) built -O3 against the wheel's cmeel.prefix, twice: the
#      algorithms instantiated in the harness with -march=native, and the wheel's precompiled
#      libpinocchio_default.so;
#   3. `iqv import-urdf` of each robot, `iqv generate` with run-time parameters and with --bake,
#      into a scratch crate (bench.rs) built in release with -C target-cpu=native;
#   4. the same random states (prepare.py) for both sides, an agreement check (compare.py), then
#      interleaved timing rounds and a Markdown table (min over rounds).
# Everything goes to $PIN_BENCH_DIR (default: <cargo target dir>/pinocchio); the table is
# $PIN_BENCH_DIR/results.md.
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
WORK=${PIN_BENCH_DIR:-$TARGET/pinocchio}
# The slow, rarely changing parts (the venv, ~1 GB, and the two harness binaries, ~20 CPU minutes
# of g++) live apart from the per-run files, so a rerun, or another checkout pointing
# PIN_CACHE_DIR at the same directory, rebuilds only the generated side.
CACHE=${PIN_CACHE_DIR:-$TARGET/pinocchio-cache}
ROBOTS=${ROBOTS:-"ur5 panda xarm7 xarm7_snap talos_arm"}
ROUNDS=${ROUNDS:-5}      # timing rounds; the table keeps the minimum per quantity
MS=${MS:-40}             # milliseconds per quantity per round
STATES=${STATES:-64}     # random states, cycled through by every timing loop
PYTHON=${PYTHON:-python3}
# Pinned for reproducible numbers; override to try another release.
PIP_PACKAGES=${PIP_PACKAGES:-"pin==4.1.0 example-robot-data==6.0.0"}

log() { printf '\n== %s\n' "$*" >&2; }

SNAP_TOL=${SNAP_TOL:-1e-4}  # --snap-angles of the xarm7_snap row (radians)

# Fixed-base URDFs from example-robot-data (path under its robots/ directory). The package has no
# iiwa; its 7-DOF arms are the xArm7 (every joint frame turned by rpy 1.5708, 3.7e-6 from π/2),
# Baxter's and TIAGo's (quarter turns written 1.57079632679, 4.9e-12 off: beyond the compiler's
# 1e-12 trig folding too), PR2's (continuous joints: nq != nv in Pinocchio) and TALOS's (exact:
# every rpy 0, every axis a coordinate axis), which is the talos_arm row.
urdf_of() {
  case "$1" in
    ur5) echo ur_description/urdf/ur5_robot.urdf ;;
    panda) echo panda_description/urdf/panda.urdf ;;  # 7 arm joints + 2 finger joints
    xarm7 | xarm7_snap) echo xarm_description/urdf/xarm7.urdf ;;
    z1) echo z1_description/urdf/z1.urdf ;;  # 6 arm joints + gripper
    talos_arm) echo talos_data/robots/talos_reduced.urdf ;;  # cut by chain.py (below)
    *) echo "unknown robot $1 (known: ur5 panda xarm7 xarm7_snap z1 talos_arm)" >&2; return 1 ;;
  esac
}
# Robots that are a chain of a bigger URDF: base link and tip link (chain.py writes that chain as
# a URDF of its own, which both sides load).
chain_of() {
  case "$1" in
    talos_arm) echo "torso_2_link arm_left_7_link" ;;  # the left arm, 7 joints, no gripper
    *) echo "" ;;
  esac
}

mkdir -p "$WORK" "$CACHE"
VENV=$CACHE/venv
PY=$VENV/bin/python

# --- 1. Python venv --------------------------------------------------------------------------
if ! "$PY" -c 'import pinocchio' 2>/dev/null; then
  log "creating $VENV with $PIP_PACKAGES"
  "$PYTHON" -m venv "$VENV"
  "$PY" -m pip install -q --upgrade pip
  "$PY" -m pip install -q --no-cache-dir $PIP_PACKAGES
fi
SITE=$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
PREFIX=$SITE/cmeel.prefix
# The wheels ship compiled libraries and pinocchio's headers but not Eigen's: take them from the
# header-only cmeel-eigen (what pin's own build uses), else from Debian's libeigen3-dev.
if [ ! -d "$PREFIX/include/eigen3" ]; then
  log "installing the header-only cmeel-eigen"
  "$PY" -m pip install -q --no-cache-dir cmeel-eigen || echo "pip could not install cmeel-eigen" >&2
fi
EIGEN=$PREFIX/include/eigen3
[ -d "$EIGEN" ] || EIGEN=/usr/include/eigen3
[ -d "$EIGEN" ] || { echo "no Eigen headers: apt-get install libeigen3-dev" >&2; exit 1; }
ROBOT_DIR=$PREFIX/share/example-robot-data/robots
PIN_VERSION=$("$PY" -c 'import pinocchio; print(pinocchio.__version__)')

# --- 2. C++ harness --------------------------------------------------------------------------
# The compile definitions are those of the wheel's pinocchio_headers CMake target.
CXXFLAGS=(-std=c++17 -O3 -DNDEBUG
  -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
  -I"$PREFIX/include" -I"$EIGEN")
LDFLAGS=(-L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib" -lpinocchio_default)
build_harness() {  # OUT [extra flags]: in the background; the pid goes to HARNESS_PIDS
  local out=$1
  shift
  # Rebuilt when the source, the flags or the compiler change (a stamp, not modification times,
  # so another checkout pointing PIN_BENCH_DIR here reuses the binaries).
  local stamp
  stamp=$( (cat "$HERE/harness.cpp"; echo "${CXXFLAGS[*]} $* ${LDFLAGS[*]}"; g++ --version) |
    sha256sum | cut -d' ' -f1)
  if [ ! -x "$out" ] || [ "$(cat "$out.stamp" 2>/dev/null)" != "$stamp" ]; then
    log "building $out in the background (g++ ${*:-})"
    { nice -n 10 g++ "${CXXFLAGS[@]}" "$@" "$HERE/harness.cpp" -o "$out.tmp" "${LDFLAGS[@]}" \
      >"$out.build.log" 2>&1 && mv "$out.tmp" "$out" &&
      echo "$stamp" >"$out.stamp"; } &
    HARNESS_PIDS+=($!)
  fi
}
HARNESS_PIDS=()
# pin_native: every algorithm compiled here, for this CPU (the fastest Pinocchio on offer).
# pin_so: PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION makes the double-precision algorithms extern
# templates, so they run from the wheel's libpinocchio_default.so as the wheel's build made them;
# no -march=native, which would change Eigen's alignment and so the layout of the Model and Data
# that the library reads (see harness.cpp).
# Each g++ takes minutes and ~2 GB; they run while cargo builds iqv and the generated code.
build_harness "$CACHE/pin_native" -march=native
build_harness "$CACHE/pin_so" -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
PIN_NATIVE=$CACHE/pin_native
PIN_SO=$CACHE/pin_so

# --- 3. iqv: import the URDFs and generate the scratch crate ----------------------------------
log "building iqv (release)"
(cd "$ROOT" && cargo build -q --release -p iqv-compiler --features cli --bin iqv)
IQV=$TARGET/release/iqv
CRATE=$WORK/crate
NEW=$WORK/generated
rm -rf "$NEW" "$WORK/models" "$WORK/data" "$WORK/logs"
mkdir -p "$NEW/rt" "$NEW/baked" "$CRATE/src" "$WORK/models" "$WORK/data" "$WORK/logs"
# Files are generated next to the crate and copied in only when they changed: cargo rebuilds on
# modification times, and the release build of the generated code is the slow step of a rerun.
update() {  # SRC DST
  cmp -s "$1" "$2" || { mkdir -p "$(dirname "$2")" && cp "$1" "$2"; }
}
update "$HERE/bench.rs" "$CRATE/src/main.rs"
# The workspace's lock file: the same nalgebra (and the rest) as the iqv tests use.
[ -f "$CRATE/Cargo.lock" ] || cp "$ROOT/Cargo.lock" "$CRATE/Cargo.lock"
quiet() {  # LOG COMMAND...: run, keep the output in LOG, show it on failure
  local out=$1
  shift
  "$@" >"$out" 2>&1 || { cat "$out" >&2; echo "failed: $*" >&2; return 1; }
}
# The URDF that Pinocchio loads for each robot: example-robot-data's, or one written here (a
# chain cut out by chain.py; the snapped URDF that `iqv import-urdf --snapped-urdf` writes).
pin_urdf() {
  if [ -n "$(chain_of "$1")" ] || [ "$1" = xarm7_snap ]; then
    echo "$WORK/models/$1.urdf"
  else
    echo "$ROBOT_DIR/$(urdf_of "$1")"
  fi
}
for robot in $ROBOTS; do
  urdf=$ROBOT_DIR/$(urdf_of "$robot")
  import_args=()
  chain=$(chain_of "$robot")
  if [ -n "$chain" ]; then
    # shellcheck disable=SC2086  # two words: base and tip
    "$PY" "$HERE/chain.py" "$urdf" $chain "$WORK/models/$robot.urdf" >&2
    urdf=$WORK/models/$robot.urdf
  fi
  if [ "$robot" = xarm7_snap ]; then
    # The same URDF with its quarter turns made exact; Pinocchio loads the snapped file.
    import_args=(--snap-angles "$SNAP_TOL" --snapped-urdf "$WORK/models/$robot.urdf")
  fi
  log "$robot: import $urdf ${import_args[*]}, generate (run-time parameters and --bake)"
  # The summaries (operation counts per function) go to a log; it is printed if a step fails.
  # Mimic joints stay independent coordinates, as Pinocchio loads the URDF.
  quiet "$WORK/logs/$robot.import.log" "$IQV" import-urdf "$urdf" --name "$robot" --mimic independent \
    ${import_args[@]+"${import_args[@]}"} -o "$WORK/models/$robot.yaml"
  urdf=$(pin_urdf "$robot")
  # The default groups plus the opt-in regressor (StandardRegressor, BaseRegressor).
  quiet "$WORK/logs/$robot.rt.log" "$IQV" generate "$WORK/models/$robot.yaml" \
    --only all,regressor -o "$NEW/rt"
  quiet "$WORK/logs/$robot.bake.log" "$IQV" generate "$WORK/models/$robot.yaml" --bake \
    --only all,regressor -o "$NEW/baked"
  update "$NEW/rt/$robot.rs" "$CRATE/src/rt/$robot.rs"
  update "$NEW/baked/$robot.rs" "$CRATE/src/baked/$robot.rs"
  "$PY" "$HERE/prepare.py" "$urdf" "$WORK/data/$robot.model" "$WORK/data/$robot.states" "$STATES"
done
"$PY" "$HERE/mkcrate.py" "$CRATE" "$ROOT/runtime" $ROBOTS
log "building the generated-code bench (release, target-cpu=native)"
(cd "$CRATE" && CARGO_TARGET_DIR=$WORK/crate-target cargo build -q --release)
GEN=$WORK/crate-target/release/gen_bench

# --- 4. agreement, then timing ----------------------------------------------------------------
for pid in "${HARNESS_PIDS[@]}"; do
  wait "$pid" || { cat "$CACHE"/pin_*.build.log >&2; echo "the C++ harness did not build" >&2; exit 1; }
done
log "agreement (generated vs Pinocchio, same states)"
for robot in $ROBOTS; do
  urdf=$(pin_urdf "$robot")
  states=$WORK/data/$robot.states
  "$PIN_NATIVE" values "$WORK/data/$robot.model" "$states" "$WORK/data/$robot.pin.values"
  "$GEN" values "$robot" "$states" "$WORK/data/$robot.gen.values"
  # pipefail: a failed check stops the script here, before any timing.
  "$PY" "$HERE/compare.py" check "$robot" "$urdf" "$WORK/data/$robot.pin.values" \
    "$WORK/data/$robot.gen.values" "$states" | tee "$WORK/data/$robot.agreement.txt"
done

# One round = each binary once per robot, in turn, so a burst of load from elsewhere hits one
# round of every side rather than all rounds of one side.
log "timing: $ROUNDS rounds, $MS ms per quantity"
ROUNDS_DIR=$WORK/rounds
rm -rf "$ROUNDS_DIR"
mkdir -p "$ROUNDS_DIR"
for round in $(seq "$ROUNDS"); do
  for robot in $ROBOTS; do
    model=$WORK/data/$robot.model
    states=$WORK/data/$robot.states
    "$PIN_NATIVE" time "$model" "$states" "$MS" >"$ROUNDS_DIR/$robot.$round.pin.txt"
    "$PIN_SO" time "$model" "$states" "$MS" >"$ROUNDS_DIR/$robot.$round.pinso.txt"
    "$GEN" time "$robot" "$states" "$MS" >"$ROUNDS_DIR/$robot.$round.gen.txt"
  done
  echo "round $round of $ROUNDS done" >&2
done

# --- 5. the table ----------------------------------------------------------------------------
CPU=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')
COMMIT=$(git -C "$ROOT" describe --always --dirty 2>/dev/null || echo unknown)
BENCH_HEADER="Machine: $CPU, $(nproc) cores; $(date -u '+%Y-%m-%d %H:%M UTC'); \
iqv $COMMIT; Pinocchio $PIN_VERSION (PyPI wheel); $(g++ --version | head -1), -O3 -march=native; \
$(rustc --version | cut -d' ' -f1-2), -C target-cpu=native, release, codegen-units=1."
export BENCH_HEADER
"$PY" "$HERE/compare.py" table "$WORK/results.md" "$ROUNDS_DIR" "$WORK/data" $ROBOTS
log "table written to $WORK/results.md"
