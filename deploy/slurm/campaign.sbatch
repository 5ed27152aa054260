#!/bin/bash
# A descent campaign as a Slurm job array: each task flies one shard (`--shard auto` reads
# SLURM_ARRAY_TASK_ID, _MIN, _COUNT and _STEP), then one dependent job joins the shards.
#
#   sbatch deploy/slurm/campaign.sbatch                      # 8 shards of 100 000 runs
#   RUNS=400 SEED=7 sbatch --array=1-4 deploy/slurm/campaign.sbatch
#
# The summary is written to campaign-summary.txt beside the shards' CSVs (OUT, default
# ./campaign). A shard that fails can be flown again alone: its CSV is rewritten.
#SBATCH --job-name=descent-campaign
#SBATCH --array=1-8
#SBATCH --cpus-per-task=2
#SBATCH --output=descent-%A_%a.out
set -euo pipefail

SCENARIO="${SCENARIO:-bakry2022-dispersed}"
RUNS="${RUNS:-100000}"
SEED="${SEED:-1}"
OUT="${OUT:-campaign}"
DESCENT="${DESCENT:-descent}"
mkdir -p "$OUT"

if [ -n "${SUMMARIZE_ONLY:-}" ]; then
    # The dependent step: every shard's rows, as one `descent mc` of the whole campaign
    # would print them (exit 1 names missing runs; `--missing` gives the command to fly them).
    "$DESCENT" summarize --missing "$OUT"/shard-*.csv | tee "$OUT/campaign-summary.txt"
    exit "${PIPESTATUS[0]}"
fi

export OUT DESCENT
# The task with the highest ID queues the summary after the whole array, before it flies its
# own shard (so a shard that fails still gets its summary, which names the missing runs). It
# submits this script without its `#SBATCH --array` line (read from stdin): sbatch would
# otherwise apply that directive to the summary too and run it as an array of 8 summaries.
# OUT and DESCENT reach it through the environment (ALL), whatever characters they hold.
if [ "${SLURM_ARRAY_TASK_ID}" = "${SLURM_ARRAY_TASK_MAX:-}" ]; then
    sed '/^#SBATCH --array/d' "$0" |
        sbatch --dependency="afterany:${SLURM_ARRAY_JOB_ID}" --job-name=descent-summary \
            --output="$OUT/summary-%j.out" \
            --export=ALL,SUMMARIZE_ONLY=1
fi

"$DESCENT" mc "$SCENARIO" --runs "$RUNS" --seed "$SEED" --shard auto \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet --csv "$OUT/shard-${SLURM_ARRAY_TASK_ID}.csv"
