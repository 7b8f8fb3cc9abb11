#!/usr/bin/env bash
# A policy trained on shifted flows: does it take Flow as Flow's flows as it takes the exact
# ones? (results/closed_loop/flow_shift_noise/)
#
# On OpenDrawer, FaF's deficit, the faf flows end beside the handle and the policy follows them
# there: the exact flow moved 12 px costs the Oracle 4 of its 10 successes
# (results/closed_loop/long_bf16/), and three times the flow run's demos do not bring the flows
# nearer (results/closed_loop/flow_demos/). The policy's training noise shifts each whole flow
# by N(0, 5.12 px) only. This trains the same OpenDrawer policy (flow_demos' policy_OpenDrawer:
# its 30 demos, the cpu preset, float32) with the shift as wide as faf's own error, so that the
# flow tells it the motion and its cameras where the handle is.
#
# Plan, fixed before any episode is scored:
# - the shift's width: the RMS of the faf30 flows' last-step EE offset (both axes) over
#   OpenDrawer's validation seeds 2000-2039 (STAGE=width, scripts/flow_error_steps.py), rounded
#   to 0.1 px; no report seed is looked at to choose it;
# - the rows, 40 validation episodes each (seeds 2000-2039): the preset's policy and the wide
#   one, each driven by faf30's flows and by the exact ones (the Oracle);
# - amended before any wide row was scored (b42c68c, at which the preset policy was found to
#   keep its Oracle's success with the exact hand track moved 12 px either way, and the faf30
#   flows it fails with to be off most mid-way, a median 20 px at their worst step): a second
#   policy, "wider", with twice the width (20.2 px), its rows as the wide one's;
# - the rule: a shift is the advice if its faf30 row wins more episodes than it loses
#   against the preset policy's faf30 row with exact McNemar p < 0.05, and its Oracle row does
#   not lose with p < 0.05 against the preset's Oracle row; otherwise the preset stays; if
#   both widths pass, the one whose faf30 row succeeds more often (a tie: the narrower);
# - then each shifted policy's two rows on the report seeds 1000-1039, paired with flow_demos'
#   drawer-faf30 and drawer-oracle rows of the preset policy, whatever the rule said;
# - a diagnostic beside the rule: each policy's Oracle episodes on the validation seeds again
#   with the exact flow's hand track moved 12 px left and right (scripts/flow_shift_probe.py):
#   does the wide policy follow a shifted track less?
#
#   STAGE=width bash scripts/flow_shift_noise.sh    # faf30's flows on the validation seeds; prints the width
#   STAGE=policy bash scripts/flow_shift_noise.sh   # the wide policy (ARM=wider: the other)
#   STAGE=valid bash scripts/flow_shift_noise.sh    # the validation rows of each trained policy
#   STAGE=valid-table bash scripts/flow_shift_noise.sh
#   STAGE=report bash scripts/flow_shift_noise.sh   # each shifted policy's two report rows
#   STAGE=report-table bash scripts/flow_shift_noise.sh
#   STAGE=probe bash scripts/flow_shift_noise.sh    # the shift probe, each policy, -12 and +12 px
#
# Needs flow_demos' data_firm and its faf30 and OpenDrawer policy runs (scripts/flow_more_demos.sh
# STAGE=collect; train's faf30 command; STAGE=policy). Every row the rule reads comes from runs
# trained on one machine: amended before any shifted row was scored, when the machine that had
# trained faf30 and the preset policy was gone, their checkpoints with it. data_firm collected
# again is the same bit for bit (train_data.json's sha256), but training is reproducible on one
# machine only (faf30's float32 loss parts from the first run's in the 9th significant digit at
# step 20), so both were trained again and the preset's rows scored again, on the report seeds
# too: the shifted rows are paired with those, flow_demos' drawer rows kept beside them. The first
# draw's rows (Oracle 29, faf30 19 of 40) and its shift probe are kept in first_draw/. Every
# stage resumes; never run an eval beside a 2-thread training.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:?name a STAGE: width, policy, valid, valid-table, report, report-table or probe}
DATA30=${DATA30:-data_firm}
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/flow_shift_noise}
DEMOS=${DEMOS:-results/closed_loop/flow_demos}   # the first draw's preset report rows (report-table)
THREADS=${THREADS:-1}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}
FLOW30=$RUNS/flow_demos/flow_faf30
ARM=${ARM:-wide}                                # STAGE=policy: wide or wider
PRESET_POLICY=$RUNS/flow_demos/policy_OpenDrawer
EPISODES=40

policy_dir() { echo "$RUNS/flow_shift_noise/policy_OpenDrawer_$1"; }  # a shifted arm's run
trained() { [[ -f $1/train_summary.json ]]; }
POLICIES="preset:$PRESET_POLICY wide:$(policy_dir wide) wider:$(policy_dir wider)"  # name:run

