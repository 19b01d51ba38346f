#!/usr/bin/env bash
# The main job: one learner, two actors and one evaluator as separate daemons on 127.0.0.1.
# The actors play the teacher and stream its tuples to the learner, the learner trains the mimic
# network and publishes snapshots, the evaluator plays each snapshot and reports how it scores.
# It ends with a row of the paper's Table 2 (the mimic beside its teacher) and a run folder with
# the logs, JSONL, SVGs and the final snapshot.
#
# Usage: deploy/run-local.sh [options]     (deploy/run-local.sh --help lists them)
set -euo pipefail
source "$(dirname "$0")/lib.sh"
cd "$mimic_root"

task=empty-goal teacher=stochastic network=unified hidden=1000,512,200,64
actors=2 trials=4000 epochs=8 eval_trials=100 final_trials=1000 seed=1
threads=2 base_port=5555 lr_step_epochs=5 run_dir="" build_dir="${BUILD_DIR:-build}" build=1 timeout_min=30

usage() {
  cat <<EOF
Usage: deploy/run-local.sh [options]
  --task empty-goal|keeper      HFO task (default $task)
  --teacher stochastic|deterministic|helios
                                the policy the actors play (default $teacher)
  --network unified|separated   mimic network (default $network)
  --hidden LIST                 hidden sizes, per tower for separated (default $hidden)
  --actors N                    actor daemons (default $actors)
  --trials N                    trials each actor plays (default $trials)
  --epochs N                    training epochs (default $epochs)
  --eval-trials N               trials per snapshot in the evaluator daemon (default $eval_trials)
  --final-trials N              trials of the final row, mimic and teacher (default $final_trials)
  --seed S                      base seed of everything (default $seed)
  --lr-step-epochs N            learning rate x0.1 every N epochs; 0: the paper's fixed rate (default $lr_step_epochs)
  --threads N                   learner training threads (default $threads)
  --base-port P                 learner ports P (ingest), P+1 (snapshots), P+2 (reports) (default $base_port)
  --run-dir DIR                 run folder (default runs/<date>-<time>)
  --build-dir DIR               build folder (default $build_dir)
  --no-build                    use the binaries already built
  --timeout-min N               stop everything after N minutes (default $timeout_min)
EOF
}

while [[ $# -gt 0 ]]; do
  case "$1" in
    --task) task="$2"; shift 2 ;;
    --teacher) teacher="$2"; shift 2 ;;
    --network) network="$2"; shift 2 ;;
    --hidden) hidden="$2"; shift 2 ;;
    --actors) actors="$2"; shift 2 ;;
    --trials) trials="$2"; shift 2 ;;
    --epochs) epochs="$2"; shift 2 ;;
    --eval-trials) eval_trials="$2"; shift 2 ;;
    --final-trials) final_trials="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --lr-step-epochs) lr_step_epochs="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --base-port) base_port="$2"; shift 2 ;;
    --run-dir) run_dir="$2"; shift 2 ;;
    --build-dir) build_dir="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    --timeout-min) timeout_min="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "run-local: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
case "$task" in empty-goal|keeper) ;; *) echo "run-local: --task must be empty-goal or keeper, not '$task'" >&2; exit 2 ;; esac
case "$teacher" in stochastic|deterministic|helios) ;; *) echo "run-local: --teacher must be stochastic, deterministic or helios, not '$teacher'" >&2; exit 2 ;; esac
case "$network" in unified|separated) ;; *) echo "run-local: --network must be unified or separated, not '$network'" >&2; exit 2 ;; esac
for n in actors trials epochs eval_trials final_trials seed threads base_port lr_step_epochs timeout_min; do
  [[ "${!n}" =~ ^[0-9]+$ ]] || { echo "run-local: --${n//_/-} must be a whole number, not '${!n}'" >&2; exit 2; }
done
(( actors >= 1 && trials >= 1 && epochs >= 1 )) || { echo "run-local: --actors, --trials and --epochs must be at least 1" >&2; exit 2; }

mimic_install_packages deploy/debian-packages.txt
if (( build )); then
  echo "run-local: building (Release) in $build_dir ..."
  build_s=$SECONDS
  # A first build leaves the tests and benchmarks out (tests/run.sh turns them on in the same folder).
  extra=()
  [[ -f "$build_dir/CMakeCache.txt" ]] || extra=(-DMIMIC_BUILD_TESTS=OFF -DMIMIC_BUILD_BENCHMARKS=OFF)
  mimic_build "$build_dir" "${extra[@]}" >/dev/null
  echo "run-local: built in $((SECONDS - build_s)) s"
fi
bin="$build_dir"
learner_bin="$bin/learner/mimic-learner"
actor_bin="$bin/actor/mimic-actor"
evaluator_bin="$bin/evaluator/mimic-evaluator"
for b in "$learner_bin" "$actor_bin" "$evaluator_bin"; do
  [[ -x "$b" ]] || { echo "run-local: $b is missing; build first (or drop --no-build)" >&2; exit 1; }
