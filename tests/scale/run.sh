#!/usr/bin/env bash
# Scale measurements for floating-base models (issue 13, "Scale"): import, generate and build
# solo12, go1, anymal (vendored `import-urdf --floating` fixtures) and TALOS reduced (imported
# here from example-robot-data: its URDF is CC BY-NC-ND, so no derived file is vendored) in a
# scratch downstream crate, dev and release. Not run in CI; see README.md in this directory.
#
# Environment:
#   IQV_EXAMPLE_ROBOT_DATA  example-robot-data's robots/ directory (required for talos_reduced)
#   IQV                     the iqv binary (default: build and use target/release/iqv)
#   SCALE_OUT               scratch directory (default /tmp/iqv-scale)
#   SCALE_MODELS            models to run (default "solo12 go1 anymal talos_reduced")
#   SCALE_SELECTIONS        "default controller" (default both)
#   SCALE_PROFILES          "dev release" (default both)
#   SCALE_JOBS              cargo -j for the scratch crate (default 1: the machine is shared)
#   SCALE_TIMEOUT           seconds per step before it is recorded as a timeout (default 1800)
# Output: $SCALE_OUT/results.tsv (one row per step), $SCALE_OUT/logs/, $SCALE_OUT/gen/*.rs.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
out=${SCALE_OUT:-/tmp/iqv-scale}
models=${SCALE_MODELS:-"solo12 go1 anymal talos_reduced"}
selections=${SCALE_SELECTIONS:-"default controller"}
profiles=${SCALE_PROFILES:-"dev release"}
jobs=${SCALE_JOBS:-1}
limit=${SCALE_TIMEOUT:-1800}
export CARGO_INCREMENTAL=0

if [ ! -x /usr/bin/time ]; then
    echo "run.sh: needs GNU time at /usr/bin/time (apt-get install time)" >&2
    exit 2
fi
if [ -z "${IQV:-}" ]; then
    (cd "$root" && cargo build --release -p iqv-compiler --bin iqv)
    IQV=$root/target/release/iqv
fi
mkdir -p "$out/logs" "$out/gen" "$out/models"
results=$out/results.tsv
printf 'step\tmodel\tselection\tprofile\tstatus\twall_s\tpeak_rss_mb\tlines\tload_1m\tnote\n' >"$results"

# Run "$@" under /usr/bin/time -v with a timeout; sets status, wall, rss (MB) from its report.
measure() {
    local log=$1
    shift
    local rc=0
    timeout "$limit" /usr/bin/time -v -o "$log.time" "$@" >"$log.out" 2>"$log.err" || rc=$?
    if [ "$rc" = 124 ]; then
        status="timeout"
    elif [ "$rc" = 0 ]; then
        status="ok"
    else
        status="failed($rc)"
    fi
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ { n = split($2, t, ":"); s = 0;
        for (i = 1; i <= n; i++) s = s * 60 + t[i]; printf "%.1f", s }' "$log.time" 2>/dev/null || true)
    rss=$(awk -F': ' '/Maximum resident set size/ { printf "%.0f", $2 / 1024 }' "$log.time" 2>/dev/null || true)
}

load() { cut -d' ' -f1 /proc/loadavg; }

row() { # step model selection profile note lines
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$1" "$2" "$3" "$4" "$status" "${wall:-}" \
        "${rss:-}" "${6:-}" "$(load)" "${5:-}" >>"$results"
}

uptime >"$out/uptime-start.txt"
rustc -V >"$out/rustc.txt"

# The sources: the vendored imports, TALOS imported now (timed).
for m in $models; do
    case $m in
    talos_reduced)
        robots=${IQV_EXAMPLE_ROBOT_DATA:?"set IQV_EXAMPLE_ROBOT_DATA to example-robot-data's robots/ directory"}
        measure "$out/logs/import-$m" "$IQV" import-urdf --floating --name "$m" \
            "$robots/talos_data/robots/talos_reduced.urdf" -o "$out/models/$m.yaml"
        row import "$m" - - "" "$(wc -l <"$out/models/$m.yaml")"
        ;;
    *) cp "$root/tests/fixtures/floating/$m.yaml" "$out/models/$m.yaml" ;;
    esac
