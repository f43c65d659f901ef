#!/usr/bin/env bash
# The engine's speed against a baseline commit (default 2ce6a9d, the engine before its rewrite
# into a rapier plugin), both release builds, run interleaved in one session:
#   (a) whole-process wall time of `hopsim run scenes/landing_flat.ron --model engine` (to rest),
#   (b) the 1,000-sample `scenes/studies/landing_flat.ron` study with `--jobs 2`.
# Prints median, min and max of each, the ratio new/baseline of the medians against the target
# (at most 1.25x), `nproc` and the load average before and after.
#
# Usage, from anywhere in the repository:
#   scripts/bench_engine_baseline.sh [--check]
# --check: exit 1 when a ratio is over its target (otherwise the verdict is only printed).
# Environment: BASELINE (commit, default 2ce6a9d), RUN_REPS (default 20, at least 20),
# STUDY_REPS (default 2, at least 2), SAMPLES (default 1000), JOBS (default 2).
#
# The baseline is built in a temporary git worktree at target/bench_baseline/src (removed on
# exit) into its own target folder target/bench_baseline/; the first build is slow (it starts
# from a copy of target/release, so only what differs is compiled), later ones reuse it: the
# worktree is made at the same path each time, its files dated at the commit's time, so cargo
# sees them unchanged. Both binaries run the baseline's scene files: the scene format is a
# contract, so the new binary must read them, and both then do the same work.
set -euo pipefail

check=0
case "${1:-}" in
--check) check=1 ;;
"") ;;
*)
    echo "usage: $0 [--check]" >&2
    exit 2
    ;;
esac

BASELINE=${BASELINE:-2ce6a9d}
RUN_REPS=${RUN_REPS:-20}
STUDY_REPS=${STUDY_REPS:-2}
SAMPLES=${SAMPLES:-1000}
JOBS=${JOBS:-2}
TARGET_RATIO=1.25
if ! [[ $RUN_REPS =~ ^[0-9]+$ && $RUN_REPS -ge 20 ]]; then
    echo "RUN_REPS = '$RUN_REPS': needs a whole number of at least 20" >&2
    exit 2
fi
if ! [[ $STUDY_REPS =~ ^[0-9]+$ && $STUDY_REPS -ge 2 ]]; then
    echo "STUDY_REPS = '$STUDY_REPS': needs a whole number of at least 2" >&2
    exit 2
fi
if ! [[ $SAMPLES =~ ^[0-9]+$ && $SAMPLES -ge 1 && $JOBS =~ ^[0-9]+$ && $JOBS -ge 1 ]]; then
    echo "SAMPLES = '$SAMPLES', JOBS = '$JOBS': need whole numbers of at least 1" >&2
    exit 2
fi

root=$(git rev-parse --show-toplevel)
cd "$root"
commit=$(git rev-parse --verify --quiet "$BASELINE^{commit}") || {
    echo "BASELINE = '$BASELINE' is not a commit of this repository" >&2
    exit 2
}
bench="$root/target/bench_baseline"
tree="$bench/src"
scratch=$(mktemp -d)
cleanup() {
    git -C "$root" worktree remove --force "$tree" >/dev/null 2>&1 || true
    rm -rf "$scratch"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# The baseline's tree, at a fixed path, every file dated at the commit's time.
mkdir -p "$bench"
git worktree remove --force "$tree" >/dev/null 2>&1 || rm -rf "$tree"
git worktree prune
git worktree add --quiet --detach "$tree" "$commit"
stamp=$(git show -s --format=%ct "$commit")
(cd "$tree" && git ls-files -z | xargs -0 touch -h -d "@$stamp")

if [ ! -d "$bench/release" ] && [ -d "$root/target/release" ]; then
    echo "seeding $bench/release from target/release (first run)" >&2
    cp -r "$root/target/release" "$bench/release"
fi
echo "building the baseline $(git rev-parse --short "$commit") (release) ..." >&2
(cd "$tree" && CARGO_TARGET_DIR="$bench" cargo build --release --quiet --bin hopsim)
echo "building the current checkout $(git rev-parse --short HEAD)$(git diff --quiet HEAD || echo '+changes') (release) ..." >&2
(cd "$root" && cargo build --release --quiet --bin hopsim)
# Copies, so that a build elsewhere during the run cannot swap a binary under it.
cp "$bench/release/hopsim" "$scratch/hopsim-baseline"
cp "$root/target/release/hopsim" "$scratch/hopsim-new"
base="$scratch/hopsim-baseline"
new="$scratch/hopsim-new"

scene="$tree/scenes/landing_flat.ron"
study="$tree/scenes/studies/landing_flat.ron"

# Seconds of wall time of one command, its output to $scratch/last.
seconds() {
    local t0 t1
    t0=$(date +%s%N)
    "$@" >"$scratch/last" 2>&1
    t1=$(date +%s%N)
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.6f\n", (b - a) / 1e9 }'
}

# median min max of the numbers in a file, one a line.
stats() {
    sort -g "$1" | awk '{ x[NR] = $1 } END {
        m = (NR % 2) ? x[(NR + 1) / 2] : (x[NR / 2] + x[NR / 2 + 1]) / 2
        printf "%.4f %.4f %.4f\n", m, x[1], x[NR] }'
}

