#include "learner/improvement.h"

#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <thread>

#include "common/core/logging.h"
#include "common/net/snapshot.h"
#include "common/net/trainer.h"
#include "common/storage/file_system.h"
#include "common/transport/snapshot_feed.h"
#include "learner/improve_checkpoint.h"
#include "learner/validation.h"
#include "proto/codec.h"

namespace mimic::learner {
namespace {

using Clock = std::chrono::steady_clock;

// Seed streams (Rng::DeriveSeed of --seed).
constexpr uint64_t kCriticStream = 0xC417C;
constexpr uint64_t kSampleStream = 0x5A3B1E;
constexpr uint64_t kTargetNoiseStream = 0x7A4637;
constexpr uint64_t kScratchStream = 0x5C4A7C;  // --improve-from-scratch's initial weights
// Draws of a lag-bounded batch before it is taken as it is (rejection sampling).
constexpr int kLagDraws = 8;
// The value check reads the replay's latest transitions: about a quarter of a version's tuples,
// a few trials of the current policy.
constexpr size_t kFreshTransitions = 1024;
constexpr auto kGreetInterval = std::chrono::milliseconds(200);
// Seconds without an insert or a publication, unable to sample, before a starved republish.
constexpr double kStarvedRepublish = 0.5;

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

uint64_t UnixMs() {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

struct Start {
  net::Network network;
  uint64_t version = 0;  // the snapshot's
};

Result<Start> ReadStart(const std::string& path, storage::FileSystem* fs) {
  auto bytes = storage::ReadFileToString(fs, path);
  if (!bytes.ok()) return bytes.status();
  proto::WeightSnapshot snapshot;
  if (EndsWith(path, "checkpoint.pb")) {
    auto checkpoint = proto::Decode<proto::Checkpoint>(*bytes, proto::kMaxCheckpointBytes);
    if (!checkpoint.ok()) return Status::Corruption(path + ": " + checkpoint.status().message());
    snapshot = checkpoint->weights();
  } else {
    auto parsed = net::ParseSnapshot(*bytes);
    if (!parsed.ok()) return Status::Corruption(path + ": " + parsed.status().message());
    snapshot = std::move(*parsed);
  }
  auto network = net::ReadSnapshot(snapshot);
  if (!network.ok()) {
    const std::string message = path + ": " + network.status().message();
    return network.status().code() == Status::Code::kCorruption ? Status::Corruption(message)
                                                                : Status::InvalidArgument(message);
  }
  return Start{std::move(*network), snapshot.version()};
}

// --improve-from-scratch: the learner's own network spec (its --network, --hidden and kick
// options, as an imitation learner would build), initialised as the trainer initialises one.
Result<Start> FreshStart(const LearnerOptions& options) {
  auto network = net::Network::Create(options.Network());
  if (!network.ok()) return network.status();
  Rng rng(Rng::DeriveSeed(options.seed, kScratchStream));
  network->InitGaussian(net::TrainerOptions{}.init_stddev, rng);
  return Start{std::move(*network), 0};
}

std::string ArchitectureBytes(const net::NetworkSpec& spec) {
  proto::Architecture a;
  net::SpecToArchitecture(spec, &a);
  return a.SerializeAsString();
}

// Sample j of `from` into slot k of `to` (both sized).
void CopySample(const improve::ReplayBatch& from, int j, int state_size, improve::ReplayBatch* to,
                int k) {
  const size_t s = static_cast<size_t>(state_size);
  const size_t a = improve::kCriticActionSize, p = net::kNumParams;
  std::copy_n(from.states.begin() + j * s, s, to->states.begin() + k * s);
  std::copy_n(from.next_states.begin() + j * s, s, to->next_states.begin() + k * s);
  std::copy_n(from.actions.begin() + j * a, a, to->actions.begin() + k * a);
  std::copy_n(from.teacher_params.begin() + j * p, p, to->teacher_params.begin() + k * p);
  to->rewards[k] = from.rewards[j];
  to->terminals[k] = from.terminals[j];
  to->mc_returns[k] = from.mc_returns[j];
  to->teacher_actions[k] = from.teacher_actions[j];
  to->policy_versions[k] = from.policy_versions[j];
  to->indices[k] = from.indices[j];
}

improve::PaDdpgOptions DdpgOptions(const LearnerOptions& options) {
  const ImproveOptions& o = options.improve;
  improve::PaDdpgOptions p;
  p.critic_hidden = o.critic_hidden;
  p.critic_seed = Rng::DeriveSeed(options.seed, kCriticStream);
  p.critic_adam.learning_rate = o.critic_lr;
  p.actor_adam.learning_rate = o.actor_lr;
  p.gamma = o.gamma;
  p.tau = o.tau;
  p.mc_mix = o.mc_mix;
  p.q_weight = o.q_weight;
  p.bc_weight = improve::LinearSchedule{o.bc_weight, 0.0, o.bc_decay_updates};
  p.bc_loss.circular_directions = options.circular_directions;
  p.critic_adam.beta1 = p.actor_adam.beta1 = o.beta1;
  p.critic_adam.clip_norm = p.actor_adam.clip_norm = o.clip_norm;
  p.twin_critics = o.twin_critics;
  p.target_noise = o.target_noise;
  p.target_noise_clip = o.target_noise_clip;
  p.noise_seed = Rng::DeriveSeed(options.seed, kTargetNoiseStream);
  p.actor_every = o.actor_every;
  p.actor_start = o.actor_start;
  p.normalize_q = o.normalize_q;
  p.q_filter = o.q_filter;
  p.codec.invert_gradients = o.invert_gradients;
  p.q_to_param = o.q_params;
  p.sil_weight = o.sil_weight;
  p.sil_clip = o.sil_clip;
  p.bin_q_weight = o.bin_q_weight;
  p.bin_q_margin = o.bin_q_margin;
  p.bin_q_top_k = o.bin_q_top_k;
  return p;
}

constexpr const char* kMoveAside =
    "the improvement checkpoint is derived state: move the file aside to start the critic afresh";

}  // namespace

Result<std::unique_ptr<Improvement>> Improvement::Create(const LearnerOptions& options,
                                                         const StateFolder* folder) {
  auto start = options.improve.from_scratch ? FreshStart(options)
                                            : ReadStart(options.improve.from, folder->fs());
  if (!start.ok()) return start.status();
  const int features = options.Features().Size();
  if (start->network.spec().input_size != features) {
    return Status::InvalidArgument(
        options.improve.from + " takes " + std::to_string(start->network.spec().input_size) +
        " features; this learner (--task, --profile) gives " + std::to_string(features));
  }
  // A restart goes on from the policy it last published (snapshots/latest.pb), when that is the
  // same architecture; the critic, the targets and Adam start afresh (not checkpointed).
  uint64_t resumed_version = 0;
  const std::string latest = folder->latest_snapshot();
  if (folder->fs()->FileExists(latest).ok()) {
    auto last = ReadStart(latest, folder->fs());
    if (!last.ok()) {
      spdlog::warn("event=improve_resume_refused path={} reason={}", LogValue(latest),
                   LogValue(last.status().ToString()));
    } else if (ArchitectureBytes(last->network.spec()) !=
               ArchitectureBytes(start->network.spec())) {
      spdlog::warn("event=improve_resume_refused path={} reason={}", LogValue(latest),
                   LogValue("another architecture than the start's"));
    } else {
      resumed_version = last->version;
      spdlog::info("event=improve_resume path={} version={}", LogValue(latest), resumed_version);
      start = std::move(last);
    }
  }
  auto ddpg = improve::PaDdpg::Create(start->network, DdpgOptions(options), options.batch);
  if (!ddpg.ok()) return ddpg.status();
  std::unique_ptr<Improvement> improvement(new Improvement(options, folder, std::move(*ddpg)));
  improvement->resumed_version_ = resumed_version;
  // The learning state (the critic, the targets, Adam, the counters) from improve_checkpoint.pb.
  // A damaged or mismatched one refuses the start: it is derived state, so nothing acknowledged
  // is lost by moving it aside, but a silent fresh critic would hide the operator's mistake.
  const std::string path = ImproveCheckpointPath(*folder);
  auto checkpoint = ReadImproveCheckpoint(*folder);
  if (!checkpoint.ok()) {
    return Status::Corruption(checkpoint.status().message() + " (" + kMoveAside + ")");
  }
  if (checkpoint->has_value()) {
    ImproveLearnerState s;
    Status restored = RestoreImproveCheckpoint(**checkpoint, &improvement->ddpg_, &s);
    if (!restored.ok()) {
      std::string m = path + ": " + restored.message() + " (" + kMoveAside + ")";
      return restored.code() == Status::Code::kCorruption ? Status::Corruption(std::move(m))
                                                          : Status::InvalidArgument(std::move(m));
    }
    improvement->sample_rng_.SetState(s.sample_rng);
    improvement->updates_.store(s.updates);
    improvement->pretrained_ = s.pretrained;
    improvement->rate_on_.store(s.pretrained);
    improvement->rate_base_.store(s.rate_base);
    improvement->rate_sampled_.store(s.rate_sampled);
    improvement->resumed_version_ = std::max(resumed_version, s.snapshot_version);
    spdlog::info(
        "event=improve_resume_checkpoint path={} updates={} version={} pretrained={} "
        "critic_updates={}",
        LogValue(path), s.updates, s.snapshot_version, s.pretrained,
        improvement->ddpg_.critic_updates());
  }
  return improvement;
}

Improvement::Improvement(const LearnerOptions& options, const StateFolder* folder,
                         improve::PaDdpg ddpg)
    : options_(options),
      o_(options.improve),
      folder_(folder),
      ddpg_(std::move(ddpg)),
      replay_(options.Features().Size(), options.improve.replay_capacity),
      pairer_(options.improve.gamma, ddpg_.actor().spec().outputs()),
      sample_rng_(Rng::DeriveSeed(options.seed, kSampleStream)) {}

void Improvement::Refill(const proto::Transition& t) {
  // The log holds what ingest validated; checked again, as nothing read from disk is trusted.
  if (t.has_played() &&
      (t.params_size() != net::kNumParams || CheckPlayed(t.played(), "record").has_value())) {
    ++refill_refused_;
    return;
  }
  pairer_.Add(t, &replay_);
}

void Improvement::Attach(transport::Socket publisher) {
  publisher_.emplace(std::move(publisher));
  replay_size_.store(replay_.size());
  const PairerCounters& c = pairer_.counters();
  spdlog::info(
      "event=improve_refill replay={} inserted={} trials={} unpaired={} unplayed={} refused={} "
      "pending_trials={} max_acting_version={} replay_capacity={} replay_bytes={}",
      replay_.size(), c.inserted, c.trials, c.unpaired, c.unplayed, refill_refused_,
      c.pending_trials, pairer_.max_acting_version(), replay_.capacity(),
      improve::Replay::BytesFor(replay_.state_size(), replay_.capacity()));
  if (rate_on_.load()) {
    rate_inserted_.store(replay_.inserted() - std::min(replay_.inserted(), rate_base_.load()));
  }
}

uint64_t Improvement::TuplesPerVersion() const {
  if (!o_.throttle || o_.lockstep_updates > 0) return 0;
  if (o_.tuples_per_version > 0) return o_.tuples_per_version;
  // What one version's updates sample, over the ratio: an actor that plays this many per version
  // keeps the ratio at --samples-per-insert, and always gives the next version's updates their
  // inserts (it plays on until the next version arrives).
  const double tuples =
      static_cast<double>(o_.publish_every) * options_.batch / o_.samples_per_insert;
  return std::max<uint64_t>(1, static_cast<uint64_t>(std::ceil(tuples)));
}

bool Improvement::CanSample(int n) const {
  return rate_on_.load() && static_cast<double>(rate_sampled_.load() + static_cast<uint64_t>(n)) <=
                                o_.samples_per_insert * static_cast<double>(rate_inserted_.load());
}

void Improvement::Offer(const proto::TransitionBatch& batch) {
  std::lock_guard lock(mu_);
  offered_.push_back(batch);
}

void Improvement::Take(const proto::TransitionBatch& batch) {
  last_insert_ = Clock::now();
  for (const proto::Transition& t : batch.transitions()) pairer_.Add(t, &replay_);
  ++batches_;
  replay_size_.store(replay_.size());
  if (rate_on_.load()) rate_inserted_.store(replay_.inserted() - rate_base_.load());
}

void Improvement::Pretrain() {
  const Clock::time_point start = Clock::now();
  improve::UpdateStats s;
  for (int64_t u = 0; u < o_.pretrain_updates; ++u) {
    replay_.Sample(options_.batch, sample_rng_, &batch_);
    s = ddpg_.UpdateCritic(batch_, /*monte_carlo=*/true);
  }
  pretrained_ = true;
  rate_base_.store(replay_.inserted());
  rate_inserted_.store(0);
  rate_sampled_.store(0);
  rate_on_.store(true);
  spdlog::info(
      "event=critic_pretrained trials={} replay={} updates={} last_loss={:.5f} mean_q={:.4f} "
      "seconds={:.2f}",
      pairer_.counters().trials, replay_.size(), o_.pretrain_updates, s.critic_loss, s.mean_q,
      Since(start));
}

bool Improvement::Update() {
  const int n = options_.batch;
  const uint64_t version = snapshot_version_.load();
  if (o_.max_lag == 0) {
    replay_.Sample(n, sample_rng_, &batch_);
    rate_sampled_.fetch_add(static_cast<uint64_t>(n));
  } else {
    // Rejection: uniform over the transitions within the bound.
    replay_.Sample(n, sample_rng_, &batch_);  // sizes batch_
    int kept = 0;
    for (int d = 0; d < kLagDraws && kept < n; ++d) {
      replay_.Sample(n, sample_rng_, &drawn_);
      rate_sampled_.fetch_add(static_cast<uint64_t>(n));
      for (int j = 0; j < n && kept < n; ++j) {
        const uint64_t v = drawn_.policy_versions[j];
        if (version - std::min(version, v) > o_.max_lag) {
          ++lag_rejected_;
          continue;
        }
        CopySample(drawn_, j, replay_.state_size(), &batch_, kept++);
      }
    }
    if (kept == 0) {
      ++lag_starved_;
      return false;
    }
    batch_.n = kept;
  }
  const improve::PolicyLag lag = improve::LagOf(batch_, version);
  lag_sum_ += lag.mean;
  lag_max_ = std::max(lag_max_, lag.max);
  const Clock::time_point t = Clock::now();
  stats_ = ddpg_.Update(batch_);
  update_seconds_ += Since(t);
  bin_q_.Add(stats_);
  q_push_.Add(stats_);
  sil_kept_ += stats_.sil_kept;
  sil_advantage_ += stats_.sil_advantage_sum;
  ++interval_updates_;
  updates_.fetch_add(1);
  return true;
}

Status Improvement::Publish(bool final) {
  net::SnapshotInfo info;
  info.version = snapshot_version_.load() + 1;
  info.samples_seen = updates_.load() * static_cast<uint64_t>(options_.batch);
  info.created_unix_ms = UnixMs();
  proto::WeightSnapshot snapshot;
  net::WriteSnapshot(ddpg_.actor(), info, &snapshot);
  snapshot.set_final(final);
  snapshot.set_improve_tuples_per_version(TuplesPerVersion());
  MIMIC_RETURN_IF_ERROR(proto::Encode(snapshot, &scratch_));
  MIMIC_RETURN_IF_ERROR(folder_->WriteSnapshot(scratch_, final));
  auto sent = publisher_->Send({transport::kSnapshotTopic, scratch_}, transport::Wait::kDontWait);
  if (!sent.ok()) return sent.status();
  last_published_.swap(scratch_);
  snapshot_version_.store(info.version);
  last_publish_ = Clock::now();
  if (final) {
    final_published_ = true;
    final_seen_ = subscribed_;
  }
  spdlog::info("event=snapshot version={} updates={} final={} bytes={} checksum={}", info.version,
               updates_.load(), final, last_published_.size(), snapshot.checksum());
  return Checkpoint();
}

Status Improvement::Checkpoint() {
  const ImproveLearnerState s{sample_rng_.state(), updates_.load(),   snapshot_version_.load(),
                              pretrained_,         rate_base_.load(), rate_sampled_.load()};
  return WriteImproveCheckpoint(*folder_, MakeImproveCheckpoint(ddpg_, s));
}

Status Improvement::GreetSubscribers() {
  for (;;) {
    auto received = publisher_->Recv(transport::Wait::kDontWait);
    if (!received.ok()) return received.status();
    if (!received->has_value()) break;
    const std::string_view frame = (*received)->frame(0);
    if (frame.empty()) continue;
    subscribed_ = frame[0] != 0;  // 0: the last subscriber of a topic left
    if (subscribed_) greet_pending_ = true;
  }
  if (!greet_pending_ || last_published_.empty()) return Status::Ok();
  if (last_greet_ && Clock::now() - *last_greet_ < kGreetInterval) return Status::Ok();
  auto sent =
      publisher_->Send({transport::kSnapshotTopic, last_published_}, transport::Wait::kDontWait);
  if (!sent.ok()) return sent.status();
  greet_pending_ = false;
  last_greet_ = Clock::now();
  if (final_published_) final_seen_ = true;
  spdlog::info("event=subscriber_greeted version={} final={}", snapshot_version_.load(),
               final_published_);
  return Status::Ok();
}

void Improvement::LogStats(double seconds) {
  const PairerCounters& c = pairer_.counters();
  // The critic against the returns of the freshest transitions (nearly the current policy's).
  improve::ValueCheck fresh;
  if (replay_.size() > 0) {
    replay_.Latest(static_cast<int>(std::min<size_t>(replay_.size(), kFreshTransitions)), &fresh_);
    fresh = ddpg_.CheckValues(fresh_);
  }

  const double n = static_cast<double>(std::max<uint64_t>(1, interval_updates_));
  spdlog::info(
      "event=improve updates={} version={} critic_loss={:.5f} q_mean={:.4f} target_mean={:.4f} "
      "actor_q={:.4f} bc_weight={:.4f} bc_loss={:.4f} samples_per_insert={:.3f} lag_mean={:.2f} "
      "lag_max={} lag_rejected={} lag_starved={} tuples_per_version={} republished={} "
      "updates_per_s={:.1f} "
      "update_seconds={:.2f} "
      "replay={} inserted={} trials={} unpaired={} pending_trials={} batches={} pretrained={} "
      "bin_q_kicks={} bin_q_differs={} bin_q_applied={} "
      "fresh_n={} fresh_q_played={:.4f} fresh_q_policy={:.4f} fresh_return={:.4f} "
      "fresh_bias={:.4f} push_dash={:.4g} push_turn={:.4g} push_tackle={:.4g} push_kick={:.4g} "
      "push_dash_power={:.4g} push_dash_dir={:.4g} push_turn_dir={:.4g} push_tackle_dir={:.4g} "
      "push_kick_power={:.4g} push_kick_dir={:.4g} sil_kept={:.4f} sil_advantage={:.4f}",
      updates_.load(), snapshot_version_.load(), stats_.critic_loss, stats_.mean_q,
      stats_.mean_target, stats_.actor_q, stats_.bc_weight, stats_.bc_loss,
      rate_on_.load() && rate_inserted_.load() > 0
          ? static_cast<double>(rate_sampled_.load()) / static_cast<double>(rate_inserted_.load())
          : 0.0,
      lag_sum_ / n, lag_max_, lag_rejected_, lag_starved_, TuplesPerVersion(), republished_,
      seconds > 0 ? static_cast<double>(interval_updates_) / seconds : 0.0, update_seconds_,
      replay_.size(), c.inserted, c.trials, c.unpaired, c.pending_trials, batches_, pretrained_,
      bin_q_.kicks, bin_q_.differs, bin_q_.applied, fresh.n, fresh.q_played, fresh.q_policy,
      fresh.mc_return, fresh.bias(), q_push_.Mean(0), q_push_.Mean(1), q_push_.Mean(2),
      q_push_.Mean(3), q_push_.Mean(4), q_push_.Mean(5), q_push_.Mean(6), q_push_.Mean(7),
      q_push_.Mean(8), q_push_.Mean(9),
      static_cast<double>(sil_kept_) / (n * static_cast<double>(options_.batch)),
      sil_kept_ > 0 ? sil_advantage_ / static_cast<double>(sil_kept_) : 0.0);
  interval_updates_ = 0;
  bin_q_ = {};
  q_push_ = {};
  sil_kept_ = 0;
  sil_advantage_ = 0.0;
  lag_sum_ = 0.0;
  lag_max_ = 0;
  update_seconds_ = 0.0;
}

Status Improvement::Run(const std::atomic<bool>& stop) {
  // The start mimic (or, after a restart, the policy starting again) as the first version.
  snapshot_version_.store(std::max(pairer_.max_acting_version(), resumed_version_));
  MIMIC_RETURN_IF_ERROR(Publish(/*final=*/false));
  spdlog::info(
      "event=improve_start from={} critic_hidden={} replay_capacity={} batch={} "
      "samples_per_insert={} max_lag={} pretrain_trials={} pretrain_updates={} bc_weight={} "
      "bc_decay_updates={} actor_lr={} critic_lr={} gamma={} tau={} publish_every={} updates={} "
      "lockstep_updates={} beta1={} clip_norm={} twin_critics={} target_noise={} "
      "target_noise_clip={} actor_every={} actor_start={} normalize_q={} q_filter={} "
      "q_params={} invert_gradients={} sil_weight={} sil_clip={} "
      "bin_q_weight={} bin_q_margin={} bin_q_top_k={}",
      LogValue(o_.from_scratch ? std::string("scratch") : o_.from),
      fmt::join(o_.critic_hidden, ","), o_.replay_capacity, options_.batch, o_.samples_per_insert,
      o_.max_lag, o_.pretrain_trials, o_.pretrain_updates, o_.bc_weight, o_.bc_decay_updates,
      o_.actor_lr, o_.critic_lr, o_.gamma, o_.tau, o_.publish_every, o_.updates,
      o_.lockstep_updates, o_.beta1, o_.clip_norm, o_.twin_critics, o_.target_noise,
      o_.target_noise_clip, o_.actor_every, o_.actor_start, o_.normalize_q, o_.q_filter,
      QParamsName(o_.q_params), o_.invert_gradients, o_.sil_weight, o_.sil_clip, o_.bin_q_weight,
      o_.bin_q_margin, o_.bin_q_top_k);
  Clock::time_point last_stats = Clock::now();
  std::optional<Clock::time_point> final_at;
  const auto limit_reached = [&] {
    return o_.updates > 0 && updates_.load() >= uint64_t(o_.updates);
  };
  const auto maybe_pretrain = [&] {
    if (!pretrained_ && pairer_.counters().trials >= o_.pretrain_trials && replay_.size() > 0) {
      Pretrain();
    }
  };
  while (!stop.load()) {
    MIMIC_RETURN_IF_ERROR(GreetSubscribers());
    {
      std::lock_guard lock(mu_);
      taking_.swap(offered_);
    }
    bool worked = !taking_.empty();
    for (const proto::TransitionBatch& b : taking_) {
      Take(b);
      if (o_.lockstep_updates > 0 && !final_published_) {
        // Exactly K updates per batch, then one snapshot: the same data gives the same bits.
        maybe_pretrain();
        if (pretrained_) {
          for (int k = 0; k < o_.lockstep_updates && !limit_reached(); ++k) Update();
        }
        MIMIC_RETURN_IF_ERROR(Publish(limit_reached()));
      }
    }
    taking_.clear();
    if (o_.lockstep_updates == 0 && !final_published_) {
      if (!pretrained_) {
        maybe_pretrain();
        // The same weights as a new version, now carrying the actors' tuple cap.
        if (pretrained_) MIMIC_RETURN_IF_ERROR(Publish(false));
      }
      // A slice of updates while the rate limit allows, then back to the inbox.
      for (int k = 0; k < 64 && pretrained_ && !limit_reached() && CanSample(options_.batch); ++k) {
        if (!Update()) break;
        worked = true;
        if (updates_.load() % static_cast<uint64_t>(o_.publish_every) == 0) {
          MIMIC_RETURN_IF_ERROR(Publish(false));
        }
      }
      if (limit_reached()) MIMIC_RETURN_IF_ERROR(Publish(/*final=*/true));
      // Liveness of the actors' cap: data-starved (no update possible, nothing new for a while,
      // after some batch came), the same weights go out as a new version, which lets capped
      // actors play on (e.g. before the pretraining's trials are in).
      const Clock::time_point quiet = std::max(last_insert_, last_publish_);
      if (!final_published_ && TuplesPerVersion() > 0 && batches_ > 0 &&
          !(pretrained_ && CanSample(options_.batch)) && Since(quiet) >= kStarvedRepublish) {
        ++republished_;
        MIMIC_RETURN_IF_ERROR(Publish(false));
      }
    }
    if (final_published_) {
      if (!final_at) {
        final_at = Clock::now();
        LogStats(Since(last_stats));
        last_stats = Clock::now();
      }
      // As imitation's: once the final snapshot went out to a subscriber, or --final-wait after.
      if (options_.exit_when_done && (final_seen_ || Since(*final_at) >= options_.final_wait_s)) {
        done_.store(true);
        return Status::Ok();
      }
    }
    if (options_.stats_every_s > 0 && Since(last_stats) >= options_.stats_every_s) {
      LogStats(Since(last_stats));
      last_stats = Clock::now();
    }
    if (!worked) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  LogStats(Since(last_stats));
  return Checkpoint();  // a clean stop (SIGINT, SIGTERM)
}

}  // namespace mimic::learner
