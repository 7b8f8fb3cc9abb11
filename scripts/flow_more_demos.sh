#!/usr/bin/env bash
# A Flow Generation run on three times the demos: do its flows drive a policy as the exact ones
# do? (results/closed_loop/flow_demos/)
#
# FaF's OpenDrawer flows end beside the handle (results/closed_loop/long_bf16/flow_errors.md),
# and the cpu preset's faf run overfits its 24 training demos a task (results/flow_fit/). This
# collects 90 demos a task (seeds from 0, so data_firm's 30 and 60 more; head_fixed only, the
# flow camera) and trains a faf run on them at the same cpu preset (faf90), beside the long
# comparison's faf run on data_firm trained again (faf30: its checkpoint went with the machine
# that made it; checkpoints are never committed). Both drive one flow-conditioned policy on the
# same episodes as the exact flows (the Oracle) do.
#
# The drawer study (done first; the long comparison's policy is no longer on disk and took 3.0 h
# at two threads in mostly bf16 to train, ~13.5 h at one in float32 on a CPU without bfloat16):
# a policy of OpenDrawer's 30 demos alone at the cpu preset (one task per policy fits its demos:
# results/closed_loop/single_task/), on OpenDrawer's report seeds 1000-1039 driven by faf30's
# flows, faf90's and the exact ones.
#
#   STAGE=collect bash scripts/flow_more_demos.sh    # data_firm/ (30 a task, every camera; 6 min at 2
#                                                    # workers) and data_firm90/ (90, head_fixed; 24 min at 1)
#   STAGE=train bash scripts/flow_more_demos.sh      # faf30 and faf90, cpu preset, one after the other
#                                                    # (43 and 50 min at 1 thread beside the policy's training)
#   STAGE=policy bash scripts/flow_more_demos.sh     # OpenDrawer's policy (78 min at 1 thread, beside train)
#   STAGE=drawer bash scripts/flow_more_demos.sh     # its three rows, 40 episodes each, each once its runs are trained
#   STAGE=drawer-table bash scripts/flow_more_demos.sh  # the rows paired against faf90's and the Oracle's, the flows' errors
#   STAGE=flow-test bash scripts/flow_more_demos.sh  # both flow runs on every task's test seeds 1000..
#                                                    # (collect, eval-flow)
#
# The 13-task rows of the first plan (the long comparison's policy at step 14400 driven by
# faf90's flows, paired with that study's FaF, Oracle and DP-Goal episodes) need that policy
# again (scripts/policy_long_bf16.sh, its flow policy's steps):
#
#   STAGE=report bash scripts/flow_more_demos.sh     # 13 x 20 episodes (~20 min)
#   STAGE=table bash scripts/flow_more_demos.sh
#
# Every stage resumes; never run an eval beside a 2-thread training.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:?name a STAGE: collect, train, policy, drawer, drawer-table, flow-test, report or table}
DATA30=${DATA30:-data_firm}
DATA=${DATA:-data_firm90}
DATA_TEST=${DATA_TEST:-data_firm_test}   # the flow test set of today's physics (seeds 1000..)
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/flow_demos}
LONG=${LONG:-results/closed_loop/long_bf16}   # the rows the 13-task row is paired with
THREADS=${THREADS:-1}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}
FLOW30=$RUNS/flow_demos/flow_faf30
FLOW_RUN=$RUNS/flow_demos/flow_faf90
DRAWER_POLICY=$RUNS/flow_demos/policy_OpenDrawer
DRAWER_EPISODES=40                              # seeds 1000-1039
POLICY=$RUNS/long_bf16/policy_flow_fp32/snapshots/policy_flow_fp32_step14400
LABEL=faf-demos90@step14400

flow_run() { if [[ $1 == 30 ]]; then echo "$FLOW30"; else echo "$FLOW_RUN"; fi; }  # faf30 or faf90
trained() { [[ -f $1/train_summary.json ]] || { echo "$1: not trained (STAGE=$2)" >&2; exit 1; }; }

case $STAGE in
  collect)
    faf-sim collect --tasks all --episodes 30 --out "$DATA30" --workers "$WORKERS" --no-progress
    faf-sim collect --tasks all --episodes 90 --out "$DATA" --cameras head_fixed \
      --workers "$WORKERS" --no-progress
    ;;
  train)  # every setting as the long comparison's faf run (long_bf16/run/flow_faf/), only the data differ
    for run in "$DATA30:$FLOW30" "$DATA:$FLOW_RUN"; do
      faf-sim train-flow --method faf --data "${run%%:*}" --preset cpu --zero-shot-tasks '' \
        --out "${run#*:}" --threads "$THREADS" --no-progress
    done
    ;;
  policy)  # the cpu preset (float32) on OpenDrawer's demos alone
    faf-sim train-policy --cond flow --data "$DATA30" --tasks OpenDrawer --preset cpu \
      --out "$DRAWER_POLICY" --threads "$THREADS" --no-progress
    ;;
  drawer)  # each row once its runs are trained (the Oracle's needs no flow run)
    trained "$DRAWER_POLICY" policy
    mkdir -p "$OUT/episodes"
    source scripts/study_eval.sh
    eval_row oracle drawer-oracle "$DRAWER_POLICY" 1000 "$DRAWER_EPISODES" OpenDrawer
    for n in 30 90; do
      trained "$(flow_run $n)" train
      eval_row faf "drawer-faf$n" "$DRAWER_POLICY" 1000 "$DRAWER_EPISODES" OpenDrawer \
        --flow-run "$(flow_run $n)"
    done
    ;;
  drawer-table)
    faf-sim eval-table "$OUT"/episodes/drawer-*_OpenDrawer.json --common-episodes \
      --reference drawer-faf90 --reference drawer-oracle --json "$OUT/drawer.json"
    for n in 30 90; do  # each run's conditioning flows step by step, joined with the rows
      python scripts/flow_error_steps.py --policy faf --policy-run "$DRAWER_POLICY" \
        --flow-run "$(flow_run $n)" --tasks OpenDrawer --seeds "1000-$((999 + DRAWER_EPISODES))" \
        --goal-cache "$RUNS/goals" --episodes "$OUT"/episodes/drawer-{faf${n},oracle}_OpenDrawer.json \
        --threads 2 --body-yaw tabletop_drawer --json "$OUT/flow_errors_faf$n.json"
      mkdir -p "$OUT/run/flow_faf$n"
      cp "$(flow_run $n)"/{config.json,loss.csv,train_data.json} "$OUT/run/flow_faf$n/"
    done
    mkdir -p "$OUT/run/policy_OpenDrawer"
    cp "$DRAWER_POLICY"/{config.json,loss.csv,train_data.json} "$OUT/run/policy_OpenDrawer/"
    ;;
  flow-test)  # both runs' flows on every task's new seeds: is OpenDrawer's small gain the rule?
    faf-sim collect --tasks all --episodes 30 --seed-start 1000 --out "$DATA_TEST" \
      --cameras head_fixed --workers "$WORKERS" --no-progress
    faf-sim eval-flow --runs "$FLOW30,$FLOW_RUN" --data "$DATA30" --test-data "$DATA_TEST" \
      --no-curve --threads "$THREADS" --json "$OUT/flow_test.json"
    ;;
  report)
    trained "$FLOW_RUN" train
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
    ;;
  *) echo "unknown STAGE $STAGE" >&2; exit 2 ;;
esac
