#!/usr/bin/env bash
# One task per policy (results/closed_loop/single_task/).
#
# The cpu preset's 13-task policy sees each demo sample about twice in its 1800 steps (batch 64,
# ~54k samples), and the five carrying tasks stay at 0-3 of 100 report episodes whatever else
# was changed. Is that the passes over the demos? The same preset trained on one carrying task's
# 30 demos for the same 1800 steps sees each of its samples about 28 times. Two such runs
# (BinPicking, PutFruitOnPlate: the two carrying tasks with the widest place targets), each as
# the Oracle on its own task's validation seeds 2000-2019 at steps 600, 1200 and 1800, paired
# with the 13-task run of the same data (results/prop_contacts/, runs/policy_flow_firm) on the
# same episodes, and the grasps of both at step 1800; offline (scripts/chunk_at_close.py, no env),
# how far each run's chunk puts the close from the expert's on the training demos and on the
# validation seeds' demos. Data: the default collect (firm contacts).
#
# The reading, fixed before scoring: the passes per task limit the picks if a single-task run's
# last checkpoint succeeds in at least 5 more of its task's 20 episodes than the 13-task run;
# then a user trains a carrying task on its own (or the 13-task preset about 13 times longer).
# Otherwise the picks fail for another reason than the passes at this preset's scale.
#
#   bash scripts/policy_single_task.sh               # all of it (~2 h on a 2-core machine)
#   STAGE=eval bash scripts/policy_single_task.sh    # only the evaluations
#   STAGE=long bash scripts/policy_single_task.sh    # not in `all`: the 13-task preset with as
#       many passes per sample as the single-task runs (a 20,000-step schedule at 2 threads,
#       resumable; stopped at step 14400, ~7 h, by the rule fixed before that snapshot:
#       LONG_STOP=20000 trains it out), its snapshots every 3600 steps on the same episodes
#   STAGE=long-eval bash scripts/policy_single_task.sh  # only those evaluations, of the
#       snapshots written so far (while the long run is stopped: it takes both cores), and each
#       snapshot on all 13 tasks' first 5 validation seeds
#   STAGE=cross bash scripts/policy_single_task.sh  # PutFruitOnPlate: the single-task run and
#       the long run's step 7200 each drive, the other is asked at its states (~20 min)
#   STAGE=long-report bash scripts/policy_single_task.sh  # the long run where it stopped, as the
#       Oracle on the report seeds 1000-1019 of all 13 tasks, beside the committed table's (~25 min)
#   STAGE=long-report-faf bash scripts/policy_single_task.sh  # and driven by FaF's generated
#       flows ($FLOW_RUN, a faf flow run on data_firm), beside the table's FaF (~25 min)
#   STAGE=long-flow-fm bash scripts/policy_single_task.sh  # fm's flow run on data_firm (and
#       # long-flow-diffusion, long-flow-faf); then STAGE=long-report-fm, long-report-diffusion
#   STAGE=long-goal bash scripts/policy_single_task.sh  # DP-Goal trained as the long run (same
#       # demos, schedule and stop; LONG_THREADS=1 beside another job; rerun to resume);
#       # STAGE=long-lang: DP-Lang
#   STAGE=long-goal-report bash scripts/policy_single_task.sh  # its row on the report seeds,
#       # beside the long run's Oracle and FaF rows and the committed table's DP-Goal
#       # (STAGE=long-lang-report: DP-Lang's)
#   TASKS="BussingTable StackCup StackBlock" STAGE=train bash scripts/policy_single_task.sh
#   TASKS="BussingTable StackCup StackBlock" STAGE=eval bash scripts/policy_single_task.sh
#       # the other three carrying tasks alone (the long run's step-14400 rule), beside the
#       # 13-task run on their validation episodes
#
# The two trainings run side by side at one thread each (two 1-thread jobs share 2 cores well).
# Every step resumes: the trainings from their --out, the evals one JSON per row and task.
set -euo pipefail
cd "$(dirname "$0")/.."
STAGE=${STAGE:-all}
DATA=${DATA:-data_firm}                 # faf-sim collect --tasks all --episodes 30 --out data_firm/
RUNS=${RUNS:-runs}
OUT=${OUT:-results/closed_loop/single_task}
WORKERS=${WORKERS:-2}
EVAL_THREADS=${EVAL_THREADS:-1}         # torch threads per eval worker: episodes replay at one count
VALID_EPISODES=${VALID_EPISODES:-20}    # per task and row, seeds 2000..
MULTI_RUN=${MULTI_RUN:-$RUNS/policy_flow_firm}  # the 13-task cpu preset on the same data
DATA_VAL=${DATA_VAL:-data_firm_val}    # the same tasks' expert demos on the validation seeds
TASKS=${TASKS:-"BinPicking PutFruitOnPlate"}
ALL_EPISODES=${ALL_EPISODES:-5}        # per task in the long run's all-task rows
source scripts/study_eval.sh
mkdir -p "$OUT/episodes"

