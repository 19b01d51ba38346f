#!/usr/bin/env bash
# The main job: one learner, two actors and one evaluator as separate daemons on 127.0.0.1.
# The actors play the teacher and stream its tuples to the learner, the learner trains the mimic
# network and publishes snapshots, the evaluator plays each snapshot and reports how it scores.
# It ends with a row of the paper's Table 2 (the mimic beside its teacher) and a run folder with
# the logs, JSONL, SVGs, the final snapshot and row.json (the row's figures, for
# deploy/reproduce.sh).
#
# Two more ways to run, used by deploy/reproduce.sh: --collect-only (the actors fill the
# learner's dataset, nothing is trained) and --dataset FILE (train on such a dataset.log, no
# actors). --protocol paper trains as the paper did (raw weights, fixed rate, minibatches in file
# order, the file's last 10% held out, the network of the last epoch is scored).
#
# Usage: deploy/run-local.sh [options]     (deploy/run-local.sh --help lists them)
set -euo pipefail
source "$(dirname "$0")/lib.sh"
cd "$mimic_root"

task=empty-goal teacher=stochastic network=unified hidden=1000,512,200,64
actors=2 trials=4000 epochs=8 eval_trials=100 final_trials=1000 seed=1
threads=2 base_port=5555 lr_step_epochs="" run_dir="" build_dir="${BUILD_DIR:-build}" build=1 timeout_min=30
protocol=mimic dataset="" collect_only=0 snapshot_every="" score="" draw=""

usage() {
  cat <<EOF
Usage: deploy/run-local.sh [options]
  --task empty-goal|keeper      HFO task (default $task)
  --teacher stochastic|deterministic|helios
                                the policy the actors play (default $teacher)
  --network unified|separated|kick-tower   mimic network (default $network)
  --hidden LIST                 hidden sizes, per tower for separated (default $hidden)
  --actors N                    actor daemons (default $actors)
  --trials N                    trials each actor plays (default $trials)
  --epochs N                    training epochs (default $epochs)
  --eval-trials N               trials per snapshot in the evaluator daemon (default $eval_trials)
  --final-trials N              trials of the final row, mimic and teacher (default $final_trials)
  --seed S                      base seed of everything (default $seed)
  --protocol mimic|paper        mimic: weight average, learning-rate step, shuffled epochs, the
                                best snapshot scored; paper: raw weights, fixed rate, file order,
                                the last 10% held out, the final network scored (default $protocol)
  --lr-step-epochs N            learning rate x0.1 every N epochs; 0: the paper's fixed rate
                                (default 5, paper protocol 0)
  --snapshot-every N            minibatches between snapshots (default 2000; paper protocol: one
                                per epoch)
  --score best|final            which snapshot the final row scores (default: by protocol)
  --collect-only                the actors fill learner/dataset.log; no training, no evaluation
  --dataset FILE                train on this dataset.log (copied in) instead of actors' tuples
  --draw SVG                    also draw 3 trials of the scored snapshot in this SVG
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
    --protocol) protocol="$2"; shift 2 ;;
    --snapshot-every) snapshot_every="$2"; shift 2 ;;
    --score) score="$2"; shift 2 ;;
    --collect-only) collect_only=1; shift ;;
    --dataset) dataset="$2"; shift 2 ;;
    --draw) draw="$2"; shift 2 ;;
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
case "$network" in unified|separated|kick-tower) ;; *) echo "run-local: --network must be unified, separated or kick-tower, not '$network'" >&2; exit 2 ;; esac
case "$protocol" in
  mimic) : "${lr_step_epochs:=5}" "${snapshot_every:=2000}" "${score:=best}"
         learner_protocol=() ;;
  # One snapshot per epoch: the learner publishes one at every epoch's end whatever the count.
  paper) : "${lr_step_epochs:=0}" "${snapshot_every:=1000000000}" "${score:=final}"
         learner_protocol=(--average-decay 0 --epoch-order file --holdout-split tail --directions raw) ;;
  *) echo "run-local: --protocol must be mimic or paper, not '$protocol'" >&2; exit 2 ;;
