#!/usr/bin/env bash
# Imitation, then improvement, over the real daemons (issue 17; docs/IMPROVEMENT.md, "The
# daemons' improvement mode"), for one seed:
#   bc       a learner with --stop-after-tuples trains a behaviour-cloning mimic on the teacher's
#            tuples from one actor; an evaluator daemon scores each snapshot
#   dagger   (with --dagger-rounds R > 0) a learner with --dagger-rounds on a copy of the BC
#            stage's dataset log (so its round 0 is the same behaviour cloning) and one actor
#            with --mimic-from
#   improve  a learner with --improve starts from the last mimic's final snapshot, one actor with
#            --improve plays it with exploration (the teacher labels), PA-DDPG runs
#            --improve-updates updates; an evaluator daemon scores each snapshot
#   scratch  (with --from-scratch) the same improvement from a freshly initialised network of the
#            mimic's shape (the learner's --improve-from-scratch, seeded), no BC term
#            (--bc-weight 0, --q-weight 1), no teacher-played trials, the same updates
# then the BC mimic, the DAgger mimic, the improved policy (and the from-scratch one) and the
# teacher on the same --eval-trials held-out trials (mimic-evaluator --once, the evaluations'
# seed stream), in table.md with each stage's wall time and environment steps, and the learning
# curve across the stages (every snapshot's score, in order).
# The mimic's defaults are deploy/dagger.sh's best per task (docs/RESULTS.md): on the empty goal
# the unified 1000-512-200-64 with directions on the circle, against the keeper the kick tower
# with 72 direction bins, 20 power bins and the goal frame; 75,000 BC tuples, 4 rounds of 25,000.
# --small-mimic gives the earlier runs' 256-128-64 mimic (50,000 tuples, 2 rounds).
# A rerun with the same --run-dir skips every stage already done.
#
# Usage: deploy/improve.sh [options]     (deploy/improve.sh --help lists them)
set -euo pipefail
source "$(dirname "$0")/lib.sh"
cd "$mimic_root"

task=empty-goal teacher=stochastic bc_tuples=75000 bc_epochs=10
eval_trials=1000 seed=1 updates=20000 critic_hidden=256,128,64 pretrain_trials=50
pretrain_updates=2000 publish_every=1000 actor_lr=1e-6 bc_weight=1 bc_decay_updates=20000
reward=shaped samples_per_insert=8 q_weight=1 dagger_rounds=4 round_tuples=25000 round_epochs=3 base_port=5900 run_dir="" build_dir="${BUILD_DIR:-build}"
# The mimic's network and loss (deploy/dagger.sh's flags); empty: the task's default (below).
network="" hidden="" kick_direction_bins="" kick_power_bins="" kick_direction_frame=""
directions=circular lr_step_epochs=5 average_decay=0.9999 beta_p=0.5
learner_args=()
build=1 from_scratch=0 scratch_updates=""
# The from-scratch arm's exploration: PA-DDPG's epsilon from 1 to 0.1 (Hausknecht & Stone), over
# the first 500 trials (about half of 20,000 updates' trials), with wider parameter noise than a
# mimic needs (the actor's defaults, 0.05 and 0.02, are for a start that already plays).
scratch_explore="--epsilon 1 --epsilon-end 0.1 --sigma 0.2 --sigma-end 0.05 --explore-trials 500"
# The improvement arm's: empty is the actor's defaults (epsilon 0.05 to 0.01, sigma 0.02 to 0.005).
improve_explore=""
# More mimic-actor flags for the DAgger stage, e.g. "--rollout-shot-y -5 0 5" (labels improved by
# rollouts of each round's mimic, docs/IMPROVEMENT.md "Policy improvement by rollouts").
dagger_actor_args=""