done

for p in "$base_port" $((base_port + 1)) $((base_port + 2)); do
  if (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
    echo "run-local: port $p on 127.0.0.1 is in use; choose others with --base-port" >&2
    exit 1
  fi
done
ingest="tcp://127.0.0.1:$base_port"
publish="tcp://127.0.0.1:$((base_port + 1))"
reports="tcp://127.0.0.1:$((base_port + 2))"

# The job's clock (first 90% snapshot, final snapshot) starts here, after any build.
start_s=$SECONDS
run_dir="${run_dir:-runs/$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$run_dir/learner" "$run_dir/evaluator"
run_dir="$(cd "$run_dir" && pwd)"
echo "run-local: run folder $run_dir"

pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
}
trap 'echo "run-local: interrupted (SIGINT); stopping the daemons"; cleanup; exit 130' INT
trap 'echo "run-local: terminated (SIGTERM); stopping the daemons"; cleanup; exit 143' TERM
trap cleanup EXIT

common=(--task "$task" --log-level info)
# Training starts once most of the teacher's tuples are in (about 68 steps per trial on the empty
# goal); later epochs take in everything that arrived since.
min_samples=$((actors * trials * 40))

"$learner_bin" "${common[@]}" --dir "$run_dir/learner" --ingest "$ingest" --publish "$publish" \
  --reports "$reports" --network "$network" --hidden "$hidden" --epochs "$epochs" \
  --threads "$threads" --seed "$seed" --lr-step-epochs "$lr_step_epochs" \
  --min-samples "$min_samples" --exit-when-done \
  --log-file "$run_dir/learner.log" >"$run_dir/learner.out" 2>&1 &
learner_pid=$!
pids+=("$learner_pid")

"$evaluator_bin" "${common[@]}" --snapshots "$publish" --reports "$reports" \
  --trials "$eval_trials" --seed "$((seed + 1000))" --out "$run_dir/evaluator" --exit-on-final \
  --log-file "$run_dir/evaluator.log" >"$run_dir/evaluator.out" 2>&1 &
evaluator_pid=$!
pids+=("$evaluator_pid")

for ((i = 1; i <= actors; ++i)); do
  "$actor_bin" "${common[@]}" --learner "$ingest" --actor-id "$i" --teacher "$teacher" \
    --seed "$seed" --trials "$trials" --log-file "$run_dir/actor-$i.log" \
    >"$run_dir/actor-$i.out" 2>&1 &
  pids+=("$!")
done
echo "run-local: learner (pid $learner_pid), evaluator (pid $evaluator_pid), $actors actors started"

# Progress: the interesting lines of every daemon's log as they come (polled, so nothing is left
# running in the background).
logs=("$run_dir/learner.log" "$run_dir/evaluator.log")
for ((i = 1; i <= actors; ++i)); do logs+=("$run_dir/actor-$i.log"); done
declare -A shown=()
show_progress() {
  local log n
  for log in "${logs[@]}"; do
    [[ -f "$log" ]] || continue
    n=$(wc -l <"$log")
    if (( n > ${shown[$log]:-0} )); then
      sed -n "$(( ${shown[$log]:-0} + 1 )),${n}p" "$log" |
        grep -E "event=(stats|training_start|epoch|eval|best|refused|exit)|level=(error|critical)" |
        sed -E 's/^[0-9T:.-]+ level=[a-z]+ //' || true
      shown[$log]=$n
    fi
  done
}

deadline=$((SECONDS + timeout_min * 60))
status=0 learner_done=0 first90=""
while kill -0 "$evaluator_pid" 2>/dev/null || { (( ! learner_done )) && kill -0 "$learner_pid" 2>/dev/null; }; do
  if (( ! learner_done )) && ! kill -0 "$learner_pid" 2>/dev/null; then
    learner_done=1
    if ! wait "$learner_pid"; then
      echo "run-local: the learner failed; see $run_dir/learner.log and learner.out" >&2; status=1; break
    fi
  fi
  if [[ -z "$first90" && -f "$run_dir/evaluator.log" ]] && grep -qE "event=eval .*goal_pct=(9[0-9]|100)" "$run_dir/evaluator.log"; then
    first90=$((SECONDS - start_s))
    echo "run-local: first snapshot scoring at least 90% after $first90 s"
  fi
  if (( SECONDS > deadline )); then
    echo "run-local: still running after $timeout_min minutes; stopping (raise --timeout-min)" >&2
    status=1; break
  fi
  show_progress
  sleep 1
