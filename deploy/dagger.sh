#!/usr/bin/env bash
# DAgger over the real daemons (issue 12): behaviour cloning first, then --rounds DAgger rounds,
# for --seeds seeds, beside behaviour cloning given the same tuples; ends with a table
# (deploy/dagger_table.py): rounds as rows, the mimic's goal rate and outcome counts on the same
# --eval-trials held-out trials, the teacher's on those trials, tuples so far and wall time.
#
# Per seed, two arms run one after the other, each a learner (--dagger-rounds), one actor
# (--mimic-from) and an evaluator daemon that scores every round's snapshot:
#   dagger  the actor executes the teacher's action with probability beta_p^round, the mimic's
#           otherwise, and labels every state with the teacher's action;
#   bc      the same schedule with beta_p = 1: the teacher executes every step, so each round
#           only adds teacher trials (behaviour cloning with as many tuples).
# Round 0 is the same in both (behaviour cloning on --bc-tuples tuples). A rerun with the same
# --run-dir skips every arm already done.
#
# Usage: deploy/dagger.sh [options]     (deploy/dagger.sh --help lists them)
set -euo pipefail
source "$(dirname "$0")/lib.sh"
cd "$mimic_root"

rounds=4 seeds=3 task=keeper teacher=stochastic network=unified hidden=1000,512,200,64
bc_tuples=75000 round_tuples=25000 bc_epochs=10 round_epochs=3 beta_p=0.5 eval_trials=1000
lr_step_epochs=5 param_loss_weights=1,1,1,1,1,1 directions=circular kick_direction_bins=0 kick_power_bins=0
kick_direction_frame=body
threads=1 base_port=5800 run_dir="" build_dir="${BUILD_DIR:-build}" build=1 arms="dagger,bc"
per_trial=0

usage() {
  cat <<EOF
Usage: deploy/dagger.sh [options]
  --quick               a small version (2 rounds, 2 seeds, 4000 + 2000 tuples, 1 epoch each,
                        a small network, 40 evaluation trials): what the test runs
  --rounds N            DAgger rounds after behaviour cloning (default $rounds)
  --seeds N             seeds 1..N (default $seeds)
  --task T              keeper | empty-goal (default $task)
  --teacher T           stochastic | stochastic-decisive | helios | deterministic (default $teacher)
  --network K           unified | separated | kick-tower (default $network)
  --hidden LIST         hidden layer sizes (default $hidden)
  --bc-tuples N         round 0's tuples, the teacher's alone (default $bc_tuples, ~1000 keeper trials)
  --round-tuples N      new tuples per round (default $round_tuples)
  --bc-epochs N         round 0's epochs (default $bc_epochs)
  --round-epochs N      epochs over the aggregate per round (default $round_epochs)
  --lr-step-epochs N    the learner's learning-rate step, in epochs of a round (default $lr_step_epochs)
  --param-loss-weights W  the learner's six parameter-loss weights (default $param_loss_weights)
  --directions D        circular | raw: how the learner measures direction errors (default $directions)
  --kick-direction-bins B  the learner chooses the kick direction among B bins (0: regresses it; default $kick_direction_bins)
  --kick-power-bins P      the learner chooses the kick power among P bins of [0, 100] (0: regresses it; default $kick_power_bins)
  --kick-direction-frame F body | goal: the learner learns the kick direction from the body's heading or the goal centre's (default $kick_direction_frame)
  --beta-p P            the dagger arm's beta_i = P^i (default $beta_p)
  --beta-per-trial      one teacher-or-mimic draw per trial instead of per step
  --arms LIST           dagger,bc or one of them (default $arms)
  --eval-trials N       held-out trials per snapshot (default $eval_trials)
  --threads N           learner threads (default $threads; the actor and evaluator take the rest)
  --base-port P         ports P .. P+1 on 127.0.0.1 (default $base_port)
  --run-dir DIR         run folder (default runs/dagger-<date>-<time>); reused: continues
  --build-dir DIR       build folder (default $build_dir)
  --no-build            use the binaries already built
EOF
}

die() { echo "dagger: $*" >&2; exit 2; }
# --quick sets small defaults first, so flags given beside it still win.
for a in "$@"; do
  if [[ "$a" == --quick ]]; then
    rounds=2 seeds=2 bc_tuples=4000 round_tuples=2000 bc_epochs=1 round_epochs=1 eval_trials=40
    hidden=64,32
  fi
