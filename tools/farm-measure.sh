#!/usr/bin/env bash
# Per-task overhead and parallel efficiency of tiled renders on the local Slurm cluster.
#
#   tools/farm-measure.sh [SAMPLES] [SIZE] [GLINT]
#       SAMPLES  samples per pixel (default 4)   SIZE  image side (default 1024)
#       GLINT    the binary (default target/release/glint)
#
# For N = 1, 2, 4, 8, 16 it submits examples/farm/still.sbatch as an array of N tasks, one
# thread each (--cpus-per-task=1), waits, merges, and reads from every task's log its
# phase timings (wall clock) and its CPU time (user + system, from bash's `time` around
# glint). On a shared machine wall times measure the neighbours as much as glint, so the
# efficiencies use CPU time. Printed, as a Markdown table:
#   overhead         parse + scene build (with its BVH) + part write, wall, mean per task
#   render           the render phase, wall, mean per task
#   CPU              CPU seconds of a task: mean, slowest, and the sum over the N tasks
#   work efficiency  E_work(N) = CPU(1) / sum of the N tasks' CPU (what tiling costs)
#   node efficiency  E_node(N) = CPU(1) / (N * slowest task's CPU): N nodes, one task
#                    each, so the imbalance between tiles counts too
#   wall             the array's wall time on this cluster, which has only `nproc` cores
# The merged image (PFM) is checked against the N = 1 image each time, byte for byte.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
samples=${1:-4}; size=${2:-1024}
glint=$(realpath "${3:-target/release/glint}")
slurm_local=
for dir in ../shared /work/shared; do
    [ -f "$dir/tools/slurm-local.sh" ] && { slurm_local=$(realpath "$dir/tools/slurm-local.sh"); break; }
done
[ -n "$slurm_local" ] || { echo "farm-measure: slurm-local.sh not found" >&2; exit 1; }
work=$(mktemp -d /tmp/glint-farm-measure.XXXXXX); chmod 755 "$work"
cluster=$work/cluster
trap 'bash "$slurm_local" stop "$cluster" || true; rm -rf "$work" 2>/dev/null || { sleep 2; rm -rf "$work"; }' EXIT
eval "$(bash "$slurm_local" start "$cluster")"
# glint under bash's `time`, which the task's log receives on stderr.
cat >"$work/glint-timed" <<WRAP
#!/usr/bin/env bash
TIMEFORMAT='cpu %U %S'
time "$glint" "\$@"
WRAP
chmod 755 "$work/glint-timed"
scene=$repo/scenes/cornell_path.toml
args="--width $size --height $size --samples $samples"
echo "glint: cornell_path.toml at ${size}x${size}, $samples spp, one thread per task;" \
     "$(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at the start"
echo
echo "| tiles | overhead, wall (s) | render, wall (s) | CPU mean (s) | CPU slowest (s) | CPU sum (s) | work eff. | node eff. | wall on $(nproc) cores (s) |"
echo "|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
t1=
for n in 1 2 4 8 16; do
    dir=$work/n$n; mkdir -p "$dir/logs"; cd "$dir"
    start=$(date +%s.%N)
    GLINT=$work/glint-timed SCENE=$scene TILES=$n GLINT_ARGS="$args" timeout 3000 sbatch --wait --quiet \
        --cpus-per-task=1 --array=0-$((n - 1)) --output="$dir/logs/%a.out" \
        "$repo/examples/farm/still.sbatch"
    wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN {print b - a}')
    "$glint" merge parts/tile_*.exr -o merged.pfm >/dev/null
    if [ "$n" = 1 ]; then cp merged.pfm "$work/reference.pfm"; else cmp merged.pfm "$work/reference.pfm"; fi
    # "phases: parse P s, build B s, render R s, write W s, total T s"
    cat logs/*.out | sed -n 's/.*phases: parse \([0-9.]*\) s, build \([0-9.]*\) s, render \([0-9.]*\) s, write \([0-9.]*\) s, total \([0-9.]*\) s.*/\1 \2 \3 \4 \5/p' >phases.txt
    [ "$(wc -l <phases.txt)" = "$n" ] || { echo "farm-measure: $n tasks, $(wc -l <phases.txt) timings" >&2; cat logs/*.out >&2; exit 1; }
    sed -n 's/^cpu \([0-9.]*\) \([0-9.]*\)$/\1 \2/p' logs/*.out >cpu.txt
    [ "$(wc -l <cpu.txt)" = "$n" ] || { echo "farm-measure: $n tasks, $(wc -l <cpu.txt) CPU times" >&2; exit 1; }
    read -r over render < <(awk '{o += $1 + $2 + $4; r += $3} END {printf "%.3f %.3f\n", o / NR, r / NR}' phases.txt)
    read -r mean slowest sum < <(awk '{c = $1 + $2; s += c; if (c > m) m = c}
        END {printf "%.2f %.2f %.2f\n", s / NR, m, s}' cpu.txt)
    [ -n "$t1" ] || t1=$sum
    work_eff=$(awk -v a="$t1" -v b="$sum" 'BEGIN {printf "%.3f", a / b}')
    node_eff=$(awk -v a="$t1" -v n="$n" -v m="$slowest" 'BEGIN {printf "%.3f", a / (n * m)}')
    printf '| %d | %s | %s | %s | %s | %s | %s | %s | %.1f |\n' "$n" "$over" "$render" "$mean" \
        "$slowest" "$sum" "$work_eff" "$node_eff" "$wall"
    cd "$repo"
done