done

# The controller-sized selection: dynamics, forward dynamics and one task per contact point
# (feet; TALOS: soles and wrist tool frames), appended to the import as a user would.
tasks() {
    local t
    case $1 in
    solo12) t="FL_FOOT FR_FOOT HL_FOOT HR_FOOT" ;;
    go1) t="FR_foot FL_foot RR_foot RL_foot" ;;
    anymal) t="LF_FOOT RF_FOOT LH_FOOT RH_FOOT" ;;
    talos_reduced) t="left_sole_link right_sole_link wrist_left_ft_tool_link wrist_right_ft_tool_link" ;;
    esac
    echo "tasks:"
    for f in $t; do
        local n
        n=$(echo "$f" | tr 'A-Z' 'a-z')
        if [ "$1" = talos_reduced ]; then
            echo "  $n: { link: $f, coordinates: [x, y, z, orientation], dimension: 6 }"
        else
            echo "  $n: { link: $f, coordinates: [x, y, z], dimension: 3 }"
        fi
    done
}

# The scratch downstream crate: a path dependency on iqv-runtime, the model as src/model.rs.
crate=$out/crate
mkdir -p "$crate/src"
cat >"$crate/Cargo.toml" <<TOML
[package]
name = "iqv-scale-scratch"
version = "0.0.0"
edition = "2021"
publish = false

[dependencies]
iqv-runtime = { path = "$root/runtime", features = ["std"] }

[workspace]
TOML
cp "$root/Cargo.lock" "$crate/Cargo.lock"
cat >"$crate/src/lib.rs" <<'RS'
//! One generated model, compiled as a downstream crate would.
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic, dead_code)]
pub mod model;
RS
: >"$crate/src/model.rs"
for p in $profiles; do
    flag=""
    [ "$p" = release ] && flag="--release"
    # Dependencies once per profile, so each measured build compiles only the model crate.
    (cd "$crate" && cargo build $flag -j "$jobs" --quiet)
done

build() { # model selection profile extra-env-label [env...]
    local m=$1 s=$2 p=$3 label=$4
    shift 4
    local flag=""
    [ "$p" = release ] && flag="--release"
    touch "$crate/src/model.rs" "$crate/src/lib.rs"
    measure "$out/logs/build-$m-$s-$p$label" env "$@" cargo build --manifest-path "$crate/Cargo.toml" \
        $flag -j "$jobs"
}

for m in $models; do
    for s in $selections; do
        src=$out/models/$m.yaml
        only=()
        if [ "$s" = controller ]; then
            src=$out/models/$m-controller.yaml
            { cat "$out/models/$m.yaml"; tasks "$m"; } >"$src"
            only=(--only dynamics,forward_dynamics,tasks)
        fi
        gen=$out/gen/$m-$s.rs
        measure "$out/logs/generate-$m-$s" "$IQV" generate "$src" ${only[@]+"${only[@]}"} -o "$out/gen/$m-$s"
        lines=""
        if [ "$status" = ok ]; then
            mv "$out/gen/$m-$s/$m.rs" "$gen"
            rmdir "$out/gen/$m-$s"
            lines=$(wc -l <"$gen")
        fi
        row generate "$m" "$s" - "" "$lines"
        [ "$status" = ok ] || continue
        cp "$gen" "$crate/src/model.rs"
        for p in $profiles; do
            build "$m" "$s" "$p" ""
            note="default stack, default debug info"
            [ "$p" = release ] && note="default stack (release: no debug info)"
            row build "$m" "$s" "$p" "$note" "$lines"
            if [ "$p" = dev ] && [ "$status" != ok ]; then
                # README "Large models": the two known remedies, each measured.
                build "$m" "$s" "$p" "-nodebug" CARGO_PROFILE_DEV_DEBUG=false
                row build "$m" "$s" "$p" "debug = false" "$lines"
                build "$m" "$s" "$p" "-stack" RUST_MIN_STACK=268435456
                row build "$m" "$s" "$p" "RUST_MIN_STACK=256 MiB" "$lines"
            fi
        done
    done
done
uptime >"$out/uptime-end.txt"
column -t -s "$(printf '\t')" "$results"
