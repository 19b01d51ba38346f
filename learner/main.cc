// mimic-learner: ingests actors' transitions into a durable dataset, trains the mimic network on
// it and publishes snapshots. Flags, files and log lines: docs/SERVICE.md (section mimic-learner).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "common/core/command_line.h"
#include "common/core/logging.h"
#include "common/core/signals.h"
#include "common/transport/curve.h"
#include "learner/huge_pages.h"
#include "learner/learner.h"

using namespace mimic;

namespace {

// The flags as typed; ToOptions parses the ones that are names or lists.
struct Flags {
  learner::LearnerOptions options;
  std::string task = "empty-goal", profile = "paper", network = "unified",
              hidden = "1000,512,200,64", epoch_order = "shuffled", holdout_split = "blocks",
              param_loss_weights = "1,1,1,1,1,1", directions = "circular",
              kick_direction_frame = "body";
  std::string log_level = "info", log_file;
  bool no_fsync = false;
  // CURVE: the learner's secret key file and the allow-lists (key files or folders of *.pub).
  std::string curve_key;
  std::vector<std::string> curve_actors, curve_evaluators;
  // Set by a flag or a config key (ApplyStopConditions needs to know).
  bool epochs_given = false, min_samples_given = false;
  std::string metrics;  // --metrics HOST:PORT
  std::string critic_hidden = "256,128,64";
  std::string q_params = "all";
};

// Improvement mode's flags (docs/SERVICE.md, "mimic-learner --improve").
void AddImproveFlags(CLI::App& app, Flags* f) {
  learner::ImproveOptions& im = f->options.improve;
  app.add_flag("--improve", im.on,
               "improvement: PA-DDPG from --improve-from on the actors' played steps instead of "
               "imitation (docs/IMPROVEMENT.md)");
  app.add_option("--improve-from", im.from,
                 "improvement: the mimic to start from (a snapshot .pb, or a checkpoint.pb)");
  app.add_flag("--improve-from-scratch", im.from_scratch,
               "improvement: start from a fresh network of --network/--hidden/--kick-* (seeded "
               "by --seed) instead of --improve-from");
  app.add_option("--critic-hidden", f->critic_hidden, "improvement: the critic's hidden sizes")
      ->capture_default_str();
  app.add_option("--replay", im.replay_capacity, "improvement: transitions the replay holds")
      ->capture_default_str();
  app.add_option("--samples-per-insert", im.samples_per_insert,
                 "improvement: updates sample only while sampled <= this x inserted")
      ->capture_default_str();
  app.add_option("--tuples-per-version", im.tuples_per_version,
                 "improvement: actors play at most this many tuples per snapshot version (0: "
                 "--publish-every x --batch / --samples-per-insert)")
      ->capture_default_str();
  app.add_flag("!--no-throttle", im.throttle,
               "improvement: actors play as fast as they can (snapshots carry no tuple cap)");
  app.add_option("--max-lag", im.max_lag,
                 "improvement: transitions more versions behind are not sampled (0: no bound)")
      ->capture_default_str();
  app.add_option("--pretrain-trials", im.pretrain_trials,
                 "improvement: trials in the replay before the critic's pretraining")
      ->capture_default_str();
  app.add_option("--pretrain-updates", im.pretrain_updates,
                 "improvement: critic updates on Monte Carlo returns before the policy moves")
      ->capture_default_str();
  app.add_option("--bc-weight", im.bc_weight, "improvement: behaviour cloning's weight at first")
      ->capture_default_str();
  app.add_option("--bc-decay-updates", im.bc_decay_updates,
                 "improvement: updates over which it falls linearly to 0")
      ->capture_default_str();
  app.add_option("--q-weight", im.q_weight, "improvement: weight of -Q in the actor's loss")
      ->capture_default_str();
  app.add_option("--actor-lr", im.actor_lr, "improvement: the actor's Adam rate")
      ->capture_default_str();
  app.add_option("--critic-lr", im.critic_lr, "improvement: the critic's Adam rate")
      ->capture_default_str();
  app.add_option("--gamma", im.gamma, "improvement: the reward discount")->capture_default_str();
  app.add_option("--tau", im.tau, "improvement: soft target update rate")->capture_default_str();
  app.add_option("--mc-mix", im.mc_mix, "improvement: Monte Carlo share of the critic's target")
      ->capture_default_str();
  app.add_option("--publish-every", im.publish_every, "improvement: updates between snapshots")
      ->capture_default_str();
  app.add_option("--improve-updates", im.updates,
                 "improvement: updates, then a final snapshot (0: forever)")
      ->capture_default_str();
  app.add_option("--beta1", im.beta1, "improvement: both Adams' beta1 (dqn-hfo: 0.95)")
      ->capture_default_str();
  app.add_option("--clip-norm", im.clip_norm,
                 "improvement: both gradients' L2 norm clipped to this (0: none; dqn-hfo: 10)")
      ->capture_default_str();
  app.add_flag("--twin-critics", im.twin_critics, "improvement: TD3's clipped double Q");
  app.add_option("--target-noise", im.target_noise,
                 "improvement: TD3's target smoothing sigma on the parameters (0: none)")
      ->capture_default_str();
  app.add_option("--target-noise-clip", im.target_noise_clip,
                 "improvement: the smoothing noise's clip")
      ->capture_default_str();
  app.add_option("--actor-every", im.actor_every,
                 "improvement: one actor step per this many critic steps (TD3's delay)")
      ->capture_default_str();
  app.add_option("--actor-start", im.actor_start,
                 "improvement: updates with the actor frozen first (the critic's TD warm-up)")
      ->capture_default_str();
  app.add_flag("--normalize-q", im.normalize_q,
               "improvement: TD3+BC, the Q term's weight over the batch's mean |Q|");
  app.add_flag("--q-filter", im.q_filter,
               "improvement: the BC term only where Q prefers the teacher's action");
  app.add_option("--q-params", f->q_params,
                 "improvement: the parameter slots the Q term's gradient reaches, all or a list "
                 "of dash_power, dash_direction, turn_direction, tackle_direction, kick_power, "
                 "kick_direction (the others left to the BC term)")
      ->capture_default_str();
  app.add_flag("!--no-invert-gradients", im.invert_gradients,
               "improvement: the plain chain rule on the bounded parameters instead of "
               "PA-DDPG's inverting gradients");
  app.add_option("--sil-weight", im.sil_weight,
                 "improvement: self-imitation, the dual loss toward the played action where the "
                 "trial's return beat the critic's value of the policy (0: off)")
      ->capture_default_str();
  app.add_option("--sil-clip", im.sil_clip, "improvement: the self-imitation advantage's cap")
      ->capture_default_str();
  app.add_option("--bin-q-weight", im.bin_q_weight,
                 "improvement: CE toward the critic's best kick bins on the mimic's kicks (0: off)")
      ->capture_default_str();
  app.add_option("--bin-q-margin", im.bin_q_margin,
                 "improvement: that CE only where Q(best bin) - Q(mimic's bin) exceeds this")
      ->capture_default_str();
  app.add_option("--bin-q-top-k", im.bin_q_top_k,
                 "improvement: the best bin among the mimic's k most likely bins only (0: all)")
      ->capture_default_str();
  app.add_option("--improve-lockstep", im.lockstep_updates,
                 "improvement, for determinism tests with one actor: exactly K updates and one "
                 "snapshot per batch received (0: off)")
      ->capture_default_str();
}

void AddFlags(CLI::App& app, Flags* f) {
  learner::LearnerOptions& o = f->options;
  app.add_option("--dir", o.dir, "state folder (dataset.log, checkpoint.pb, snapshots/, ...)")
      ->required();
  app.add_option("--ingest", o.ingest_endpoint, "ROUTER bound for actors")->capture_default_str();
  app.add_option("--publish", o.publish_endpoint, "PUB bound for snapshots")->capture_default_str();
  app.add_option("--reports", o.reports_endpoint, "PULL bound for EvalReports (empty: off)")
      ->capture_default_str();
  app.add_option("--curve-key", f->curve_key,
                 "CURVE on every socket: the learner's secret key file (mimic-keygen)");
  app.add_option(
      "--curve-actors", f->curve_actors,
      "with --curve-key: actors' public key files or folders of *.pub, admitted on --ingest");
  app.add_option("--curve-evaluators", f->curve_evaluators,
                 "with --curve-key: evaluators' public keys, admitted on --publish and --reports");
  app.add_option("--task", f->task, "empty-goal | keeper")->capture_default_str();
  app.add_option("--profile", f->profile, "paper | current feature profile")->capture_default_str();
  app.add_option("--network", f->network,
                 "unified | separated | kick-tower (unified, the kick direction on a tower of "
                 "its own)")
      ->capture_default_str();
  app.add_option("--hidden", f->hidden, "hidden layer sizes (per tower when separated)")
      ->capture_default_str();
  app.add_option("--epochs", o.epochs, "epochs to train; 0 trains on forever")->capture_default_str();
  app.add_option("--lr-step-epochs", o.lr_step_epochs,
                 "multiply the learning rate by --lr-gamma every this many epochs (0: fixed)")
      ->capture_default_str();
  app.add_option("--lr-gamma", o.lr_gamma, "factor of each learning-rate step")
      ->capture_default_str();
  app.add_option("--param-loss-weights", f->param_loss_weights,
                 "weights of the six parameters' squared error: dash power, dash direction, "
                 "turn, tackle, kick power, kick direction")
      ->capture_default_str();
  app.add_option("--directions", f->directions,
                 "circular (errors wrapped into [-180, 180)) | raw (the paper's difference)")
      ->capture_default_str();
  app.add_option("--kick-direction-bins", o.kick_direction_bins,
                 "choose the kick direction among this many bins, plus a residual (0: regress "
                 "it, the paper's)")
      ->capture_default_str();
  app.add_option("--kick-power-bins", o.kick_power_bins,
                 "choose the kick power among this many bins of [0, 100], plus a residual (0: "
                 "regress it, the paper's; unified or kick-tower network)")
      ->capture_default_str();
  app.add_option("--kick-direction-frame", f->kick_direction_frame,
                 "body (degrees from the body's heading, the paper's) | goal (learned as degrees "
                 "from the goal centre's direction)")
      ->capture_default_str();
  app.add_option("--batch", o.batch, "minibatch")->capture_default_str();
  app.add_option("--threads", o.threads, "training threads")->capture_default_str();
  app.add_option("--holdout", o.holdout, "held-out fraction")->capture_default_str();
  app.add_option("--holdout-split", f->holdout_split,
                 "blocks (spread over the file) | tail (the file's end, the paper's)")
      ->capture_default_str();
  app.add_option("--epoch-order", f->epoch_order,
                 "shuffled (per epoch, from --seed) | file (the paper's)")
      ->capture_default_str();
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
  app.add_option("--stop-after-tuples", o.stop_after_tuples,
                 "stop collecting at this many tuples (later batches are refused as "
                 "collection_done and the actors exit), train --epochs on them, then exit; "
                 "training starts there unless --min-samples is given (0: no limit)")
      ->capture_default_str();
  app.add_option("--stop-after-epochs", o.stop_after_epochs,
                 "train this many epochs, taking tuples all along, then exit (--epochs N "
                 "--exit-when-done); 0: no limit")
      ->capture_default_str();
  app.add_option(
         "--final-wait", o.final_wait_s,
         "with --exit-when-done: seconds to wait for a subscriber to get the final snapshot")
      ->capture_default_str();
  app.add_option("--dagger-rounds", o.dagger_rounds,
                 "DAgger rounds after behaviour cloning (--epochs); 0: imitation alone")
      ->capture_default_str();
  app.add_option("--round-tuples", o.round_tuples, "with --dagger-rounds: new tuples per round")
      ->capture_default_str();
  app.add_option("--round-epochs", o.round_epochs,
                 "with --dagger-rounds: epochs over the aggregate per round")
      ->capture_default_str();
  app.add_option("--capacity", o.capacity,
                 "tuples the in-memory dataset can hold (0: what --memory-budget holds)")
      ->capture_default_str();
  app.add_option("--memory-budget", o.memory_budget,
                 "bytes the dataset may take when --capacity is 0, e.g. 12GiB (0: half of "
                 "MemTotal)")
      ->transform(CLI::AsSizeValue(false))
      ->capture_default_str();
  app.add_option("--session-timeout", o.session_timeout_s,
                 "seconds without a message after which an actor's session lapses")
      ->capture_default_str();
  app.add_option("--sequence-window", o.sequence_window,
                 "batch sequences admitted above a session's cursor (at least the actors' --queue)")
      ->capture_default_str();
  app.add_option("--max-sessions", o.max_sessions, "actor sessions open at once, at most")
      ->capture_default_str();
  app.add_option("--stats-every", o.stats_every_s, "seconds between event=ingest lines")
      ->capture_default_str();
  app.add_flag("--paranoid", o.paranoid,
               "refuse to start on a damaged dataset log (file untouched) instead of recovering");
  app.add_flag("--no-fsync", f->no_fsync,
               "do not fsync (benchmarks of everything but the disk only)");
  app.add_option("--metrics", f->metrics,
                 "serve Prometheus metrics on HOST:PORT at /metrics (e.g. 127.0.0.1:9101; "
                 "default: off)");
  app.add_option("--log-level", f->log_level, "trace|debug|info|warn|error")->capture_default_str();
  app.add_option("--log-file", f->log_file, "also append the log to this file");
  AddImproveFlags(app, f);
  app.set_config("--config", "", "TOML/INI file with the same options");
}

// The learner's options, or the error of the first flag that does not parse or fit.
Result<learner::LearnerOptions> ToOptions(const Flags& f) {
  learner::LearnerOptions o = f.options;
  o.fsync = !f.no_fsync;
  auto task = env::ParseTask(f.task);
  auto profile = features::ParseFeatureProfile(f.profile);
  auto network = net::ParseNetworkKind(f.network);
  auto hidden = learner::ParseHiddenSizes(f.hidden);
  auto order = learner::ParseEpochOrder(f.epoch_order);
  auto split = learner::ParseHoldoutSplit(f.holdout_split);
  auto weights = learner::ParseParamLossWeights(f.param_loss_weights);
  auto directions = learner::ParseDirections(f.directions);
  auto frame = net::ParseKickDirectionFrame(f.kick_direction_frame);
  for (const Status* st :
       {&task.status(), &profile.status(), &network.status(), &hidden.status(), &order.status(),
        &split.status(), &weights.status(), &directions.status(), &frame.status()}) {
    if (!st->ok()) return *st;
  }
  if (!f.curve_key.empty()) {
    auto keys = transport::ReadCurveKeyFile(f.curve_key);
    if (!keys.ok()) return Status::InvalidArgument("--curve-key: " + keys.status().message());
    if (keys->secret_key.empty()) {
      return Status::InvalidArgument("--curve-key: " + f.curve_key +
                                     " holds no secret-key (give the .key file, not .pub)");
    }
    o.curve_secret_key = keys->secret_key;
    auto actors = transport::ReadCurvePublicKeys(f.curve_actors);
    if (!actors.ok())
      return Status::InvalidArgument("--curve-actors: " + actors.status().message());
    auto evaluators = transport::ReadCurvePublicKeys(f.curve_evaluators);
    if (!evaluators.ok()) {
      return Status::InvalidArgument("--curve-evaluators: " + evaluators.status().message());
    }
    o.curve_actor_keys = *actors;
    o.curve_evaluator_keys = *evaluators;
  } else if (!f.curve_actors.empty() || !f.curve_evaluators.empty()) {
    return Status::InvalidArgument("--curve-actors and --curve-evaluators need --curve-key");
  }
  auto critic_hidden = learner::ParseHiddenSizes(f.critic_hidden);
  if (!critic_hidden.ok()) {
    return Status::InvalidArgument("--critic-hidden: " + critic_hidden.status().message());
  }
  o.improve.critic_hidden = *critic_hidden;
  auto q_params = learner::ParseQParams(f.q_params);
  if (!q_params.ok()) return q_params.status();
  o.improve.q_params = *q_params;
  o.task = *task;
  o.profile = *profile;
  o.network = *network;
  o.hidden = *hidden;
  o.epoch_order = *order;
  o.holdout_split = *split;
  o.param_loss_weights = *weights;
  o.circular_directions = *directions;
  o.kick_direction_frame = *frame;
  MIMIC_RETURN_IF_ERROR(o.ApplyStopConditions(f.epochs_given, f.min_samples_given));
  MIMIC_RETURN_IF_ERROR(o.Validate());
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  learner::ReexecWithHugePageMalloc(argv);
  CLI::App app{"mimic-learner: dataset ingest, training and snapshot publishing"};
  Flags flags;
  AddFlags(app, &flags);
  if (std::optional<int> code = ParseCommandLine(app, argc, argv)) return *code;
  flags.epochs_given = app.count("--epochs") > 0;
  flags.min_samples_given = app.count("--min-samples") > 0;

  if (Status st = SetupLogging({"learner", flags.log_level, flags.log_file}); !st.ok()) {
    std::fprintf(stderr, "mimic-learner: %s\n", st.ToString().c_str());
    return 2;
  }
  auto options = ToOptions(flags);
  if (!options.ok()) {
    std::fprintf(stderr, "mimic-learner: %s\n", options.status().message().c_str());
    return 2;
  }

  std::unique_ptr<metrics::Server> metrics_server;
  if (Status st = metrics::ServeIfAsked(flags.metrics, &options->metrics, &metrics_server);
      !st.ok()) {
    if (st.code() == Status::Code::kInvalidArgument) {  // a malformed address: a bad flag
      std::fprintf(stderr, "mimic-learner: %s\n", st.message().c_str());
      return 2;
    }
    spdlog::error("event=metrics_failed error={}", LogValue(st.message()));
    return 1;
  }
  InstallShutdownHandlers();
  auto learner = learner::Learner::Open(*options);
  if (!learner.ok()) {
    spdlog::error("event=open_failed error={}", LogValue(learner.status().ToString()));
    return 1;
  }
  Status st = (*learner)->Run(ShutdownFd());
  if (!st.ok()) {
    spdlog::error("event=exit error={}", LogValue(st.ToString()));
    return 1;
  }
  spdlog::info("event=exit signal={} dataset={}", ShutdownSignal(), (*learner)->dataset_size());
  return 0;
}
