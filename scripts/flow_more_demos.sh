#!/usr/bin/env bash
# A Flow Generation run on three times the demos, driving the long comparison's policy
# (results/closed_loop/flow_demos/).
#
# FaF's OpenDrawer flows end beside the handle (results/closed_loop/long_bf16/flow_errors.md),
# and the cpu preset's faf run overfits its 24 training demos a task (results/flow_fit/). This
# collects 90 demos a task (seeds from 0, so data_firm's 30 and 60 more; head_fixed only, the
# flow camera), trains a faf run on them at the same cpu preset, and scores the long
# comparison's flow policy at step 14400 driven by its flows on the same report episodes as
# that study's FaF, Oracle and DP-Goal rows.
#
#   STAGE=collect bash scripts/flow_more_demos.sh   # 13 x 90 demos into data_firm90/ (~30 min at 2 workers)
#   STAGE=train bash scripts/flow_more_demos.sh     # the faf flow run, cpu preset, all 13 tasks (~15 min at 2 threads)
#   STAGE=report bash scripts/flow_more_demos.sh    # FaF with its flows, 13 x 20 episodes (~20 min)
#   STAGE=table bash scripts/flow_more_demos.sh     # that row beside long_bf16's, paired against it
#
# Needs scripts/policy_long_bf16.sh's flow policy ($RUNS/long_bf16/policy_flow_fp32, its
# step-14400 snapshot). Every stage resumes; never run an eval beside a 2-thread training.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:?name a STAGE: collect, train, report or table}
DATA=${DATA:-data_firm90}
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/flow_demos}
LONG=${LONG:-results/closed_loop/long_bf16}   # the rows it is paired with
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}
FLOW_RUN=$RUNS/flow_demos/flow_faf90
POLICY=$RUNS/long_bf16/policy_flow_fp32/snapshots/policy_flow_fp32_step14400
LABEL=faf-demos90@step14400

case $STAGE in
  collect)
    faf-sim collect --tasks all --episodes 90 --out "$DATA" --cameras head_fixed \
      --workers "$WORKERS" --no-progress
    ;;
  train)
    faf-sim train-flow --method faf --data "$DATA" --preset cpu --zero-shot-tasks '' \
      --out "$FLOW_RUN" --threads "$THREADS" --no-progress
    ;;
  report)
    [[ -f $FLOW_RUN/train_summary.json ]] || { echo "$FLOW_RUN: not trained (STAGE=train)" >&2; exit 1; }
    [[ -d $POLICY ]] || { echo "$POLICY: missing (scripts/policy_long_bf16.sh)" >&2; exit 1; }
    mkdir -p "$OUT/episodes"
    source scripts/study_eval.sh
    for t in $BENCHMARK_TASKS; do
      eval_row faf "$LABEL" "$POLICY" 1000 20 "$t" --flow-run "$FLOW_RUN"
    done
    ;;
  table)
    faf-sim eval-table "$OUT"/episodes/"$LABEL"_*.json \
      "$LONG"/episodes/{faf,oracle,dp-goal}@step14400_*.json --common-episodes \
      --reference "$LABEL" --json "$OUT/report.json"
    mkdir -p "$OUT/run/flow_faf90"
    cp "$FLOW_RUN"/{config.json,loss.csv,train_data.json} "$OUT/run/flow_faf90/"
    ;;
  *) echo "unknown STAGE $STAGE" >&2; exit 2 ;;
esac
