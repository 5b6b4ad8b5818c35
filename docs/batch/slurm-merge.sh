#!/bin/bash
# The final step after slurm-render.sh's array: one image from every part (it refuses parts of
# other scenes or settings, overlapping ranges and missing ones).
#SBATCH --job-name=strata-merge
set -euo pipefail
STRATA=${STRATA:-strata}
PARTS=${PARTS:-parts}
OUT=${OUT:-out/merged.exr}
"$STRATA" merge "$PARTS"/part-*.strata -o "$OUT"
