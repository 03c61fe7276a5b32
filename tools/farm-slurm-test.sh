#!/usr/bin/env bash
# The render farm on a real Slurm cluster: starts a single-node cluster with
# shared/tools/slurm-local.sh, submits examples/farm/still.sbatch (4 tiles) and
# examples/farm/animation.sbatch (4 frames) with `sbatch --wait` under `timeout`, merges
# the tiles and checks the image is byte-identical to one `glint render`, checks each
# frame against `glint render --frame K` run directly, reruns one failed index and checks
# it rewrote only its own part, then stops the cluster.
#
#   tools/farm-slurm-test.sh [GLINT]     GLINT: the binary (default target/debug/glint)
#
# Skipped (exit 0, with a message) only when Slurm cannot be started on this machine.
# Images are tiny so that it takes seconds on CI's two cores.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
glint=$(realpath "${1:-target/debug/glint}")
[ -x "$glint" ] || { echo "farm-slurm-test: no glint binary at $glint (cargo build first)" >&2; exit 1; }

# CI has the shared folder beside the clone; a developer's checkout may have it elsewhere.
slurm_local=
for dir in ../shared /work/shared; do
    if [ -x "$dir/tools/slurm-local.sh" ] || [ -f "$dir/tools/slurm-local.sh" ]; then
        slurm_local=$(realpath "$dir/tools/slurm-local.sh"); break
    fi
done
if [ -z "$slurm_local" ]; then
    echo "SKIP farm-slurm-test: shared/tools/slurm-local.sh not found, Slurm cannot be started" >&2
    exit 0
fi

work=$(mktemp -d /tmp/glint-farm-slurm.XXXXXX)
chmod 755 "$work"   # munged runs as the munge user and must reach its folder inside
cluster=$work/cluster
cleanup() {
    bash "$slurm_local" stop "$cluster" || true
    # slurmctld may still be saving its state as it stops: retry, never fail on it.
    rm -rf "$work" 2>/dev/null || { sleep 2; rm -rf "$work" || true; }
}
if ! started=$(bash "$slurm_local" start "$cluster" 2>"$work/start.log"); then
    echo "SKIP farm-slurm-test: Slurm cannot be started here:" >&2
    tail -n 15 "$work/start.log" >&2 || true
    bash "$slurm_local" stop "$cluster" || true
    rm -rf "$work"
    exit 0
fi
trap cleanup EXIT
eval "$started"   # export SLURM_CONF=...
echo "farm-slurm-test: Slurm is up ($(sinfo -h -o '%P %D nodes %c cpus' | head -n 1))"

jobs=$work/jobs
mkdir -p "$jobs/logs"
cd "$jobs"
small=(--width 100 --height 70 --samples 1)   # more than one 64x64 EXR chunk
scene=$repo/scenes/cornell_path.toml
anim=$repo/scenes/animation.toml
# sbatch's own options come before the script; the script reads the rest from the
# environment, as a user would set SCENE and GLINT_ARGS.
submit() {
    timeout 300 sbatch --wait --quiet --cpus-per-task=1 --output="$jobs/logs/%x_%a.out" "$@"
}

fail() {
    echo "farm-slurm-test FAILED: $*" >&2
    tail -n 5 "$jobs"/logs/*.out >&2 || true
    exit 1
}

echo "farm-slurm-test: tiled still, 4 tasks"
GLINT=$glint SCENE=$scene TILES=4 GLINT_ARGS="${small[*]}" \
    submit --array=0-3 "$repo/examples/farm/still.sbatch" || fail "the still's array failed"
ls parts/tile_0000.exr parts/tile_0001.exr parts/tile_0002.exr parts/tile_0003.exr >/dev/null \
    || fail "not every part was written"
"$glint" render "$scene" "${small[@]}" -o whole.png >/dev/null
"$glint" render "$scene" "${small[@]}" -o whole.exr >/dev/null
"$glint" merge parts/tile_*.exr -o merged.png >/dev/null
"$glint" merge parts/tile_*.exr -o merged.exr >/dev/null
cmp whole.png merged.png || fail "the merged PNG differs from glint render"
cmp whole.exr merged.exr || fail "the merged EXR differs from glint render"

echo "farm-slurm-test: rerun of index 2 rewrites only its own part"
sums_before=$(cd parts && sha256sum tile_0000.exr tile_0001.exr tile_0003.exr)
stamp_before=$(stat -c %Y.%y parts/tile_0000.exr parts/tile_0001.exr parts/tile_0003.exr)
rm parts/tile_0002.exr
"$glint" merge parts/tile_*.exr -o broken.png 2>merge.err && fail "a merge with a missing part succeeded"
grep -q "rerun array index 2" merge.err || fail "the merge did not name index 2: $(cat merge.err)"
[ ! -e broken.png ] || fail "a refused merge wrote its output"
GLINT=$glint SCENE=$scene TILES=4 GLINT_ARGS="${small[*]}" \
    submit --array=2 "$repo/examples/farm/still.sbatch" || fail "the rerun failed"
[ "$sums_before" = "$(cd parts && sha256sum tile_0000.exr tile_0001.exr tile_0003.exr)" ] \
    || fail "the rerun changed another part"
[ "$stamp_before" = "$(stat -c %Y.%y parts/tile_0000.exr parts/tile_0001.exr parts/tile_0003.exr)" ] \
    || fail "the rerun rewrote another part"
"$glint" merge parts/tile_*.exr -o merged.png >/dev/null
cmp whole.png merged.png || fail "the merge after the rerun differs"
[ -z "$(find parts -name '.*tmp*')" ] || fail "temporary files were left in parts/"

echo "farm-slurm-test: animation, frames 0, 13, 30, 47"
GLINT=$glint SCENE=$anim GLINT_ARGS="--width 40 --height 30" \
    submit --array=0,13,30,47 "$repo/examples/farm/animation.sbatch" \
    || fail "the animation's array failed"
for k in 0 13 30 47; do
    name=$(printf 'frame_%04d.png' "$k")
    "$glint" render "$anim" --frame "$k" --width 40 --height 30 -o "direct_$name" >/dev/null
    cmp "frames/$name" "direct_$name" || fail "frame $k from Slurm differs from --frame $k"
done
cmp frames/frame_0000.png frames/frame_0047.png >/dev/null && fail "the first and last frames are the same"
echo "farm-slurm-test: 3 passed, 0 failed"
