#!/usr/bin/env bash
# The closed-loop study (the paper's Table 3 in simulation), every command in order, from the
# demos to the table: results/closed_loop/success_cpu.{json,md,png} and the rest of results/closed_loop/.
#
#   bash scripts/closed_loop_study.sh            # all of it (about 7 h on a 2-core machine)
#   STAGE=eval bash scripts/closed_loop_study.sh # only the evaluations and the tables
#   METHODS="oracle faf" bash scripts/closed_loop_study.sh   # only the runs and rows these need
#
# Stages: data (6-25 min), train (three flow runs and three policy runs: two 1-thread jobs at a
# time, ~5 h in all; METHODS trains only the runs its methods use), eval (METHODS x 13 tasks x
# EPISODES episodes on seeds 1000+, and with the Oracle the flow-conditioned policy's
# snapshots at steps 600 and 1200 on seeds 1000-1002; about 17 min per method at 20 episodes
# with two processes), table (of the methods whose JSONs are there).
# Every training resumes from its --out directory, and every eval is one JSON per method and
# task, so a stage that was stopped is run again as it is; a study split over several
# machines' sessions is run once per part with its METHODS (a training is deterministic on one
# kind of CPU: the same data and seed give the same run).
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA=${DATA:-data}          # the demos: 30 per task, seeds from 0, gaze on, head camera stored
PROP_CONTACTS=${PROP_CONTACTS:-firm}  # soft: MuJoCo's default contacts, the committed tables' data
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop}
WORKERS=${WORKERS:-2}
THREADS=${THREADS:-}        # torch threads per eval worker (default cores / workers; 1 beside a training)
EPISODES=${EPISODES:-20}    # per task
METHODS=${METHODS:-oracle faf fm diffusion dp-goal dp-lang}
REPORT_SEEDS="--episodes $EPISODES --seed-start 1000"   # disjoint from the demos' seeds (0-33)
SNAPSHOT_EPISODES=${SNAPSHOT_EPISODES:-3}   # the snapshots on seeds 1000-1002

if [[ $STAGE == all || $STAGE == data ]]; then
  faf-sim collect --tasks all --episodes 30 --out "$DATA" --workers "$WORKERS" \
    --prop-contacts "$PROP_CONTACTS"
fi

wants() {  # METHOD...: whether METHODS names one of them
  local m
  for m in "$@"; do [[ " $METHODS " == *" $m "* ]] && return 0; done
  return 1
}

if [[ $STAGE == all || $STAGE == train ]]; then
  # The runs the methods need, two 1-thread jobs at a time. Flow Generation runs are on all 13
  # tasks (no task held out: Table 3 evaluates all of them).
  flow_run() {  # METHOD
    faf-sim train-flow --method "$1" --data "$DATA" --preset cpu --zero-shot-tasks '' \
      --out "$RUNS/flow_$1" --threads 1
  }
  policy_run() {  # COND [train-policy options]
    local cond=$1
    shift
    faf-sim train-policy --cond "$cond" --data "$DATA" --preset cpu --out "$RUNS/policy_$cond" \
      --threads 1 "$@"
  }
  jobs=()  # each a function and its arguments, without spaces inside one
  wants faf && jobs+=("flow_run faf")
  wants oracle faf fm diffusion && jobs+=("policy_run flow --snapshot-steps 600,1200")
  wants fm && jobs+=("flow_run fm")
  wants dp-goal && jobs+=("policy_run goal")
  wants diffusion && jobs+=("flow_run diffusion")
  wants dp-lang && jobs+=("policy_run lang")
  for ((i = 0; i < ${#jobs[@]}; i += 2)); do
    pid=
    if [[ -n ${jobs[i + 1]:-} ]]; then
      ${jobs[i + 1]} &
      pid=$!
    fi
    ${jobs[i]}
    [[ -z $pid ]] || wait "$pid"  # its failure stops the study, as the foreground job's does
  done
fi

if [[ $STAGE == all || $STAGE == eval ]]; then
  mkdir -p "$OUT/episodes"
  # TASKS (default all 13) splits a method's tasks over two 1-worker processes at once
  TASKS=${TASKS:-$(python -c "from faf_sim.registry import tasks; print(' '.join(tasks(benchmark_only=True)))")}
  # One JSON per method and task: a stopped eval loses at most one task's episodes, and is
  # resumed by running this stage again (JSONs already there are kept). Each episode's goal
  # (an expert run on a twin) is computed once and reused by every method (--goal-cache).
  threads=()
  [[ -z $THREADS ]] || threads=(--threads "$THREADS")
  one() {  # NAME TASK eval-options...
    local json="$OUT/episodes/$1_$2.json" task=$2
    shift 2
    [[ -f $json ]] || faf-sim eval --workers "$WORKERS" "${threads[@]}" \
      --goal-cache "$RUNS/goals" --tasks "$task" $REPORT_SEEDS --json "$json" "$@"
  }
  for t in $TASKS; do
    wants oracle && one oracle "$t" --policy oracle --policy-run "$RUNS/policy_flow"
    wants faf && one faf "$t" --policy faf --policy-run "$RUNS/policy_flow" --flow-run "$RUNS/flow_faf"
    wants fm && one fm "$t" --policy fm --policy-run "$RUNS/policy_flow" --flow-run "$RUNS/flow_fm"
    wants diffusion && one diffusion "$t" --policy diffusion --policy-run "$RUNS/policy_flow" \
      --flow-run "$RUNS/flow_diffusion"
    wants dp-goal && one dp-goal "$t" --policy dp-goal --policy-run "$RUNS/policy_goal"
    wants dp-lang && one dp-lang "$t" --policy dp-lang --policy-run "$RUNS/policy_lang"
    # does more training still help? the Oracle's snapshots on the first seeds (the reported
    # policy is the last checkpoint whatever they show)
    if wants oracle; then
      for step in 600 1200; do
        one "oracle@step$step" "$t" --policy oracle --episodes "$SNAPSHOT_EPISODES" \
          --policy-run "$RUNS/policy_flow/snapshots/policy_flow_step$step" --label "oracle@step$step"
      done
    fi
  done
fi

if [[ $STAGE == all || $STAGE == table ]]; then
  shopt -s nullglob  # a method not evaluated is left out of the table
  faf-sim eval-table "$OUT"/episodes/{faf,fm,diffusion,oracle,dp-goal,dp-lang}_*.json \
    --json "$OUT/success_cpu.json"
  if wants oracle; then
    faf-sim eval-table "$OUT"/episodes/oracle_*.json "$OUT"/episodes/oracle@step*_*.json \
      --common-episodes --json "$OUT/oracle_snapshots.json"
  fi
fi
