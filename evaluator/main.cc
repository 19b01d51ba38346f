// mimic-evaluator: plays a policy on HFO trials and reports how they end.
//   --once: play N trials and print one summary line (issue 3).
// The daemon mode (subscribe to snapshots, evaluate each) comes with the distributed service.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <memory>

#include "common/core/logging.h"
#include "common/env/embedded_environment.h"
#include "common/env/rcss_environment.h"
#include "common/policies/factory.h"
#include "evaluator/evaluation.h"

using namespace mimic;

int main(int argc, char** argv) {
  CLI::App app{"mimic-evaluator: plays a policy on HFO trials and reports how they end"};
  bool once = false;
  std::string policy_name = "deterministic";
  std::string task_name = "empty-goal";
  int trials = 100;
  uint64_t seed = 1;
  std::string server;
  bool deterministic_sim = false;
  std::string log_level = "warn";
  app.add_flag("--once", once, "play --trials trials, print one summary line and exit");
  app.add_option("--policy", policy_name, "deterministic | stochastic | mimic:PATH")->capture_default_str();
  app.add_option("--task", task_name, "empty-goal | keeper")->capture_default_str();
  app.add_option("--trials", trials, "number of trials")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--seed", seed, "seed of placements, simulator noise and stochastic policies")->capture_default_str();
  app.add_option("--server", server, "host:port of mimic-server or rcssserver (default: embedded)");
  app.add_flag("--no-noise", deterministic_sim, "turn all simulator noise off");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error")->capture_default_str();
  app.set_config("--config", "", "TOML/INI file with the same options");
  CLI11_PARSE(app, argc, argv);

  if (Status st = SetupLogging({"evaluator", log_level, ""}); !st.ok()) {
    std::fprintf(stderr, "mimic-evaluator: %s\n", st.ToString().c_str());
    return 2;
  }
  if (!once) {
    std::fprintf(stderr, "mimic-evaluator: only --once is implemented so far (the daemon mode is not)\n");
    return 2;
  }
  auto task = env::ParseTask(task_name);
  if (!task.ok()) {
    std::fprintf(stderr, "mimic-evaluator: --task: %s\n", task.status().message().c_str());
    return 2;
  }
  auto policy = policies::MakePolicy(policy_name, Rng::DeriveSeed(seed, 2));
  if (!policy.ok()) {
    std::fprintf(stderr, "mimic-evaluator: --policy: %s\n", policy.status().message().c_str());
    return 2;
  }
  env::TrialConfig trial;
  trial.seed = seed;
  std::unique_ptr<world::Policy> keeper;
  if (*task == env::Task::kKeeper) {
    keeper = policies::MakeKeeper(Rng::DeriveSeed(seed, 3));
    if (!keeper) {
      std::fprintf(stderr, "mimic-evaluator: the keeper is not implemented yet\n");
      return 2;
    }
  }
  std::unique_ptr<env::Environment> environment;
  if (server.empty()) {
    env::EmbeddedOptions options;
    options.task = *task;
    options.trial = trial;
    options.sim_seed = Rng::DeriveSeed(seed, 1);
    if (deterministic_sim) options.params.DisableNoise();
    environment = std::make_unique<env::EmbeddedEnvironment>(options, keeper.get());
  } else {
    env::RcssOptions options;
    options.task = *task;
    options.trial = trial;
    if (Status st = env::ParseServerAddress(server, &options); !st.ok()) {
      std::fprintf(stderr, "mimic-evaluator: %s\n", st.message().c_str());
      return 2;
    }
    if (deterministic_sim) {
      std::fprintf(stderr, "mimic-evaluator: --no-noise is a server setting with --server (server::player_rand=0 ...)\n");
      return 2;
    }
    auto rcss = env::RcssEnvironment::Create(options, keeper.get());
    if (!rcss.ok()) {
      std::fprintf(stderr, "mimic-evaluator: %s\n", rcss.status().ToString().c_str());
      return 1;
    }
    environment = std::move(*rcss);
  }
  auto summary = evaluator::RunTrials(*environment, **policy, trials);
  if (!summary.ok()) {
    std::fprintf(stderr, "mimic-evaluator: %s\n", summary.status().ToString().c_str());
    return 1;
  }
  std::printf("%s\n", summary->ToLine().c_str());
  return 0;
}