# chunk_once JSON POLICY_RUN DATA TASK: scripts/chunk_at_close.py into JSON, unless it is there
chunk_once() {
  [[ -f $1 ]] || python scripts/chunk_at_close.py --policy-run "$2" --data "$3" --tasks "$4" \
    --threads 2 --json "$1"
}

if [[ $STAGE == all || $STAGE == train ]]; then
  for t in $TASKS; do
    faf-sim train-policy --cond flow --data "$DATA" --tasks "$t" --preset cpu \
      --snapshot-steps 600,1200 --out "$RUNS/policy_single_$t" --threads 1 --no-progress &
  done
  wait
fi

if [[ $STAGE == all || $STAGE == eval ]]; then  # validation seeds; the snapshots and the last
  for t in $TASKS; do
    run="$RUNS/policy_single_$t"
    eval_row oracle "single@step1800" "$run" 2000 "$VALID_EPISODES" "$t"
    eval_row oracle "13-task@step1800" "$MULTI_RUN" 2000 "$VALID_EPISODES" "$t"
    for step in 600 1200; do
      eval_row oracle "single@step$step" "$run/snapshots/policy_single_${t}_step$step" 2000 \
        "$VALID_EPISODES" "$t"
    done
  done
fi

if [[ $STAGE == all || $STAGE == grasp ]]; then  # where the hand closes, both runs, step 1800
  for t in $TASKS; do
    grasp_tasks_once "$OUT/grasp_single_$t.json" "$RUNS/policy_single_$t" "$t" &
    grasp_tasks_once "$OUT/grasp_13-task_$t.json" "$MULTI_RUN" "$t" &
    wait
  done
fi

if [[ $STAGE == all || $STAGE == offline ]]; then  # the chunk at each demo's close, no env
  tasks=$(echo $TASKS | tr ' ' ,)
  faf-sim collect --tasks "$tasks" --episodes "$VALID_EPISODES" --seed-start 2000 \
    --out "$DATA_VAL" --workers "$WORKERS"
  for t in $TASKS; do
    for split in train:"$DATA" valid:"$DATA_VAL"; do
      name=${split%%:*}
      chunk_once "$OUT/chunk_single_${t}_$name.json" "$RUNS/policy_single_$t" "${split#*:}" "$t"
      chunk_once "$OUT/chunk_13-task_${t}_$name.json" "$MULTI_RUN" "${split#*:}" "$t"
    done
  done
fi

LONG_RUN="$RUNS/policy_flow_firm_20k"
LONG_SNAPSHOTS="3600 7200 10800 14400"
# At step 14400 neither of the rules fixed before it (README) said the closed loop still rises:
# the run stops there. Its checkpoint is kept; LONG_STOP=20000 trains it out.
LONG_STOP=${LONG_STOP:-14400}
run_finished() {  # RUN: has it trained its whole schedule (not stopped by --stop-after)?
  [[ -f $1/train_summary.json ]] && python -c "import json, sys
s = json.load(open(sys.argv[1]))
sys.exit(s['step'] != s.get('steps', s['step']))" "$1/train_summary.json"
}
long_finished() { run_finished "$LONG_RUN"; }
stop_snapshot() {  # RUN: its checkpoint at step LONG_STOP (the run itself once trained out)
  if [[ $LONG_STOP == 20000 ]]; then echo "$1"; else echo "$1/snapshots/$(basename "$1")_step$LONG_STOP"; fi
}
# beside_long_rows JSON COMMITTED_ROW_GLOB LABEL: eval-table of the committed table's row of a
# method, the long run's Oracle and FaF rows and the method's row LABEL at the same training
beside_long_rows() {
  faf-sim eval-table $2 "$OUT/episodes/report-13-task-20k@step${LONG_STOP}"_*.json \
    "$OUT/episodes/report-faf-13-task-20k@step${LONG_STOP}"_*.json "$OUT/episodes/$3"_*.json \
    --common-episodes --json "$1"
}
if [[ $STAGE == long ]]; then  # does one 13-task network get there with the same passes?
  faf-sim train-policy --cond flow --data "$DATA" --preset cpu --steps 20000 \
    --snapshot-steps "${LONG_SNAPSHOTS// /,}" --stop-after "$LONG_STOP" --out "$LONG_RUN" \
    --threads 2 --no-progress
