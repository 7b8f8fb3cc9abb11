#!/usr/bin/env bash
# Flow as Flow at 128 px instead of the cpu preset's 64: do its OpenDrawer flows come near enough
# for the policy to open the drawer as it does with the exact flows?
# (results/closed_loop/flow_image_size/)
#
# On OpenDrawer, FaF's deficit in the long comparison, faf's flows end beside the handle, their
# sideways error going with the chest's yaw; three times the flow run's demos do not bring them
# nearer (results/closed_loop/flow_demos/), nor does a policy trained on flows shifted as far
# (results/closed_loop/flow_shift_noise/). The flow model sees I and G through ResNet-18 at
# 64 px, where a 10 px error of the 256 px metric image is 2.5 px, and its last feature map is
# 2 x 2; the paper's model sees 256 px. The demos store 128 px images.
#
# Plan, fixed before any episode is scored:
# - faf128: flow_demos' faf30 (the long comparison's faf run: cpu preset, 1800 steps, float32,
#   data_firm, no held-out task) at --image-size 128, its random shift scaled with the image
#   (8 px of 128 for the preset's 4 of 64); nothing else differs;
# - its row: flow_shift_noise's preset OpenDrawer policy (flow_demos' policy_OpenDrawer, trained
#   again on this machine) driven by faf128's flows on OpenDrawer's validation seeds 2000-2039,
#   paired with that policy's faf30 and Oracle rows there (flow_shift_noise's
#   valid-preset-faf30 and valid-preset-oracle: the same checkpoints, the same episodes);
# - the rule: 128 px is the advice for the flow run if the faf128 row wins more episodes than it
#   loses against the faf30 row with exact McNemar p < 0.05; otherwise the preset's 64 px stays;
# - then the report seeds 1000-1039, paired with flow_shift_noise's preset-faf30 and
#   preset-oracle rows, whatever the rule said;
# - beside the rule: faf128's and faf30's flows on OpenDrawer's validation seeds
#   (scripts/flow_error_steps.py: last-step and sideways error, the chest's yaw), and both runs'
#   EE ADE on every task's new seeds (data_firm_test, seeds 1000-1029; faf-sim eval-flow).
#
#   STAGE=train bash scripts/flow_image_size.sh         # faf128 (~1 h at two threads)
#   STAGE=valid bash scripts/flow_image_size.sh         # its validation row
#   STAGE=valid-table bash scripts/flow_image_size.sh
#   STAGE=report bash scripts/flow_image_size.sh        # its report row
#   STAGE=report-table bash scripts/flow_image_size.sh
#   STAGE=flow-test bash scripts/flow_image_size.sh     # both runs' flows on every task's new seeds
#
# Needs flow_demos' data_firm, faf30 and OpenDrawer policy runs (scripts/flow_more_demos.sh
# STAGE=collect; train's faf30 command; STAGE=policy) and flow_shift_noise's preset rows
# (scripts/flow_shift_noise.sh STAGE=valid and STAGE=report), made on the same machine: an
# episode repeats bit for bit on one machine only. Every stage resumes; never run an eval beside
# a 2-thread training.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:?name a STAGE: train, valid, valid-table, report, report-table or flow-test}
DATA30=${DATA30:-data_firm}
DATA_TEST=${DATA_TEST:-data_firm_test}   # flow_demos' flow test set (seeds 1000-1029)
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/flow_image_size}
SHIFT_ROWS=${SHIFT_ROWS:-results/closed_loop/flow_shift_noise}   # the preset policy's rows
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}   # torch threads per eval worker, as the paired rows' (episodes replay at one count)
FLOW30=$RUNS/flow_demos/flow_faf30
FLOW128=$RUNS/flow_image_size/flow_faf128
POLICY=$RUNS/flow_demos/policy_OpenDrawer
EPISODES=40

trained() { [[ -f $1/train_summary.json ]] || { echo "$1: not trained (STAGE=$2)" >&2; exit 1; }; }

# flow_errors ROW_PREFIX RUN NAME: a run's flows on the validation seeds, joined with the rows
flow_errors() {
  python scripts/flow_error_steps.py --policy faf --policy-run "$POLICY" --flow-run "$2" \
    --tasks OpenDrawer --seeds "2000-$((1999 + EPISODES))" --goal-cache "$RUNS/goals" \
    --threads 2 --body-yaw tabletop_drawer --episodes "$OUT"/episodes/valid-faf128_OpenDrawer.json \
    "$SHIFT_ROWS"/episodes/valid-preset-{oracle,faf30}_OpenDrawer.json \
    --pair "valid-preset-oracle,$1" --json "$OUT/flow_errors_valid_$3.json"
}

case $STAGE in
  train)
    faf-sim train-flow --method faf --data "$DATA30" --preset cpu --zero-shot-tasks '' \
      --image-size 128 --shift-px 8 --out "$FLOW128" --threads "$THREADS" --no-progress
    ;;
  valid|report)
    trained "$FLOW128" train
    mkdir -p "$OUT/episodes"
    source scripts/study_eval.sh
    if [[ $STAGE == valid ]]; then prefix=valid- start=2000; else prefix= start=1000; fi
    eval_row faf "${prefix}faf128" "$POLICY" "$start" "$EPISODES" OpenDrawer --flow-run "$FLOW128"
    ;;
  valid-table)
    faf-sim eval-table "$OUT"/episodes/valid-faf128_OpenDrawer.json \
      "$SHIFT_ROWS"/episodes/valid-preset-{faf30,oracle}_OpenDrawer.json --common-episodes \
      --reference valid-preset-faf30 --reference valid-preset-oracle --json "$OUT/valid.json"
    flow_errors valid-faf128 "$FLOW128" faf128
    flow_errors valid-preset-faf30 "$FLOW30" faf30
    ;;
  report-table)
    faf-sim eval-table "$OUT"/episodes/faf128_OpenDrawer.json \
      "$SHIFT_ROWS"/episodes/preset-{faf30,oracle}_OpenDrawer.json --common-episodes \
      --reference preset-faf30 --reference preset-oracle --json "$OUT/report.json"
    mkdir -p "$OUT/run/flow_faf128"
    cp "$FLOW128"/{config.json,loss.csv,train_data.json} "$OUT/run/flow_faf128/"
    ;;
  flow-test)
    [[ -d $DATA_TEST ]] || faf-sim collect --tasks all --episodes 30 --seed-start 1000 \
      --out "$DATA_TEST" --cameras head_fixed --workers "$WORKERS" --no-progress
    faf-sim eval-flow --runs "$FLOW30,$FLOW128" --data "$DATA30" --test-data "$DATA_TEST" \
      --no-curve --threads "$THREADS" --json "$OUT/flow_test.json"
    ;;
  *) echo "unknown STAGE $STAGE" >&2; exit 2 ;;
esac
