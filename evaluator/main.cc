// mimic-evaluator: plays a policy on HFO trials and reports how they end.
//   --once: play N trials of --policy and print one summary line (issue 3).
//   otherwise a daemon: evaluate every snapshot the learner publishes (evaluator/daemon.h,
//   docs/SERVICE.md).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <memory>

#include "common/core/command_line.h"
#include "common/core/logging.h"
#include "common/core/signals.h"
#include "common/env/task.h"
#include "common/env/task_environment.h"
#include "common/storage/atomic_file.h"
#include "common/transport/curve.h"
#include "evaluator/daemon.h"
#include "evaluator/evaluation.h"
#include "evaluator/svg.h"

using namespace mimic;

namespace {

// What --once draws: the first `trials` trials into `path` (nothing when path is empty).
struct OnceDrawing {
  std::string path, title;
  int trials = 5;
};

int RunOnce(const env::TaskOptions& task, const std::string& policy_name, int trials,
            const OnceDrawing& drawing) {
  auto policy = evaluator::EvaluationPolicy(policy_name, task);
  if (!policy.ok()) {
    std::fprintf(stderr, "mimic-evaluator: --policy (--task %s): %s\n",
                 std::string(env::TaskName(task.task)).c_str(), policy.status().message().c_str());
    return 2;
  }
  if (Status st = env::CheckTaskOptions(task); !st.ok()) {
    std::fprintf(stderr, "mimic-evaluator: %s\n", st.message().c_str());
    return 2;
  }
  auto environment = env::TaskEnvironment::Create(task);
  if (!environment.ok()) {
    std::fprintf(stderr, "mimic-evaluator: %s\n", environment.status().ToString().c_str());
    return 1;
  }
  evaluator::PathRecorder drawn(drawing.path.empty() ? 0 : drawing.trials);
  // On a terminal, a progress line on stderr, rewritten in place about five times a second; in
  // a log or a pipe, nothing (the summary line on stdout is what scripts read).
  const bool progress = isatty(STDERR_FILENO) == 1;
  auto next_progress = std::chrono::steady_clock::now();
  int done = 0, goals = 0;
  const auto show = [&](bool last) {
    std::fprintf(stderr, "\r%d/%d trials  goals %.1f%%%s", done, trials,
                 done > 0 ? 100.0 * goals / done : 0.0, last ? "\n" : "");
    std::fflush(stderr);
  };
  auto summary = evaluator::RunTrials(
      **environment, **policy, trials,
      [&](const world::WorldState& s, const world::Action&) { drawn.OnStep(s); },
      [&](const world::WorldState& s, const evaluator::TrialRecord& r) {
        drawn.OnEnd(s, r.status, r.steps);
        ++done;
        if (r.status == world::TrialStatus::kGoal) ++goals;
        if (progress && std::chrono::steady_clock::now() >= next_progress) {
          show(false);
          next_progress = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
        }
      });
  if (progress) show(true);
  if (!summary.ok()) {
    std::fprintf(stderr, "mimic-evaluator: %s\n", summary.status().ToString().c_str());
    return 1;
  }
  if (!(*environment)->recording_error().ok()) {
    std::fprintf(stderr, "mimic-evaluator: %s (the trials went on unrecorded)\n",
                 (*environment)->recording_error().message().c_str());
  }
  if (!drawing.path.empty()) {
    const std::string title = drawing.title.empty() ? policy_name : drawing.title;
    if (Status st = storage::ReplaceFileAtomically(drawing.path,
                                                   evaluator::TrialsSvg(drawn.paths(), title));
        !st.ok()) {
      std::fprintf(stderr, "mimic-evaluator: --svg: %s\n", st.message().c_str());
      return 1;
    }
  }
  std::printf("%s %s %s\n", summary->ToLine().c_str(), summary->ActionMixLine().c_str(),
              summary->PlayLine().c_str());
  return 0;
}

int RunDaemon(evaluator::DaemonOptions options) {
  options.wake_on_shutdown = true;
  InstallShutdownHandlers();
  transport::Context context;
  auto daemon = evaluator::Daemon::Create(context, std::move(options));
  if (!daemon.ok()) {
    spdlog::error("event=bad_flag reason={}", LogValue(daemon.status().ToString()));
    return 2;
  }
  const Status st = (*daemon)->Run(ShutdownRequested);
  const evaluator::DaemonCounters& c = (*daemon)->counters();
  spdlog::info("event=exit status={} evaluated={} received={} superseded={} garbage={} "
               "bad_snapshots={} reports_sent={} reports_dropped={}",
               st.ok() ? "ok" : "failed", c.evaluated, c.received, c.superseded, c.garbage,
               c.bad_snapshots, c.reports_sent, c.reports_dropped);
  if (!st.ok()) spdlog::error("event=failed reason={}", LogValue(st.ToString()));
  return st.ok() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mimic-evaluator: plays a policy on HFO trials and reports how they end"};
  bool once = false;
  std::string policy_name = "deterministic";
  std::string task_name = "empty-goal";
  int trials = 100;
  env::TaskOptions task;  // stream: the evaluations' (env/task.h)
  evaluator::DaemonOptions daemon;
  LogOptions log{"evaluator", "", ""};
  OnceDrawing drawing;
  std::string curve_key, learner_key;
  std::string metrics_address;
  app.add_flag("--once", once, "play --trials trials, print one summary line and exit");
  app.add_option("--policy", policy_name,
                 "--once: deterministic | stochastic | stochastic-decisive | helios | mimic:PATH | "
                 "mimic-bf16:PATH | mimic-int8:PATH | kick-oracle:PATH (the mimic with the "
                 "stochastic teacher's kick parameters, a diagnostic; kick-oracle-shots:PATH and "
                 "kick-oracle-touches:PATH only on its full-power or its softer kicks, "
                 "kick-oracle-shot-power:PATH and kick-oracle-shot-direction:PATH one parameter of "
                 "its shots)")
      ->capture_default_str();
  app.add_option("--svg", drawing.path, "--once: draw the first --draw-trials trials in this SVG");
  app.add_option("--title", drawing.title, "--once: the SVG's title (default: the policy)");
  app.add_option("--task", task_name, "empty-goal | keeper")->capture_default_str();
  app.add_option("--trials", trials, "number of trials (per snapshot in the daemon)")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--seed", task.seed, "seed of placements, simulator noise and stochastic policies")
      ->capture_default_str();
  app.add_option("--server", task.server,
                 "host:port of mimic-server or rcssserver (default: embedded)");
  app.add_flag("--no-noise", task.no_noise, "turn all simulator noise off");
  app.add_flag("--no-fullstate", task.no_fullstate,
               "the agents observe from see and sense_body through a world model, as HFO's "
               "agents do by default (embedded: the visual sensor in-process)");
  app.add_option("--snapshots", daemon.snapshots, "daemon: SUB endpoint of the learner's snapshots")->capture_default_str();
  app.add_option("--reports", daemon.reports, "daemon: PUSH endpoint for EvalReports (empty: off)")->capture_default_str();
  app.add_option("--out", daemon.out_dir, "daemon: folder of evaluations.jsonl, learning_curve.svg, trials.svg")->capture_default_str();
  app.add_flag("--exit-on-final", daemon.exit_on_final, "daemon: exit 0 after evaluating a snapshot marked final");
  app.add_option("--draw-trials", daemon.drawn_trials,
                 "trials drawn: of each snapshot in trials.svg (daemon), in --svg (--once)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--evaluator-id", daemon.evaluator_id, "daemon: id in EvalReports (default: host:pid)");
  app.add_option(
      "--record-games", task.record_games,
      "write every trial as an rcssserver game log (.rcg) in this folder, for "
      "rcssmonitor / soccerwindow2 / rcsslogplayer (daemon: one subfolder per snapshot)");
  app.add_option("--teacher", daemon.teacher,
                 "daemon: play this policy (a --policy name) once on the same trials and draw its "
                 "goal rate on the learning curve");
  double paper_goal_pct = -1;
  app.add_option("--paper-goal-pct", paper_goal_pct,
                 "daemon: the paper's goal % for this setting, marked on the learning curve")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--curve-key", curve_key,
                 "daemon, CURVE: this evaluator's secret key file (mimic-keygen)");
  app.add_option("--learner-key", learner_key, "daemon, CURVE: the learner's public key file");
  app.add_option("--metrics", metrics_address,
                 "daemon: serve Prometheus metrics on HOST:PORT at /metrics (e.g. "
                 "127.0.0.1:9103; default: off)");
  app.add_option("--log-level", log.level, "trace|debug|info|warn|error (default: warn with --once, else info)");
  app.add_option("--log-file", log.file, "also append the log to this file");
  app.set_config("--config", "", "TOML/INI file with the same options");
  if (std::optional<int> code = ParseCommandLine(app, argc, argv)) return *code;

