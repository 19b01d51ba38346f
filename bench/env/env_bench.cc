// Embedded HFO trials per second (issue 3, item 8): the simulator, the trial rules, a policy and
// the HFO feature extraction every step, on one thread, as an actor runs them.
//
//   mimic-env-bench [--seconds 3] [--repeats 3] [--seed 1] [--cases a,b,...] [--server host:port]
//
// Cases (each a task and an attacker; the keeper task adds the keeper, also a policy):
//   stochastic        empty goal, stochastic teacher               (the target: >= 200,000 steps/s)
//   stochastic-bare   the same without feature extraction (what the features cost)
//   deterministic     empty goal, deterministic teacher
//   keeper            keeper task, stochastic teacher, 66 features (the keeper is one more policy)
//   mimic             empty goal, mimic policy with the paper's network (58-1000-512-200-64-10),
//                     random weights: the inference cost per step
//   mimic-keeper      keeper task, mimic policy with the paper's network on 66 features
//   mimic-bf16, mimic-bf16-keeper   the same with the weights in bfloat16 (net::Bf16InferenceNet),
//                     what a DAgger actor acts with
//   mimic-int8, mimic-int8-keeper   hidden layers in 8-bit integers (Int8InferenceNet)
// With --server, the stochastic case is also played against that server over UDP (mimic-server or
// rcssserver in synch mode), the peer an actor would otherwise use.
//
// A step is one agent action (one Environment::Step); the time includes resets and their dead
// cycles. Each repeat runs --seconds after a warm-up; the figure is the median repeat (and best).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "bench/load_average.h"
#include "common/core/rng.h"
#include "common/env/embedded_environment.h"
#include "common/env/rcss_environment.h"
#include "common/features/feature_extractor.h"
#include "common/net/snapshot.h"
#include "common/policies/factory.h"
#include "common/policies/mimic_policy.h"
#include "proto/mimic.pb.h"

