// mimic-learner: ingests actors' transitions into a durable dataset, trains the mimic network on
// it and publishes snapshots. Flags, files and log lines: docs/SERVICE.md (section mimic-learner).
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <string>

#include "common/core/logging.h"
#include "common/core/signals.h"
#include "learner/huge_pages.h"
#include "learner/learner.h"

using namespace mimic;

int main(int argc, char** argv) {
  learner::ReexecWithHugePageMalloc(argv);
  CLI::App app{"mimic-learner: dataset ingest, training and snapshot publishing"};
  learner::LearnerOptions o;
  std::string task = "empty-goal", profile = "paper", network = "unified",
              hidden = "1000,512,200,64";
  std::string log_level = "info", log_file;
  bool no_fsync = false;
  app.add_option("--dir", o.dir, "state folder (dataset.log, checkpoint.pb, snapshots/, ...)")
      ->required();
  app.add_option("--ingest", o.ingest_endpoint, "ROUTER bound for actors")->capture_default_str();
  app.add_option("--publish", o.publish_endpoint, "PUB bound for snapshots")->capture_default_str();
  app.add_option("--reports", o.reports_endpoint, "PULL bound for EvalReports (empty: off)")
      ->capture_default_str();
  app.add_option("--task", task, "empty-goal | keeper")->capture_default_str();
  app.add_option("--profile", profile, "paper | current feature profile")->capture_default_str();
  app.add_option("--network", network, "unified | separated")->capture_default_str();
  app.add_option("--hidden", hidden, "hidden layer sizes (per tower when separated)")
      ->capture_default_str();
  app.add_option("--epochs", o.epochs, "epochs to train; 0 trains on forever")->capture_default_str();
  app.add_option("--batch", o.batch, "minibatch")->capture_default_str();
  app.add_option("--threads", o.threads, "training threads")->capture_default_str();
  app.add_option("--holdout", o.holdout, "held-out fraction")->capture_default_str();
  app.add_option("--seed", o.seed, "weights and epoch order")->capture_default_str();
  app.add_option("--min-samples", o.min_samples, "training starts at this many tuples")
      ->capture_default_str();
  app.add_option("--snapshot-every", o.snapshot_every, "minibatches between snapshots")
      ->capture_default_str();
  app.add_option("--average-decay", o.average_decay,
                 "per-step decay of the weight average snapshots carry (0: raw weights)")
      ->capture_default_str();
  app.add_option("--average-every", o.average_every, "minibatches between folds of the average")
      ->capture_default_str();
  app.add_option("--checkpoint-every", o.checkpoint_every_s, "seconds between checkpoints")
      ->capture_default_str();
  app.add_flag("--exit-when-done", o.exit_when_done,
               "with --epochs: exit 0 after the final snapshot is published and written");
  app.add_option("--capacity", o.capacity, "tuples the in-memory dataset can hold")
      ->capture_default_str();
  app.add_option("--stats-every", o.stats_every_s, "seconds between event=ingest lines")
      ->capture_default_str();
  app.add_flag("--no-fsync", no_fsync, "do not fsync (benchmarks of everything but the disk only)");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error")->capture_default_str();
  app.add_option("--log-file", log_file, "also append the log to this file");
  app.set_config("--config", "", "TOML/INI file with the same options");
  CLI11_PARSE(app, argc, argv);

  if (Status st = SetupLogging({"learner", log_level, log_file}); !st.ok()) {
    std::fprintf(stderr, "mimic-learner: %s\n", st.ToString().c_str());
    return 2;
  }
  o.fsync = !no_fsync;
  auto parsed_task = env::ParseTask(task);
  auto parsed_profile = features::ParseFeatureProfile(profile);
  auto parsed_network = learner::ParseNetworkKind(network);
  auto parsed_hidden = learner::ParseHiddenSizes(hidden);
  for (const Status* st : {&parsed_task.status(), &parsed_profile.status(),
                           &parsed_network.status(), &parsed_hidden.status()}) {
    if (!st->ok()) {
      std::fprintf(stderr, "mimic-learner: %s\n", st->message().c_str());
      return 2;
    }
  }
  o.task = *parsed_task;
  o.profile = *parsed_profile;
  o.network = *parsed_network;
  o.hidden = *parsed_hidden;
  if (Status st = o.Validate(); !st.ok()) {
    std::fprintf(stderr, "mimic-learner: %s\n", st.message().c_str());
    return 2;
  }

  InstallShutdownHandlers();
  auto learner = learner::Learner::Open(o);
  if (!learner.ok()) {
    spdlog::error("event=open_failed error={}", LogValue(learner.status().ToString()));
    return 1;
  }
  Status st = (*learner)->Run(ShutdownFd());
  if (!st.ok()) {
    spdlog::error("event=exit error={}", LogValue(st.ToString()));
    return 1;
  }
  spdlog::info("event=exit signal={}", ShutdownSignal());
  return 0;
}
