#!/usr/bin/env bash
# Do more demos of the carrying tasks fix the picks? (results/closed_loop/grasp_demos/)
#
# With 30 demos per task the cpu preset's policy closes the hand centimetres from the object in
# the five tasks that carry an object to a place, and succeeds in 0-3 of 100 such episodes at
# every training length, flow encoder, image size, action frame and execution horizon tried
# (results/closed_loop/). Diffusion Policy's pick-and-place tasks train on 100-200 demos each.
# This collects 90 demos of each carrying task (the first 30 are the 30 of $DATA: the same
# seeds, collected bit for bit the same on the same machine), trains the flow policy of the cpu
# preset on them and the other 8 tasks' 30 (1800 steps, the same compute as the 30-demo run),
# and scores its Oracle on the validation seeds 2000+ beside the 30-demo run's, paired on the
# same episodes, with the grasps of the carrying episodes.
#
# The reading was fixed before scoring: more demos fix the picks if the 90-demo run's Oracle
# succeeds in 3 or more of the 25 carrying validation episodes where the 30-demo run succeeds
# in 0 (then "collect more carrying demos" is the advice, and its report rows would follow);
# the other 8 tasks' success is reported beside it (their share of the training samples, the
# demos' steps, falls from 55% to 29%).
#
#   bash scripts/policy_grasp_demos.sh              # all of it (~70 min on a 2-core machine)
#   STAGE=eval bash scripts/policy_grasp_demos.sh   # only the validation evaluations
#
# Every step resumes: the collection per task file, the training from its --out, the evals one
# JSON per row and task. Never run an eval beside a 2-thread training; two 1-thread jobs share
# 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA=${DATA:-data}                      # faf-sim collect --tasks all --episodes 30 --out data/
GRASP_DATA=${GRASP_DATA:-data_grasp90}  # the carrying tasks' 90 demos
MIXED_DATA=${MIXED_DATA:-data_mixed90}  # links: 90 carrying demos, the other tasks' 30
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/grasp_demos}
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}         # torch threads per eval worker: episodes replay at one count
VALID_EPISODES=${VALID_EPISODES:-5}     # per task and row, seeds 2000..
RUN="$RUNS/policy_flow_grasp90"
BASE_RUN=${BASE_RUN:-$RUNS/policy_flow}  # the 30-demo run of scripts/closed_loop_study.sh
CARRYING="BinPicking,PutFruitOnPlate,BussingTable,StackCup,StackBlock"

if [[ $STAGE == all || $STAGE == collect ]]; then
  faf-sim collect --tasks "$CARRYING" --episodes 90 --out "$GRASP_DATA" --workers "$WORKERS" \
    --quiet
  mkdir -p "$MIXED_DATA"
  for f in "$DATA"/*.hdf5; do
    task=$(basename "$f" .hdf5)
    src=$f
    [[ ,$CARRYING, == *,$task,* ]] && src="$GRASP_DATA/$task.hdf5"
    ln -sfn "$(realpath "$src")" "$MIXED_DATA/$task.hdf5"
  done
fi

if [[ $STAGE == all || $STAGE == train ]]; then
  faf-sim train-policy --cond flow --data "$MIXED_DATA" --preset cpu \
    --snapshot-steps 600,1200 --out "$RUN" --threads "$THREADS" --no-progress
fi

mkdir -p "$OUT/episodes"
source scripts/study_eval.sh
TASKS=$BENCHMARK_TASKS

if [[ $STAGE == all || $STAGE == eval ]]; then
  for t in $TASKS; do  # the reading: both runs' last checkpoints on validation seeds
    eval_row oracle "demos90@step1800" "$RUN" 2000 "$VALID_EPISODES" "$t"
    eval_row oracle "demos30@step1800" "$BASE_RUN" 2000 "$VALID_EPISODES" "$t"
  done
fi

if [[ $STAGE == all || $STAGE == grasp ]]; then  # where the carrying episodes close the hand
  grasp_once "$OUT/grasp_demos90.json" "$RUN"
  grasp_once "$OUT/grasp_demos30.json" "$BASE_RUN"
fi

if [[ $STAGE == all || $STAGE == table ]]; then  # paired on the same episodes
  faf-sim eval-table "$OUT"/episodes/demos30@step1800_*.json \
    "$OUT"/episodes/demos90@step1800_*.json --json "$OUT/validation.json"
fi
