#!/bin/bash
# One task of a Slurm job array renders its share of the samples; slurm-merge.sh joins them.
#
#   sbatch --array=0-15 docs/batch/slurm-render.sh            # 16 tasks, each spp/16 samples
#   sbatch --dependency=afterok:<array job id> docs/batch/slurm-merge.sh
#
# Every task renders the same scene with the same settings (the parts merge only then), a
# different range of sample indices: --part I/N maps task I of N to its range.
#SBATCH --job-name=strata-parts
#SBATCH --cpus-per-task=2
set -euo pipefail
STRATA=${STRATA:-strata}
SCENE=${SCENE:-scenes/cornell-box.gltf}
SPP=${SPP:-4096}
PARTS=${PARTS:-parts}
index=${SLURM_ARRAY_TASK_ID:?run as a Slurm array task (or set SLURM_ARRAY_TASK_ID)}
count=${SLURM_ARRAY_TASK_COUNT:?run as a Slurm array task (or set SLURM_ARRAY_TASK_COUNT)}
mkdir -p "$PARTS"
"$STRATA" render "$SCENE" --spp "$SPP" --part "$index/$count" --quiet ${STRATA_FLAGS:-} -o "$PARTS/part-$index.exr"