done
show_progress
cleanup
trap - EXIT
train_s=$((SECONDS - start_s))
# A failed or stopped run gets no table: snapshots left in a reused run folder by an earlier run
# would be scored as if they were this run's.
if (( status != 0 )); then
  echo "run-local: no final evaluation or summary; see the logs in $run_dir" >&2
  exit "$status"
fi

final="$run_dir/learner/snapshots/final.pb"
if [[ ! -f "$final" ]]; then
  echo "run-local: no final snapshot ($final); see the logs in $run_dir" >&2
  exit 1
fi
cp "$final" "$run_dir/final-snapshot.pb"

# The evaluator keeps the snapshot that scored best on its trials; the table's row is that one,
# scored afresh on other trials (another seed), beside the final snapshot and the teacher.
best="$run_dir/evaluator/best-snapshot.pb"
[[ -f "$best" ]] || best="$final"
cp "$best" "$run_dir/best-snapshot.pb"
echo "run-local: final evaluation, $final_trials trials each of the best and final snapshots and the teacher ..."
eval_seed=$((seed + 2000))
once() { "$evaluator_bin" --once --policy "$1" --task "$task" --trials "$final_trials" --seed "$eval_seed" | tail -n 1; }
mimic_line=$(once "mimic:$best")
final_line=$(once "mimic:$final")
teacher_line=$(once "$teacher")
{
  echo "best snapshot:  $mimic_line"
  echo "final snapshot: $final_line"
  echo "teacher:        $teacher_line"
} | tee "$run_dir/final-eval.txt"

best_version() { grep -o "event=best version=[0-9]*" "$run_dir/evaluator.log" | tail -n 1 | cut -d= -f3; }
field() { sed -n "s/.*\b$1=\([^ ]*\).*/\1/p" <<<"$2"; }
last_epoch=$(tail -n 1 "$run_dir/learner/train.jsonl")
h() { jq -r ".heldout.$1" <<<"$last_epoch"; }
arch=$([[ "$network" == unified ]] && echo UNI || echo SEP)
case "$teacher" in stochastic) teach=STO ;; helios) teach=HEL ;; *) teach=DET ;; esac
goalie=$([[ "$task" == keeper ]] && echo Y || echo N)
{
  echo "# mimic run $(basename "$run_dir")"
  echo
  echo "$arch mimic ($hidden) of the $teacher teacher, task $task, $epochs epochs on" \
    "$(jq -r .dataset_size <<<"$last_epoch") tuples from $actors actors x $trials trials;" \
    "wall time $((train_s / 60)) min $((train_s % 60)) s to the final snapshot."
  echo "Losses, accuracies (%) and deviations are the held-out split's at the last epoch; score and"
  echo "trial time are the best snapshot's (the one the evaluator daemon scored highest) over"
  echo "$final_trials other trials, the teacher's in parentheses on the same trials."
  echo
  echo "| Arch | Teacher | Goalie | Softmax loss | Euclidean loss | Dash acc | Turn acc | Kick acc | Dash power | Dash angle | Turn angle | Kick power | Kick angle | Score % | Avg trial time |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  printf '| %s | %s | %s | %.4f | %.2f | %.2f | %.2f | %.2f | %.4f | %.4f | %.3f | %.3f | %.3f | %s (%s) | %s (%s) |\n' \
    "$arch" "$teach" "$goalie" "$(h softmax_loss)" "$(h euclidean_loss)" \
    "$(h 'action_accuracy[0] * 100')" \
    "$(h 'action_accuracy[1] * 100')" \
    "$(h 'action_accuracy[3] * 100')" \
    "$(h 'param_deviation[0]')" \
    "$(h 'param_deviation[1]')" \
    "$(h 'param_deviation[2]')" \
    "$(h 'param_deviation[4]')" \
    "$(h 'param_deviation[5]')" \
    "$(field goal_pct "$mimic_line")" "$(field goal_pct "$teacher_line")" \
    "$(field mean_steps "$mimic_line")" "$(field mean_steps "$teacher_line")"
  echo
  echo "Outcomes of the best snapshot (version $(best_version)), $(field trials "$mimic_line") trials:" \
    "goal $(field goal_pct "$mimic_line")%, captured $(field captured "$mimic_line")," \
    "out of bounds $(field out_of_bounds "$mimic_line"), out of time $(field out_of_time "$mimic_line")."
  echo "The final snapshot scored $(field goal_pct "$final_line")% ($(field mean_steps "$final_line") steps)" \
    "on the same trials."
  echo
  echo "Files: learner.log, evaluator.log, actor-*.log; learner/train.jsonl (per epoch),"
  echo "evaluator/evaluations.jsonl (per snapshot), evaluator/learning_curve.svg,"
  echo "evaluator/trials.svg, best-snapshot.pb and final-snapshot.pb (play one:
mimic-evaluator --once --policy mimic:PATH)."
} >"$run_dir/summary.md"
echo
cat "$run_dir/summary.md"
exit "$status"
