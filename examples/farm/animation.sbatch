#!/usr/bin/env bash
# An animation on a Slurm job array: task K renders frame K of the scene's [animation].
#   sbatch --array=0-47 examples/farm/animation.sbatch    # the 48 frames of the scene
#   ffmpeg -framerate 24 -i frames/frame_%04d.png anim.mp4
#SBATCH --job-name=glint-animation
#SBATCH --cpus-per-task=16
#SBATCH --output=logs/%x_%a.out
set -euo pipefail
GLINT=${GLINT:-glint}
SCENE=${SCENE:-scenes/animation.toml}
mkdir -p frames
# shellcheck disable=SC2086  # GLINT_ARGS is a list of options, split on purpose
"$GLINT" render "$SCENE" --frame auto --threads "${SLURM_CPUS_PER_TASK:-1}" \
    -o frames/frame_####.png ${GLINT_ARGS:-}