usage() {
  cat <<EOF
Usage: deploy/improve.sh [options]
  --quick                  a small version (30000 BC tuples, 10 epochs, a 64-unit mimic, 1 DAgger
                           round, 3000 updates, 100 evaluation trials): what the test runs
  --small-mimic            the earlier runs' mimic: unified 256,128,64, no weight average, 50000
                           BC tuples, 2 DAgger rounds (flags after it still win)
  --task T                 empty-goal | keeper (default $task)
  --teacher T              stochastic | stochastic-decisive | helios | deterministic (default $teacher)
  --network K              unified | separated | kick-tower (default: unified on the empty goal,
                           kick-tower against the keeper)
  --hidden LIST            the mimic's hidden sizes (default 1000,512,200,64)
  --kick-direction-bins B  (default: 0 on the empty goal, 72 against the keeper)
  --kick-power-bins P      (default: 0 on the empty goal, 20 against the keeper)
  --kick-direction-frame F body | goal (default: body on the empty goal, goal against the keeper)
  --directions D           circular | raw (default $directions)
  --lr-step-epochs N       the imitation learner's learning-rate step (default $lr_step_epochs)
  --average-decay D        the imitation learner's weight average (0: none; default $average_decay)
  --beta-p P               the DAgger actor's beta_i = P^i (default $beta_p)
  --bc-tuples N            the teacher's tuples behaviour cloning learns from (default $bc_tuples)
  --bc-epochs N            (default $bc_epochs)
  --dagger-rounds N        DAgger rounds after behaviour cloning, before the improvement (0: none;
                           default $dagger_rounds)
  --round-tuples N         new tuples per DAgger round (default $round_tuples)
  --round-epochs N         epochs over the aggregate per round (default $round_epochs)
  --updates N              PA-DDPG updates (default $updates)
  --critic-hidden LIST     (default $critic_hidden)
  --pretrain-trials N      trials before the critic's pretraining; the first N/2 are the teacher's
                           (default $pretrain_trials)
  --pretrain-updates N     (default $pretrain_updates)
  --publish-every N        updates between snapshots (default $publish_every)
  --actor-lr R             (default $actor_lr)
  --bc-weight W            the behaviour-cloning term's weight at first (default $bc_weight)
  --q-weight W             the weight of -Q in the actor's loss; 0: the BC term alone (default $q_weight)
  --bc-decay-updates N     (default $bc_decay_updates)
  --samples-per-insert R   (default $samples_per_insert)
  --reward R               shaped | sparse (default $reward)
  --from-scratch           also the from-scratch arm: the same improvement from a fresh network
                           of the mimic's shape, --bc-weight 0, --q-weight 1, no teacher trials
  --scratch-updates N      that arm's PA-DDPG updates (default: --updates)
  --scratch-explore "ARGS" that arm's actor exploration flags (default "$scratch_explore")
  --improve-explore "ARGS" the improvement arm's actor exploration flags (default: the actor's,
                           epsilon 0.05 to 0.01 and sigma 0.02 to 0.005 over 2000 trials), or
                           its other flags, e.g. "--rollout-shot-y -5 0 5"
  --dagger-actor-args "ARGS" more mimic-actor flags for the DAgger stage, e.g.
                           "--rollout-shot-y -5 0 5" (labels improved by rollouts)
  --learner-args "ARGS"    more mimic-learner flags for the improvement stage, e.g. the stability
                           options "--actor-start 20000 --twin-critics --clip-norm 10"
                           (docs/SERVICE.md)
  --eval-trials N          held-out trials per evaluation and in the table (default $eval_trials)
  --seed N                 (default $seed)
  --base-port P            ports P .. P+1 on 127.0.0.1 (default $base_port)
  --run-dir DIR            run folder (default runs/improve-<date>-<time>); reused: continues
  --build-dir DIR          build folder (default $build_dir)
  --no-build               use the binaries already built
EOF
}

die() { echo "improve: $*" >&2; exit 2; }
for a in "$@"; do
  if [[ "$a" == --quick ]]; then
    bc_tuples=30000 bc_epochs=10 hidden=64 eval_trials=100 updates=3000 critic_hidden=64,64
    dagger_rounds=1 round_tuples=10000 round_epochs=2
    pretrain_trials=10 pretrain_updates=500 publish_every=500 bc_decay_updates=3000
  elif [[ "$a" == --small-mimic ]]; then
    network=unified hidden=256,128,64 kick_direction_bins=0 kick_power_bins=0
    kick_direction_frame=body average_decay=0 bc_tuples=50000 dagger_rounds=2
  fi