namespace mimic {
namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

using bench::LoadAverage;

struct Case {
  std::string name;
  env::Task task;
  std::string policy;  // "deterministic" | "stochastic" | "mimic" | "mimic-bf16" | "mimic-int8"
  bool features = true;
};

// The paper's unified network (Gaussian weights, std 0.01) on the task's features.
Result<std::unique_ptr<world::Policy>> PaperMimicPolicy(env::Task task, uint64_t seed,
                                                        policies::MimicPrecision precision) {
  const int opponents = task == env::Task::kKeeper ? 1 : 0;
  net::NetworkSpec spec = net::NetworkSpec::Unified(58 + 8 * opponents, {1000, 512, 200, 64});
  spec.feature_profile = proto::FEATURE_PROFILE_PAPER;
  spec.num_opponents = opponents;
  Result<net::Network> net = net::Network::Create(spec);
  if (!net.ok()) return net.status();
  Rng rng(seed);
  net->InitGaussian(0.01f, rng);
  proto::WeightSnapshot snapshot;
  net::WriteSnapshot(*net, {}, &snapshot);
  auto policy = policies::MakeMimicPolicy(snapshot, precision);
  if (!policy.ok()) return policy.status();
  return std::unique_ptr<world::Policy>(std::move(*policy));
}

struct Totals {
  int64_t steps = 0;
  int64_t trials = 0;
  int64_t goals = 0;
  double seconds = 0.0;
  float checksum = 0.0f;  // keeps the features alive
};

// Plays whole trials until `seconds` have passed, extracting the features every step.
Result<Totals> Play(env::Environment& environment, world::Policy& policy,
                    const features::FeatureExtractor* extractor, std::vector<float>& features,
                    double seconds) {
  Totals t;
  const double start = Now();
  do {
    if (Status st = environment.Reset(); !st.ok()) return st;
    policy.BeginTrial();
    world::TrialStatus status = world::TrialStatus::kInGame;
    while (status == world::TrialStatus::kInGame) {
      if (extractor != nullptr) {
        extractor->Extract(environment.State(), features.data());
        t.checksum += features[features::kBallProximity];
      }
      environment.Act(policy.Act(environment.State()));
      status = environment.Step();
      ++t.steps;
    }
    if (status == world::TrialStatus::kServerDown) return environment.last_error();
    ++t.trials;
    t.goals += status == world::TrialStatus::kGoal;
  } while (Now() - start < seconds);
  t.seconds = Now() - start;
  return t;
}

struct Figure {
  double median = 0.0;
  double best = 0.0;
  Totals all;
};

Result<Figure> RunCase(const Case& c, const std::string& server, uint64_t seed, double seconds,
                       int repeats) {
  std::unique_ptr<world::Policy> keeper;
  if (c.task == env::Task::kKeeper) keeper = policies::MakeKeeper(Rng::DeriveSeed(seed, 3));
  // "mimic" or "mimic-<precision>".
  std::optional<policies::MimicPrecision> precision;
  if (c.policy == "mimic") precision = policies::MimicPrecision::kExact;
  if (c.policy.starts_with("mimic-"))
    precision = policies::MimicPrecisionFromName(std::string_view(c.policy).substr(6));
  auto policy = precision ? PaperMimicPolicy(c.task, Rng::DeriveSeed(seed, 4), *precision)
                          : policies::MakePolicy(c.policy, Rng::DeriveSeed(seed, 2));
  if (!policy.ok()) return policy.status();

  env::TrialConfig trial;
  trial.seed = seed;
  std::unique_ptr<env::Environment> environment;
  if (server.empty()) {
    env::EmbeddedOptions options;
    options.task = c.task;
    options.trial = trial;
    options.sim_seed = Rng::DeriveSeed(seed, 1);
    environment = std::make_unique<env::EmbeddedEnvironment>(options, keeper.get());
  } else {
    env::RcssOptions options;
    options.task = c.task;
    options.trial = trial;
    MIMIC_RETURN_IF_ERROR(env::ParseServerAddress(server, &options));
    auto rcss = env::RcssEnvironment::Create(options, keeper.get());
    if (!rcss.ok()) return rcss.status();
    environment = std::move(*rcss);
  }

  features::FeatureSpec spec;
  spec.num_opponents = c.task == env::Task::kKeeper ? 1 : 0;
  const features::FeatureExtractor extractor(spec);
  std::vector<float> features(static_cast<size_t>(extractor.size()));
  const features::FeatureExtractor* extract = c.features ? &extractor : nullptr;

  if (auto warm = Play(*environment, **policy, extract, features, 0.3); !warm.ok()) {
    return warm.status();
  }
  Figure fig;
  std::vector<double> rates;
  for (int r = 0; r < repeats; ++r) {
    auto t = Play(*environment, **policy, extract, features, seconds);
    if (!t.ok()) return t.status();
    rates.push_back(static_cast<double>(t->steps) / t->seconds);
    fig.all.steps += t->steps;
    fig.all.trials += t->trials;
    fig.all.goals += t->goals;
    fig.all.seconds += t->seconds;
    fig.all.checksum += t->checksum;
  }
  std::sort(rates.begin(), rates.end());
  fig.median = rates[rates.size() / 2];
  fig.best = rates.back();
  return fig;
}

int Main(int argc, char** argv) {
  CLI::App app{"mimic-env-bench: embedded HFO trial steps per second"};
  double seconds = 3.0;
  int repeats = 3;
  uint64_t seed = 1;
  std::string cases_arg =
      "stochastic,stochastic-bare,deterministic,keeper,mimic,mimic-keeper,mimic-bf16,"
      "mimic-bf16-keeper,mimic-int8,mimic-int8-keeper";
  std::string server;
  app.add_option("--seconds", seconds, "timed seconds per repeat")->capture_default_str();
  app.add_option("--repeats", repeats, "repeats per case")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--seed", seed, "trial, simulator and policy seed")->capture_default_str();
  app.add_option("--cases", cases_arg, "comma-separated cases")->capture_default_str();
  app.add_option("--server", server, "host:port: also play the stochastic case over UDP");
  CLI11_PARSE(app, argc, argv);

  const std::vector<Case> known = {
      {"stochastic", env::Task::kEmptyGoal, "stochastic"},
      {"stochastic-bare", env::Task::kEmptyGoal, "stochastic", false},
      {"deterministic", env::Task::kEmptyGoal, "deterministic"},
      {"keeper", env::Task::kKeeper, "stochastic"},
      {"mimic", env::Task::kEmptyGoal, "mimic"},
      {"mimic-keeper", env::Task::kKeeper, "mimic"},
      {"mimic-bf16", env::Task::kEmptyGoal, "mimic-bf16"},
      {"mimic-bf16-keeper", env::Task::kKeeper, "mimic-bf16"},
      {"mimic-int8", env::Task::kEmptyGoal, "mimic-int8"},
      {"mimic-int8-keeper", env::Task::kKeeper, "mimic-int8"},
  };
  std::vector<std::pair<Case, std::string>> runs;  // case, server
  std::stringstream list(cases_arg);
  for (std::string name; std::getline(list, name, ',');) {
    auto it = std::find_if(known.begin(), known.end(), [&](const Case& c) { return c.name == name; });
    if (it == known.end()) {
      std::fprintf(stderr, "mimic-env-bench: unknown case '%s'\n", name.c_str());
      return 2;
    }
    runs.push_back({*it, ""});
  }
  if (!server.empty()) runs.push_back({known[0], server});

  std::printf("load_avg_start=%s seconds=%.1f repeats=%d seed=%llu\n", LoadAverage().c_str(),
              seconds, repeats, static_cast<unsigned long long>(seed));
  for (const auto& [c, where] : runs) {
    auto fig = RunCase(c, where, seed, seconds, repeats);
    if (!fig.ok()) {
      std::fprintf(stderr, "mimic-env-bench: %s: %s\n", c.name.c_str(), fig.status().ToString().c_str());
      return 1;
    }
    std::printf(
        "case=%s env=%s steps_per_s=%.0f best_steps_per_s=%.0f trials_per_s=%.1f "
        "steps_per_trial=%.1f goal_pct=%.1f load_avg=%s\n",
        c.name.c_str(), where.empty() ? "embedded" : where.c_str(), fig->median, fig->best,
        static_cast<double>(fig->all.trials) / fig->all.seconds,
        static_cast<double>(fig->all.steps) / static_cast<double>(fig->all.trials),
        100.0 * static_cast<double>(fig->all.goals) / static_cast<double>(fig->all.trials),
        LoadAverage().c_str());
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace
}  // namespace mimic

int main(int argc, char** argv) { return mimic::Main(argc, argv); }