esac
case "$score" in best|final) ;; *) echo "run-local: --score must be best or final, not '$score'" >&2; exit 2 ;; esac
for n in actors trials epochs eval_trials final_trials seed threads base_port lr_step_epochs snapshot_every timeout_min; do
  [[ "${!n}" =~ ^[0-9]+$ ]] || { echo "run-local: --${n//_/-} must be a whole number, not '${!n}'" >&2; exit 2; }
done
if [[ -n "$dataset" ]]; then
  (( ! collect_only )) || { echo "run-local: --dataset and --collect-only exclude each other" >&2; exit 2; }
  [[ -f "$dataset" ]] || { echo "run-local: --dataset $dataset: no such file" >&2; exit 2; }
  dataset="$(cd "$(dirname "$dataset")" && pwd)/$(basename "$dataset")"
  actors=0
fi
{ (( actors >= 1 )) || [[ -n "$dataset" ]]; } && (( trials >= 1 && epochs >= 1 && snapshot_every >= 1 )) ||
  { echo "run-local: --actors, --trials, --epochs and --snapshot-every must be at least 1" >&2; exit 2; }

mimic_install_packages deploy/debian-packages.txt
if (( build )); then
  echo "run-local: building (Release) in $build_dir ..."
  build_s=$SECONDS
  mimic_build_daemons "$build_dir" >/dev/null
  echo "run-local: built in $((SECONDS - build_s)) s"
fi
mimic_find_daemons run-local "$build_dir"

mimic_require_free_ports run-local "$base_port" $((base_port + 1)) $((base_port + 2))
ingest="tcp://127.0.0.1:$base_port"
publish="tcp://127.0.0.1:$((base_port + 1))"
reports="tcp://127.0.0.1:$((base_port + 2))"

# The job's clock (first 90% snapshot, final snapshot) starts here, after any build.
start_s=$SECONDS
run_dir="${run_dir:-runs/$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$run_dir/learner" "$run_dir/evaluator"
run_dir="$(cd "$run_dir" && pwd)"
echo "run-local: run folder $run_dir"
if [[ -n "$dataset" && ! -f "$run_dir/learner/dataset.log" ]]; then
  cp "$dataset" "$run_dir/learner/dataset.log"
fi

mimic_stop_daemons_on_exit run-local  # deploy/lib.sh: SIGINT, SIGTERM and exit stop them

common=(--task "$task" --log-level info)
# Training starts once most of the teacher's tuples are in (about 68 steps per trial on the empty
# goal); later epochs take in everything that arrived since.
min_samples=$((actors * trials * 40))
# A dataset given whole is read before training starts; --collect-only never starts it.
[[ -z "$dataset" ]] || min_samples=1
(( ! collect_only )) || min_samples=18446744073709551615

"$learner_bin" "${common[@]}" --dir "$run_dir/learner" --ingest "$ingest" --publish "$publish" \
  --reports "$reports" --network "$network" --hidden "$hidden" --epochs "$epochs" \
  --threads "$threads" --seed "$seed" --lr-step-epochs "$lr_step_epochs" \
  --snapshot-every "$snapshot_every" "${learner_protocol[@]}" \
  --min-samples "$min_samples" --exit-when-done \
  --log-file "$run_dir/learner.log" >"$run_dir/learner.out" 2>&1 &
learner_pid=$!
mimic_pids+=("$learner_pid")

evaluator_pid=""
if (( ! collect_only )); then
  "$evaluator_bin" "${common[@]}" --snapshots "$publish" --reports "$reports" \
    --trials "$eval_trials" --seed "$((seed + 1000))" --out "$run_dir/evaluator" --exit-on-final \
    --teacher "$teacher" --log-file "$run_dir/evaluator.log" >"$run_dir/evaluator.out" 2>&1 &
  evaluator_pid=$!
  mimic_pids+=("$evaluator_pid")
fi
actor_pids=()

for ((i = 1; i <= actors; ++i)); do
  "$actor_bin" "${common[@]}" --learner "$ingest" --actor-id "$i" --teacher "$teacher" \
    --seed "$seed" --trials "$trials" --log-file "$run_dir/actor-$i.log" \
    >"$run_dir/actor-$i.out" 2>&1 &
  mimic_pids+=("$!")
  actor_pids+=("$!")
