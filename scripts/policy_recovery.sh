#!/usr/bin/env bash
# Do the expert's corrections from the policy's own states make the picks? (results/closed_loop/recovery/)
#
# DART demos (results/closed_loop/dart/) show states near the expert's plan; the closed-loop
# policy's closes are 6 cm from the object, further than any such noise. This collects
# recovery demos (DAgger-style, scripts/collect_recovery.py): the cpu preset's flow policy
# (its Oracle, the run of results/closed_loop/noise_scale/) acts from reset on seeds 0-59 of
# the five carrying tasks up to its first close command (odd seeds: a step drawn before it),
# and the task's expert finishes each episode from there, recorded with the episode's reference
# flow. It trains the same preset on the plain demos plus these (train-policy --extra-data)
# and scores its Oracle on the validation seeds 2000+, paired with the plain run's episodes
# (results/closed_loop/noise_scale/episodes/scale1@step1800_*), with both runs' grasps and the
# experts' on the same seeds.
#
# The reading, fixed before scoring: recovery demos help the picks if the run's Oracle
# completes at least 5 of the 25 carrying validation episodes, or lifts the object in at least
# 5 more of them than the plain run (1 completed, 2 lifted); the recovery demos join the study's
# data if the Oracle succeeds in at least 5 more of the 65 validation episodes than the plain
# run's 25.
#
#   bash scripts/policy_recovery.sh              # all of it (~80 min on a 2-core machine)
#   STAGE=eval bash scripts/policy_recovery.sh   # only the validation evaluations
#
# Every step resumes: the collection (seeds tried are skipped) and the training from their
# --out, the evals one JSON per row and task. Never run an eval beside a 2-thread training.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA=${DATA:-data}
DATA_RECOVERY=${DATA_RECOVERY:-data_recovery}
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/recovery}
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}         # torch threads per eval worker: episodes replay at one count
VALID_EPISODES=${VALID_EPISODES:-5}     # per task and row, seeds 2000..
SEEDS=${SEEDS:-0-59}                    # the recovery episodes' seeds, per carrying task
POLICY_RUN=${POLICY_RUN:-$RUNS/policy_flow}  # the policy whose states are corrected
RUN="$RUNS/policy_flow_recovery"
BASE=${BASE:-results/closed_loop/noise_scale}  # the plain run's rows and grasps, same seeds
source scripts/study_eval.sh
mkdir -p "$OUT"

if [[ $STAGE == all || $STAGE == collect ]]; then
  python scripts/collect_recovery.py --policy oracle --policy-run "$POLICY_RUN" \
    --tasks "$CARRYING_TASKS" --seeds "$SEEDS" --out "$DATA_RECOVERY" --workers "$WORKERS" \
    --goal-cache "$RUNS/goals" --quiet | tee "$OUT/collect_summary.json"
fi

if [[ $STAGE == all || $STAGE == train ]]; then
  faf-sim train-policy --cond flow --data "$DATA" --extra-data "$DATA_RECOVERY" --preset cpu \
    --out "$RUN" --threads "$THREADS" --no-progress
fi

mkdir -p "$OUT/episodes"
TASKS=$BENCHMARK_TASKS

if [[ $STAGE == all || $STAGE == eval ]]; then  # the last checkpoint, validation seeds
  for t in $TASKS; do
    eval_row oracle "recovery@step1800" "$RUN" 2000 "$VALID_EPISODES" "$t"
  done
fi

if [[ $STAGE == all || $STAGE == grasp ]]; then  # where the carrying episodes close the hand
  grasp_once "$OUT/grasp_recovery.json" "$RUN"
  grasp_once "$OUT/grasp_plain.json" "$POLICY_RUN"  # again: falls and contact depths are new
  [[ -f $OUT/grasp_expert.json ]] || python scripts/grasp_diagnosis.py --policy expert \
    --tasks "$CARRYING_TASKS" --seeds 2000-$((2000 + VALID_EPISODES - 1)) \
    --json "$OUT/grasp_expert.json"
fi

if [[ $STAGE == all || $STAGE == table ]]; then  # paired on the same episodes
  faf-sim eval-table "$BASE"/episodes/scale1@step1800_*.json \
    "$OUT"/episodes/recovery@step1800_*.json --json "$OUT/validation.json"
  python scripts/grasp_table.py "plain demos=$OUT/grasp_plain.json" \
    "plain + recovery demos=$OUT/grasp_recovery.json" "scripted expert=$OUT/grasp_expert.json" \
    > "$OUT/grasps.md"
fi
