#include "actor/actor.h"

#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <utility>

#include "actor/hello.h"
#include "common/core/cpu.h"
#include "common/core/logging.h"
#include "common/env/task.h"
#include "common/net/kernels.h"

namespace mimic::actor {

using std::chrono::milliseconds;

Actor::~Actor() = default;

Result<std::unique_ptr<Actor>> Actor::Create(transport::Context& context,
                                             const ActorOptions& options) {
  MIMIC_RETURN_IF_ERROR(CheckOptions(options.collect));
  if (options.batch_size < 1) return Status::InvalidArgument("--batch-size must be at least 1");
  if (options.queue < 1) return Status::InvalidArgument("--queue must be at least 1");
  if (options.learner.empty() && options.record.empty()) {
    return Status::InvalidArgument("nowhere to put the transitions: give --learner or --record");
  }
  if (options.learner.empty() && options.collect.actor_id == 0) {
    return Status::InvalidArgument(
        "a record-only actor needs --actor-id: without a learner nobody assigns one");
  }
  const DaggerOptions& dagger = options.dagger;
  if (!(dagger.beta_p >= 0 && dagger.beta_p <= 1)) {
    return Status::InvalidArgument("--beta-p must be in [0, 1]");
  }
  if (!dagger.snapshots.empty() && options.learner.empty()) {
    return Status::InvalidArgument(
        "--mimic-from needs --learner (DAgger's rounds are the learner's)");
  }
  if (options.collect.improve.on && options.dagger.snapshots.empty()) {
    return Status::InvalidArgument(
        "--improve needs --mimic-from (the improving policy's snapshots)");
  }
  if (!options.collect.rollout.shot_y.empty() && options.dagger.snapshots.empty()) {
    return Status::InvalidArgument(
        "--rollout-shot-y needs --mimic-from (the mimic that plays the rollouts)");
  }
  if (options.improve.lockstep && !options.collect.improve.on) {
    return Status::InvalidArgument("--improve-lockstep needs --improve");
  }
  std::unique_ptr<Actor> actor(new Actor(options));
  if (!dagger.snapshots.empty()) {
    auto feed = transport::SnapshotFeed::Connect(context, dagger.snapshots, options.delivery.curve);
    if (!feed.ok()) return feed.status();
    actor->feed_.emplace(std::move(*feed));
  }
  if (!options.learner.empty()) {
    DeliveryOptions d = options.delivery;
    d.endpoint = options.learner;
    d.max_queue = options.queue;
    d.hello = MakeHello(options.collect.actor_id, "actor", KindOf(options.collect));
    auto delivery = Delivery::Create(context, std::move(d));
    if (!delivery.ok()) return delivery.status();
    actor->delivery_ = std::move(*delivery);
  }
  if (!options.record.empty()) {
    auto recorder = StreamRecorder::Open(
        options.record, options.file_system ? options.file_system : storage::FileSystem::Default());
    if (!recorder.ok()) return recorder.status();
    actor->recorder_ = std::move(*recorder);
  }
  return actor;
}

Status Actor::Start(const StopFn& stop) {
  uint64_t next_sequence = 1;
  uint64_t next_trial_id = 0;
  const bool assigned = options_.collect.actor_id == 0;
  if (delivery_) {
    auto reply = delivery_->ConnectUntil(stop);
    if (!reply.ok()) return reply.status();
    next_sequence = reply->stored_sequence + 1;
    next_trial_id = reply->next_trial_id;
    if (assigned) {
      // Batches, transitions and the trials' seed stream all take the learner's id.
      options_.collect.actor_id = reply->actor_id;
      batcher_ = Batcher(reply->actor_id, options_.batch_size, next_sequence);
    }
  } else {
    next_sequence = recorder_->last_sequence() + 1;
    next_trial_id = recorder_->next_trial_id();
  }
  batcher_.set_next_sequence(next_sequence);
  auto collector = Collector::Create(options_.collect, next_trial_id);
  if (!collector.ok()) return collector.status();
  collector_ = std::move(*collector);
  spdlog::info(
      "event=start actor_id={} assigned={} next_sequence={} next_trial_id={} task={} teacher={} "
      "curve={} rollout_shot_y={} rollout_samples={} rollout_confidence={}",
      options_.collect.actor_id, assigned, next_sequence, next_trial_id,
      env::TaskName(options_.collect.task), options_.collect.teacher,
      options_.delivery.curve.role == transport::CurveOptions::Role::kNone ? "off" : "on",
      options_.collect.rollout.shot_y.empty()
          ? "none"
          : fmt::format("{}", fmt::join(options_.collect.rollout.shot_y, ",")),
      options_.collect.rollout.samples, options_.collect.rollout.confidence);
  spdlog::info("event=cpu {} {}", DescribeCpu(ThisCpu()), net::DescribeKernels());
  const ImproveCollectOptions& im = options_.collect.improve;
  if (im.on) {
    spdlog::info(
        "event=improve_start reward={} epsilon_start={} epsilon_end={} sigma_start={} "
        "sigma_end={} schedule_trials={} teacher_trials={} lockstep={}",
        improve::RewardKindName(im.reward), im.epsilon.start, im.epsilon.end, im.sigma.start,
        im.sigma.end, im.epsilon.steps, im.teacher_trials, options_.improve.lockstep);
  }
  return Status::Ok();
}

bool Actor::TrialsPlayed() const {
  return options_.trials > 0 && !collector_->in_trial() &&
         collector_->next_trial_id() >= options_.trials;
}

bool Actor::NoMoreTrials() const {
  if (CollectionOver()) return true;  // anything more would be refused: stop mid-trial
  const bool between_trials = !collector_->in_trial();
  return TrialsPlayed() || (final_seen_ && between_trials) || (between_trials && CollectionFull());
}

bool Actor::CollectionOver() const {
  if (!delivery_) return false;
  const LearnerView& view = delivery_->learner_view();
  return view.collect_until > 0 && view.dataset_size >= view.collect_until;
}

bool Actor::CollectionFull() const {
  if (!delivery_) return false;
  const uint64_t until = delivery_->learner_view().collect_until;
  return until > 0 && ProjectedDatasetSize() >= until;
}

uint64_t Actor::ProjectedDatasetSize() const {
  return delivery_->learner_view().dataset_size + delivery_->queued_transitions() +
         batcher_.transitions();
}

bool Actor::done() const {
  return NoMoreTrials() && batcher_.empty() && (!delivery_ || delivery_->idle());
}

Status Actor::TakeSnapshots() {
  auto taken = feed_->TakeNewest([](const std::string& reason) {
    spdlog::warn("event=snapshot_garbage reason={}", LogValue(reason));
  });
  if (!taken.ok()) return taken.status();
  if (!*taken) return Status::Ok();
  const proto::WeightSnapshot& snapshot = **taken;
  if (snapshot.final()) final_seen_ = true;
  if (options_.collect.improve.on) return TakeActingSnapshot(snapshot);
  // A DAgger learner (one that says where rounds end) numbers its rounds: a round-0 snapshot is
  // behaviour cloning still training, and the teacher collects round 0 alone; each later round's
  // first snapshot is that round's mimic. From a plain learner every newer snapshot plays, as
  // round 1.
  const bool rounds = snapshot.round_collect_until() > 0;
  if (rounds && snapshot.dagger_round() == 0) return Status::Ok();
  const uint32_t round = rounds ? snapshot.dagger_round() : 1;
  if (snapshot.version() <= mimic_version_ ||
      (rounds && mimic_version_ > 0 && round <= mimic_round_)) {
    return Status::Ok();
  }
  auto policy = policies::MakeMimicPolicy(snapshot, options_.dagger.precision);
  Status bad;
  if (!policy.ok()) {
    bad = policy.status();
  } else if (!((*policy)->feature_spec() ==
               env::FeatureSpecOf(options_.collect.task, options_.collect.profile))) {
    bad = Status::InvalidArgument(
        "snapshot takes " + std::to_string((*policy)->feature_spec().Size()) +
        " features; this actor's task gives " + std::to_string(collector_->feature_size()));
  }
  if (!bad.ok()) {
    ++bad_snapshots_;
    spdlog::warn("event=bad_snapshot version={} bad_snapshots={} reason={}", snapshot.version(),
                 bad_snapshots_, LogValue(bad.ToString()));
    return Status::Ok();
  }
  MimicMix mix;
  mix.policy = std::move(*policy);
  mix.version = snapshot.version();
  mix.round = round;
  mix.beta = std::pow(options_.dagger.beta_p, static_cast<double>(round));
  mix.per_trial = options_.dagger.per_trial;
  mimic_version_ = mix.version;
  mimic_round_ = round;
  mimic_collect_until_ = snapshot.round_collect_until();
  spdlog::info(
      "event=mimic version={} round={} beta={:.4f} per_trial={} precision={} collect_until={} "
      "final={}",
      mix.version, round, mix.beta, mix.per_trial,
      policies::MimicPrecisionName(options_.dagger.precision), mimic_collect_until_,
      snapshot.final());
  collector_->SetMimic(std::move(mix));
  return Status::Ok();
}

Status Actor::TakeActingSnapshot(const proto::WeightSnapshot& snapshot) {
  if (snapshot.version() <= mimic_version_) return Status::Ok();
  auto net = net::InferenceNet::FromSnapshot(snapshot, collector_->feature_size(), 1);
  if (!net.ok()) {
    ++bad_snapshots_;
    spdlog::warn("event=bad_snapshot version={} bad_snapshots={} reason={}", snapshot.version(),
                 bad_snapshots_, LogValue(net.status().ToString()));
    return Status::Ok();
  }
  mimic_version_ = snapshot.version();
  // The learner's rate limit: at most this many tuples with this version (0: no cap).
  tuples_per_version_ = snapshot.improve_tuples_per_version();
  version_tuples_from_ = collector_->counters().transitions;
  collector_->SetActing(
      ActingNet{std::make_shared<net::InferenceNet>(std::move(*net)), snapshot.version()});
  spdlog::info(
      "event=acting version={} epsilon={:.4f} sigma={:.4f} next_trial_id={} tuples_per_version={}",
      mimic_version_, collector_->epsilon(), collector_->sigma(), collector_->next_trial_id(),
      tuples_per_version_);
  return Status::Ok();
}

bool Actor::WaitingForLearner() {
  if (options_.improve.lockstep) return mimic_version_ < batches_ + 1;
  const bool capped =
      tuples_per_version_ > 0 &&
      collector_->counters().transitions - version_tuples_from_ >= tuples_per_version_;
  if (capped && !throttled_) {
    ++throttles_;
    spdlog::debug("event=throttled version={} tuples_per_version={} throttles={}", mimic_version_,
                  tuples_per_version_, throttles_);
  }
  throttled_ = capped;
  return capped;
}

bool Actor::RoundCollected() const {
  if (!delivery_) return false;
  const LearnerView& view = delivery_->learner_view();
  if (view.round_collect_until == 0) return false;  // not a DAgger learner: no rounds to keep
  // The round this actor collects: its mimic's, or behaviour cloning's (0) before any.
  const uint32_t round = mimic_version_ > 0 ? mimic_round_ : 0;
  if (view.dagger_round > round) return true;  // the learner is ahead: wait for its snapshot
  const uint64_t until = mimic_version_ > 0 ? mimic_collect_until_ : view.round_collect_until;
  return ProjectedDatasetSize() >= until;
}

Status Actor::Hand(proto::TransitionBatch batch) {
  if (recorder_) MIMIC_RETURN_IF_ERROR(recorder_->Write(batch));
  if (delivery_) MIMIC_RETURN_IF_ERROR(delivery_->Enqueue(batch));
  ++batches_;
  return Status::Ok();
}

Status Actor::Turn(int cycles, milliseconds wait) {
  bool paused = false;
  if (feed_) MIMIC_RETURN_IF_ERROR(TakeSnapshots());
  for (int i = 0; i < cycles; ++i) {
    if (batcher_.full()) {
      if (!Room()) {
        paused = true;  // the learner is behind: wait for acks instead of playing on
        break;
      }
      MIMIC_RETURN_IF_ERROR(Hand(batcher_.Take()));
    }
    if (options_.collect.improve.on && !collector_->in_trial()) {
      // Improvement: each trial's tuples go on at its end (the learner pairs a trial's steps
      // and needs its terminal one), and with lockstep the next waits for the learner.
      if (!batcher_.empty()) {
        if (!Room()) {
          paused = true;
          break;
        }
        MIMIC_RETURN_IF_ERROR(Hand(batcher_.Take()));
      }
      if (!NoMoreTrials() && WaitingForLearner()) {
        paused = true;
        break;
      }
    }
    if (NoMoreTrials()) break;
    if (feed_ && !options_.collect.improve.on && !collector_->in_trial()) {
      const bool collected = RoundCollected();
      if (collected != waiting_for_round_) {
        spdlog::info("event={} round={} dataset={} queued_tuples={}",
                     collected ? "round_collected" : "round_open", mimic_round_,
                     delivery_->learner_view().dataset_size, delivery_->queued_transitions());
        waiting_for_round_ = collected;
      }
      if (collected) {
        paused = true;
        // The round's last tuples go now: the learner waits for them.
        if (!batcher_.empty() && Room()) MIMIC_RETURN_IF_ERROR(Hand(batcher_.Take()));
        break;
      }
    }
    MIMIC_RETURN_IF_ERROR(collector_->Step(batcher_));
  }
  const bool over = NoMoreTrials();
  if (over && !batcher_.empty() && Room()) MIMIC_RETURN_IF_ERROR(Hand(batcher_.Take()));
  if (delivery_) return delivery_->Pump(paused || over ? wait : milliseconds(0));
  return Status::Ok();
}

Status Actor::Drain(milliseconds grace) {
  const Clock::TimePoint deadline = clock_->Now() + grace;
  if (!batcher_.empty() && Room()) MIMIC_RETURN_IF_ERROR(Hand(batcher_.Take()));
  Status st;
  while (delivery_ && !delivery_->idle() && st.ok()) {
    const auto left = std::chrono::duration_cast<milliseconds>(deadline - clock_->Now());
    if (left.count() <= 0) break;
    st = delivery_->Pump(std::min(left, milliseconds(50)));
  }
  if (recorder_) {
    Status synced = recorder_->Sync();
    if (st.ok()) st = synced;
  }
  return st;
}

void Actor::LogStats(double seconds) {
  const CollectorCounters& c = collector_->counters();
  const double trials_per_s = seconds > 0 ? static_cast<double>(c.trials - last_trials_) / seconds : 0;
  const double tuples_per_s =
      seconds > 0 ? static_cast<double>(c.transitions - last_tuples_) / seconds : 0;
  last_trials_ = c.trials;
  last_tuples_ = c.transitions;
  const DeliveryCounters d = delivery_ ? delivery_->counters() : DeliveryCounters{};
  spdlog::info(
      "event=stats trials={} trials_per_s={:.2f} tuples={} tuples_per_s={:.1f} acked={} "
      "batches={} queued={} resent={} duplicates={} refused={} reconnects={} garbage={} "
      "skipped={} clamped={} next_trial_id={} mimic_version={} mimic_round={} mimic_steps={} "
      "explored_actions={} rollout_labels={} epsilon={:.4f} sigma={:.4f} throttles={}",
      c.trials, trials_per_s, c.transitions, tuples_per_s, d.acked_transitions, batches_,
      delivery_ ? delivery_->queued() : 0, d.resent, d.duplicates, d.refused, d.reconnects,
      d.garbage, c.skipped, c.clamped, collector_->next_trial_id(), mimic_version_, mimic_round_,
      c.mimic_steps, c.explored_actions, c.rollout_labels, collector_->epsilon(),
      collector_->sigma(), throttles_);
}

void Actor::ExportMetrics() {
  metrics::Board* board = options_.metrics.get();
  if (board == nullptr) return;
  using metrics::Kind;
  board->Define("mimic_actor_trials_total", Kind::kCounter, "Trials played to their end");
  board->Define("mimic_actor_tuples_played_total", Kind::kCounter, "Tuples recorded");
  board->Define("mimic_actor_tuples_acknowledged_total", Kind::kCounter,
                "Tuples the learner acknowledged (stored, or stored before)");
  board->Define("mimic_actor_batches_total", Kind::kCounter,
                "Batches, by event: sent, resent, acknowledged, duplicate, refused, "
                "collection_done");
  board->Define("mimic_actor_reconnects_total", Kind::kCounter,
                "Fresh connections to the learner after the first");
  board->Define("mimic_actor_queue_batches", Kind::kGauge,
                "Batches waiting for the learner's Ack (play pauses at --queue)");
  board->Define("mimic_actor_connected", Kind::kGauge, "1 while the learner answers");
  board->Define("mimic_actor_mimic_version", Kind::kGauge,
                "DAgger: the snapshot playing beside the teacher (0: none)");
  const metrics::Labels id = {{"actor_id", std::to_string(options_.collect.actor_id)}};
  const CollectorCounters c = collector_ ? collector_->counters() : CollectorCounters{};
  board->Set("mimic_actor_trials_total", id, static_cast<double>(c.trials));
  board->Set("mimic_actor_tuples_played_total", id, static_cast<double>(c.transitions));
  board->Set("mimic_actor_mimic_version", id, static_cast<double>(mimic_version_));
  if (!delivery_) return;
  const DeliveryCounters& d = delivery_->counters();
  board->Set("mimic_actor_tuples_acknowledged_total", id, static_cast<double>(d.acked_transitions));
  const std::pair<const char*, uint64_t> batches[] = {
      {"sent", d.sent},          {"resent", d.resent},
      {"acknowledged", d.acked}, {"duplicate", d.duplicates},
      {"refused", d.refused},    {"collection_done", d.collection_done}};
  for (const auto& [event, n] : batches) {
    metrics::Labels labels = id;
    labels.emplace_back("event", event);
    board->Set("mimic_actor_batches_total", labels, static_cast<double>(n));
  }
  board->Set("mimic_actor_reconnects_total", id, static_cast<double>(d.reconnects));
  board->Set("mimic_actor_queue_batches", id, static_cast<double>(delivery_->queued()));
  board->Set("mimic_actor_connected", id, delivery_->connected() ? 1.0 : 0.0);
}

Status Actor::Run(const StopFn& stop) {
  MIMIC_RETURN_IF_ERROR(Start(stop));
  Clock::TimePoint last_stats = clock_->Now();
  Clock::TimePoint last_export = clock_->Now();
  ExportMetrics();
  Status st;
  while (st.ok() && !done() && !(stop && stop())) {
    st = Turn(64, milliseconds(100));
    if (clock_->Now() - last_export >= std::chrono::seconds(1)) {
      ExportMetrics();
      last_export = clock_->Now();
    }
    const double since = std::chrono::duration<double>(clock_->Now() - last_stats).count();
    if (options_.stats_every_s > 0 && since >= options_.stats_every_s) {
      LogStats(since);
      last_stats = clock_->Now();
    }
  }
  if (!done()) {
    // Stopped (or failed): deliver what is queued for a little while.
    Status drained = Drain(options_.shutdown_grace);
    if (st.ok()) st = drained;
  } else if (recorder_) {
    MIMIC_RETURN_IF_ERROR(recorder_->Sync());
  }
  LogStats(std::chrono::duration<double>(clock_->Now() - last_stats).count());
  ExportMetrics();
  // The id is free for the next process at once (a restart need not wait for a timeout).
  if (delivery_) delivery_->Close(milliseconds(200));
  return st;
}

}  // namespace mimic::actor