done
echo "run-local: learner (pid $learner_pid), evaluator (pid ${evaluator_pid:-none}), $actors actors started"

# Progress: the interesting lines of every daemon's log as they come, the new lines of all of
# them merged in time order (each starts with its time; polled, so nothing is left running in
# the background).
logs=("$run_dir/learner.log" "$run_dir/evaluator.log")
for ((i = 1; i <= actors; ++i)); do logs+=("$run_dir/actor-$i.log"); done
declare -A shown=()
show_progress() {
  local log n fresh=""
  for log in "${logs[@]}"; do
    [[ -f "$log" ]] || continue
    n=$(wc -l <"$log")
    if (( n > ${shown[$log]:-0} )); then
      fresh+=$(sed -n "$(( ${shown[$log]:-0} + 1 )),${n}p" "$log" |
        grep -E "event=(stats|training_start|collection_done|epoch|eval|teacher|best|refused|exit)|level=(error|critical)" || true)
      fresh+=$'\n'
      shown[$log]=$n
    fi
  done
  [[ -n "${fresh//$'\n'/}" ]] || return 0
  printf '%s' "$fresh" | grep -v '^$' | sort -s -k1,1 | sed -E 's/^([0-9-]+T)?([0-9:.]+) level=[a-z]+ /\2 /' || true
}

deadline=$((SECONDS + timeout_min * 60))
status=0 learner_done=0 first90=""
if (( collect_only )); then
  # The actors exit once their trials are acknowledged; then the learner is stopped, and every
  # acknowledged tuple is in learner/dataset.log.
  for p in "${actor_pids[@]}"; do
    while kill -0 "$p" 2>/dev/null; do
      if ! kill -0 "$learner_pid" 2>/dev/null; then
        echo "run-local: the learner stopped while the actors played; see $run_dir/learner.log" >&2
        exit 1
      fi
      if (( SECONDS > deadline )); then
        echo "run-local: still collecting after $timeout_min minutes; stopping (raise --timeout-min)" >&2
        exit 1
      fi
      show_progress
      sleep 1
    done
    wait "$p" || { echo "run-local: an actor failed; see $run_dir/actor-*.log" >&2; exit 1; }
  done
  kill -TERM "$learner_pid"
  wait "$learner_pid" || { echo "run-local: the learner failed; see $run_dir/learner.log" >&2; exit 1; }
  show_progress
  trap - EXIT
  tuples=$(grep -o "event=exit .*" "$run_dir/learner.log" | grep -o "dataset=[0-9]*" | tail -n 1 | cut -d= -f2)
  echo "run-local: collected ${tuples:-?} tuples in $run_dir/learner/dataset.log in $((SECONDS - start_s)) s"
  exit 0
fi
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
mimic_stop_daemons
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

# The evaluator keeps the snapshot that scored best on its trials. With --score best (the mimic
# protocol) the table's row is that one scored afresh on other trials (another seed); with
# --score final (the paper's) it is the last epoch's network. The teacher plays the same trials.
best="$run_dir/evaluator/best-snapshot.pb"
[[ -f "$best" ]] || best="$final"
cp "$best" "$run_dir/best-snapshot.pb"
echo "run-local: final evaluation, $final_trials trials each of the best and final snapshots and the teacher ..."
eval_seed=$((seed + 2000))
once() { "$evaluator_bin" --once --policy "$1" --task "$task" --trials "$final_trials" --seed "$eval_seed" "${@:2}" | tail -n 1; }
best_line=$(once "mimic:$best")
final_line=$(once "mimic:$final")
teacher_line=$(once "$teacher")
{
  echo "best snapshot:  $best_line"
  echo "final snapshot: $final_line"
  echo "teacher:        $teacher_line"
} | tee "$run_dir/final-eval.txt"
if [[ "$score" == best ]]; then scored="$best" mimic_line="$best_line"; else scored="$final" mimic_line="$final_line"; fi
if [[ -n "$draw" ]]; then
  once "mimic:$scored" --svg "$draw" --draw-trials 3 \
    --title "$network $hidden, $teacher teacher, $task ($score snapshot)" >/dev/null
