#!/usr/bin/env bash
# Does a spatial-softmax pooling of the camera features fix the picks? (results/closed_loop/image_pool/)
#
# The cpu preset's policy encodes each camera with a GroupNorm ResNet-18 whose last map it
# averages globally: what fires survives, where it fires does not. In the five carrying tasks
# its hand closes a median 7 cm from the object, and neither more training, a point-set flow
# encoder, 64 px, another action frame or horizon, nor three times the carrying demos fixed that
# (results/closed_loop/). Diffusion Policy (after robomimic) replaces the average by a spatial
# softmax: each of 32 learned keypoints is the expected image position of a feature. This trains
# the flow policy of the cpu preset so (`train-policy --image-pool spatial_softmax`, 1800 steps)
# and scores its Oracle beside the averaging run's on the validation seeds 2000+, paired on the
# same episodes, with the grasps of the carrying episodes.
#
# The choice is made on the validation seeds only, and was fixed before scoring:
# spatial_softmax becomes the cpu preset's pooling if its Oracle at step 1800 succeeds in more
# of the 65 validation episodes than the averaging run's (then the report rows follow).
#
#   bash scripts/policy_image_pool.sh              # all of it (~70 min on a 2-core machine)
#   STAGE=eval bash scripts/policy_image_pool.sh   # only the validation evaluations
#
# Every step resumes: the training from its --out, the evals one JSON per row and task. Never
# run an eval beside a 2-thread training; two 1-thread jobs share 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA=${DATA:-data}        # faf-sim collect --tasks all --episodes 30 --out data/ (gaze on)
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/image_pool}
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}         # torch threads per eval worker: episodes replay at one count
VALID_EPISODES=${VALID_EPISODES:-5}     # per task and row, seeds 2000..
RUN="$RUNS/policy_flow_spatial"
BASE_RUN=${BASE_RUN:-$RUNS/policy_flow}  # the averaging run of scripts/closed_loop_study.sh

if [[ $STAGE == all || $STAGE == train ]]; then
  faf-sim train-policy --cond flow --image-pool spatial_softmax --data "$DATA" --preset cpu \
    --snapshot-steps 600,1200 --out "$RUN" --threads "$THREADS" --no-progress
fi

mkdir -p "$OUT/episodes"
source scripts/study_eval.sh
TASKS=$BENCHMARK_TASKS

if [[ $STAGE == all || $STAGE == eval ]]; then
  for t in $TASKS; do  # the decision: both poolings' last checkpoints on validation seeds
    eval_row oracle "spatial_softmax@step1800" "$RUN" 2000 "$VALID_EPISODES" "$t"
  done
  for t in $TASKS; do
    eval_row oracle "avg@step1800" "$BASE_RUN" 2000 "$VALID_EPISODES" "$t"
  done
fi

if [[ $STAGE == all || $STAGE == grasp ]]; then  # where the carrying episodes close the hand
  grasp_once "$OUT/grasp_spatial_softmax.json" "$RUN"
fi

if [[ $STAGE == all || $STAGE == table ]]; then  # paired on the same episodes
  faf-sim eval-table "$OUT"/episodes/avg@step1800_*.json \
    "$OUT"/episodes/spatial_softmax@step1800_*.json --json "$OUT/validation.json"
fi
