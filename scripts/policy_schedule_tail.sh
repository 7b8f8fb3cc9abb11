#!/usr/bin/env bash
# The last 5600 steps of the long comparison's schedule for the flow-conditioned policy
# (results/closed_loop/schedule_tail/).
#
# results/closed_loop/long_bf16/ stopped every policy at step 14400 of a 20,000-step cosine
# schedule, where the learning rate is still 18% of its peak. This trains the flow policy
# (the Oracle's and FaF's) out to the schedule's end in float32, as it went from step 10,800,
# and scores the Oracle and FaF there on the same report episodes as their step-14400 rows.
#
#   STAGE=train bash scripts/policy_schedule_tail.sh    # step 14400 -> 20000 (~90 min at 2 threads), snapshot at 17200
#   STAGE=report bash scripts/policy_schedule_tail.sh   # the Oracle and FaF at step 20000, 13 x 20 episodes each (~12 min a row)
#   STEP=17200 STAGE=report ...                         # the same at the snapshot half-way
#   STAGE=table bash scripts/policy_schedule_tail.sh    # the rows at 7200-20000, paired on the episodes
#
# Needs scripts/policy_long_bf16.sh's runs ($RUNS/long_bf16: the flow policy's float32 run at
# step 14400 and the faf flow run). Every stage resumes; never run an eval beside a 2-thread
# training.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:?name a STAGE: train, report or table}
DATA=${DATA:-data_firm}
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/schedule_tail}
LONG=${LONG:-results/closed_loop/long_bf16}   # the step-7200 and step-14400 rows
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}
ROOT="$RUNS/long_bf16"
RUN=$ROOT/policy_flow_fp32
END=20000    # the schedule's last step: the report row, whatever the readings
STEP=${STEP:-$END}

case $STAGE in
  train)
    faf-sim train-policy --cond flow --data "$DATA" --preset cpu --precision fp32 \
      --steps "$END" --snapshot-steps 3600,7200,10800,14400,17200 --stop-after "$END" \
      --out "$RUN" --threads "$THREADS" --no-progress
    ;;
  report)
    snap=$RUN/snapshots/policy_flow_fp32_step$STEP
    if [[ $STEP == "$END" ]]; then   # the run itself, once trained to the end
      snap=$RUN
      python -c "import json, sys; sys.exit(json.load(open('$RUN/train_summary.json'))['step'] != $END)" \
        || { echo "$RUN: not trained to step $END yet (STAGE=train)" >&2; exit 1; }
    fi
    [[ -d $snap ]] || { echo "$snap: not trained to step $STEP yet (STAGE=train)" >&2; exit 1; }
    mkdir -p "$OUT/episodes"
    source scripts/study_eval.sh
    for t in $BENCHMARK_TASKS; do
      eval_row oracle "oracle@step$STEP" "$snap" 1000 20 "$t"
    done
    for t in $BENCHMARK_TASKS; do
      eval_row faf "faf@step$STEP" "$snap" 1000 20 "$t" --flow-run "$ROOT/flow_faf"
    done
    ;;
  table)
    shopt -s nullglob
    faf-sim eval-table "$LONG"/episodes/{oracle,faf}@step{7200,14400}_*.json \
      "$OUT"/episodes/{oracle,faf}@step*_*.json --common-episodes --json "$OUT/report.json"
    mkdir -p "$OUT/run/policy_flow_fp32"
    cp "$RUN"/{config.json,loss.csv,train_data.json} "$OUT/run/policy_flow_fp32/"
    ;;
  *) echo "unknown STAGE $STAGE" >&2; exit 2 ;;
esac
