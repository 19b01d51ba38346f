// mimic-actor: plays HFO trials with a teacher and delivers the (state, action, parameters)
// tuples to mimic-learner, at least once, in acknowledged batches (docs/SERVICE.md).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>

#include "actor/actor.h"
#include "common/core/command_line.h"
#include "common/core/logging.h"
#include "common/core/signals.h"
#include "common/transport/curve.h"

using namespace mimic;

int main(int argc, char** argv) {
  CLI::App app{"mimic-actor: plays trials with a teacher and delivers the tuples to the learner"};
  actor::ActorOptions o;
  std::string task = "empty-goal";
  std::string profile = "paper";
  double ack_timeout_s = 5.0;
  double connect_timeout_s = 600.0;
  LogOptions log{"actor", "info", ""};
  std::string curve_key, learner_key;
  std::string metrics_address;
  app.add_option("--learner", o.learner, "learner ROUTER endpoint (empty: no learner, --record only)")
      ->capture_default_str();
  o.collect.actor_id = 0;  // not given: the learner assigns one
  app.add_option("--actor-id", o.collect.actor_id,
                 "stable id; a restarted actor with the same id continues its numbering "
                 "(default: the learner assigns a free one; required without a learner)");
  app.add_option("--task", task, "empty-goal | keeper")->capture_default_str();
  app.add_option("--teacher", o.collect.teacher,
                 "deterministic | stochastic | stochastic-decisive | helios")
      ->capture_default_str();
  app.add_option("--profile", profile, "paper | current")->capture_default_str();
  app.add_option("--seed", o.collect.seed, "trials are seeded from (seed, actor id, trial id)")
      ->capture_default_str();
  app.add_option("--trials", o.trials, "play trial ids 0..N-1 of this actor id (0: forever)")
      ->capture_default_str();
  app.add_option("--server", o.collect.server, "host:port of mimic-server or rcssserver (default: embedded)");
  app.add_flag("--no-fullstate", o.collect.no_fullstate,
               "the teacher observes from see and sense_body through a world model, as HFO's "
               "agents do by default (embedded: the visual sensor in-process)");
  app.add_option("--batch-size", o.batch_size, "transitions per batch")->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--queue", o.queue, "unacknowledged batches held; play pauses while full")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--record", o.record, "also append every batch to this file (replay with mimic-replay)");
  app.add_option("--stats-every", o.stats_every_s, "seconds between event=stats lines")->capture_default_str();
  app.add_option("--ack-timeout", ack_timeout_s, "seconds an unacknowledged batch waits before a resend")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--connect-timeout", connect_timeout_s,
                 "seconds without a reply from the learner (at the start, or after losing it) "
                 "before the actor gives up and exits 3 (0: wait forever)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  std::string precision = "auto";
  app.add_option("--mimic-from", o.dagger.snapshots,
                 "DAgger: the learner's snapshot endpoint; each trial mixes the newest round's "
                 "mimic with the teacher (the label is always the teacher's)");
  app.add_option("--beta-p", o.dagger.beta_p,
                 "DAgger: the teacher's action is executed with probability beta_p^round")
      ->capture_default_str();
  app.add_flag("--beta-per-trial", o.dagger.per_trial,
               "DAgger: draw teacher-or-mimic once per trial instead of per step");
  app.add_option(
         "--mimic-precision", precision,
         "DAgger: auto (int8 where the CPU has AVX-512 VNNI, else bf16) | int8 | bf16 | exact")
      ->capture_default_str();
  // Improvement mode (docs/IMPROVEMENT.md "The daemons' improvement mode").
  actor::ImproveCollectOptions& im = o.collect.improve;
  std::string reward = "shaped";
  app.add_flag("--improve", im.on,
               "improvement: the newest snapshot from --mimic-from acts with exploration, the "
               "teacher labels, and every step carries its played action and reward");
  app.add_option("--reward", reward, "improvement: shaped | sparse")->capture_default_str();
  app.add_option("--epsilon", im.epsilon.start,
                 "improvement: probability of a uniformly drawn discrete action, at trial 0")
      ->capture_default_str();
  app.add_option("--epsilon-end", im.epsilon.end, "improvement: epsilon from --explore-trials on")
      ->capture_default_str();
  app.add_option("--sigma", im.sigma.start,
                 "improvement: parameter noise (a fraction of each half range), at trial 0")
      ->capture_default_str();
  app.add_option("--sigma-end", im.sigma.end, "improvement: sigma from --explore-trials on")
      ->capture_default_str();
  uint64_t explore_trials = im.epsilon.steps;
  app.add_option("--explore-trials", explore_trials,
                 "improvement: trial ids over which epsilon and sigma go linearly to their ends")
      ->capture_default_str();
  app.add_option("--teacher-trials", im.teacher_trials,
                 "improvement: trial ids below this are played by the teacher (one-hot weights)")
      ->capture_default_str();
  actor::RolloutLabelOptions& ro = o.collect.rollout;
  app.add_option("--rollout-shot-y", ro.shot_y,
                 "DAgger and improvement: at kickable states, full-power shots at these points of "
                 "the goal line (metres) replace the teacher's label when rollouts of the mimic "
                 "(the round's, or the acting one) say they score better (docs/IMPROVEMENT.md "
                 "\"Policy improvement by rollouts\"; default: none)");
  app.add_option("--rollout-samples", ro.samples, "rollouts per candidate of --rollout-shot-y")
      ->capture_default_str();
  app.add_option("--rollout-confidence", ro.confidence,
                 "standard errors a shot must beat the teacher's label by")
      ->capture_default_str();
  app.add_flag("--improve-lockstep", o.improve.lockstep,
               "improvement, for determinism tests: start a trial only once the learner's "
               "snapshot after every batch sent is in (the learner's --improve-lockstep)");
  app.add_option("--curve-key", curve_key, "CURVE: this actor's secret key file (mimic-keygen)");
  app.add_option("--learner-key", learner_key, "CURVE: the learner's public key file");
  app.add_option("--metrics", metrics_address,
                 "serve Prometheus metrics on HOST:PORT at /metrics (e.g. 127.0.0.1:9102; "
                 "default: off)");
  app.add_option("--log-level", log.level, "trace|debug|info|warn|error")->capture_default_str();
  app.add_option("--log-file", log.file, "also append the log to this file");
  app.set_config("--config", "", "TOML/INI file with the same options");
  if (std::optional<int> code = ParseCommandLine(app, argc, argv)) return *code;

  if (Status st = SetupLogging(log); !st.ok()) {
    std::fprintf(stderr, "mimic-actor: %s\n", st.ToString().c_str());
    return 2;
  }
  auto parsed_task = env::ParseTask(task);
  auto parsed_profile = features::ParseFeatureProfile(profile);
  if (!parsed_task.ok() || !parsed_profile.ok()) {
    const Status& bad = parsed_task.ok() ? parsed_profile.status() : parsed_task.status();
    spdlog::error("event=bad_flag reason={}", LogValue(bad.message()));
    return 2;
  }
  auto curve = transport::CurveClientOptions(curve_key, learner_key);
  if (!curve.ok()) {
    spdlog::error("event=bad_flag reason={}",
                  LogValue("--curve-key/--learner-key: " + curve.status().message()));
    return 2;
  }
  o.delivery.curve = *curve;
  const auto parsed_precision = policies::MimicPrecisionFromName(precision);
  if (!parsed_precision) {
    spdlog::error("event=bad_flag reason={}",
                  LogValue("--mimic-precision '" + precision + "': auto, int8, bf16 or exact"));
    return 2;
  }
  o.dagger.precision = *parsed_precision;
  auto parsed_reward = improve::ParseRewardKind(reward);
  if (!parsed_reward.ok()) {
    spdlog::error("event=bad_flag reason={}",
                  LogValue("--reward: " + parsed_reward.status().message()));
    return 2;
  }
  im.reward = *parsed_reward;
  im.epsilon.steps = explore_trials;
  im.sigma.steps = explore_trials;
  const auto in01 = [](double v) { return v >= 0 && v <= 1; };
  if (!in01(im.epsilon.start) || !in01(im.epsilon.end) || !(im.sigma.start >= 0) ||
      !(im.sigma.end >= 0)) {
    spdlog::error("event=bad_flag reason={}",
                  LogValue("--epsilon and --epsilon-end must be in [0, 1], --sigma and "
                           "--sigma-end at least 0"));
    return 2;
  }
  o.collect.task = *parsed_task;
  o.collect.profile = *parsed_profile;
  o.delivery.ack_timeout = std::chrono::milliseconds(static_cast<int64_t>(ack_timeout_s * 1000));
  o.delivery.connect_timeout =
      std::chrono::milliseconds(static_cast<int64_t>(connect_timeout_s * 1000));
  o.delivery.wake_on_shutdown = true;
  std::unique_ptr<metrics::Server> metrics_server;
  if (Status st = metrics::ServeIfAsked(metrics_address, &o.metrics, &metrics_server); !st.ok()) {
    if (st.code() == Status::Code::kInvalidArgument) {  // a malformed address: a bad flag
      spdlog::error("event=bad_flag reason={}", LogValue(st.message()));
      return 2;
    }
    spdlog::error("event=metrics_failed error={}", LogValue(st.message()));
    return 1;
  }
  InstallShutdownHandlers();

  transport::Context context;
  auto a = actor::Actor::Create(context, o);
  if (!a.ok()) {
    spdlog::error("event=bad_flag reason={}", LogValue(a.status().message()));
    return 2;
  }
  const Status st = (*a)->Run(ShutdownRequested);
  const actor::Delivery* delivery = (*a)->delivery();
  const uint64_t refused = delivery ? delivery->counters().refused : 0;
  if (delivery && delivery->gave_up()) {
    spdlog::error("event=exit status=no_learner endpoint={} reason={}", o.learner,
                  LogValue(st.message()));
    return 3;
  }
  if (!st.ok() && !ShutdownRequested()) {
    spdlog::error("event=exit status=failed reason={}", LogValue(st.ToString()));
    return 1;
  }
  if (refused > 0) {
    // The learner refused batches (say, a task or profile it was not started for).
    spdlog::error("event=exit status=refused refused={}", refused);
    return 1;
  }
  if (delivery && !delivery->hello_reply()) {
    // Stopped by a signal before any learner answered: nothing was delivered.
    spdlog::warn("event=exit status=stopped_unconnected signal={} endpoint={}", ShutdownSignal(),
                 o.learner);
    return 0;
  }
  const char* status = (*a)->CollectionOver() ? "collection_done" : "ok";
  spdlog::info("event=exit status={} signal={} queued={} collection_done_batches={}", status,
               ShutdownSignal(), delivery ? delivery->queued() : 0,
               delivery ? delivery->counters().collection_done : 0);
  return 0;
}
