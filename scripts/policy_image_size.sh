#!/usr/bin/env bash
# Do larger observations fix the picks? (results/closed_loop/image_size/)
#
# At the cpu preset the policy sees its two cameras at 32 px, and in the five carrying tasks
# it closes the hand a median 2.5-4.5 cm from the object (results/closed_loop/flow_encoder/):
# about one pixel of the 32 px head camera at the table. This trains the same policy with
# 64 px observations (--image-size 64; the random shift scaled with it, 6 px) on the schedule
# of scripts/policy_training_length.sh (3600 steps, snapshots 1200 and 2400; that script's run
# is the 32 px row) and scores the Oracle on the validation seeds 2000+ at the three steps;
# then the last checkpoint on the report seeds 1000+ and the grasps of its carrying episodes.
#
# The choice is made on the validation seeds only, and was fixed before scoring: 64 px becomes
# the cpu preset's size if its Oracle at step 3600 beats 32 px's 28 of 65 there.
#
#   bash scripts/policy_image_size.sh             # all of it (~2 h on a 2-core machine)
#   STAGE=eval bash scripts/policy_image_size.sh  # only the evaluations
#
# Every step resumes: the training from its --out, the evals one JSON per row and task. Never
# run an eval beside a 2-thread training (six times slower); two 1-thread jobs share 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA=${DATA:-data}        # faf-sim collect --tasks all --episodes 30 --out data/ (gaze on)
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/image_size}
SIZE=${SIZE:-64}
SHIFT=${SHIFT:-6}                      # the preset's 3 px at 32 px, scaled
STEPS=${STEPS:-3600}
SNAPSHOTS=${SNAPSHOTS:-1200,2400}
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
VALID_EPISODES=${VALID_EPISODES:-5}    # per task and step, seeds 2000..
REPORT_EPISODES=${REPORT_EPISODES:-10} # seeds 1000.., as the 32 px run's report row
RUN="$RUNS/policy_flow_${SIZE}px_$STEPS"
BASE_EPISODES=${BASE_EPISODES:-results/closed_loop/training_length/episodes}  # the 32 px rows

if [[ $STAGE == all || $STAGE == train ]]; then
  faf-sim train-policy --cond flow --image-size "$SIZE" --shift-px "$SHIFT" --data "$DATA" \
    --preset cpu --steps "$STEPS" --snapshot-steps "$SNAPSHOTS" --out "$RUN" \
    --threads "$THREADS" --no-progress
fi

mkdir -p "$OUT/episodes"
source scripts/study_eval.sh
TASKS=$BENCHMARK_TASKS
one() {  # POLICY LABEL POLICY_RUN SEED_START EPISODES TASK [eval options]: into <LABEL>_<TASK>
  eval_once "$OUT/episodes/$2_$6.json" "$@"
}
LABEL="${SIZE}px"

if [[ $STAGE == all || $STAGE == eval ]]; then
  for t in $TASKS; do  # the decision: the last checkpoint on validation seeds
    one oracle "$LABEL@step$STEPS" "$RUN" 2000 "$VALID_EPISODES" "$t"
  done
  for t in $TASKS; do  # the curve
    for step in ${SNAPSHOTS//,/ }; do
      one oracle "$LABEL@step$step" "$RUN/snapshots/$(basename "$RUN")_step$step" 2000 \
        "$VALID_EPISODES" "$t"
    done
  done
fi

if [[ $STAGE == all || $STAGE == report ]]; then
  for t in $TASKS; do
    one oracle "$LABEL-report@step$STEPS" "$RUN" 1000 "$REPORT_EPISODES" "$t"
  done
fi

if [[ $STAGE == all || $STAGE == grasp ]]; then  # where its carrying episodes close the hand
  grasp_once "$OUT/grasp.json" "$RUN"
fi

if [[ $STAGE == all || $STAGE == table ]]; then
  faf-sim eval-table "$OUT"/episodes/"$LABEL"@step*_*.json --json "$OUT/validation_curve.json"
  for step in ${SNAPSHOTS//,/ } $STEPS; do  # 32 px (labelled valid@step<S>) beside $SIZE px
    faf-sim eval-table "$BASE_EPISODES"/valid@step"${step}"_*.json \
      "$OUT"/episodes/"$LABEL"@step"${step}"_*.json --json "$OUT/32px_${LABEL}_step$step.json"
  done
  if compgen -G "$OUT/episodes/$LABEL-report@step${STEPS}_*.json" > /dev/null; then
    faf-sim eval-table "$BASE_EPISODES"/oracle@step"$STEPS"_[A-Z]*.json \
      "$OUT"/episodes/"$LABEL"-report@step"$STEPS"_*.json --common-episodes \
      --json "$OUT/report_seeds.json"
  fi
fi
