#!/usr/bin/env bash
# The methods of the paper's Table 3 at eight times the cpu preset's training, on one set of
# demos, in bfloat16 (results/closed_loop/long_bf16/).
#
# results/closed_loop/single_task/ trained the flow-conditioned policy on a 20,000-step
# schedule and stopped it at step 14400 by a validation rule: 47% as the Oracle, 39% driven by
# Flow as Flow's flows on the report seeds. DP-Goal and DP-Lang have no row at that training:
# their runs were lost with the machine before they got there, and today's default collect
# gives other demos than that run's (the table pick experts changed after it: BinPicking and
# BussingTable take other seeds), so their rows need the flow run remade beside them.
# `--precision bf16` (results/precision/: 0.67 of float32's time per step, the same validation
# success) makes the four runs about 5 h on a 2-core machine with AVX512-BF16, instead of ~8.
#
# Every run takes the earlier long run's schedule and stop, fixed before any of these was
# scored: 20,000 steps, snapshots at 3600, 7200, 10800 and 14400, the report row at 14400.
#
#   STAGE=train-flow bash scripts/policy_long_bf16.sh   # the flow-conditioned policy (~80 min at 2 threads)
#   STAGE=flow-fp32 bash scripts/policy_long_bf16.sh    # it diverged at ~12,000: on from step 10,800 in float32
#   STAGE=train-goal bash scripts/policy_long_bf16.sh   # DP-Goal (~110 min); train-lang: DP-Lang
#   STOP=10800 STAGE=train-lang, then PRECISION=fp32 STAGE=train-lang: DP-Lang in bf16 to step
#     10,800 and on in float32 to the stop, as DP-Goal and the flow policy went (their bf16 runs rose late)
#   STAGE=flow-faf bash scripts/policy_long_bf16.sh     # Flow as Flow on the same demos (1800 steps, ~15 min)
#   STAGE=flow-diffusion (flow-fm): the Track2Act-style diffusion (fm) flow run, the same way
#   STAGE=report bash scripts/policy_long_bf16.sh       # the rows the trained runs allow, 13 x 20 episodes each (~25 min a row)
#   STAGE=table bash scripts/policy_long_bf16.sh        # Table 3 of those rows, paired on the episodes
#
# STOP=7200 (any snapshot step) makes every stage work at that step instead: a training ends
# there (rerun without STOP to go on), `report` and `table` give the rows of the runs' step-7200
# snapshots (the flow policy's from its bf16 run, before the divergence) in report_step7200.*.
#
# The bf16 flow policy diverged at step ~12,000 (results/closed_loop/long_bf16/: a replay from
# its step-10,800 snapshot diverged again, the same state in float32 did not), and the guard
# refuses to resume it. `flow-fp32` goes on from that snapshot in float32 to the stop, in
# $ROOT/policy_flow_fp32; the Oracle and FaF rows are that run's.
#
# Every step resumes: rerun a training to go on from its checkpoint, the report one JSON per
# row and task. Never run an eval beside a 2-thread training.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:?name a STAGE: train-flow, flow-fp32, train-goal, train-lang, flow-faf, flow-fm, flow-diffusion, report or table}
DATA=${DATA:-data_firm}   # faf-sim collect --tasks all --episodes 30 --out data_firm/ (the default collect)
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/long_bf16}
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}   # torch threads per eval worker: episodes replay at one count
ROOT="$RUNS/long_bf16"
FINAL_STOP=14400   # the report row's step, fixed before any run was scored
STOP=${STOP:-$FINAL_STOP}
SNAPSHOTS=3600,7200,10800,$FINAL_STOP

train_long() {  # COND [PRECISION [RUN]]: the cpu preset on the 20,000-step schedule, stopped at STOP
  local run=${3:-policy_$1}
  faf-sim train-policy --cond "$1" --data "$DATA" --preset cpu --precision "${2:-bf16}" \
    --steps 20000 --snapshot-steps "$SNAPSHOTS" --stop-after "$STOP" --out "$ROOT/$run" \
    --threads "$THREADS" --no-progress
}
RESUMED_FROM=10800  # the flow policy's last snapshot before its divergence
snapshot() {  # COND: the run's snapshot at STOP (the flow policy's after 10800: its float32 continuation)
  local run=policy_$1
  [[ $1 == flow && $STOP -gt $RESUMED_FROM ]] && run=policy_flow_fp32
  echo "$ROOT/$run/snapshots/${run}_step$STOP"
}

case $STAGE in
  train-flow) train_long flow ;;
  flow-fp32)
    if [[ ! -d $ROOT/policy_flow_fp32 ]]; then
      cp -r "$ROOT/policy_flow/snapshots/policy_flow_step$RESUMED_FROM" "$ROOT/policy_flow_fp32"
    fi
    train_long flow fp32 policy_flow_fp32
    ;;
  train-goal) train_long goal "${PRECISION:-bf16}" ;;
  train-lang) train_long lang "${PRECISION:-bf16}" ;;
  flow-faf | flow-fm | flow-diffusion)  # a Flow Generation run: the cpu preset, all 13 tasks
    method=${STAGE#flow-}
    faf-sim train-flow --method "$method" --data "$DATA" --preset cpu --zero-shot-tasks '' \
      --out "$ROOT/flow_$method" --threads "$THREADS" --no-progress
    ;;
  report)
    mkdir -p "$OUT/episodes"
    source scripts/study_eval.sh
    # method:conditioning run:flow run ("" for none); a row is run once its runs exist
    for row in oracle:flow: faf:flow:"$ROOT/flow_faf" dp-goal:goal: dp-lang:lang: \
        diffusion:flow:"$ROOT/flow_diffusion" fm:flow:"$ROOT/flow_fm"; do
      IFS=: read -r method cond flow_run <<< "$row"
      snap=$(snapshot "$cond")
      if [[ ! -d $snap || ( -n $flow_run && ! -f $flow_run/train_summary.json ) ]]; then
        echo "$method: skipped, $snap or ${flow_run:-its flow run} not trained yet" >&2
        continue
      fi
      for t in $BENCHMARK_TASKS; do
        eval_row "$method" "$method@step$STOP" "$snap" 1000 20 "$t" \
          ${flow_run:+--flow-run "$flow_run"}
      done
    done
    ;;
  table)
    report=report
    [[ $STOP == "$FINAL_STOP" ]] || report=report_step$STOP
    faf-sim eval-table "$OUT"/episodes/*@step${STOP}_*.json --common-episodes \
      --json "$OUT/$report.json"
    for run in "$ROOT"/policy_* "$ROOT"/flow_*; do  # the runs' records, not their checkpoints
      [[ -d $run ]] || continue
      mkdir -p "$OUT/run/$(basename "$run")"
      cp "$run"/{config.json,loss.csv,train_data.json} "$OUT/run/$(basename "$run")/"
    done
    ;;
  *) echo "unknown STAGE $STAGE" >&2; exit 2 ;;
esac
