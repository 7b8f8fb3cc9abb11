#!/usr/bin/env bash
# The closed-loop study (the paper's Table 3 in simulation), every command in order, from the
# demos to the table: results/success_cpu.{json,md,png} and results/closed_loop/.
#
#   bash scripts/closed_loop_study.sh            # all of it (about 8 h on a 2-core machine)
#   STAGE=eval bash scripts/closed_loop_study.sh # only the evaluations and the tables
#
# Stages: data (25 min), train (three flow runs and three policy runs: two 1-thread jobs at a
# time, ~5 h in all), eval (the six methods x 13 tasks x 20 episodes on seeds 1000-1019, and
# the flow-conditioned policy's snapshots on the validation seeds 2000-2004), table.
# Every training resumes from its --out directory, and every eval is one JSON per method, so a
# stage that was stopped is run again as it is.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA=${DATA:-data}          # the demos: 30 per task, seeds from 0, gaze on, head camera stored
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop}
WORKERS=${WORKERS:-2}
REPORT_SEEDS="--episodes 20 --seed-start 1000"   # disjoint from the demos' seeds (0-33)
VALID_SEEDS="--episodes 5 --seed-start 2000"     # for looking at snapshots, never reported

if [[ $STAGE == all || $STAGE == data ]]; then
  faf-sim collect --tasks all --episodes 30 --out "$DATA" --workers "$WORKERS"
fi

if [[ $STAGE == all || $STAGE == train ]]; then
  # Flow Generation runs on all 13 tasks (no task held out: Table 3 evaluates all of them)
  faf-sim train-flow --method faf --data "$DATA" --preset cpu --zero-shot-tasks '' \
    --out "$RUNS/flow_faf" --threads 1 &
  faf-sim train-policy --cond flow --data "$DATA" --preset cpu --snapshot-steps 600,1200 \
    --out "$RUNS/policy_flow" --threads 1
  wait
  faf-sim train-flow --method fm --data "$DATA" --preset cpu --zero-shot-tasks '' \
    --out "$RUNS/flow_fm" --threads 1 &
  faf-sim train-policy --cond goal --data "$DATA" --preset cpu --out "$RUNS/policy_goal" \
    --threads 1
  wait
  faf-sim train-flow --method diffusion --data "$DATA" --preset cpu --zero-shot-tasks '' \
    --out "$RUNS/flow_diffusion" --threads 1 &
  faf-sim train-policy --cond lang --data "$DATA" --preset cpu --out "$RUNS/policy_lang" \
    --threads 1
  wait
fi

if [[ $STAGE == all || $STAGE == eval ]]; then
  mkdir -p "$OUT"
  # each episode's goal (an expert run on a twin) is computed once and reused by every method
  run() { faf-sim eval --tasks all $REPORT_SEEDS --workers "$WORKERS" --goal-cache "$RUNS/goals" "$@"; }
  run --policy oracle --policy-run "$RUNS/policy_flow" --json "$OUT/oracle.json"
  run --policy faf --policy-run "$RUNS/policy_flow" --flow-run "$RUNS/flow_faf" \
    --json "$OUT/faf.json"
  run --policy fm --policy-run "$RUNS/policy_flow" --flow-run "$RUNS/flow_fm" \
    --json "$OUT/fm.json"
  run --policy diffusion --policy-run "$RUNS/policy_flow" --flow-run "$RUNS/flow_diffusion" \
    --json "$OUT/diffusion.json"
  run --policy dp-goal --policy-run "$RUNS/policy_goal" --json "$OUT/dp-goal.json"
  run --policy dp-lang --policy-run "$RUNS/policy_lang" --json "$OUT/dp-lang.json"
  # does more training still help? the Oracle at three steps of the same run
  for step in 600 1200; do
    faf-sim eval --tasks all $VALID_SEEDS --workers "$WORKERS" --goal-cache "$RUNS/goals" --policy oracle \
      --policy-run "$RUNS/policy_flow/snapshots/policy_flow_step$step" --label "oracle@step$step" \
      --json "$OUT/valid_oracle_step$step.json"
  done
  faf-sim eval --tasks all $VALID_SEEDS --workers "$WORKERS" --goal-cache "$RUNS/goals" --policy oracle \
    --policy-run "$RUNS/policy_flow" --label oracle@step1800 --json "$OUT/valid_oracle_step1800.json"
fi

if [[ $STAGE == all || $STAGE == table ]]; then
  faf-sim eval-table "$OUT"/{faf,fm,diffusion,oracle,dp-goal,dp-lang}.json \
    --json results/success_cpu.json
  faf-sim eval-table "$OUT"/valid_oracle_step{600,1200,1800}.json \
    --json "$OUT/oracle_snapshots.json"
fi
