#!/usr/bin/env bash
# The closed loop with firm prop contacts (results/prop_contacts/).
#
# Since commit 16b2196 the light loose props take the finger pads' 4 ms contact time constant
# (faf_sim/scene/contacts.py, prop_contacts="firm", the env default): under MuJoCo's default
# 20 ms a hand pressed down on a can sank it 2 cm into the table and shot it off. This
# measures what the change costs the scripted experts and what it does to the closed loop:
# scripts/contact_probe.py on the experts' seeds 0-29 and six policy episodes with and without
# it; the demos collected again with it; the cpu preset's flow policy trained on them and its
# Oracle scored on the validation seeds 2000+, paired with the soft-contact run's episodes
# (results/closed_loop/noise_scale/episodes/scale1@step1800_*) and with the soft run itself
# evaluated in firm physics (eval --prop-contacts firm), with both runs' grasps; the experts'
# success table on seeds 1000-1049 again, with each contact model.
#
# The firm contacts stay whatever the policy does: they are judged by the physics (how far a
# squeeze presses a prop in), not by success. The reading, fixed before scoring: the committed
# closed-loop tables (made with soft contacts) still describe the default physics if the firm
# run's Oracle succeeds within 5 of the soft run's 25 of 65 validation episodes; otherwise
# their rows must be made again on firm data before they are quoted as the default's.
#
#   bash scripts/policy_prop_contacts.sh              # all of it (~100 min on a 2-core machine)
#   STAGE=eval bash scripts/policy_prop_contacts.sh   # only the validation evaluations
#
# Every step resumes: the collection and the training from their --out, the evals one JSON per
# row and task. Never run an eval beside a 2-thread training.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA=${DATA:-data_firm}                 # the demos collected with firm contacts
RUNS=${RUNS:-runs}
OUT=${OUT:-results/prop_contacts}
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}         # torch threads per eval worker: episodes replay at one count
VALID_EPISODES=${VALID_EPISODES:-5}     # per task and row, seeds 2000..
SOFT_RUN=${SOFT_RUN:-$RUNS/policy_flow}  # the cpu preset trained on the soft-contact demos
RUN="$RUNS/policy_flow_firm"
BASE=${BASE:-results/closed_loop/noise_scale}  # the soft run's rows, same seeds
source scripts/study_eval.sh
mkdir -p "$OUT/probes"

if [[ $STAGE == all || $STAGE == collect ]]; then
  faf-sim collect --tasks all --episodes 30 --out "$DATA" --workers "$WORKERS"
fi

if [[ $STAGE == all || $STAGE == probe ]]; then  # experts' seeds 0-29; the soft run's squeezes
  for which in none firm; do
    [[ -f $OUT/probes/$which.json ]] || python scripts/contact_probe.py --stiffen "$which" \
      --expert-seeds 0-29 --policy-run "$SOFT_RUN" --goal-cache "$RUNS/goals" \
      --episodes BinPicking:0,BinPicking:3,PutFruitOnPlate:2003,BussingTable:2000,StackCup:2000,StackBlock:2003 \
      --json "$OUT/probes/$which.json"
  done
fi

if [[ $STAGE == all || $STAGE == train ]]; then
  faf-sim train-policy --cond flow --data "$DATA" --preset cpu --out "$RUN" \
    --threads "$THREADS" --no-progress
fi

mkdir -p "$OUT/episodes"
if [[ $STAGE == all || $STAGE == eval ]]; then  # the last checkpoint, validation seeds
  for t in $BENCHMARK_TASKS; do
    eval_row oracle "firm@step1800" "$RUN" 2000 "$VALID_EPISODES" "$t"
  done
  for t in $BENCHMARK_TASKS; do  # the soft run itself in firm physics: the contacts alone
    eval_row oracle "soft-run@firm" "$SOFT_RUN" 2000 "$VALID_EPISODES" "$t" --prop-contacts firm
  done
fi

if [[ $STAGE == all || $STAGE == grasp ]]; then  # where the carrying episodes close the hand
  grasp_once "$OUT/grasp_firm.json" "$RUN"
  grasp_once "$OUT/grasp_soft.json" "$SOFT_RUN"  # in its own (soft) physics
  [[ -f $OUT/grasp_expert.json ]] || python scripts/grasp_diagnosis.py --policy expert \
    --tasks "$CARRYING_TASKS" --seeds 2000-$((2000 + VALID_EPISODES - 1)) \
    --json "$OUT/grasp_expert.json"
fi

if [[ $STAGE == all || $STAGE == table ]]; then  # paired on the same episodes
  faf-sim eval-table "$BASE"/episodes/scale1@step1800_*.json \
    "$OUT"/episodes/firm@step1800_*.json "$OUT"/episodes/soft-run@firm_*.json \
    --json "$OUT/validation.json"
  python scripts/grasp_table.py "soft contacts=$OUT/grasp_soft.json" \
    "firm contacts=$OUT/grasp_firm.json" "scripted expert (firm)=$OUT/grasp_expert.json" \
    > "$OUT/grasps.md"
fi

if [[ $STAGE == all || $STAGE == experts ]]; then  # results/expert_random/'s row, today's physics
  for contacts in firm soft; do
    [[ -f $OUT/expert_$contacts.json ]] || faf-sim eval --policy expert --tasks all \
      --episodes 50 --seed-start 1000 --workers "$WORKERS" --prop-contacts "$contacts" \
      --json "$OUT/expert_$contacts.json"
  done
fi
