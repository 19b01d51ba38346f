#!/usr/bin/env bash
# Every experiment of the paper (Hausknecht, Chen & Stone), through the real daemons, under two
# training protocols, over several seeds: Tables 1-3 and Figure 5, written to a run folder as
# Markdown, CSV and SVG (deploy/reproduce_tables.py).
#
#   1. Datasets: for each seed, one actor plays 15,000 trials of each teacher the tables need
#      (the helios teacher on the empty goal and against the keeper, the deterministic teacher on
#      the empty goal) into a learner that only stores them (run-local.sh --collect-only).
#   2. Rows: every network is trained on its seed's dataset by a learner, with an evaluator
#      daemon scoring its snapshots (run-local.sh --dataset), once per protocol:
#        paper  raw weights, fixed learning rate, 30 epochs, minibatches in file order, the last
#               10% of the file held out, the last epoch's network scored;
#        mimic  mimic's defaults: weight average, learning rate x0.1 every 5 epochs, 8 epochs,
#               shuffled minibatches, blocks held out across the file, the snapshot the evaluator
#               scored best scored again on other trials.
#      Each row's score is over --final-trials trials, the teacher's on the same trials beside it.
#   3. Teachers alone on the keeper task (Table 3), Figure 5's panels, then the tables.
#
# Rows run --jobs at a time (each learner with --threads 1, so two jobs use the two cores); a
# rerun with the same --run-dir skips every dataset and row already done.
#
# Usage: deploy/reproduce.sh [options]     (deploy/reproduce.sh --help lists them)
set -euo pipefail
source "$(dirname "$0")/lib.sh"
cd "$mimic_root"

quick=0 seeds=3 protocols="paper,mimic" tables="1,2,3" jobs=2 base_port=5600 run_dir=""
build_dir="${BUILD_DIR:-build}" build=1 sto=helios
trials="" paper_epochs="" mimic_epochs="" final_trials="" eval_trials="" sep=1

usage() {
  cat <<EOF
Usage: deploy/reproduce.sh [options]
  --quick                 a small version of everything (200 trials per dataset, 2 seeds,
                          1 epoch, 40 final trials): minutes, not hours; what the test runs
  --seeds N               seeds 1..N of every learned row (default $seeds, --quick 2)
  --protocols LIST        paper,mimic or one of them (default $protocols)
  --tables LIST           which of 1,2,3 to run (default $tables; Figure 5 comes with them)
  --no-sep                leave the separated network's rows out (the slowest by far)
  --sto-teacher NAME      the stochastic teacher (STO): helios or stochastic (default $sto)
  --trials N              trials per dataset (default 15000, --quick 200)
  --paper-epochs N        epochs of the paper protocol (default 30, --quick 1)
  --mimic-epochs N        epochs of the mimic protocol (default 8, --quick 1)
  --final-trials N        trials each row is scored on (default 1000, --quick 40)
  --eval-trials N         trials per snapshot in each row's evaluator daemon (default 50, --quick 10)
  --jobs N                rows trained at once (default $jobs)
  --base-port P           job j uses ports P+3j .. P+3j+2 on 127.0.0.1 (default $base_port)
  --run-dir DIR           run folder (default runs/reproduce-<date>-<time>); reused: continues
  --build-dir DIR         build folder (default $build_dir)
  --no-build              use the binaries already built
EOF
}

die() { echo "reproduce: $*" >&2; exit 2; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) quick=1; shift ;;
    --seeds) seeds="$2"; seeds_set=1; shift 2 ;;
    --protocols) protocols="$2"; shift 2 ;;
    --tables) tables="$2"; shift 2 ;;
    --no-sep) sep=0; shift ;;
    --sto-teacher) sto="$2"; shift 2 ;;
    --trials) trials="$2"; shift 2 ;;
    --paper-epochs) paper_epochs="$2"; shift 2 ;;
    --mimic-epochs) mimic_epochs="$2"; shift 2 ;;
    --final-trials) final_trials="$2"; shift 2 ;;
    --eval-trials) eval_trials="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --base-port) base_port="$2"; shift 2 ;;
    --run-dir) run_dir="$2"; shift 2 ;;
    --build-dir) build_dir="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "reproduce: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
if (( quick )); then
  [[ -n "${seeds_set:-}" ]] || seeds=2
  : "${trials:=200}" "${paper_epochs:=1}" "${mimic_epochs:=1}" "${final_trials:=40}" "${eval_trials:=10}"
else
  : "${trials:=15000}" "${paper_epochs:=30}" "${mimic_epochs:=8}" "${final_trials:=1000}" "${eval_trials:=50}"
fi
for n in seeds jobs base_port trials paper_epochs mimic_epochs final_trials eval_trials; do
  [[ "${!n}" =~ ^[0-9]+$ ]] || die "--${n//_/-} must be a whole number, not '${!n}'"
done
(( seeds >= 1 && jobs >= 1 && trials >= 1 && paper_epochs >= 1 && mimic_epochs >= 1 && final_trials >= 1 && eval_trials >= 1 )) ||
  die "--seeds, --jobs, --trials, --*-epochs and --*-trials must be at least 1"