fi

if [[ $STAGE == long || $STAGE == long-eval ]]; then  # the snapshots written so far, the last
  for t in $TASKS; do                                  # once the run has finished
    for step in $LONG_SNAPSHOTS; do
      snap="$LONG_RUN/snapshots/policy_flow_firm_20k_step$step"
      [[ -d $snap ]] || continue
      eval_row oracle "13-task-20k@step$step" "$snap" 2000 "$VALID_EPISODES" "$t"
      # narrower draws: do the 13-task run's wide chunks (3 cm spread at the close, alone 1.2)
      # keep it from the pick? Read: yes if scale 0.5 succeeds in 5 or more episodes more. It
      # did not at steps 3600, 7200 and 10800, nor the vote below at 7200 and 10800: later
      # snapshots are scored without them.
      if (( step <= 10800 )); then
        eval_row oracle "13-task-20k@step$step-scale0.5" "$snap" 2000 "$VALID_EPISODES" "$t" \
          --noise-scale 0.5
      fi
      # the gripper by a vote of 9 draws (at step 7200 the hand reaches the fruit and closes in
      # only 6 of 20 episodes; 62-65% of the draws close at the demos' closes). Read: the vote
      # helps if it succeeds in 5 or more of the two tasks' episodes more.
      if (( step >= 7200 && step <= 10800 )); then
        eval_row oracle "13-task-20k@step$step-vote9" "$snap" 2000 "$VALID_EPISODES" "$t" \
          --gripper-draws 9
        grasp_tasks_once "$OUT/grasp_13-task-20k@step${step}-vote9_$t.json" "$snap" "$t" \
          --gripper-draws 9
      fi
      grasp_tasks_once "$OUT/grasp_13-task-20k@step${step}_$t.json" "$snap" "$t"  # its closes
      for split in train:"$DATA" valid:"$DATA_VAL"; do  # and its chunk at each demo's close
        chunk_once "$OUT/chunk_13-task-20k@step${step}_${t}_${split%%:*}.json" "$snap" \
          "${split#*:}" "$t"
      done
    done
    if long_finished; then
      eval_row oracle "13-task-20k@step20000" "$LONG_RUN" 2000 "$VALID_EPISODES" "$t"
    fi
  done
  # and every task (5 validation episodes each, seeds 2000-2004): does the longer training help
  # the whole benchmark, or only the picks? The 1800-step run's row on the same episodes is
  # results/prop_contacts/episodes/firm@step1800_*. Read: it helps if a snapshot succeeds in 5
  # or more of the 65 episodes more.
  for step in $LONG_SNAPSHOTS 20000; do
    snap="$LONG_RUN/snapshots/policy_flow_firm_20k_step$step"
    if [[ $step == 20000 ]]; then  # the last checkpoint, once the run has finished
      snap=$LONG_RUN
      long_finished || continue
    fi
    [[ -d $snap ]] || continue
    for t in $BENCHMARK_TASKS; do
      eval_row oracle "13-task-20k-all@step$step" "$snap" 2000 "$ALL_EPISODES" "$t"
    done
  done
  faf-sim eval-table results/prop_contacts/episodes/firm@step1800_*.json \
    "$OUT"/episodes/13-task-20k-all@step*_*.json --common-episodes --json "$OUT/long_all.json"
  for t in $TASKS; do  # the single-task runs' grasps with today's goals (the BinPicking expert
    # that makes the Oracle's flow changed at 1eba0cc)
    grasp_tasks_once "$OUT/grasp_single_now_$t.json" "$RUNS/policy_single_$t" "$t"
  done
  for t in $TASKS; do  # the scripted expert's grasps on the same seeds: where it closes
    json="$OUT/grasp_expert_$t.json"
    [[ -f $json ]] || python scripts/grasp_diagnosis.py --policy expert --tasks "$t" \
      --seeds "2000-$((2000 + VALID_EPISODES - 1))" --json "$json"
  done
  columns=()  # the closes of the 13-task run at step 1800, of the long run's snapshots, alone
  for t in $TASKS; do
    columns+=("$t, 13 tasks 1800=$OUT/grasp_13-task_$t.json")
    for step in $LONG_SNAPSHOTS; do
      json="$OUT/grasp_13-task-20k@step${step}_$t.json"
      if [[ -f $json ]]; then columns+=("$t, 13 tasks $step of 20k=$json"); fi
      json="$OUT/grasp_13-task-20k@step${step}-vote9_$t.json"
      if [[ -f $json ]]; then columns+=("$t, 13 tasks $step of 20k, vote 9=$json"); fi
    done
    columns+=("$t, alone=$OUT/grasp_single_now_$t.json")
    columns+=("$t, expert=$OUT/grasp_expert_$t.json")
  done
  python scripts/grasp_table.py "${columns[@]}" > "$OUT/grasps_long.md"
