#!/usr/bin/env bash
# Do demos that show recoveries make the picks? (results/closed_loop/dart/)
#
# At the demos' own states the cpu preset's flow policy puts its close 2.5 cm from the
# expert's, on new seeds as on trained ones; in the closed loop its first close is 6 cm from
# the object (results/closed_loop/noise_scale/): the policy drifts into states the demos never
# show. This collects the same 30 demos per task as DART demos (Laskey et al. 2017: `collect
# --action-noise 0.01`, the expert's executed poses displaced by a noise of 1 cm per axis
# drifting over 0.5 s, its planned poses recorded), trains the preset's flow policy on them and
# scores its Oracle on the validation seeds 2000+, paired with the same preset's run on the
# plain demos (results/closed_loop/noise_scale/episodes/scale1@step1800_*), with the grasps.
# 1 cm is the largest noise of those tried (1, 2, 4 cm) at which the experts of BinPicking,
# PutFruitOnPlate and BussingTable keep all of seeds 0-3; the stacking experts keep 1 and 2 of 4.
#
# The reading, fixed before scoring: recovery demos help the picks if the DART run's Oracle
# completes at least 5 of the 25 carrying validation episodes, or lifts the object in at least
# 5 more of them than the plain run (1 completed, 2 lifted); DART demos replace the plain ones
# as the study's data if the Oracle succeeds in at least 5 more of the 65 validation episodes
# than the plain run's 25.
#
#   bash scripts/policy_dart.sh              # all of it (~65 min on a 2-core machine)
#   STAGE=eval bash scripts/policy_dart.sh   # only the validation evaluations
#
# Every step resumes: the collection and the training from their --out, the evals one JSON per
# row and task. Never run an eval beside a 2-thread training; two 1-thread jobs share 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA_DART=${DATA_DART:-data_dart}
NOISE=${NOISE:-0.01}
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/dart}
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}         # torch threads per eval worker: episodes replay at one count
VALID_EPISODES=${VALID_EPISODES:-5}     # per task and row, seeds 2000..
RUN="$RUNS/policy_flow_dart"
BASE=${BASE:-results/closed_loop/noise_scale}  # the plain run's rows and grasps, same seeds

if [[ $STAGE == all || $STAGE == collect ]]; then
  # status 1: a task is short of its 30 demos (the stacking experts under noise): train on
  # what was collected; any other failure stops the script
  faf-sim collect --tasks all --episodes 30 --out "$DATA_DART" --workers "$WORKERS" \
    --action-noise "$NOISE" --quiet || [[ $? == 1 ]]
fi

if [[ $STAGE == all || $STAGE == train ]]; then
  faf-sim train-policy --cond flow --data "$DATA_DART" --preset cpu --out "$RUN" \
    --threads "$THREADS" --no-progress
fi

mkdir -p "$OUT/episodes"
source scripts/study_eval.sh
TASKS=$BENCHMARK_TASKS

if [[ $STAGE == all || $STAGE == eval ]]; then  # the last checkpoint, validation seeds
  for t in $TASKS; do
    eval_row oracle "dart@step1800" "$RUN" 2000 "$VALID_EPISODES" "$t"
  done
fi

if [[ $STAGE == all || $STAGE == grasp ]]; then  # where the carrying episodes close the hand
  grasp_once "$OUT/grasp_dart.json" "$RUN"
fi

if [[ $STAGE == all || $STAGE == table ]]; then  # paired on the same episodes
  faf-sim eval-table "$BASE"/episodes/scale1@step1800_*.json "$OUT"/episodes/dart@step1800_*.json \
    --json "$OUT/validation.json"
  python scripts/grasp_table.py "plain demos=$BASE/grasp_scale1.json" \
    "DART demos=$OUT/grasp_dart.json" > "$OUT/grasps.md"
fi