(( base_port + 3 * jobs < 65536 )) || die "--base-port $base_port leaves no room for $jobs jobs"
case "$sto" in helios|stochastic) ;; *) die "--sto-teacher must be helios or stochastic, not '$sto'" ;; esac
IFS=, read -r -a protocol_list <<<"$protocols"
for p in "${protocol_list[@]}"; do [[ "$p" == paper || "$p" == mimic ]] || die "--protocols: '$p' is not paper or mimic"; done
IFS=, read -r -a table_list <<<"$tables"
for t in "${table_list[@]}"; do [[ "$t" =~ ^[123]$ ]] || die "--tables: '$t' is not 1, 2 or 3"; done
want_table() { [[ ",$tables," == *",$1,"* ]]; }

mimic_install_packages deploy/debian-packages.txt
if (( build )); then
  echo "reproduce: building (Release) in $build_dir ..."
  mimic_build_daemons "$build_dir" >/dev/null
fi
build_dir="$(cd "$build_dir" && pwd)"
evaluator_bin="$build_dir/evaluator/mimic-evaluator"
[[ -x "$evaluator_bin" ]] || { echo "reproduce: $evaluator_bin is missing; build first (or drop --no-build)" >&2; exit 1; }

run_dir="${run_dir:-runs/reproduce-$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$run_dir"/{datasets,rows,teachers,panels}
run_dir="$(cd "$run_dir" && pwd)"
log="$run_dir/reproduce.log"
say() { echo "reproduce: $*" | tee -a "$log"; }
say "run folder $run_dir; $(date -u +%Y-%m-%dT%H:%M:%SZ); CPU $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) cores"
cat >"$run_dir/config.json" <<EOF
{"quick": $quick, "seeds": $seeds, "protocols": "$protocols", "tables": "$tables", "sep": $sep,
 "sto_teacher": "$sto", "trials": $trials, "paper_epochs": $paper_epochs,
 "mimic_epochs": $mimic_epochs, "final_trials": $final_trials, "eval_trials": $eval_trials,
 "jobs": $jobs, "commit": "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"}
EOF

# ---- the job pool: at most $jobs commands at once, each with its own three ports ----
# Each job is a session of its own (setsid), so stopping one stops its daemons too.
declare -A slot_pid=()
failures=0
reap() {  # slot: collect a finished job's status
  [[ -n "${slot_pid[$1]:-}" ]] || return 0
  wait "${slot_pid[$1]}" || failures=$((failures + 1))
  slot_pid[$1]=""
}
# run_job NAME OUT AFTER CMD...: runs CMD --base-port P in a free slot (waiting for one), its
# output to OUT; on success runs the shell snippet AFTER and logs the job done.
run_job() {
  local name="$1" out="$2" after="$3" s; shift 3
  while :; do
    for ((s = 0; s < jobs; ++s)); do
      if [[ -n "${slot_pid[$s]:-}" ]] && kill -0 "${slot_pid[$s]}" 2>/dev/null; then continue; fi
      reap "$s"
      setsid bash -c '"${@:5}" --base-port "$3" || { echo "reproduce: FAILED $1, see $4" >>"$2"; exit 1; }
                      '"$after"'
                      echo "reproduce: done $1" >>"$2"' _ "$name" "$log" $((base_port + 3 * s)) "$out" "$@" \
        >"$out" 2>&1 &
      slot_pid[$s]=$!
      return 0
    done
    sleep 1
  done
}
wait_all() { local s; for ((s = 0; s < jobs; ++s)); do reap "$s"; done; }
stop_all() {
  local s
  for ((s = 0; s < jobs; ++s)); do
    [[ -n "${slot_pid[$s]:-}" ]] && kill -TERM -- "-${slot_pid[$s]}" 2>/dev/null || true
  done
  wait 2>/dev/null || true
}
trap 'say "interrupted; stopping the jobs (rerun with --run-dir $run_dir to continue)"; stop_all; exit 130' INT TERM

local_run=(deploy/run-local.sh --no-build --build-dir "$build_dir" --threads 1 --timeout-min 100000)
task_of() { [[ "$1" == Y ]] && echo keeper || echo empty-goal; }
teacher_of() { [[ "$1" == DET ]] && echo deterministic || echo "$sto"; }

# ---- 1. datasets ----
# The (teacher, goalie) pairs the chosen tables train on.
pairs=()
if want_table 1 || want_table 2; then pairs+=("STO N"); fi
if want_table 2; then pairs+=("DET N"); fi
if want_table 2 || want_table 3; then pairs+=("STO Y"); fi
start_s=$SECONDS
for ((seed = 1; seed <= seeds; ++seed)); do
  for pair in "${pairs[@]}"; do
    read -r teach goalie <<<"$pair"
    d="$run_dir/datasets/$teach-$goalie-s$seed"
    [[ -f "$d/done" ]] && continue
    rm -rf "$d"
    run_job "dataset $teach-$goalie-s$seed" "$run_dir/datasets/$teach-$goalie-s$seed.out" \
      "touch '$d/done'" "${local_run[@]}" --collect-only --actors 1 \
      --trials "$trials" --task "$(task_of "$goalie")" --teacher "$(teacher_of "$teach")" \
      --seed "$seed" --run-dir "$d"
  done