load_before=$(cut -d' ' -f1-3 /proc/loadavg)

# Interleaved, the order swapped every repetition (ABBA), so drift in the machine's load falls
# on both alike.
echo "(a) hopsim run scenes/landing_flat.ron --model engine, $RUN_REPS repetitions each ..." >&2
: >"$scratch/run-baseline"
: >"$scratch/run-new"
same_run=yes
for ((i = 0; i < RUN_REPS; i++)); do
    for which in $( ((i % 2)) && echo "new baseline" || echo "baseline new"); do
        bin=$base
        [ "$which" = new ] && bin=$new
        seconds "$bin" run "$scene" --model engine >>"$scratch/run-$which"
        cp "$scratch/last" "$scratch/run-$which.out"
    done
    cmp -s "$scratch/run-baseline.out" "$scratch/run-new.out" || same_run=no
done

echo "(b) hopsim montecarlo scenes/studies/landing_flat.ron --samples $SAMPLES --jobs $JOBS, $STUDY_REPS repetitions each ..." >&2
: >"$scratch/mc-baseline"
: >"$scratch/mc-new"
for ((i = 0; i < STUDY_REPS; i++)); do
    for which in $( ((i % 2)) && echo "new baseline" || echo "baseline new"); do
        bin=$base
        [ "$which" = new ] && bin=$new
        rm -rf "$scratch/mc-$which-out"
        seconds "$bin" montecarlo "$study" --samples "$SAMPLES" --jobs "$JOBS" \
            --out "$scratch/mc-$which-out" >>"$scratch/mc-$which"
    done
done
same_mc=no
cmp -s "$scratch/mc-baseline-out/samples.csv" "$scratch/mc-new-out/samples.csv" && same_mc=yes

load_after=$(cut -d' ' -f1-3 /proc/loadavg)

verdict=0
row() {
    local label=$1 file=$2
    read -r bm bmin bmax < <(stats "$scratch/$file-baseline")
    read -r nm nmin nmax < <(stats "$scratch/$file-new")
    local ratio ok
    ratio=$(awk -v n="$nm" -v b="$bm" 'BEGIN { printf "%.3f", n / b }')
    ok=$(awk -v r="$ratio" -v t="$TARGET_RATIO" 'BEGIN { print (r <= t) ? "ok" : "OVER" }')
    [ "$ok" = ok ] || verdict=1
    printf '%-34s %9.3f [%.3f, %.3f] %9.3f [%.3f, %.3f] %7s  <= %s  %s\n' \
        "$label" "$bm" "$bmin" "$bmax" "$nm" "$nmin" "$nmax" "$ratio" "$TARGET_RATIO" "$ok"
}

echo
echo "baseline $(git rev-parse --short "$commit"), new $(git rev-parse --short HEAD)$(git diff --quiet HEAD || echo '+changes')"
echo "nproc $(nproc); load average (1, 5, 15 min) $load_before before, $load_after after"
printf '%-34s %26s %26s %7s  %s\n' "wall time, s: median [min, max]" "baseline" "new" "ratio" "target"
row "(a) run landing_flat, engine x$RUN_REPS" run
row "(b) study $SAMPLES samples, jobs $JOBS x$STUDY_REPS" mc
echo "same output: (a) $same_run, (b) samples.csv $same_mc"
if [ "$check" = 1 ]; then
    exit "$verdict"
fi