fi

# The Flow Generation runs that drive the long run: each method's cpu preset on the same demos,
# all 13 tasks (the committed table's runs/flow_{faf,fm,diffusion}, remade on data_firm/;
# STAGE=long-flow-faf|fm|diffusion, ~25 min each alone at 1 thread, ~40 beside another job)
if [[ $STAGE =~ ^long-(flow|report)-(faf|fm|diffusion)$ ]]; then
  method=${BASH_REMATCH[2]}
  FLOW_RUN=${FLOW_RUN:-$RUNS/flow_${method}_firm}
fi
if [[ $STAGE =~ ^long-flow-(faf|fm|diffusion)$ ]]; then
  faf-sim train-flow --method "$method" --data "$DATA" --preset cpu --zero-shot-tasks '' \
    --out "$FLOW_RUN" --threads "${FLOW_THREADS:-1}" --no-progress
fi
[[ $STAGE =~ ^long-report(-faf|-fm|-diffusion)?$ ]] && REPORT_SNAP=$(stop_snapshot "$LONG_RUN")
if [[ $STAGE =~ ^long-report-(faf|fm|diffusion)$ ]]; then  # the same checkpoint driven by
  # the method's generated flows (a flow run on the same demos)
  run_finished "$FLOW_RUN" || { echo "$FLOW_RUN: not trained to its end yet" >&2; exit 1; }
  for t in $BENCHMARK_TASKS; do
    eval_row "$method" "report-$method-13-task-20k@step$LONG_STOP" "$REPORT_SNAP" 1000 20 "$t" \
      --flow-run "$FLOW_RUN"
  done
fi
if [[ $STAGE == long-report-faf ]]; then
  # FaF against the Oracle at the same training (the targets' FaF / Oracle), and FaF at step
  # 1800 (the committed table's row, on the soft-contact demos) against the long run
  faf-sim eval-table "$OUT/episodes/report-13-task-20k@step${LONG_STOP}"_*.json \
    "$OUT/episodes/report-faf-13-task-20k@step${LONG_STOP}"_*.json --common-episodes \
    --json "$OUT/report_faf.json"
  faf-sim eval-table results/closed_loop/cpu_64px/episodes/faf_*.json \
    "$OUT/episodes/report-faf-13-task-20k@step${LONG_STOP}"_*.json --common-episodes \
    --json "$OUT/report_faf_steps.json"
elif [[ $STAGE =~ ^long-report-(fm|diffusion)$ ]]; then  # beside FaF and the Oracle of the
  # same checkpoint, and the committed table's row of the method
  beside_long_rows "$OUT/report_$method.json" "results/closed_loop/cpu_64px/episodes/${method}_*.json" \
    "report-$method-13-task-20k@step$LONG_STOP"