  if (log.level.empty()) log.level = once ? "warn" : "info";
  if (Status st = SetupLogging(log); !st.ok()) {
    std::fprintf(stderr, "mimic-evaluator: %s\n", st.ToString().c_str());
    return 2;
  }
  auto parsed_task = env::ParseTask(task_name);
  if (!parsed_task.ok()) {
    std::fprintf(stderr, "mimic-evaluator: --task: %s\n", parsed_task.status().message().c_str());
    return 2;
  }
  task.task = *parsed_task;
  drawing.trials = daemon.drawn_trials;
  if (once) return RunOnce(task, policy_name, trials, drawing);
  auto curve = transport::CurveClientOptions(curve_key, learner_key);
  if (!curve.ok()) {
    std::fprintf(stderr, "mimic-evaluator: --curve-key/--learner-key: %s\n",
                 curve.status().message().c_str());
    return 2;
  }
  daemon.curve = *curve;
  daemon.environment = task;
  daemon.trials = trials;
  if (paper_goal_pct >= 0) daemon.paper_goal_pct = paper_goal_pct;
  if (!daemon.teacher.empty()) {
    // A name that is no policy is a bad flag: say so now, not after the first snapshot.
    auto probe = evaluator::EvaluationPolicy(daemon.teacher, task);
    if (!probe.ok()) {
      std::fprintf(stderr, "mimic-evaluator: --teacher: %s\n", probe.status().message().c_str());
      return 2;
    }
  }
  std::unique_ptr<metrics::Server> metrics_server;
  if (Status st = metrics::ServeIfAsked(metrics_address, &daemon.metrics, &metrics_server);
      !st.ok()) {
    if (st.code() == Status::Code::kInvalidArgument) {  // a malformed address: a bad flag
      std::fprintf(stderr, "mimic-evaluator: %s\n", st.message().c_str());
      return 2;
    }
    spdlog::error("event=metrics_failed error={}", LogValue(st.message()));
    return 1;
  }
  return RunDaemon(std::move(daemon));
}