done
need() { [[ $# -ge 2 && -n "$2" ]] || die "$1 needs a value"; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) shift ;;
    --rounds) need "$@"; rounds="$2"; shift 2 ;;
    --seeds) need "$@"; seeds="$2"; shift 2 ;;
    --task) need "$@"; task="$2"; shift 2 ;;
    --teacher) need "$@"; teacher="$2"; shift 2 ;;
    --network) need "$@"; network="$2"; shift 2 ;;
    --hidden) need "$@"; hidden="$2"; shift 2 ;;
    --bc-tuples) need "$@"; bc_tuples="$2"; shift 2 ;;
    --round-tuples) need "$@"; round_tuples="$2"; shift 2 ;;
    --bc-epochs) need "$@"; bc_epochs="$2"; shift 2 ;;
    --round-epochs) need "$@"; round_epochs="$2"; shift 2 ;;
    --beta-p) need "$@"; beta_p="$2"; shift 2 ;;
    --lr-step-epochs) need "$@"; lr_step_epochs="$2"; shift 2 ;;
    --param-loss-weights) need "$@"; param_loss_weights="$2"; shift 2 ;;
    --directions) need "$@"; directions="$2"; shift 2 ;;
    --kick-direction-bins) need "$@"; kick_direction_bins="$2"; shift 2 ;;
    --kick-power-bins) need "$@"; kick_power_bins="$2"; shift 2 ;;
    --kick-direction-frame) need "$@"; kick_direction_frame="$2"; shift 2 ;;
    --beta-per-trial) per_trial=1; shift ;;
    --arms) need "$@"; arms="$2"; shift 2 ;;
    --eval-trials) need "$@"; eval_trials="$2"; shift 2 ;;
    --threads) need "$@"; threads="$2"; shift 2 ;;
    --base-port) need "$@"; base_port="$2"; shift 2 ;;
    --run-dir) need "$@"; run_dir="$2"; shift 2 ;;
    --build-dir) need "$@"; build_dir="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown option '$1'" ;;
  esac
done
for n in rounds seeds bc_tuples round_tuples bc_epochs round_epochs eval_trials threads base_port \
  lr_step_epochs; do
  [[ "${!n}" =~ ^[0-9]+$ ]] || die "--${n//_/-} must be a whole number, not '${!n}'"
done
(( rounds >= 1 && seeds >= 1 && bc_tuples >= 1 && round_tuples >= 1 && bc_epochs >= 1 &&
   round_epochs >= 1 && eval_trials >= 1 && threads >= 1 )) ||
  die "--rounds, --seeds, --bc-tuples, --round-tuples, the epochs, --eval-trials and --threads must be at least 1"
[[ "$beta_p" =~ ^(0(\.[0-9]+)?|1(\.0+)?)$ ]] || die "--beta-p must be a number in [0, 1], not '$beta_p'"
[[ "$task" == keeper || "$task" == empty-goal ]] || die "--task must be keeper or empty-goal"
[[ "$teacher" =~ ^(stochastic|stochastic-decisive|helios|deterministic)$ ]] || die "--teacher must be stochastic, stochastic-decisive, helios or deterministic"
[[ "$network" == unified || "$network" == separated || "$network" == kick-tower ]] || die "--network must be unified, separated or kick-tower"
[[ "$param_loss_weights" =~ ^[0-9.]+(,[0-9.]+){5}$ ]] || die "--param-loss-weights must be six comma-separated numbers, not '$param_loss_weights'"
[[ "$directions" == circular || "$directions" == raw ]] || die "--directions must be circular or raw"
[[ "$kick_direction_bins" =~ ^[0-9]+$ ]] || die "--kick-direction-bins must be a whole number, not '$kick_direction_bins'"
[[ "$kick_power_bins" =~ ^[0-9]+$ ]] || die "--kick-power-bins must be a whole number, not '$kick_power_bins'"
[[ "$kick_direction_frame" == body || "$kick_direction_frame" == goal ]] || die "--kick-direction-frame must be body or goal, not '$kick_direction_frame'"
IFS=, read -r -a arm_list <<<"$arms"
for a in "${arm_list[@]}"; do [[ "$a" == dagger || "$a" == bc ]] || die "--arms: unknown arm '$a'"; done

mimic_install_packages deploy/debian-packages.txt
if (( build )); then
  echo "dagger: building (Release) in $build_dir ..."
  mimic_build_daemons "$build_dir" >/dev/null
fi
mimic_find_daemons dagger "$build_dir"
mimic_require_free_ports dagger "$base_port" $((base_port + 1))
ingest="tcp://127.0.0.1:$base_port"
publish="tcp://127.0.0.1:$((base_port + 1))"

run_dir="${run_dir:-runs/dagger-$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$run_dir"
run_dir="$(cd "$run_dir" && pwd)"
echo "dagger: run folder $run_dir"
cat >"$run_dir/config.json" <<EOF
{"rounds": $rounds, "seeds": $seeds, "task": "$task", "teacher": "$teacher",
 "network": "$network", "hidden": "$hidden", "bc_tuples": $bc_tuples,
 "round_tuples": $round_tuples, "bc_epochs": $bc_epochs, "round_epochs": $round_epochs,
 "lr_step_epochs": $lr_step_epochs, "param_loss_weights": "$param_loss_weights",
 "directions": "$directions", "kick_direction_bins": $kick_direction_bins,
 "kick_power_bins": $kick_power_bins, "kick_direction_frame": "$kick_direction_frame",
 "beta_p": $beta_p, "beta_per_trial": $per_trial, "eval_trials": $eval_trials,
 "cpu": "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"}
EOF

mimic_stop_daemons_on_exit dagger

# The evaluators' trials: the same for every snapshot, arm and the teacher of a seed.
eval_seed() { echo $(($1 + 1000)); }

