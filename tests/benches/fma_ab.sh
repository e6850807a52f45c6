#!/usr/bin/env bash
# FMA A/B (tests/benches/fma.rs): the generated M, τ, C of PUMA 560 and Panda, run-time and baked
# parameters, in two builds run in alternation:
#   default  the default target (no `fma` target feature: the facade's mul_add is a * b + c);
#   native   -C target-cpu=native (hardware fma where the CPU has it).
# Each build's binary times `fused` (the facade) and `unfused` (a * b + c by shadowing, see
# fma.rs) side by side, so unfused/fused is a same-run ratio; default/native is across runs, so
# the rounds alternate the builds. Prints min and median over rounds of each ratio.
#
#   tests/benches/fma_ab.sh                 # ROUNDS=3 MEASURE=3 (seconds per function)
#   BUILDS=native IQV=target/release/iqv tests/benches/fma_ab.sh   # the same-run A/B only
#   METHOD=criterion tests/benches/fma_ab.sh   # criterion medians per round instead (noisier)
#
# The bench is also `cargo bench -p iqv-tests --bench fma`; here it is built in a scratch crate
# that depends on the runtime only (the two release builds skip the compiler and the bundled
# models), with the baked files from `iqv generate --bake`. Not part of CI.
# Output: $CARGO_TARGET_DIR/fma-ab/ (per-round estimates, results.md).
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
ROUNDS=${ROUNDS:-3}
MEASURE=${MEASURE:-3}
OUT=$TARGET/fma-ab
CRATE=$OUT/crate
mkdir -p "$OUT" "$CRATE/baked"
rm -f "$OUT"/*.tsv

# IQV: an iqv binary to use instead of building one.
if [ -z "${IQV:-}" ]; then
  echo "building iqv (release)" >&2
  (cd "$ROOT" && nice -n 5 cargo build -q --release -p iqv-compiler --features cli --bin iqv)
  IQV=$TARGET/release/iqv
fi
for m in puma560 panda; do
  "$IQV" generate "$ROOT/models/$m.yaml" --bake -o "$CRATE/baked.new" >/dev/null
  cmp -s "$CRATE/baked.new/$m.rs" "$CRATE/baked/$m.rs" || cp "$CRATE/baked.new/$m.rs" "$CRATE/baked/"
done
cat >"$CRATE/Cargo.toml.new" <<TOML
[package]
name = "fma_ab"
version = "0.0.0"
edition = "2021"
publish = false

[workspace]

[dependencies]
iqv-runtime = { path = "$ROOT/runtime" }
nalgebra = { version = "0.35", features = ["std"] }

[dev-dependencies]
criterion = { version = "0.8", default-features = false, features = ["cargo_bench_support"] }

[[bench]]
name = "fma"
path = "$HERE/fma.rs"
harness = false
TOML
cmp -s "$CRATE/Cargo.toml.new" "$CRATE/Cargo.toml" || mv "$CRATE/Cargo.toml.new" "$CRATE/Cargo.toml"
cat >"$CRATE/build.rs.new" <<'RS'
// The baked models for fma.rs's `include!(concat!(env!("OUT_DIR"), ...))`.
fn main() {
    let out = std::env::var("OUT_DIR").unwrap();
    for m in ["puma560", "panda"] {
        let src = format!("baked/{m}.rs");
        println!("cargo:rerun-if-changed={src}");
        std::fs::copy(&src, format!("{out}/{m}.rs")).unwrap();
    }
}
RS
cmp -s "$CRATE/build.rs.new" "$CRATE/build.rs" || mv "$CRATE/build.rs.new" "$CRATE/build.rs"
mkdir -p "$CRATE/src"
[ -f "$CRATE/src/lib.rs" ] || echo "// The bench is tests/benches/fma.rs." >"$CRATE/src/lib.rs"
[ -f "$CRATE/Cargo.lock" ] || cp "$ROOT/Cargo.lock" "$CRATE/Cargo.lock"

bench() {  # BUILD [cargo bench args...]
  local flags=""
  [ "$1" = native ] && flags="-C target-cpu=native"
  local build=$1
  shift
  (cd "$CRATE" && CARGO_TARGET_DIR=$OUT/target-$build RUSTFLAGS="$flags" \
    nice -n 5 cargo bench -q --bench fma "$@")
}

collect() {  # BUILD ROUND: criterion's estimates of the last run into a TSV
  python3 - "$OUT/target-$1/criterion" "$OUT/$2.$1.tsv" <<'PY'
import json, pathlib, sys
root, out = pathlib.Path(sys.argv[1]), sys.argv[2]
rows = []
for b in root.glob("*/*/new/benchmark.json"):
    meta = json.loads(b.read_text())
    est = json.loads((b.parent / "estimates.json").read_text())
    rows.append((meta["group_id"], meta["function_id"], est["median"]["point_estimate"]))