done
need() { [[ $# -ge 2 && -n "$2" ]] || die "$1 needs a value"; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick|--small-mimic) shift ;;
    --task) need "$@"; task="$2"; shift 2 ;;
    --teacher) need "$@"; teacher="$2"; shift 2 ;;
    --hidden) need "$@"; hidden="$2"; shift 2 ;;
    --network) need "$@"; network="$2"; shift 2 ;;
    --kick-direction-bins) need "$@"; kick_direction_bins="$2"; shift 2 ;;
    --kick-power-bins) need "$@"; kick_power_bins="$2"; shift 2 ;;
    --kick-direction-frame) need "$@"; kick_direction_frame="$2"; shift 2 ;;
    --directions) need "$@"; directions="$2"; shift 2 ;;
    --lr-step-epochs) need "$@"; lr_step_epochs="$2"; shift 2 ;;
    --average-decay) need "$@"; average_decay="$2"; shift 2 ;;
    --beta-p) need "$@"; beta_p="$2"; shift 2 ;;
    --from-scratch) from_scratch=1; shift ;;
    --scratch-updates) need "$@"; scratch_updates="$2"; shift 2 ;;
    --scratch-explore) need "$@"; scratch_explore="$2"; shift 2 ;;
    --improve-explore) need "$@"; improve_explore="$2"; shift 2 ;;
    --dagger-actor-args) need "$@"; dagger_actor_args="$2"; shift 2 ;;
    --bc-tuples) need "$@"; bc_tuples="$2"; shift 2 ;;
    --bc-epochs) need "$@"; bc_epochs="$2"; shift 2 ;;
    --updates) need "$@"; updates="$2"; shift 2 ;;
    --dagger-rounds) need "$@"; dagger_rounds="$2"; shift 2 ;;
    --round-tuples) need "$@"; round_tuples="$2"; shift 2 ;;
    --round-epochs) need "$@"; round_epochs="$2"; shift 2 ;;
    --critic-hidden) need "$@"; critic_hidden="$2"; shift 2 ;;
    --pretrain-trials) need "$@"; pretrain_trials="$2"; shift 2 ;;
    --pretrain-updates) need "$@"; pretrain_updates="$2"; shift 2 ;;
    --publish-every) need "$@"; publish_every="$2"; shift 2 ;;
    --actor-lr) need "$@"; actor_lr="$2"; shift 2 ;;
    --bc-weight) need "$@"; bc_weight="$2"; shift 2 ;;
    --bc-decay-updates) need "$@"; bc_decay_updates="$2"; shift 2 ;;
    --q-weight) need "$@"; q_weight="$2"; shift 2 ;;
    --samples-per-insert) need "$@"; samples_per_insert="$2"; shift 2 ;;
    --reward) need "$@"; reward="$2"; shift 2 ;;
    --learner-args) need "$@"; read -r -a learner_args <<<"$2"; shift 2 ;;
    --eval-trials) need "$@"; eval_trials="$2"; shift 2 ;;
    --seed) need "$@"; seed="$2"; shift 2 ;;
    --base-port) need "$@"; base_port="$2"; shift 2 ;;
    --run-dir) need "$@"; run_dir="$2"; shift 2 ;;
    --build-dir) need "$@"; build_dir="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown option '$1'" ;;
  esac
done
# The task's best mimic of docs/RESULTS.md where a flag left it open.
if [[ "$task" == keeper ]]; then
  : "${network:=kick-tower}" "${kick_direction_bins:=72}" "${kick_power_bins:=20}" "${kick_direction_frame:=goal}"
else
  : "${network:=unified}" "${kick_direction_bins:=0}" "${kick_power_bins:=0}" "${kick_direction_frame:=body}"
fi
: "${hidden:=1000,512,200,64}" "${scratch_updates:=$updates}"
for n in bc_tuples bc_epochs dagger_rounds round_tuples round_epochs updates pretrain_trials pretrain_updates publish_every \
  bc_decay_updates eval_trials seed base_port kick_direction_bins kick_power_bins lr_step_epochs scratch_updates; do
  [[ "${!n}" =~ ^[0-9]+$ ]] || die "--${n//_/-} must be a whole number, not '${!n}'"
