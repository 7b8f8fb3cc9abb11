#!/usr/bin/env bash
# ACT's temporal ensemble: does averaging the overlapping chunks let the policy look again
# sooner without switching between ways of doing the task? (results/closed_loop/temporal_ensemble/)
#
# Executing fewer actions of each chunk cost the Oracle success (K = 4: 20%, K = 2: 23% against
# K = 8's 34%, results/closed_loop/execute/): each call draws its chunk from new noise, and the
# steady pushes (PushChair, CloseDrawer) broke off. ACT (Zhao et al. 2023) predicts at every
# step and executes the exp(-m i)-weighted mean of every chunk's action for that step
# (`faf-sim eval --temporal-ensemble M`). Does it help here, at K = 1 (ACT's) or at the preset's
# K = 8 (each step averaged over two chunks)?
#
# Plan, fixed before any episode is scored:
# - one flow-conditioned policy at the cpu preset on data_firm (13 x 30 demos, today's default
#   collect), trained by the closed-loop study's command; its Oracle (the exact flows) on the
#   validation seeds 2000-2009 (10 a task, 130 episodes) in three rows, the same checkpoint:
#   plain (K = 8, no ensemble), ens8 (K = 8, m = 0.01) and ens1 (K = 1, m = 0.01); m is ACT's,
#   not tuned;
# - the rule: an ensemble row is the advice if it wins more episodes than it loses against
#   plain with exact McNemar p < 0.05; if both pass, the one with more successes (a tie: ens8,
#   8 times fewer calls); otherwise the receding horizon without an ensemble stays;
# - only a row that passes is scored on the report seeds 1000-1019 (ARM=ens8|ens1 STAGE=report),
#   beside plain there.
#
#   STAGE=collect bash scripts/policy_temporal_ensemble.sh     # data_firm/ (6 min at 2 workers)
#   STAGE=train bash scripts/policy_temporal_ensemble.sh       # the policy (~1 h at two threads)
#   STAGE=valid bash scripts/policy_temporal_ensemble.sh       # the three validation rows
#   STAGE=valid-table bash scripts/policy_temporal_ensemble.sh
#   ARM=ens1 STAGE=report bash scripts/policy_temporal_ensemble.sh   # only a row that passed
#   STAGE=report-table bash scripts/policy_temporal_ensemble.sh
#
# Every stage resumes (one JSON per row and task); never run an eval beside a 2-thread training.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:?name a STAGE: collect, train, valid, valid-table, report or report-table}
DATA=${DATA:-data_firm}
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/temporal_ensemble}
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}   # torch threads per eval worker: episodes replay at one count
VALID_EPISODES=${VALID_EPISODES:-10}    # per task and row, seeds 2000..
REPORT_EPISODES=${REPORT_EPISODES:-20}  # per task and row, seeds 1000..
M=0.01  # ACT's
RUN=$RUNS/temporal_ensemble/policy_flow

# arm_options ARM: the eval options of a row
arm_options() {
  case $1 in
    plain) echo "--execute 8" ;;
    ens8) echo "--execute 8 --temporal-ensemble $M" ;;
    ens1) echo "--execute 1 --temporal-ensemble $M" ;;
    *) echo "unknown ARM $1 (plain, ens8 or ens1)" >&2; exit 2 ;;
  esac
}

case $STAGE in
  collect)
    faf-sim collect --tasks all --episodes 30 --out "$DATA" --workers "$WORKERS" --no-progress
    ;;
  train)
    faf-sim train-policy --cond flow --data "$DATA" --preset cpu --out "$RUN" \
      --threads "$THREADS" --no-progress
    ;;
  valid|report)
    [[ -f $RUN/train_summary.json ]] || { echo "$RUN: not trained (STAGE=train)" >&2; exit 1; }
    mkdir -p "$OUT/episodes"
    source scripts/study_eval.sh
    if [[ $STAGE == valid ]]; then
      arms="plain ens8 ens1" prefix=valid- start=2000 episodes=$VALID_EPISODES
    else
      arms="plain ${ARM:?ARM=ens8|ens1: the row that passed the rule}" prefix= start=1000
      episodes=$REPORT_EPISODES
    fi
    for arm in $arms; do
      # shellcheck disable=SC2046  # the options are words
      for t in $BENCHMARK_TASKS; do
        eval_row oracle "$prefix$arm" "$RUN" "$start" "$episodes" "$t" $(arm_options "$arm")
      done
    done
    ;;
  valid-table)
    faf-sim eval-table "$OUT"/episodes/valid-{plain,ens8,ens1}_*.json --common-episodes \
      --reference valid-plain --json "$OUT/valid.json"
    ;;
  report-table)
    faf-sim eval-table "$OUT"/episodes/[!v]*_*.json --common-episodes --reference plain \
      --json "$OUT/report.json"
    mkdir -p "$OUT/run/policy_flow"
    cp "$RUN"/{config.json,loss.csv,train_data.json} "$OUT/run/policy_flow/"
    ;;
  *) echo "unknown STAGE $STAGE" >&2; exit 2 ;;
esac
