#!/usr/bin/env bash
# Does longer training lift the flow-conditioned policy? (results/closed_loop/training_length/)
#
# The committed closed-loop table uses the cpu preset's 1800 steps, and the Oracle's snapshots
# of that run still rise (8, 23, 36% at steps 600, 1200, 1800). This trains the same policy
# twice as long (warmup 180 steps, cosine decay to 0 at 3600; 2 threads, ~75 min here) and
# scores the Oracle at its steps 1200, 2400 and 3600 on validation seeds 2000+ (disjoint from
# the demos' 0-33 and the report seeds 1000-1019); then its last checkpoint on the report seeds
# 1000-1009, as the Oracle and as the policy driven by Flow as Flow's flows (faf): both rows on
# one machine, from one policy run.
#
#   bash scripts/policy_training_length.sh            # all of it (~2 h on a 2-core machine)
#   STAGE=eval bash scripts/policy_training_length.sh # only the Oracle's evaluations
#
# Stages: train (the policy, then the Flow as Flow run at $FLOW_RUN), eval (the Oracle's rows),
# eval_faf (the faf row; needs $FLOW_RUN), report20 (both rows to 20 episodes per task), table.
# Every step resumes: a training from its --out (a finished one returns at once), the evals one
# JSON per row and task.
# Never run two of them beside a 2-thread training: torch's threads then wait on each other and
# the training goes six times slower. Two 1-thread jobs share the 2 cores well.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA=${DATA:-data}        # faf-sim collect --tasks all --episodes 30 --out data/ (gaze on)
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/training_length}
STEPS=${STEPS:-3600}
SNAPSHOTS=${SNAPSHOTS:-1200,2400}
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-}         # torch threads per eval worker (default: cores / workers)
VALID_EPISODES=${VALID_EPISODES:-5}    # per task and step, seeds 2000..
REPORT_EPISODES=${REPORT_EPISODES:-10} # the last checkpoint, seeds 1000.. (faf was run with 5)
RUN="$RUNS/policy_flow_$STEPS"
FLOW_RUN=${FLOW_RUN:-$RUNS/flow_faf}   # the closed-loop study's Flow as Flow run (all 13 tasks)

if [[ $STAGE == all || $STAGE == train ]]; then
  faf-sim train-policy --cond flow --data "$DATA" --preset cpu --steps "$STEPS" \
    --snapshot-steps "$SNAPSHOTS" --out "$RUN" --threads "$THREADS" --no-progress
  faf-sim train-flow --method faf --data "$DATA" --preset cpu --zero-shot-tasks '' \
    --out "$FLOW_RUN" --threads "$THREADS" --no-progress
fi

mkdir -p "$OUT/episodes"
source scripts/study_eval.sh
TASKS=$BENCHMARK_TASKS

if [[ $STAGE == all || $STAGE == eval ]]; then
  for t in $TASKS; do  # the curve, on validation seeds
    for step in ${SNAPSHOTS//,/ }; do
      eval_row oracle "valid@step$step" "$RUN/snapshots/$(basename "$RUN")_step$step" 2000 \
        "$VALID_EPISODES" "$t"
    done
    eval_row oracle "valid@step$STEPS" "$RUN" 2000 "$VALID_EPISODES" "$t"
  done
  for t in $TASKS; do  # the last checkpoint, on the report seeds
    eval_row oracle "oracle@step$STEPS" "$RUN" 1000 "$REPORT_EPISODES" "$t"
  done
fi

if [[ $STAGE == all || $STAGE == eval_faf ]]; then
  for t in $TASKS; do
    eval_row faf "faf@step$STEPS" "$RUN" 1000 "$REPORT_EPISODES" "$t" --flow-run "$FLOW_RUN"
  done
fi

if [[ $STAGE == all || $STAGE == report20 ]]; then  # the report seeds to 20 per task: 1010-1019
  for t in $TASKS; do  # for the Oracle, and 1005-1019 for faf (its first rows have 1000-1004)
    eval_once "$OUT/episodes/oracle@step${STEPS}_s1010_$t.json" oracle "oracle@step$STEPS" \
      "$RUN" 1010 10 "$t"
  done
  for t in $TASKS; do
    eval_once "$OUT/episodes/faf@step${STEPS}_s1005_$t.json" faf "faf@step$STEPS" "$RUN" 1005 \
      15 "$t" --flow-run "$FLOW_RUN"
  done
fi

if [[ $STAGE == all || $STAGE == table ]]; then
  shopt -s nullglob
  faf-sim eval-table "$OUT"/episodes/valid@step*_*.json --json "$OUT/validation_curve.json"
  faf-sim eval-table "$OUT"/episodes/oracle@step"$STEPS"_[A-Z]*.json --json "$OUT/report_seeds.json"
  faf_rows=("$OUT"/episodes/faf@step"$STEPS"_*.json)
  if (( ${#faf_rows[@]} )); then  # faf beside the Oracle, on the seeds both have
    faf-sim eval-table "$OUT"/episodes/{oracle,faf}@step"$STEPS"_[A-Z]*.json --common-episodes \
      --json "$OUT/faf_oracle.json"
  fi
  if compgen -G "$OUT/episodes/faf@step${STEPS}_s1005_*.json" > /dev/null; then  # 20 per task
    faf-sim eval-table "$OUT"/episodes/{oracle,faf}@step"$STEPS"_*.json --common-episodes \
      --json "$OUT/faf_oracle_20.json"
  fi
fi