done
(( bc_tuples >= 1 && bc_epochs >= 1 && updates >= 1 && eval_trials >= 1 && publish_every >= 1 &&
   round_tuples >= 1 && round_epochs >= 1 )) ||
  die "--bc-tuples, --bc-epochs, --updates, --eval-trials, --publish-every, --round-tuples and --round-epochs must be at least 1"
[[ "$task" == keeper || "$task" == empty-goal ]] || die "--task must be keeper or empty-goal"
[[ "$teacher" =~ ^(stochastic|stochastic-decisive|helios|deterministic)$ ]] ||
  die "--teacher must be stochastic, stochastic-decisive, helios or deterministic"
[[ "$reward" == shaped || "$reward" == sparse ]] || die "--reward must be shaped or sparse"
[[ "$network" =~ ^(unified|separated|kick-tower)$ ]] || die "--network must be unified, separated or kick-tower"
[[ "$hidden" =~ ^[0-9]+(,[0-9]+)*$ ]] || die "--hidden must be comma-separated sizes, not '$hidden'"
[[ "$kick_direction_frame" == body || "$kick_direction_frame" == goal ]] ||
  die "--kick-direction-frame must be body or goal, not '$kick_direction_frame'"
[[ "$directions" == circular || "$directions" == raw ]] || die "--directions must be circular or raw"
(( scratch_updates >= 1 )) || die "--scratch-updates must be at least 1"
for n in actor_lr bc_weight q_weight samples_per_insert average_decay beta_p; do
  [[ "${!n}" =~ ^[0-9.]+(e-?[0-9]+)?$ ]] || die "--${n//_/-} must be a number, not '${!n}'"
done

mimic_install_packages deploy/debian-packages.txt
if (( build )); then
  echo "improve: building (Release) in $build_dir ..."
  mimic_build_daemons "$build_dir" >/dev/null
fi
mimic_find_daemons improve "$build_dir"
mimic_require_free_ports improve "$base_port" $((base_port + 1))
ingest="tcp://127.0.0.1:$base_port"
publish="tcp://127.0.0.1:$((base_port + 1))"
eval_seed=$((seed + 1000))  # the held-out trials: the same for every snapshot and the table

run_dir="${run_dir:-runs/improve-$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$run_dir"
run_dir="$(cd "$run_dir" && pwd)"
echo "improve: run folder $run_dir"

mimic_stop_daemons_on_exit improve

