// mimic-hfo-npc: an HFO NPC, mimic's keeper (common/policies/keeper.h) as the defense's goalie
// (base_right 1), in a game that mimic-hfo-trainer runs. It plays each trial as the keeper of the
// embedded back end's trial does (a keeper seeded per trial from the seed's evaluation stream,
// common/env/task.h), learns the trials from what the trainer says, and exits 0 on HFO_FINISHED.
//   mimic-hfo-npc --port 6000 --seed 3
// Exit 1 when the server or the trainer failed, 2 for bad flags.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "common/core/command_line.h"
#include "common/core/logging.h"
#include "common/core/signals.h"
#include "common/env/command_layer.h"
#include "common/env/rcss_player_environment.h"
#include "common/env/task.h"
#include "common/policies/factory.h"

using namespace mimic;

int main(int argc, char** argv) {
  CLI::App app{"mimic-hfo-npc: mimic's keeper as the goalie of an HFO game"};
  env::RcssPlayerOptions o;
  o.goalie = true;
  o.trainer_timeout_ms = 0;  // the launcher starts the NPC before the agents: wait as it waits
  uint64_t seed = 1;
  LogOptions log{"hfo-npc", "info", ""};
  app.add_option("--port", o.port, "the server's player port")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  app.add_option("--seed", seed, "the launcher's seed: trial k's keeper is the embedded back end's")
      ->capture_default_str();
  app.add_option("--trainer-timeout", o.trainer_timeout_ms,
                 "ms to wait for the trainer's setup and each trial; 0: forever")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--log-level", log.level, "trace|debug|info|warn|error")->capture_default_str();
  app.add_option("--log-file", log.file, "also append the log to this file");
  app.set_config("--config", "", "TOML/INI file with the same options");
  if (std::optional<int> code = ParseCommandLine(app, argc, argv)) return *code;
  if (Status st = SetupLogging(log); !st.ok()) {
    std::fprintf(stderr, "mimic-hfo-npc: %s\n", st.ToString().c_str());
    return kBadFlagsExit;
  }
  InstallShutdownHandlers();
  auto env = env::RcssPlayerEnvironment::Create(o);
  if (!env.ok()) {
    spdlog::error("event=connect_failed port={} error={}", o.port,
                  LogValue(env.status().ToString()));
    return 1;
  }
  int64_t trials = 0;
  while (!ShutdownRequested()) {
    if (Status st = (*env)->Reset(); !st.ok()) {
      if ((*env)->finished()) break;
      spdlog::error("event=failed trials={} error={}", trials, LogValue(st.ToString()));
      return 1;
    }
    auto keeper = policies::MakeKeeper(
        env::SeedsFor(seed, env::kEvaluationStream, (*env)->trial_id()).keeper);
    keeper->BeginTrial();
    world::TrialStatus status = world::TrialStatus::kInGame;
    while (status == world::TrialStatus::kInGame && !ShutdownRequested()) {
      (*env)->Act(keeper->Act((*env)->State()));
      status = (*env)->Step();
    }
    if (status == world::TrialStatus::kServerDown) {
      if ((*env)->finished()) break;
      spdlog::error("event=failed trials={} error={}", trials,
                    LogValue((*env)->last_error().ToString()));
      return 1;
    }
    ++trials;
  }
  spdlog::info("event=exit trials={} late_statuses={} disagreements={} signal={}", trials,
               (*env)->late_statuses(), (*env)->disagreements(), ShutdownSignal());
  return 0;
}
