#!/usr/bin/env bash
# Does bfloat16 training keep the policy's success, and how much sooner does it end?
# (results/precision/)
#
# Every closed-loop target still missed is a matter of training (results/closed_loop/): the
# cpu preset's 1800 steps see each demo sample about twice, the 14400-step run that reached 47%
# took 7 CPU-hours. `train-policy --precision bf16` (TrainConfig.precision) runs the forward
# pass under bfloat16 autocast with float32 weights and channels-last convolutions. This
# measures its step time against float32 (`faf-sim bench-train`, every precision alternating
# in one process; STAGE=timing's whole steps: fp32 and bf16) and trains the flow policy of the
# cpu preset in each of $PRECISIONS on the same demos (seed 0, 1800 steps), then scores each
# Oracle on the validation seeds 2000+, paired on the episodes with float32's.
#
# The rule was fixed before scoring: bf16 is the advice for machines with bfloat16 arithmetic
# (lscpu: avx512_bf16 or amx_bf16; GPUs) if its Oracle succeeds in no fewer than 5 episodes
# below float32's of the 65 and the paired exact McNemar test does not find it worse
# (p >= 0.05); the presets keep fp32 either way (a CPU without bfloat16 emulates it).
# bf16-encoders (the DiT trunk in float32, added after bf16's long runs diverged) is trained
# and scored the same way, by the same rule against the same float32 run.
#
#   bash scripts/policy_precision.sh                # all of it (~85 min on a 2-core machine)
#   STAGE=bench bash scripts/policy_precision.sh    # only the step times (bench-train)
#   STAGE=timing bash scripts/policy_precision.sh   # whole training steps, alternating (~8 min)
#
# Every step resumes: the trainings from their --out, the evals one JSON per row and task. Never
# run an eval or a benchmark beside a 2-thread training.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA=${DATA:-data_firm}   # faf-sim collect --tasks all --episodes 30 --out data_firm/ (the default collect)
RUNS=${RUNS:-runs}
OUT=${OUT:-results/precision}
THREADS=${THREADS:-2}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}         # torch threads per eval worker: episodes replay at one count
VALID_EPISODES=${VALID_EPISODES:-5}     # per task and row, seeds 2000..
PRECISIONS="fp32 bf16 bf16-encoders"    # the trainings, evals and table rows; fp32 first

mkdir -p "$OUT/episodes"

if [[ $STAGE == all || $STAGE == bench ]]; then  # medians of 10 steps, each precision
  for cond in flow goal; do
    [[ -f $OUT/bench_train_$cond.json ]] ||
      faf-sim bench-train --cond "$cond" --threads "$THREADS" > "$OUT/bench_train_$cond.json"
  done
fi

if [[ $STAGE == all || $STAGE == timing ]]; then  # whole training steps, data included:
  # 100 steps of the same run in each precision, alternating three times (a shared machine's
  # speed drifts over minutes), the median samples/s of each run's rows from step 20 on
  json="$OUT/train_timing.json"
  if [[ ! -f $json ]]; then
    for i in 1 2 3; do
      for precision in fp32 bf16; do
        rm -rf "$RUNS/precision_timing/$precision-$i"
        faf-sim train-policy --cond flow --data "$DATA" --preset cpu --precision "$precision" \
          --stop-after 100 --out "$RUNS/precision_timing/$precision-$i" --threads "$THREADS" \
          --no-progress
      done
    done
    python - "$RUNS/precision_timing" "$json" <<'PY'
import csv, json, statistics, sys
from pathlib import Path
runs, out = Path(sys.argv[1]), {}
for precision in ("fp32", "bf16"):
    per_run = []
    for i in (1, 2, 3):
        rows = list(csv.DictReader(open(runs / f"{precision}-{i}" / "loss.csv")))
        per_run.append(statistics.median(float(r["samples_per_s"]) for r in rows if int(r["step"]) > 20))
    out[precision] = {"samples_per_s_per_run": per_run, "median_samples_per_s": statistics.median(per_run)}
out["bf16_time_over_fp32"] = out["fp32"]["median_samples_per_s"] / out["bf16"]["median_samples_per_s"]
Path(sys.argv[2]).write_text(json.dumps(out, indent=1) + "\n")
print(json.dumps(out))
PY
  fi
fi

if [[ $STAGE == all || $STAGE == train ]]; then
  for precision in $PRECISIONS; do
    faf-sim train-policy --cond flow --data "$DATA" --preset cpu --precision "$precision" \
      --out "$RUNS/precision/$precision" --threads "$THREADS" --no-progress
  done
fi

source scripts/study_eval.sh
TASKS=$BENCHMARK_TASKS

if [[ $STAGE == all || $STAGE == eval ]]; then  # the decision: validation seeds only
  for precision in $PRECISIONS; do
    for t in $TASKS; do
      eval_row oracle "$precision@step1800" "$RUNS/precision/$precision" 2000 "$VALID_EPISODES" "$t"
    done
  done
fi

if [[ $STAGE == all || $STAGE == table ]]; then  # paired on the same episodes
  reports=()  # float32's first: the row every other is paired against
  for precision in $PRECISIONS; do reports+=("$OUT"/episodes/"$precision"@step1800_*.json); done
  faf-sim eval-table "${reports[@]}" --json "$OUT/validation.json"
  mkdir -p "$OUT/run"
  for precision in $PRECISIONS; do  # the runs' records, not their checkpoints
    mkdir -p "$OUT/run/$precision"
    cp "$RUNS/precision/$precision"/{config.json,loss.csv,train_data.json} "$OUT/run/$precision/"
  done
fi