fi
# DP-Goal and DP-Lang at the long run's training: the same demos, schedule, snapshots and stop,
# the goal image or the instruction in place of the flow (the committed table's trained 1800
# steps). ~10 h each at 2 threads, ~14 h at 1 beside the other; rerun to resume. Then each
# one's report row, beside the long run's Oracle and FaF rows and the committed table's row.
if [[ $STAGE =~ ^long-(goal|lang)(-report)?$ ]]; then
  cond=${BASH_REMATCH[1]}
  cond_run="$RUNS/policy_${cond}_firm_20k"
  if [[ -z ${BASH_REMATCH[2]} ]]; then
    faf-sim train-policy --cond "$cond" --data "$DATA" --preset cpu --steps 20000 \
      --snapshot-steps "${LONG_SNAPSHOTS// /,}" --stop-after "$LONG_STOP" --out "$cond_run" \
      --threads "${LONG_THREADS:-2}" --no-progress
  else
    snap=$(stop_snapshot "$cond_run")
    [[ -d $snap ]] || { echo "$snap: not trained to step $LONG_STOP yet" >&2; exit 1; }
    for t in $BENCHMARK_TASKS; do
      eval_row "dp-$cond" "report-$cond-13-task-20k@step$LONG_STOP" "$snap" 1000 20 "$t"
    done
    beside_long_rows "$OUT/report_$cond.json" "results/closed_loop/cpu_64px/episodes/dp-${cond}_*.json" \
      "report-$cond-13-task-20k@step$LONG_STOP"
  fi
fi
if [[ $STAGE == long-report ]]; then  # where it stopped, as the Oracle on the report seeds
  # 1000-1019 (13 x 20 episodes, the committed table's; chosen by no report seed: the run's last
  # checkpoint, stopped by its validation rule), paired with that table's Oracle (the 1800-step
  # run on the soft-contact demos, results/closed_loop/cpu_64px/)
  for t in $BENCHMARK_TASKS; do
    eval_row oracle "report-13-task-20k@step$LONG_STOP" "$REPORT_SNAP" 1000 20 "$t"
  done
  faf-sim eval-table results/closed_loop/cpu_64px/episodes/oracle_*.json \
    "$OUT/episodes/report-13-task-20k@step${LONG_STOP}"_*.json --common-episodes \
    --json "$OUT/report.json"
fi

if [[ $STAGE == cross ]]; then  # would the other run close here? (scripts/gripper_cross.py)
  snap="$LONG_RUN/snapshots/policy_flow_firm_20k_step7200"
  for t in PutFruitOnPlate; do  # each run drives, the other is asked at its states
    for pair in "single:$RUNS/policy_single_$t:$snap" "13-task:$snap:$RUNS/policy_single_$t"; do
      IFS=: read -r name driver other <<< "$pair"
      json="$OUT/cross_${name}_drives_$t.json"
      [[ -f $json ]] || python scripts/gripper_cross.py --driver "$driver" --other "$other" \
        --tasks "$t" --seeds "2000-$((2000 + VALID_EPISODES - 1))" --draws 5 \
        --goal-cache "$RUNS/goals" --json "$json"
    done
  done
fi

if [[ $STAGE == all || $STAGE == table ]]; then  # paired on the same episodes
  faf-sim eval-table "$OUT"/episodes/{13-task,single}@step1800_*.json --common-episodes \
    --json "$OUT/validation.json"
  faf-sim eval-table "$OUT"/episodes/single@step*_*.json --json "$OUT/snapshots.json"
  columns=()
  for t in $TASKS; do
    columns+=("$t, 13 tasks=$OUT/grasp_13-task_$t.json" "$t, alone=$OUT/grasp_single_$t.json")
  done
  python scripts/grasp_table.py "${columns[@]}" > "$OUT/grasps.md"
  mkdir -p "$OUT/run"
  for t in $TASKS; do
    mkdir -p "$OUT/run/$t"
    cp "$RUNS/policy_single_$t"/{config.json,loss.csv,train_data.json,train_summary.json} \
      "$OUT/run/$t/"
  done
fi
