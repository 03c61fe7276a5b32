#!/usr/bin/env bash
# A tiled still on a Slurm job array: task I renders tile I of N and writes its part.
#   sbatch --array=0-15 examples/farm/still.sbatch        # N = 16 tiles, one per task
#   glint merge parts/tile_*.exr -o still.png             # when all 16 are done
# A failed task is rerun alone (sbatch --array=5 ...): it rewrites only parts/tile_05.exr.
#SBATCH --job-name=glint-still
#SBATCH --cpus-per-task=16
#SBATCH --output=logs/%x_%a.out
set -euo pipefail
GLINT=${GLINT:-glint}                       # the binary, on the compute nodes' shared disk
SCENE=${SCENE:-scenes/cornell_path.toml}
TILES=${TILES:-$SLURM_ARRAY_TASK_COUNT}     # the same N in every task: the merge checks it
mkdir -p parts
# shellcheck disable=SC2086  # GLINT_ARGS is a list of options, split on purpose
"$GLINT" render "$SCENE" --tile "auto/$TILES" --threads "${SLURM_CPUS_PER_TASK:-1}" \
    -o parts/tile_####.exr ${GLINT_ARGS:-}
