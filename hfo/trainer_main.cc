// mimic-hfo-trainer: the trainer of an HFO game on a mimic-server (or rcssserver 19) in synch mode,
// as bin/HFO's Trainer: waits for the players, runs --trials trials with HFO's rules and says
// each trial's status to them (hfo/trainer.h). mimic-hfo starts it; it runs alone too:
//   mimic-hfo-trainer --port 6000 --defense-npcs 1 --trials 100 --seed 3
// HFO's progress lines go to stdout, key=value log lines to stderr. Exit 0 when the run ended
// (trials, frames, a player left, SIGINT/SIGTERM), 1 when the server failed, 2 for bad flags.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "common/core/command_line.h"
#include "common/core/logging.h"
#include "common/core/signals.h"
#include "hfo/trainer.h"

using namespace mimic;

int main(int argc, char** argv) {
  CLI::App app{"mimic-hfo-trainer: runs HFO trials through a server's trainer port"};
  launch::TrainerOptions o;
  LogOptions log{"hfo-trainer", "info", ""};
  app.add_option("--port", o.port, "the server's player port (the trainer's is the next)")
      ->check(CLI::Range(1, 65534))
      ->capture_default_str();
  app.add_option("--defense-npcs", o.defense_npcs,
                 "0: the empty goal (1v0); 1: against mimic's keeper (1v1)")
      ->check(CLI::Range(0, 1))
      ->capture_default_str();
  app.add_option("--trials", o.trials, "trials to run; negative: unlimited")->capture_default_str();
  app.add_option("--frames", o.frames, "frames of play to run; negative: unlimited")
      ->capture_default_str();
  app.add_option("--frames-per-trial", o.trial.max_trial_time,
                 "a trial's most frames; negative: unlimited")
      ->capture_default_str();
  app.add_option("--untouched-time", o.trial.max_untouched_time,
                 "end a trial when nobody touched the ball this long; negative: unlimited")
      ->capture_default_str();
  app.add_option(
         "--offense-on-ball", o.trial.offense_on_ball,
         "k >= 1: the k-th offense player starts on the ball (beyond the roster: a random one)")
      ->capture_default_str();
  app.add_option("--ball-x-min", o.trial.min_ball_x,
                 "ball placement, fraction of the half length [0, 1]")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--ball-x-max", o.trial.max_ball_x, "[0, 1]")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--ball-y-min", o.trial.min_ball_y, "fraction of the half width [-1, 1]")
      ->check(CLI::Range(-1.0, 1.0))
      ->capture_default_str();
  app.add_option("--ball-y-max", o.trial.max_ball_y, "[-1, 1]")
      ->check(CLI::Range(-1.0, 1.0))
      ->capture_default_str();
  app.add_option("--seed", o.seed,
                 "trial k is placed as trial k of the embedded back end with this seed")
      ->capture_default_str();
  app.add_option("--wait-timeout", o.wait_timeout_s, "seconds to wait for the players; 0: forever")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--log-level", log.level, "trace|debug|info|warn|error")->capture_default_str();
  app.add_option("--log-file", log.file, "also append the log to this file");
  app.set_config("--config", "", "TOML/INI file with the same options");
  if (std::optional<int> code = ParseCommandLine(app, argc, argv)) return *code;
  if (Status st = SetupLogging(log); !st.ok()) {
    std::fprintf(stderr, "mimic-hfo-trainer: %s\n", st.ToString().c_str());
    return kBadFlagsExit;
  }
  InstallShutdownHandlers();
  auto trainer = launch::Trainer::Connect(o);
  if (!trainer.ok()) {
    spdlog::error("event=connect_failed port={} error={}", o.port + 1,
                  LogValue(trainer.status().ToString()));
    return 1;
  }
  const Status st = (*trainer)->Run(ShutdownRequested, stdout);
  (*trainer)->PrintStats(stdout);
  if (!st.ok()) {
    spdlog::error("event=failed error={}", LogValue(st.ToString()));
    return 1;
  }
  spdlog::info("event=exit reason={} signal={}", (*trainer)->end_reason(), ShutdownSignal());
  return 0;
}
