#!/usr/bin/env bash
# How many actions of each chunk should the policy execute before it predicts again?
# (results/closed_loop/execute/)
#
# The cpu preset predicts 16 actions and executes 8 (0.8 s) before the next call. In the
# carrying tasks the hand closes centimetres from the object (results/closed_loop/image_size/,
# action_frame/): a policy that looks again sooner could correct the approach. This scores the
# Oracle of the committed flow policy (runs/policy_flow, scripts/closed_loop_study.sh) with
# `faf-sim eval --execute K` for K in $KS on the validation seeds 2000+; its K = 8 row is the
# run's own setting, whose episodes are those of the episode-frame row of
# scripts/policy_action_frame.sh (BASE_VALID) bit for bit. No training.
#
# The choice is made on the validation seeds only, and was fixed before scoring: a K that beats
# K = 8 there (the most successes; ties keep 8) is then scored as the Oracle and as FaF on the
# report seeds 1000-1019 (STAGE=report), paired with the committed K = 8 rows.
#
#   bash scripts/policy_execute.sh                 # validation (~20 min on a 2-core machine)
#   REPORT_K=4 STAGE=report bash scripts/policy_execute.sh   # the chosen K on the report seeds
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-eval}
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/execute}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}         # torch threads per eval worker: episodes replay at one count
KS=${KS:-8 4 2 16}  # 8: the run's own, again (the same episodes as BASE_VALID's row)
VALID_EPISODES=${VALID_EPISODES:-5}     # per task and row, seeds 2000..
REPORT_EPISODES=${REPORT_EPISODES:-20}  # seeds 1000.., as the committed rows
RUN=${RUN:-$RUNS/policy_flow}
FLOW_RUN=${FLOW_RUN:-$RUNS/flow_faf}
BASE_VALID=${BASE_VALID:-results/closed_loop/action_frame/episodes}  # its K = 8 validation row
BASE_REPORT=${BASE_REPORT:-results/closed_loop/cpu_64px/episodes}    # its K = 8 report rows

mkdir -p "$OUT/episodes"
source scripts/study_eval.sh
TASKS=$BENCHMARK_TASKS

if [[ $STAGE == eval ]]; then
  for k in $KS; do
    for t in $TASKS; do
      eval_row oracle "execute$k" "$RUN" 2000 "$VALID_EPISODES" "$t" --execute "$k"
    done
  done
fi

if [[ $STAGE == report ]]; then
  : "${REPORT_K:?REPORT_K=K: the K chosen on the validation seeds}"
  for t in $TASKS; do
    eval_row oracle "oracle-execute$REPORT_K" "$RUN" 1000 "$REPORT_EPISODES" "$t" --execute "$REPORT_K"
  done
  for t in $TASKS; do
    eval_row faf "faf-execute$REPORT_K" "$RUN" 1000 "$REPORT_EPISODES" "$t" --execute "$REPORT_K" \
      --flow-run "$FLOW_RUN"
  done
fi

if [[ $STAGE == eval || $STAGE == table ]]; then
  rows=()
  for k in $KS; do rows+=("$OUT"/episodes/execute"$k"_*.json); done
  faf-sim eval-table "${rows[@]}" --json "$OUT/validation.json"
  if compgen -G "$OUT/episodes/execute8_*.json" > /dev/null; then  # the same episodes again?
    python scripts/same_episodes.py "$OUT/episodes/execute8_*.json" \
      "$BASE_VALID/episode@step1800_*.json"
  fi
  if compgen -G "$OUT/episodes/oracle-execute*_*.json" > /dev/null; then
    faf-sim eval-table "$BASE_REPORT"/oracle_*.json "$OUT"/episodes/oracle-execute*_*.json \
      "$BASE_REPORT"/faf_*.json "$OUT"/episodes/faf-execute*_*.json --common-episodes \
      --json "$OUT/report_seeds.json"
  fi
fi