done
wait_all
(( failures == 0 )) || { say "$failures dataset(s) failed"; exit 1; }
say "datasets ready after $((SECONDS - start_s)) s"

# ---- 2. rows ----
# "table-keys arch teacher goalie hidden", cheapest first within a seed so that every table
# fills early; the separated network (7 towers) last.
rows=()
want_table 1 && for h in 256 256,32 256,100,32 500,256,100,32; do rows+=("UNI STO N $h"); done
if want_table 1 || want_table 2; then rows+=("UNI STO N 1000,512,200,64"); fi
want_table 2 && rows+=("UNI DET N 1000,512,200,64")
if want_table 2 || want_table 3; then rows+=("UNI STO Y 1000,512,200,64"); fi
if (( sep )); then
  want_table 2 && rows+=("SEP DET N 1000,512,200,64" "SEP STO N 1000,512,200,64")
  if want_table 2 || want_table 3; then rows+=("SEP STO Y 1000,512,200,64"); fi
fi
row_name() { echo "$1-$2-$3-$4-${5//,/-}-s$6"; }   # protocol arch teacher goalie hidden seed
schedule_row() {  # protocol seed arch teacher goalie hidden
  local protocol="$1" seed="$2" arch="$3" teach="$4" goalie="$5" hidden="$6" name d epochs draw
  name=$(row_name "$protocol" "$arch" "$teach" "$goalie" "$hidden" "$seed")
  d="$run_dir/rows/$name"
  [[ -f "$d/row.json" ]] && return 0
  rm -rf "$d"
  epochs=$([[ "$protocol" == paper ]] && echo "$paper_epochs" || echo "$mimic_epochs")
  draw=()
  (( seed == 1 )) && draw=(--draw "$run_dir/panels/$name.svg")
  # The learner's copy of the dataset goes once the row is done (the seed's dataset stays).
  run_job "row $name" "$run_dir/rows/$name.out" "rm -f '$d/learner/dataset.log'" \
    "${local_run[@]}" --dataset "$run_dir/datasets/$teach-$goalie-s$seed/learner/dataset.log" \
    --protocol "$protocol" --epochs "$epochs" --task "$(task_of "$goalie")" \
    --teacher "$(teacher_of "$teach")" --network "$([[ $arch == UNI ]] && echo unified || echo separated)" \
    --hidden "$hidden" --seed "$seed" --eval-trials "$eval_trials" --final-trials "$final_trials" \
    --run-dir "$d" "${draw[@]}"
}
start_s=$SECONDS
# The unified rows first, the mimic protocol (8 epochs) before the paper's (30), seed after
# seed; then the separated ones in the same order.
for which in UNI SEP; do
  for protocol in mimic paper; do
    [[ ",$protocols," == *",$protocol,"* ]] || continue
    for ((seed = 1; seed <= seeds; ++seed)); do
      for row in "${rows[@]}"; do
        read -r arch teach goalie hidden <<<"$row"
        [[ "$arch" == "$which" ]] && schedule_row "$protocol" "$seed" "$arch" "$teach" "$goalie" "$hidden"
      done
    done
  done
done
wait_all
rows_s=$((SECONDS - start_s))
say "rows trained and scored in $rows_s s ($failures failed)"

# ---- 3. the teachers alone (Table 3 and Figure 5), on the rows' evaluation trials ----
for ((seed = 1; seed <= seeds; ++seed)); do
  for teacher in "$sto" deterministic; do
    for task in empty-goal keeper; do
      f="$run_dir/teachers/$task-$teacher-s$seed.txt"
      [[ -s "$f" ]] && continue
      draw=()
      (( seed == 1 )) && draw=(--svg "$run_dir/panels/teacher-$task-$teacher.svg" --draw-trials 3
                               --title "$teacher teacher, $task")
      "$evaluator_bin" --once --policy "$teacher" --task "$task" --trials "$final_trials" \
        --seed $((seed + 2000)) "${draw[@]}" | tail -n 1 >"$f.tmp" && mv "$f.tmp" "$f"
    done
  done
done

python3 deploy/reproduce_tables.py "$run_dir"
# The epochs of the main network under both protocols (seed 1): held-out losses, the goal rate of
# each epoch's last snapshot, the drift of the weights (bench/learner/epoch_curves.py).
curves=()
for protocol in paper mimic; do
  d="$run_dir/rows/$(row_name "$protocol" UNI STO N 1000,512,200,64 1)"
  [[ -f "$d/row.json" ]] && curves+=("$protocol=$d")
done
if (( ${#curves[@]} )); then
  python3 bench/learner/epoch_curves.py --svg "$run_dir/curves.svg" "${curves[@]}" >"$run_dir/curves.md"
fi
say "tables in $run_dir/tables.md (and table1.csv, table2.csv, table3.csv, figure5-*.svg, curves.md, curves.svg); wall time of this invocation $SECONDS s"
(( failures == 0 )) || { say "$failures job(s) failed; their rows are missing from the tables"; exit 1; }