fi

best_version() { grep -o "event=best version=[0-9]*" "$run_dir/evaluator.log" | tail -n 1 | cut -d= -f3; }
field() { sed -n "s/.*\b$1=\([^ ]*\).*/\1/p" <<<"$2"; }
last_epoch=$(tail -n 1 "$run_dir/learner/train.jsonl")
h() { jq -r ".heldout.$1" <<<"$last_epoch"; }
arch=$([[ "$network" == unified ]] && echo UNI || echo SEP)
case "$teacher" in stochastic) teach=STO ;; helios) teach=HEL ;; *) teach=DET ;; esac
goalie=$([[ "$task" == keeper ]] && echo Y || echo N)
if [[ -n "$dataset" ]]; then source_text="the dataset $dataset"; else source_text="$actors actors x $trials trials"; fi
if [[ "$score" == best ]]; then
  score_text="score and trial time are the best snapshot's (the one the evaluator daemon scored highest)"
else
  score_text="score and trial time are the final snapshot's (the last epoch's network)"
fi
{
  echo "# mimic run $(basename "$run_dir")"
  echo
  echo "$arch mimic ($hidden) of the $teacher teacher, task $task, protocol $protocol, $epochs epochs on" \
    "$(jq -r .dataset_size <<<"$last_epoch") tuples from $source_text;" \
    "wall time $((train_s / 60)) min $((train_s % 60)) s to the final snapshot."
  echo "Losses, accuracies (%) and deviations are the held-out split's at the last epoch (raw weights);"
  echo "$score_text over"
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
  echo "Outcomes of the best snapshot (version $(best_version)), $(field trials "$best_line") trials:" \
    "goal $(field goal_pct "$best_line")%, captured $(field captured "$best_line")," \
    "out of bounds $(field out_of_bounds "$best_line"), out of time $(field out_of_time "$best_line")."
  echo "The final snapshot scored $(field goal_pct "$final_line")% ($(field mean_steps "$final_line") steps)" \
    "on the same trials."
  echo
  echo "Files: learner.log, evaluator.log, actor-*.log; learner/train.jsonl (per epoch),"
  echo "evaluator/evaluations.jsonl (per snapshot), evaluator/learning_curve.svg,"
  echo "evaluator/trials.svg, best-snapshot.pb and final-snapshot.pb (play one:"
  echo "mimic-evaluator --once --policy mimic:PATH), row.json (the row's figures)."
} >"$run_dir/summary.md"

# row.json: everything deploy/reproduce.sh tabulates, as numbers.
outcome() {
  jq -n --arg l "$1" '$l | [scan("([a-z_]+)=([0-9.]+)") | {(.[0]): (.[1] | tonumber)}] | add'
}
jq -n --argjson epoch "$(jq -c 'del(.tensors)' <<<"$last_epoch")" \
  --argjson scored "$(outcome "$mimic_line")" --argjson best "$(outcome "$best_line")" \
  --argjson final "$(outcome "$final_line")" --argjson teacher "$(outcome "$teacher_line")" \
  --arg arch "$arch" --arg teach "$teach" --arg goalie "$goalie" --arg task "$task" \
  --arg teacher_name "$teacher" --arg network "$network" --arg hidden "$hidden" \
  --arg protocol "$protocol" --arg score "$score" --argjson seed "$seed" --argjson epochs "$epochs" \
  --argjson final_trials "$final_trials" --argjson train_s "$train_s" --arg best_version "$(best_version)" \
  '{arch: $arch, teacher: $teach, teacher_name: $teacher_name, goalie: $goalie, task: $task,
    network: $network, hidden: $hidden, protocol: $protocol, scored_snapshot: $score,
    seed: $seed, epochs: $epochs, final_trials: $final_trials, train_s: $train_s,
    best_version: (if $best_version == "" then null else ($best_version | tonumber) end),
    dataset_size: $epoch.dataset_size, heldout: $epoch.heldout, train: $epoch.train,
    scored: $scored, best: $best, final: $final, teacher_eval: $teacher}' >"$run_dir/row.json"
echo
cat "$run_dir/summary.md"
exit "$status"
