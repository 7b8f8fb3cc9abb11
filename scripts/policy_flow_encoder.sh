#!/usr/bin/env bash
# How should the policy read its flow? (results/closed_loop/flow_encoder/)
#
# The flat encoder (one MLP over all 100 points' coordinates in grid order) must find the hand
# among points whose indices change from episode to episode. The points encoder
# (--flow-encoder points) puts each point's track through one shared MLP and pools the hand's
# points by their EE labels. This trains it on the schedule of scripts/policy_training_length.sh
# (3600 steps, snapshots 1200 and 2400; that script's run is the flat row) and scores the Oracle
# on the validation seeds 2000+ at the three steps; then both runs' last checkpoints on the
# carrying tasks again (their lift records), and the points run on the report seeds 1000+, as
# the Oracle and driven by Flow as Flow's flows (faf).
#
# The choice is made on the validation seeds only: points becomes the cpu preset's encoder if
# its Oracle at step 3600 beats flat's there (28 of 65). The report seeds are scored after.
#
#   bash scripts/policy_flow_encoder.sh             # all of it (~2 h on a 2-core machine)
#   STAGE=eval bash scripts/policy_flow_encoder.sh  # only the evaluations
#
# Every step resumes: the training from its --out, the evals one JSON per row and task. Never
# run an eval beside a 2-thread training (six times slower); two 1-thread jobs share 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA=${DATA:-data}        # faf-sim collect --tasks all --episodes 30 --out data/ (gaze on)
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/flow_encoder}
STEPS=${STEPS:-3600}
SNAPSHOTS=${SNAPSHOTS:-1200,2400}
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
VALID_EPISODES=${VALID_EPISODES:-5}    # per task and step, seeds 2000..
REPORT_EPISODES=${REPORT_EPISODES:-10} # seeds 1000..
FAF_EPISODES=${FAF_EPISODES:-5}        # seeds 1000.., as the flat run's faf row
FLOW_RUN=${FLOW_RUN:-$RUNS/flow_faf}   # the closed-loop study's Flow as Flow run (all 13 tasks)
RUN="$RUNS/policy_points_$STEPS"
FLAT_RUN=${FLAT_RUN:-$RUNS/policy_flow_$STEPS}  # scripts/policy_training_length.sh's run
FLAT_EPISODES=${FLAT_EPISODES:-results/closed_loop/training_length/episodes}  # its validation rows
CARRYING="BinPicking PutFruitOnPlate BussingTable StackCup StackBlock"

if [[ $STAGE == all || $STAGE == train ]]; then
  faf-sim train-policy --cond flow --flow-encoder points --data "$DATA" --preset cpu \
    --steps "$STEPS" --snapshot-steps "$SNAPSHOTS" --out "$RUN" --threads "$THREADS" --no-progress
fi

mkdir -p "$OUT/episodes"
source scripts/study_eval.sh
TASKS=$BENCHMARK_TASKS
one() {  # POLICY LABEL POLICY_RUN SEED_START EPISODES TASK [eval options]: into <LABEL>_<TASK>
  eval_once "$OUT/episodes/$2_$6.json" "$@"
}

if [[ $STAGE == all || $STAGE == eval ]]; then
  for t in $TASKS; do  # the curve, on validation seeds
    for step in ${SNAPSHOTS//,/ }; do
      one oracle "points@step$step" "$RUN/snapshots/$(basename "$RUN")_step$step" 2000 \
        "$VALID_EPISODES" "$t"
    done
    one oracle "points@step$STEPS" "$RUN" 2000 "$VALID_EPISODES" "$t"
  done
  for t in $CARRYING; do  # flat's carrying episodes again, now with their lift records
    one oracle "flat@step$STEPS" "$FLAT_RUN" 2000 "$VALID_EPISODES" "$t"
  done
fi

if [[ $STAGE == all || $STAGE == report ]]; then
  for t in $TASKS; do
    one oracle "points-report@step$STEPS" "$RUN" 1000 "$REPORT_EPISODES" "$t"
  done
fi

if [[ $STAGE == all || $STAGE == eval_faf ]]; then  # driven by Flow as Flow's flows
  for t in $TASKS; do
    one faf "points-faf@step$STEPS" "$RUN" 1000 "$FAF_EPISODES" "$t" --flow-run "$FLOW_RUN"
  done
fi

if [[ $STAGE == all || $STAGE == table ]]; then
  faf-sim eval-table "$OUT"/episodes/points@step*_*.json --json "$OUT/validation_curve.json"
  for step in ${SNAPSHOTS//,/ } $STEPS; do  # flat (labelled valid@step<S>) beside points
    faf-sim eval-table "$FLAT_EPISODES"/valid@step"${step}"_*.json \
      "$OUT"/episodes/points@step"${step}"_*.json --json "$OUT/flat_points_step$step.json"
  done
  faf-sim eval-table "$OUT"/episodes/{points,flat}@step"$STEPS"_*.json --common-episodes \
    --json "$OUT/carrying.json"
  if compgen -G "$OUT/episodes/points-report@step${STEPS}_*.json" > /dev/null; then
    faf-sim eval-table "$OUT"/episodes/points-report@step"$STEPS"_*.json \
      --json "$OUT/report_seeds.json"
  fi
  if compgen -G "$OUT/episodes/points-faf@step${STEPS}_*.json" > /dev/null; then
    faf-sim eval-table "$OUT"/episodes/points-{report,faf}@step"$STEPS"_*.json \
      --common-episodes --json "$OUT/faf_oracle.json"
  fi
fi