with open(out, "w") as f:
    for g, fn, ns in sorted(rows):
        f.write(f"{g}\t{fn}\t{ns}\n")
PY
}

BUILDS=${BUILDS:-"default native"}
echo "building the bench ($BUILDS)" >&2
for build in $BUILDS; do bench "$build" --no-run; done
grep -q -m1 ' fma' /proc/cpuinfo || echo "warning: this CPU has no FMA; native = default" >&2

if [ "${METHOD:-interleaved}" = interleaved ]; then
  # The bench's FMA_INTERLEAVED mode: fused and unfused alternate sample by sample inside one
  # process (minimum over 400 samples of 64 calls each), so their ratio survives a loaded machine.
  for round in $(seq "$ROUNDS"); do
    for build in $BUILDS; do
      echo "round $round/$ROUNDS: $build (interleaved)" >&2
      FMA_INTERLEAVED=1 bench "$build" >"$OUT/$round.$build.tsv"
    done
  done
  CPU=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')
  COMMIT=$(git -C "$ROOT" describe --always --dirty 2>/dev/null || echo unknown)
  python3 - "$OUT" "$ROUNDS" "$CPU" "$COMMIT" "$BUILDS" <<'PY' | tee "$OUT/results.md"
import statistics, sys
out, rounds, cpu, commit, builds = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5].split()
t = {}  # (build, row) -> [(fused ns, unfused ns)] per round
for r in range(1, rounds + 1):
    for build in builds:
        for line in open(f"{out}/{r}.{build}.tsv"):
            row, f, u, _ = line.rstrip("\n").split("\t")
            t.setdefault((build, row), []).append((float(f), float(u)))
rows = sorted({row for (_, row) in t})
def cell(build, row):
    if (build, row) not in t:
        return "–", "–"
    xs = t[(build, row)]
    f = min(a for a, _ in xs)
    rs = sorted(u / a for a, u in xs)
    return f"{f:.0f}", f"{min(rs):.3f} / {statistics.median(rs):.3f} / {max(rs):.3f}"
print(f"FMA A/B, {rounds} rounds, interleaved: fused and unfused alternate sample by sample in one "
      f"process, minimum time per call over 400 samples of 64 calls; ratio cells min / median / max "
      f"over the rounds of unfused / fused; {cpu}; iqv {commit}.\n")
head = "| model/quantity | " + " | ".join(f"{b}: fused ns | {b}: unfused / fused" for b in builds) + " |"
print(head)
print("|---|" + "--:|--:|" * len(builds))
for row in rows:
    cells = []
    for b in builds:
        cells.extend(cell(b, row))
    print(f"| {row} | " + " | ".join(cells) + " |")
PY
  exit 0
fi

for round in $(seq "$ROUNDS"); do
  for build in $BUILDS; do
    echo "round $round/$ROUNDS: $build" >&2
    rm -rf "$OUT/target-$build/criterion"
    bench "$build" -- --warm-up-time 1 --measurement-time "$MEASURE" --noplot >"$OUT/$round.$build.log"
    collect "$build" "$round"
  done
done

CPU=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')
COMMIT=$(git -C "$ROOT" describe --always --dirty 2>/dev/null || echo unknown)
python3 - "$OUT" "$ROUNDS" "$CPU" "$COMMIT" "$BUILDS" <<'PY' | tee "$OUT/results.md"
import statistics, sys
out, rounds, cpu, commit, builds = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5].split()
t = {}  # (build, group, fn) -> [ns per round]
for r in range(1, rounds + 1):
    for build in builds:
        for line in open(f"{out}/{r}.{build}.tsv"):
            g, fn, ns = line.rstrip("\n").split("\t")
            t.setdefault((build, g, fn), []).append(float(ns))
groups = sorted({g for (_, g, _) in t})
def ratio(a, b):
    if a not in t or b not in t:
        return "–"
    rs = sorted(x / y for x, y in zip(t[a], t[b]))
    return f"{min(rs):.3f} / {statistics.median(rs):.3f}"
print(f"FMA A/B, {rounds} rounds, each cell min / median over the rounds of the ratio of "
      f"criterion medians; {cpu}; iqv {commit}.\n")
print("| model/quantity | native fused ns | native: unfused / fused | default: unfused / fused "
      "(noise) | default / native, fused | default / native, unfused |")
print("|---|--:|--:|--:|--:|--:|")
for g in groups:
    nf = statistics.median(t.get(("native", g, "fused"), [float("nan")]))
    print(f"| {g} | {nf:.0f} | {ratio(('native', g, 'unfused'), ('native', g, 'fused'))} "
          f"| {ratio(('default', g, 'unfused'), ('default', g, 'fused'))} "
          f"| {ratio(('default', g, 'fused'), ('native', g, 'fused'))} "
          f"| {ratio(('default', g, 'unfused'), ('native', g, 'unfused'))} |")
PY
