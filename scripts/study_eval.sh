# Sourced by the closed-loop study scripts (policy_training_length.sh, policy_flow_encoder.sh):
# the benchmark tasks, and one resumable `faf-sim eval` per JSON. Needs $WORKERS and $RUNS.

BENCHMARK_TASKS=$(python -c "from faf_sim.registry import tasks; print(' '.join(tasks(benchmark_only=True)))")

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
