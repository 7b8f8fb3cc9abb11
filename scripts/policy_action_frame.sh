#!/usr/bin/env bash
# Do actions relative to the hand fix the picks? (results/closed_loop/action_frame/)
#
# The cpu preset's policy predicts its chunk of `ee_pose` targets in the episode frame (the
# base's frame at reset). To reach an object that the moving head and hand cameras see, it must
# turn what it sees into a position in a frame the cameras have driven away from; in the five
# carrying tasks it closes the hand centimetres from the object and carries nothing
# (results/closed_loop/flow_encoder/, image_size/). With `--action-frame ee` the chunk is
# relative to the grasp site's pose when it is predicted (UMI's relative trajectory): "2 cm
# ahead of the hand" is the same action wherever the base has driven. This trains the flow
# policy of the cpu preset (1800 steps, snapshots 600 and 1200) so, and scores the Oracle of
# both frames on the validation seeds 2000+, the ee run at its three steps, and the grasps of
# the carrying episodes of both runs.
#
# The choice is made on the validation seeds only, and was fixed before scoring: ee becomes
# the cpu preset's action frame if its Oracle at step 1800 beats the episode frame's there
# (then its report rows would follow; it did not: results/closed_loop/action_frame/).
#
#   bash scripts/policy_action_frame.sh              # all of it (~80 min on a 2-core machine)
#   STAGE=eval bash scripts/policy_action_frame.sh   # only the validation evaluations
#
# Every step resumes: the training from its --out, the evals one JSON per row and task. Never
# run an eval beside a 2-thread training (six times slower); two 1-thread jobs share 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA=${DATA:-data}        # faf-sim collect --tasks all --episodes 30 --out data/ (gaze on)
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/action_frame}
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}         # torch threads per eval worker: episodes replay at one count
VALID_EPISODES=${VALID_EPISODES:-5}     # per task and row, seeds 2000..
RUN="$RUNS/policy_flow_ee"
BASE_RUN=${BASE_RUN:-$RUNS/policy_flow}  # the episode-frame run of scripts/closed_loop_study.sh
SNAPSHOTS="600 1200"

if [[ $STAGE == all || $STAGE == train ]]; then
  faf-sim train-policy --cond flow --action-frame ee --data "$DATA" --preset cpu \
    --snapshot-steps 600,1200 --out "$RUN" --threads "$THREADS" --no-progress
fi

mkdir -p "$OUT/episodes"
source scripts/study_eval.sh
TASKS=$BENCHMARK_TASKS

if [[ $STAGE == all || $STAGE == eval ]]; then
  for t in $TASKS; do  # the decision: both frames' last checkpoints on validation seeds
    eval_row oracle "ee@step1800" "$RUN" 2000 "$VALID_EPISODES" "$t"
    eval_row oracle "episode@step1800" "$BASE_RUN" 2000 "$VALID_EPISODES" "$t"
  done
  for t in $TASKS; do  # the ee run's curve
    for step in $SNAPSHOTS; do
      eval_row oracle "ee@step$step" "$RUN/snapshots/$(basename "$RUN")_step$step" 2000 \
        "$VALID_EPISODES" "$t"
    done
  done
fi

if [[ $STAGE == all || $STAGE == grasp ]]; then  # where the carrying episodes close the hand
  grasp_once "$OUT/grasp_ee.json" "$RUN"
  grasp_once "$OUT/grasp_episode.json" "$BASE_RUN"
fi

if [[ $STAGE == all || $STAGE == table ]]; then
  faf-sim eval-table "$OUT"/episodes/episode@step1800_*.json "$OUT"/episodes/ee@step1800_*.json \
    --json "$OUT/validation.json"  # the decision, paired on the same episodes
  faf-sim eval-table "$OUT"/episodes/ee@step*_*.json --json "$OUT/ee_curve.json"  # its steps
fi
