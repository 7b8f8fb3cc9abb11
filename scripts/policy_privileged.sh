#!/usr/bin/env bash
# Do the picks fail in perception or in action? (results/closed_loop/privileged/)
#
# In the five carrying tasks the cpu preset's flow policy closes its hand centimetres from the
# object and completes none of its 25 validation episodes, whatever was changed: training
# length, flow encoder, 64 px, action frame, horizon, three times the demos, spatial-softmax
# pooling (results/closed_loop/). This separates the two halves of a pick. It trains the same
# policy with the carried object's position, read from the simulator, appended to its state
# (`train-policy --privileged-object`: a diagnostic, never a method) and scores its Oracle on
# the validation seeds 2000+, paired on the same episodes with the averaging run's committed
# rows (results/closed_loop/image_pool/episodes/avg@step1800_*: runs/policy_flow, trained on
# these demos, whose digest the training records), with the grasps of the carrying episodes.
#
# The reading, fixed before scoring: perception limits the picks if the privileged Oracle
# completes at least 5 of the 25 carrying validation episodes, or lifts the carried object in at
# least 5 more of them than the averaging run (0 completed, lifts in its episode JSONs); if it
# does neither, the action side does (knowing where the object is does not make the grasp).
#
#   bash scripts/policy_privileged.sh              # all of it (~65 min on a 2-core machine)
#   STAGE=eval bash scripts/policy_privileged.sh   # only the validation evaluations
#
# Every step resumes: the training from its --out, the evals one JSON per row and task. Never
# run an eval beside a 2-thread training; two 1-thread jobs share 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA=${DATA:-data}        # faf-sim collect --tasks all --episodes 30 --out data/ (gaze on)
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/privileged}
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}         # torch threads per eval worker: episodes replay at one count
VALID_EPISODES=${VALID_EPISODES:-5}     # per task and row, seeds 2000..
RUN="$RUNS/policy_flow_privileged"
BASE_EPISODES=${BASE_EPISODES:-results/closed_loop/image_pool/episodes}  # avg@step1800_<task>.json

if [[ $STAGE == all || $STAGE == train ]]; then
  faf-sim train-policy --cond flow --privileged-object --data "$DATA" --preset cpu \
    --snapshot-steps 600,1200 --out "$RUN" --threads "$THREADS" --no-progress
fi

mkdir -p "$OUT/episodes"
source scripts/study_eval.sh
TASKS=$BENCHMARK_TASKS

if [[ $STAGE == all || $STAGE == eval ]]; then  # the reading: the last checkpoint, validation seeds
  for t in $TASKS; do
    eval_row oracle "privileged@step1800" "$RUN" 2000 "$VALID_EPISODES" "$t"
  done
fi

if [[ $STAGE == all || $STAGE == grasp ]]; then  # where the carrying episodes close the hand
  grasp_once "$OUT/grasp_privileged.json" "$RUN"
  [[ -f $OUT/grasp_expert.json ]] || python scripts/grasp_diagnosis.py --policy expert \
    --seeds 2000-$((2000 + VALID_EPISODES - 1)) --json "$OUT/grasp_expert.json"
fi

if [[ $STAGE == all || $STAGE == table ]]; then  # paired on the same episodes
  faf-sim eval-table "$BASE_EPISODES"/avg@step1800_*.json \
    "$OUT"/episodes/privileged@step1800_*.json --json "$OUT/validation.json"
  python scripts/grasp_table.py "averaging run=results/closed_loop/grasp_demos/grasp_demos30.json" \
    "privileged=$OUT/grasp_privileged.json" "expert=$OUT/grasp_expert.json" > "$OUT/grasps.md"
fi
