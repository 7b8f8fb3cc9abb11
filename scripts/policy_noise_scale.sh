#!/usr/bin/env bash
# Is a chunk one wide draw around a right mean? (results/closed_loop/noise_scale/)
#
# Given the carried object's exact position, the cpu preset's flow policy still closes its hand
# a median 4.7 cm from the object, and the chunk itself aims there (results/closed_loop/
# privileged/). A flow-matching policy trained for two passes over the demos may have learned
# the mean of the expert's chunks better than their spread: each call then draws one chunk
# from a distribution wider than the expert's, centimetres off even when its mean is on the
# object. This scores the same run two ways. Offline (scripts/chunk_at_close.py), the chunk at
# each demo's first close, on the training demos and on demos of the validation seeds: the
# error of the mean of 16 draws (bias) against their spread. In the closed loop, the Oracle
# on the validation seeds with the ODE's starting noise at scale 1 (the learned distribution),
# 0.5 and 0 (each chunk integrated from the noise's mean: `faf-sim eval --noise-scale 0`),
# paired on the same episodes, with the grasps of the carrying episodes. (0.5 was added after
# the offline scores, before any episode: at 0 the chunk of only a third of the demos commands
# the close where the expert does, the gripper's two modes averaging below the threshold.)
#
# The reading, fixed before scoring: the sampling breadth limits the picks if at a scale below
# 1 the Oracle completes at least 5 of the 25 carrying validation episodes, or lifts the object
# in at least 5 more of them than at scale 1. A scale below 1 replaces 1 as the recommended
# inference setting if it succeeds in at least 5 more of the 65 validation episodes than scale
# 1 does (the larger gain if both do).
#
#   bash scripts/policy_noise_scale.sh              # all of it (~75 min on a 2-core machine)
#   STAGE=eval bash scripts/policy_noise_scale.sh   # only the validation evaluations
#
# Every step resumes: the training from its --out, the evals one JSON per row and task. Never
# run an eval beside a 2-thread training; two 1-thread jobs share 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA=${DATA:-data}        # faf-sim collect --tasks all --episodes 30 --out data/ (gaze on)
DATA_VAL=${DATA_VAL:-data_val}  # the carrying tasks' demos on the validation seeds
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/noise_scale}
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}         # torch threads per eval worker: episodes replay at one count
VALID_EPISODES=${VALID_EPISODES:-5}     # per task and row, seeds 2000..
SCALES=${SCALES:-"1 0.5 0"}
RUN="$RUNS/policy_flow"
source scripts/study_eval.sh
TASKS=$BENCHMARK_TASKS

if [[ $STAGE == all || $STAGE == train ]]; then  # the preset's flow policy
  faf-sim train-policy --cond flow --data "$DATA" --preset cpu --out "$RUN" \
    --threads "$THREADS" --no-progress
  [[ -d $DATA_VAL ]] || faf-sim collect --tasks "$CARRYING_TASKS" --episodes "$VALID_EPISODES" \
    --seed-start 2000 --out "$DATA_VAL" --workers "$WORKERS"
fi

mkdir -p "$OUT/episodes"

if [[ $STAGE == all || $STAGE == offline ]]; then  # the chunk at each demo's close, no env
  for split in train:"$DATA" valid:"$DATA_VAL"; do
    [[ -f $OUT/chunk_${split%%:*}.json ]] || python scripts/chunk_at_close.py \
      --policy-run "$RUN" --data "${split#*:}" --tasks "$CARRYING_TASKS" --threads "$THREADS" \
      --json "$OUT/chunk_${split%%:*}.json"
  done
fi

if [[ $STAGE == all || $STAGE == eval ]]; then  # the last checkpoint, validation seeds
  for scale in $SCALES; do
    for t in $TASKS; do
      eval_row oracle "scale${scale}@step1800" "$RUN" 2000 "$VALID_EPISODES" "$t" \
        --noise-scale "$scale"
    done
  done
fi

if [[ $STAGE == all || $STAGE == grasp ]]; then  # where the carrying episodes close the hand
  for scale in $SCALES; do
    grasp_once "$OUT/grasp_scale$scale.json" "$RUN" --noise-scale "$scale"
  done
fi

if [[ $STAGE == all || $STAGE == table ]]; then  # paired on the same episodes
  rows=()
  for scale in $SCALES; do rows+=("$OUT"/episodes/scale${scale}@step1800_*.json); done
  faf-sim eval-table "${rows[@]}" --json "$OUT/validation.json"
  grasps=()
  for scale in $SCALES; do grasps+=("noise scale $scale=$OUT/grasp_scale$scale.json"); done
  python scripts/grasp_table.py "${grasps[@]}" > "$OUT/grasps.md"
fi