run_arm() {
  local seed=$1 arm=$2 dir="$run_dir/s$1/$2" p="$beta_p"
  [[ "$arm" == bc ]] && p=1
  if [[ -f "$dir/done" ]]; then echo "dagger: seed $seed $arm: done already"; return 0; fi
  rm -rf "$dir"
  mkdir -p "$dir/learner" "$dir/evaluator"
  local start_ms
  start_ms=$(date +%s%3N)
  echo "$start_ms" >"$dir/start_ms"
  local common=(--task "$task" --log-level info)
  "$evaluator_bin" "${common[@]}" --snapshots "$publish" --reports "" --trials "$eval_trials" \
    --seed "$(eval_seed "$seed")" --out "$dir/evaluator" --exit-on-final --draw-trials 3 \
    --log-file "$dir/evaluator.log" >"$dir/evaluator.out" 2>&1 &
  local evaluator_pid=$!
  mimic_pids+=("$evaluator_pid")
  # Subscribed before the learner publishes anything, so no round's snapshot goes by unseen.
  for _ in $(seq 1 100); do
    grep -q "event=start" "$dir/evaluator.log" 2>/dev/null && break
    sleep 0.05
  done
  "$learner_bin" "${common[@]}" --dir "$dir/learner" --ingest "$ingest" --publish "$publish" \
    --reports "" --network "$network" --hidden "$hidden" --threads "$threads" --seed "$seed" \
    --epochs "$bc_epochs" --min-samples "$bc_tuples" --dagger-rounds "$rounds" \
    --lr-step-epochs "$lr_step_epochs" --param-loss-weights "$param_loss_weights" \
    --directions "$directions" --kick-direction-bins "$kick_direction_bins" \
    --kick-power-bins "$kick_power_bins" --kick-direction-frame "$kick_direction_frame" \
    --round-tuples "$round_tuples" --round-epochs "$round_epochs" --exit-when-done \
    --final-wait 60 --log-file "$dir/learner.log" >"$dir/learner.out" 2>&1 &
  local learner_pid=$!
  mimic_pids+=("$learner_pid")
  local trial_flag=()
  (( per_trial )) && trial_flag=(--beta-per-trial)
  "$actor_bin" "${common[@]}" --learner "$ingest" --mimic-from "$publish" --actor-id 1 \
    --teacher "$teacher" --seed "$seed" --beta-p "$p" "${trial_flag[@]}" \
    --log-file "$dir/actor.log" >"$dir/actor.out" 2>&1 &
  local actor_pid=$!
  mimic_pids+=("$actor_pid")
  echo "dagger: seed $seed $arm (beta_p $p): learner $learner_pid, evaluator $evaluator_pid, actor $actor_pid"
  local status=0
  wait "$learner_pid" || status=$?
  if (( status != 0 )); then
    echo "dagger: seed $seed $arm: the learner failed (exit $status); see $dir/learner.log" >&2
    mimic_stop_daemons
    return 1
  fi
  # The evaluator scores the final snapshot, then exits; the actor exits once it saw it.
  wait "$evaluator_pid" || { echo "dagger: seed $seed $arm: the evaluator failed; see $dir/evaluator.log" >&2; mimic_stop_daemons; return 1; }
  wait "$actor_pid" || { echo "dagger: seed $seed $arm: the actor failed; see $dir/actor.log" >&2; mimic_stop_daemons; return 1; }
  mimic_pids=()
  echo "$(date +%s%3N)" >"$dir/end_ms"
  touch "$dir/done"
  grep -h "event=eval " "$dir/evaluator.log" | sed -E 's/.*(version=[0-9]+).*(goal_pct=[0-9.]+).*(dagger_round=[0-9]+).*/  \1 \3 \2/'
}

for ((seed = 1; seed <= seeds; ++seed)); do
  mkdir -p "$run_dir/s$seed"
  if [[ ! -s "$run_dir/s$seed/teacher.txt" ]]; then
    "$evaluator_bin" --once --policy "$teacher" --task "$task" --trials "$eval_trials" \
      --seed "$(eval_seed "$seed")" >"$run_dir/s$seed/teacher.txt"
    echo "dagger: seed $seed teacher: $(cut -d' ' -f1-6 "$run_dir/s$seed/teacher.txt")"
  fi
  for arm in "${arm_list[@]}"; do
    run_arm "$seed" "$arm"
    # The diagnostic of docs/RESULTS.md: the final mimic's actions with the teacher's kick
    # parameters, on the same trials (kick-oracle plays the stochastic teacher's).
    oracle="$run_dir/s$seed/$arm/kick_oracle.txt"
    if [[ "$teacher" == stochastic && ! -s "$oracle" ]]; then
      "$evaluator_bin" --once --policy "kick-oracle:$run_dir/s$seed/$arm/learner/snapshots/final.pb" \
        --task "$task" --trials "$eval_trials" --seed "$(eval_seed "$seed")" >"$oracle"
      echo "dagger: seed $seed $arm with the teacher's kick parameters: $(cut -d' ' -f1-6 "$oracle")"
    fi
  done
done

python3 deploy/dagger_table.py "$run_dir"
echo "dagger: table in $run_dir/table.md"