# policy_rows PREFIX SEED_START: each trained policy's Oracle and faf30 rows, $EPISODES each,
# labelled PREFIX<name>-oracle and PREFIX<name>-faf30
policy_rows() {
  mkdir -p "$OUT/episodes"
  source scripts/study_eval.sh
  for row in $POLICIES; do
    local run=${row#*:}
    trained "$run" || { echo "$run: not trained (STAGE=policy)" >&2; continue; }
    eval_row oracle "$1${row%%:*}-oracle" "$run" "$2" "$EPISODES" OpenDrawer
    eval_row faf "$1${row%%:*}-faf30" "$run" "$2" "$EPISODES" OpenDrawer --flow-run "$FLOW30"
  done
}

width() {  # the plan's width [px of 256] from STAGE=width's JSON: $1 times faf30's RMS offset
  python - "$OUT/flow_errors_valid.json" "${1:-1}" <<'EOF'
import json, math, sys
records = json.load(open(sys.argv[1]))["tasks"]["OpenDrawer"]
offsets = [c for r in records for c in r["offset_px"]]
rms = round(math.sqrt(sum(c * c for c in offsets) / len(offsets)), 1)
print(f"{float(sys.argv[2]) * rms:.1f}")
EOF
}

case $STAGE in
  width)
    mkdir -p "$OUT"
    [[ -f $OUT/flow_errors_valid.json ]] || python scripts/flow_error_steps.py --policy faf \
      --policy-run "$PRESET_POLICY" --flow-run "$FLOW30" --tasks OpenDrawer \
      --seeds "2000-$((1999 + EPISODES))" --goal-cache "$RUNS/goals" --threads 2 \
      --body-yaw tabletop_drawer --json "$OUT/flow_errors_valid.json"
    echo "shift width: $(width) px of 256"
    ;;
  policy)  # flow_demos' policy_OpenDrawer but for the shift's width
    case $ARM in wide) factor=1 ;; wider) factor=2 ;; *) echo "ARM: wide or wider" >&2; exit 2 ;; esac
    faf-sim train-policy --cond flow --data "$DATA30" --tasks OpenDrawer --preset cpu \
      --flow-noise-offset "$(width $factor)" --out "$(policy_dir "$ARM")" --threads "$THREADS" \
      --no-progress
    ;;
  valid)
    policy_rows valid- 2000
    ;;
  valid-table)
    faf-sim eval-table "$OUT"/episodes/valid-*_OpenDrawer.json --common-episodes \
      --reference valid-preset-faf30 --reference valid-preset-oracle --json "$OUT/valid.json"
    # faf30's flows (the width's, the same draws as the rows') joined with the six rows
    python scripts/flow_error_steps.py --policy faf --policy-run "$PRESET_POLICY" \
      --flow-run "$FLOW30" --tasks OpenDrawer --seeds "2000-$((1999 + EPISODES))" \
      --goal-cache "$RUNS/goals" --threads 2 --body-yaw tabletop_drawer \
      --episodes "$OUT"/episodes/valid-*_OpenDrawer.json \
      --pair valid-preset-oracle,valid-preset-faf30 --json "$OUT/flow_errors_valid_rows.json"
    ;;
  report)  # the preset's rows too: flow_demos' drawer rows are of the first draw's runs
    policy_rows "" 1000
    ;;
  report-table)  # beside them, flow_demos' rows of the first draw's preset policy and faf30
    faf-sim eval-table "$OUT"/episodes/{preset,wide,wider}-*_OpenDrawer.json \
      "$DEMOS"/episodes/drawer-{faf30,oracle}_OpenDrawer.json --common-episodes \
      --reference preset-faf30 --reference preset-oracle --json "$OUT/report.json"
    for row in "flow_faf30:$FLOW30" $(printf 'policy_OpenDrawer_%s ' $POLICIES); do
      trained "${row#*:}" || continue
      mkdir -p "$OUT/run/${row%%:*}"
      cp "${row#*:}"/{config.json,loss.csv,train_data.json} "$OUT/run/${row%%:*}/"
    done
    ;;
  probe)
    mkdir -p "$OUT/shift_probe"
    for row in $POLICIES; do
      trained "${row#*:}" || { echo "${row#*:}: not trained" >&2; continue; }
      for px in -12 12; do
        json=$OUT/shift_probe/${row%%:*}_shift$px.json
        [[ -f $json ]] || python scripts/flow_shift_probe.py --policy-run "${row#*:}" \
          --tasks OpenDrawer --seeds "2000-$((1999 + EPISODES))" --shift-px "$px" \
          --goal-cache "$RUNS/goals" --threads "$EVAL_THREADS" --json "$json"
      done
    done
    ;;
  *) echo "unknown STAGE $STAGE" >&2; exit 2 ;;
esac
