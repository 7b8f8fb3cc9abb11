# Sourced by the closed-loop study scripts (scripts/policy_*.sh): the benchmark tasks, one
# resumable `faf-sim eval` per JSON, and the Oracle's grasps on the validation seeds. Needs
# $WORKERS and $RUNS; eval_row and grasp_*once need $OUT, grasp_*once $VALID_EPISODES.

BENCHMARK_TASKS=$(python -c "from faf_sim.registry import tasks; print(' '.join(tasks(benchmark_only=True)))")
CARRYING_TASKS=BinPicking,PutFruitOnPlate,BussingTable,StackCup,StackBlock  # grasp_diagnosis.py's

# eval_once JSON POLICY LABEL POLICY_RUN SEED_START EPISODES TASK [faf-sim eval options]:
# the episodes of one row and task into JSON, unless it is there already (a stopped study
# loses at most one task's episodes; each episode's goal is computed once, in $RUNS/goals).
eval_once() {
  local json=$1 policy=$2 label=$3 run=$4 start=$5 episodes=$6 task=$7
  shift 7
  [[ -f $json ]] || faf-sim eval --policy "$policy" --policy-run "$run" --label "$label" \
    --tasks "$task" --episodes "$episodes" --seed-start "$start" --workers "$WORKERS" \
    --goal-cache "$RUNS/goals" --json "$json" "$@"
}

# eval_row POLICY LABEL POLICY_RUN SEED_START EPISODES TASK [faf-sim eval options]: eval_once
# into $OUT/episodes/<LABEL>_<TASK>.json, at $EVAL_THREADS torch threads per worker where set.
eval_row() {
  eval_once "$OUT/episodes/$2_$6.json" "$@" ${EVAL_THREADS:+--threads "$EVAL_THREADS"}
}

# grasp_tasks_once JSON POLICY_RUN TASKS [grasp_diagnosis.py options]: scripts/grasp_diagnosis.py's
# Oracle grasps in TASKS (comma-separated) on the validation seeds 2000.. ($VALID_EPISODES per
# task) into JSON, unless it is there already.
grasp_tasks_once() {
  local json=$1 run=$2 tasks=$3
  shift 3
  [[ -f $json ]] || python scripts/grasp_diagnosis.py --policy oracle --policy-run "$run" \
    --tasks "$tasks" --seeds 2000-$((2000 + VALID_EPISODES - 1)) \
    --goal-cache "$RUNS/goals" --json "$json" "$@"
}

# grasp_once JSON POLICY_RUN [grasp_diagnosis.py options]: grasp_tasks_once in every carrying task.
grasp_once() {
  local json=$1 run=$2
  shift 2
  grasp_tasks_once "$json" "$run" "$CARRYING_TASKS" "$@"
}