# run_stage NAME LEARNER_ARGS... -- ACTOR_ARGS...: an evaluator daemon (subscribed first), the
# learner and one actor; waits for the three; writes the stage's wall time.
run_stage() {
  local stage=$1 dir="$run_dir/$1"
  shift
  local learner_args=() actor_args=()
  while [[ $# -gt 0 && "$1" != -- ]]; do learner_args+=("$1"); shift; done
  shift
  actor_args=("$@")
  if [[ -f "$dir/done" ]]; then echo "improve: $stage: done already"; return 0; fi
  rm -rf "$dir"
  mkdir -p "$dir/learner" "$dir/evaluator"
  # DAgger's round 0 is the BC stage's behaviour cloning: the same tuples.
  [[ "$stage" == dagger ]] && cp "$run_dir/bc/learner/dataset.log" "$dir/learner/dataset.log"
  local start_ms
  start_ms=$(date +%s%3N)
  local common=(--task "$task" --log-level info)
  "$evaluator_bin" "${common[@]}" --snapshots "$publish" --reports "" --trials "$eval_trials" \
    --seed "$eval_seed" --out "$dir/evaluator" --exit-on-final --draw-trials 3 \
    --log-file "$dir/evaluator.log" >"$dir/evaluator.out" 2>&1 &
  local evaluator_pid=$!
  mimic_pids+=("$evaluator_pid")
  for _ in $(seq 1 100); do
    grep -q "event=start" "$dir/evaluator.log" 2>/dev/null && break
    sleep 0.05
  done
  "$learner_bin" "${common[@]}" --dir "$dir/learner" --ingest "$ingest" --publish "$publish" \
    --reports "" --seed "$seed" --threads 1 --exit-when-done --final-wait 60 \
    "${learner_args[@]}" --log-file "$dir/learner.log" >"$dir/learner.out" 2>&1 &
  local learner_pid=$!
  mimic_pids+=("$learner_pid")
  "$actor_bin" "${common[@]}" --learner "$ingest" --actor-id 1 --teacher "$teacher" \
    --seed "$seed" "${actor_args[@]}" --log-file "$dir/actor.log" >"$dir/actor.out" 2>&1 &
  local actor_pid=$!
  mimic_pids+=("$actor_pid")
  echo "improve: $stage: learner $learner_pid, evaluator $evaluator_pid, actor $actor_pid"
  wait "$learner_pid" || { echo "improve: $stage: the learner failed; see $dir/learner.log" >&2; mimic_stop_daemons; exit 1; }
  # The evaluator scores the final snapshot, then exits (it takes the snapshots that come while it
  # plays between its trials, so the final one is not lost behind them); the actor exits once it
  # saw it.
  wait "$evaluator_pid" || { echo "improve: $stage: the evaluator failed; see $dir/evaluator.log" >&2; mimic_stop_daemons; exit 1; }
  wait "$actor_pid" || { echo "improve: $stage: the actor failed; see $dir/actor.log" >&2; mimic_stop_daemons; exit 1; }
  mimic_pids=()
  echo $(( $(date +%s%3N) - start_ms )) >"$dir/wall_ms"
  touch "$dir/done"
  grep -h "event=eval " "$dir/evaluator.log" |
    sed -E 's/.*(version=[0-9]+).*(goal_pct=[0-9.]+).*(mean_goal_steps=[0-9.]+).*/  \1 \2 \3/'
}

# The mimic's network and loss, as deploy/dagger.sh gives them; the from-scratch arm's network too.
mimic_flags=(--network "$network" --hidden "$hidden" --kick-direction-bins "$kick_direction_bins"
  --kick-power-bins "$kick_power_bins" --kick-direction-frame "$kick_direction_frame"
  --directions "$directions")
imitation_flags=("${mimic_flags[@]}" --lr-step-epochs "$lr_step_epochs" --average-decay "$average_decay"
  --checkpoint-every 0)
run_stage bc --stop-after-tuples "$bc_tuples" --epochs "$bc_epochs" "${imitation_flags[@]}" -- \
  --batch-size 256

bc_snapshot="$run_dir/bc/learner/snapshots/final.pb"
[[ -s "$bc_snapshot" ]] || die "the BC stage left no $bc_snapshot"
start_snapshot="$bc_snapshot"
read -r -a dagger_actor_extra <<<"$dagger_actor_args"
if (( dagger_rounds > 0 )); then
  run_stage dagger --dagger-rounds "$dagger_rounds" --min-samples "$bc_tuples" \
    --epochs "$bc_epochs" --round-tuples "$round_tuples" --round-epochs "$round_epochs" \
    "${imitation_flags[@]}" -- --mimic-from "$publish" --beta-p "$beta_p" --batch-size 256 \
    "${dagger_actor_extra[@]}"
  start_snapshot="$run_dir/dagger/learner/snapshots/final.pb"
  [[ -s "$start_snapshot" ]] || die "the DAgger stage left no $start_snapshot"
fi
# Both improvement arms: the same critic, rate limit, schedule and reward.
improve_flags=(--improve --critic-hidden "$critic_hidden" --pretrain-trials "$pretrain_trials"
  --pretrain-updates "$pretrain_updates" --publish-every "$publish_every" --actor-lr "$actor_lr"
  --bc-decay-updates "$bc_decay_updates" --samples-per-insert "$samples_per_insert"
  --stats-every 5)
read -r -a improve_explore_args <<<"$improve_explore"
run_stage improve "${improve_flags[@]}" --improve-from "$start_snapshot" --directions "$directions" \
  --improve-updates "$updates" \
  --bc-weight "$bc_weight" --q-weight "$q_weight" "${learner_args[@]}" -- \
  --mimic-from "$publish" --improve --reward "$reward" --teacher-trials $((pretrain_trials / 2)) \
  "${improve_explore_args[@]}"
read -r -a scratch_explore_args <<<"$scratch_explore"
if (( from_scratch )); then
  # No mimic: a fresh network of its shape, no BC term, every trial the fresh policy's own.
  run_stage scratch "${improve_flags[@]}" --improve-from-scratch "${mimic_flags[@]}" \
    --improve-updates "$scratch_updates" --bc-weight 0 --q-weight 1 "${learner_args[@]}" -- \
    --mimic-from "$publish" --improve --reward "$reward" --teacher-trials 0 "${scratch_explore_args[@]}"
fi

# The table: the same held-out trials for every row.
score() {
  local out="$run_dir/$1.txt"
  shift
  [[ -s "$out" ]] || "$evaluator_bin" --once "$@" --task "$task" --trials "$eval_trials" \
    --seed "$eval_seed" >"$out"
  cat "$out"
}
field() { sed -nE "s/.*(^| )$1=([^ ]+).*/\\2/p" <<<"$2"; }
secs() { awk -v ms="$(cat "$run_dir/$1/wall_ms")" 'BEGIN { printf "%.1f", ms / 1000 }'; }
bc_line=$(score bc_final --policy "mimic:$bc_snapshot")
(( dagger_rounds > 0 )) && dagger_line=$(score dagger_final --policy "mimic:$start_snapshot")
improved_line=$(score improved_final --policy "mimic:$run_dir/improve/learner/snapshots/final.pb")
(( from_scratch )) && scratch_line=$(score scratch_final --policy "mimic:$run_dir/scratch/learner/snapshots/final.pb")
teacher_line=$(score teacher --policy "$teacher")
# A stage's environment steps: the tuples its actor played (its last stats line).
steps() { grep -h "event=stats " "$run_dir/$1/actor.log" | tail -1 | sed -nE 's/.* tuples=([0-9]+).*/\1/p'; }
# The 95% Wilson interval of a goal rate on n trials, in percent.
wilson() {
  awk -v p="$1" -v n="$2" 'BEGIN { p /= 100; z = 1.96; d = 1 + z*z/n; c = (p + z*z/(2*n)) / d;
    h = z * sqrt(p*(1-p)/n + z*z/(4*n*n)) / d; printf "%.1f-%.1f", 100*(c-h), 100*(c+h) }'
}
row() {
  local name=$1 line=$2 wall=$3 env_steps=$4
  local trials goal_pct
  trials=$(field trials "$line")
  goal_pct=$(field goal_pct "$line")
  printf '| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n' "$name" "$goal_pct" \
    "$(wilson "$goal_pct" "$trials")" \
    "$(awk -v p="$goal_pct" -v n="$trials" 'BEGIN { printf "%d", p * n / 100 + 0.5 }')" \
    "$(field captured "$line")" "$(field out_of_bounds "$line")" "$(field out_of_time "$line")" \
    "$(field mean_goal_steps "$line")" "$wall" "$env_steps"
}
{
  echo "# mimic improvement run $(basename "$run_dir")"
  echo
  echo "Task $task, teacher $teacher, seed $seed; a $network $hidden mimic (kick direction bins"
  echo "$kick_direction_bins, power bins $kick_power_bins, $kick_direction_frame frame, $directions directions,"
  echo "weight average $average_decay), behaviour cloning on $bc_tuples tuples"
  echo "($bc_epochs epochs), $dagger_rounds DAgger rounds of $round_tuples tuples ($round_epochs epochs each),"
  echo "then $updates PA-DDPG updates from the last mimic ($reward reward, critic $critic_hidden,"
  echo "actor lr $actor_lr, BC weight $bc_weight decaying over $bc_decay_updates updates, Q weight $q_weight). Every row on"
  echo "the same $eval_trials held-out trials (mimic-evaluator --once --seed $eval_seed); the interval is"
  echo "the goal rate's 95% Wilson interval on them; environment steps are the tuples the stage's actor played."
  if (( from_scratch )); then
    echo "From scratch: $scratch_updates PA-DDPG updates from a fresh $network $hidden network (seed $seed),"
    echo "BC weight 0, Q weight 1, no teacher-played trials, exploration \`$scratch_explore\`;"
    echo "otherwise as the improvement."
  fi
  if [[ -n "$improve_explore" ]]; then
    echo "The improvement actor's exploration: \`$improve_explore\`."
  fi
  if [[ -n "$dagger_actor_args" ]]; then
    echo "The DAgger actor's further flags: \`$dagger_actor_args\`."
  fi
  if (( ${#learner_args[@]} )); then
    echo "The improvement learner's further flags: \`${learner_args[*]}\`."
  fi
  echo
  echo "| policy | goal % | 95% interval | goals | captured | out of bounds | out of time | steps per goal | stage wall time (s) | environment steps |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  row "BC mimic" "$bc_line" "$(secs bc)" "$(steps bc)"
  if (( dagger_rounds > 0 )); then
    row "DAgger mimic ($dagger_rounds rounds)" "$dagger_line" "$(secs dagger)" "$(steps dagger)"
  else
    echo "| DAgger mimic | not run (--dagger-rounds 0) | | | | | | | | |"
  fi
  # With --q-weight 0 the critic does not move the policy: the row is the BC term's alone.
  improved_name="improved (PA-DDPG)"
  awk -v w="$q_weight" 'BEGIN { exit !(w == 0) }' && improved_name="BC term alone (Q weight 0)"
  row "$improved_name" "$improved_line" "$(secs improve)" "$(steps improve)"
  (( from_scratch )) && row "from scratch (PA-DDPG, no mimic)" "$scratch_line" "$(secs scratch)" "$(steps scratch)"
  row "teacher ($teacher)" "$teacher_line" "-" "-"
  echo
  echo "Learning curve: every snapshot the evaluator daemons scored, in order (stage, version,"
  echo "goal %, steps per goal, and what it played: mean dash and kick power, kicks per trial);"
  echo "evaluator/learning_curve.svg in each stage's folder draws it."
  echo
  echo "| stage | version | goal % | steps per goal | dash power | kick power | kicks per trial |"
  echo "|---|---|---|---|---|---|---|"
  stages=(bc)
  (( dagger_rounds > 0 )) && stages+=(dagger)
  stages+=(improve)
  (( from_scratch )) && stages+=(scratch)
  for stage in "${stages[@]}"; do
    grep -h "event=eval " "$run_dir/$stage/evaluator.log" | while read -r l; do
      echo "| $stage | $(field version "$l") | $(field goal_pct "$l") | $(field mean_goal_steps "$l") |" \
        "$(field dash_power "$l") | $(field kick_power "$l") | $(field kicks_per_trial "$l") |"
    done
  done
  echo
  echo "The critic against the returns, per stats interval of the improvement learner: Q of the"
  echo "actions played and the discounted Monte Carlo return over the replay's latest transitions"
  echo "(bias = Q - return), and the critic's mean dQ/dx at the actor's action on the dash and kick"
  echo "power inputs (negative: it asks for softer)."
  echo
  echo "| updates | BC weight | Q (played) | return | bias | dQ/d dash power | dQ/d kick power |"
  echo "|---|---|---|---|---|---|---|"
  grep -h "event=improve " "$run_dir/improve/learner.log" | while read -r l; do
    echo "| $(field updates "$l") | $(field bc_weight "$l") | $(field fresh_q_played "$l") |" \
      "$(field fresh_return "$l") | $(field fresh_bias "$l") | $(field push_dash_power "$l") |" \
      "$(field push_kick_power "$l") |"
  done
  echo
  echo "The improvement learner's last interval: $(grep -h "event=improve " "$run_dir/improve/learner.log" | tail -1 | sed -E 's/.*event=improve //')"
  if (( from_scratch )); then
    echo
    echo "The from-scratch learner's last interval: $(grep -h "event=improve " "$run_dir/scratch/learner.log" | tail -1 | sed -E 's/.*event=improve //')"
  fi
} >"$run_dir/table.md"
echo
cat "$run_dir/table.md"
