#include "learner/training.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <thread>
#include <utility>
#include <vector>

#include "common/core/logging.h"
#include "proto/codec.h"

namespace mimic::learner {
namespace {

using Clock = std::chrono::steady_clock;

// Minibatches per TrainSteps call: short enough that a stop request is seen within a fraction of
// a second even for the paper's network.
constexpr int64_t kStepsPerCall = 20;
constexpr auto kGreetInterval = std::chrono::milliseconds(500);

uint64_t UnixMs() {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}

nlohmann::json MetricsJson(const net::Metrics& m) {
  return {{"softmax_loss", m.softmax_loss},
          {"euclidean_loss", m.euclidean_loss},
          {"accuracy", m.accuracy},
          {"action_accuracy", m.action_accuracy},
          {"action_count", m.action_count},
          {"param_deviation", m.param_deviation},
          {"samples", m.samples}};
}

// The held-out pass is never split by a resume, so its per-slot Euclidean losses are exact (a
// checkpoint does not carry the training epoch's).
nlohmann::json HeldoutJson(const net::Metrics& m) {
  nlohmann::json j = MetricsJson(m);
  j["param_euclidean"] = m.param_euclidean;
  return j;
}

nlohmann::json TensorsJson(const std::vector<net::TensorDiagnostics>& tensors) {
  nlohmann::json out = nlohmann::json::array();
  for (const net::TensorDiagnostics& d : tensors) {
    out.push_back({{"name", d.name},
                   {"size", d.size},
                   {"weight_norm", d.weight_norm},
                   {"update_norm", d.update_norm},
                   {"grad_rms", d.grad_rms},
                   {"delta_rms", d.delta_rms},
                   {"rate_mean", d.rate_mean},
                   {"rate_max", d.rate_max},
                   {"softmax_grad_norm", d.softmax_grad_norm},
                   {"euclidean_grad_norm", d.euclidean_grad_norm}});
  }
  return out;
}

net::Metrics MetricsFromJson(const nlohmann::json& j) {
  net::Metrics m;
  m.softmax_loss = j.value("softmax_loss", 0.0);
  m.euclidean_loss = j.value("euclidean_loss", 0.0);
  m.accuracy = j.value("accuracy", 0.0);
  m.samples = j.value("samples", uint64_t{0});
  if (j.contains("action_accuracy")) m.action_accuracy = j["action_accuracy"];
  if (j.contains("action_count")) m.action_count = j["action_count"];
  if (j.contains("param_deviation")) m.param_deviation = j["param_deviation"];
  if (j.contains("param_euclidean")) m.param_euclidean = j["param_euclidean"];
  return m;
}

}  // namespace

Result<std::unique_ptr<Training>> Training::Create(const LearnerOptions& options,
                                                   const StateFolder* folder,
                                                   const net::Dataset* dataset,
                                                   transport::Socket publisher,
                                                   std::function<CommitPoint()> commit_point) {
  net::TrainerOptions t;
  t.network = options.Network();
  t.batch_size = options.batch;
  t.seed = options.seed;
  const DaggerSchedule dagger = options.Dagger();
  t.epochs = dagger.on() ? dagger.total_epochs() : options.epochs;
  if (dagger.on()) {
    // Each round trains its aggregate from the top of the learning-rate schedule.
    t.lr_restart_first = dagger.bc_epochs;
    t.lr_restart_every = dagger.round_epochs;
  }
  t.holdout_fraction = options.holdout;
  t.holdout_split = options.holdout_split;
  t.epoch_order = options.epoch_order;
  t.lr_step_epochs = options.lr_step_epochs;
  t.lr_gamma = static_cast<float>(options.lr_gamma);
  t.loss.param_weight = options.param_loss_weights;
  t.loss.circular_directions = options.circular_directions;
  t.threads = options.threads;
  auto trainer = net::Trainer::Create(t, dataset);
  if (!trainer.ok()) return trainer.status();
  return std::unique_ptr<Training>(new Training(options, folder, dataset, std::move(*trainer),
                                                std::move(publisher), std::move(commit_point)));
}

Training::Training(const LearnerOptions& options, const StateFolder* folder,
                   const net::Dataset* dataset, std::unique_ptr<net::Trainer> trainer,
                   transport::Socket publisher, std::function<CommitPoint()> commit_point)
    : options_(options),
      folder_(folder),
      dataset_(dataset),
      trainer_(std::move(trainer)),
      publisher_(std::move(publisher)),
      commit_point_(std::move(commit_point)),
      dagger_(options.Dagger()),
      average_(options.average_decay) {}

Status Training::Resume(const std::optional<proto::Checkpoint>& maybe_checkpoint) {
  // A fresh run trains every epoch again, so no old epoch line stays.
  if (!maybe_checkpoint) return TrimTrainLog(0);
  const proto::Checkpoint& checkpoint = *maybe_checkpoint;
  MIMIC_RETURN_IF_ERROR(trainer_->RestoreState(TrainerStateOf(checkpoint)));
  if (options_.average_decay > 0 && checkpoint.has_average()) {
    MIMIC_RETURN_IF_ERROR(average_.Restore(checkpoint.average()));
  }
  snapshot_version_.store(checkpoint.snapshot_version());
  if (dagger_.on()) dagger_round_.store(dagger_.RoundOf(trainer_->epochs_done()));
  MIMIC_RETURN_IF_ERROR(TrimTrainLog(trainer_->epochs_done()));
  spdlog::info("event=checkpoint_restored epoch={} epoch_position={} samples_seen={} "
               "snapshot_version={} dataset_records={}",
               trainer_->epochs_done(), trainer_->epoch_position(), trainer_->samples_seen(),
               checkpoint.snapshot_version(), checkpoint.dataset_records());
  return Status::Ok();
}

Status Training::TrimTrainLog(uint32_t epochs_done) {
  last_epoch_.reset();
  auto log = folder_->ReadTrainLog();
  if (!log.ok()) return log.status();
  if (log->lines.empty() && log->bad_lines == 0) return Status::Ok();  // no file yet
  std::vector<std::string> kept;
  for (const storage::JsonLine& line : log->lines) {
    const nlohmann::json& j = line.value;
    if (j.value("epoch", 0u) > epochs_done || j.value("epoch", 0u) == 0) continue;
    kept.push_back(line.text);
    net::EpochReport report;
    report.epoch = j.value("epoch", 0u);
    report.samples_seen = j.value("samples_seen", uint64_t{0});
    report.dataset_size = j.value("dataset_size", uint64_t{0});
    if (j.contains("train")) report.train = MetricsFromJson(j["train"]);
    if (j.contains("heldout")) report.heldout = MetricsFromJson(j["heldout"]);
    last_epoch_ = report;
  }
  return folder_->ReplaceTrainLog(kept);
}

Status Training::AppendEpochLine(const net::EpochReport& e) {
  nlohmann::json j = {{"epoch", e.epoch},
                      {"samples_seen", e.samples_seen},
                      {"dataset_size", e.dataset_size},
                      {"unix_ms", UnixMs()},
                      {"train", MetricsJson(e.train)},
                      {"heldout", HeldoutJson(e.heldout)},
                      {"learning_rate", e.learning_rate},
                      {"tensors", TensorsJson(trainer_->epoch_diagnostics())}};
  return folder_->AppendTrainLine(j);
}

void Training::FoldAverage(bool exported) {
  if (average_.step() == trainer_->steps() && !average_.empty()) return;  // folded already
  if (!exported) trainer_->ExportSnapshot(0, 0, &raw_);
  average_.Update(raw_, trainer_->steps());
}

Status Training::Publish(bool final) {
  proto::WeightSnapshot snapshot;
  const uint64_t version = snapshot_version_.load() + 1;
  trainer_->ExportSnapshot(version, UnixMs(), &raw_);
  if (options_.average_decay > 0) {
    FoldAverage(/*exported=*/true);
    average_.Export(raw_, &snapshot);
  } else {
    snapshot = raw_;
  }
  if (last_epoch_) {
    last_epoch_->train.ToProto(snapshot.mutable_train());
    last_epoch_->heldout.ToProto(snapshot.mutable_heldout());
  }
  snapshot.set_final(final);
  if (dagger_.on()) {
    const uint32_t round = dagger_.RoundOf(trainer_->epochs_done());
    snapshot.set_dagger_round(round);
    snapshot.set_round_collect_until(dagger_.CollectUntil(round));
  }
  MIMIC_RETURN_IF_ERROR(proto::Encode(snapshot, &scratch_));
  // Files first: a subscriber told about version N can always read it from latest.pb.
  MIMIC_RETURN_IF_ERROR(folder_->WriteSnapshot(scratch_, final));
  // PUB never blocks: a slow subscriber misses versions and keeps only the latest anyway.
  auto sent = publisher_.Send({transport::kSnapshotTopic, scratch_}, transport::Wait::kDontWait);
  if (!sent.ok()) return sent.status();
  last_published_.swap(scratch_);
  snapshot_version_.store(version);
  if (final) {
    final_published_ = true;
    final_seen_ = subscribed_;
  }
  spdlog::info(
      "event=snapshot version={} samples_seen={} epoch={} final={} bytes={} dagger_round={}",
      version, trainer_->samples_seen(), trainer_->epochs_done(), final, last_published_.size(),
      snapshot.dagger_round());
  return Status::Ok();
}

Status Training::GreetSubscribers() {
  for (;;) {
    auto received = publisher_.Recv(transport::Wait::kDontWait);
    if (!received.ok()) return received.status();
    if (!received->has_value()) break;
    const std::string_view frame = (*received)->frame(0);
    if (frame.empty()) continue;
    if (frame[0] == 0) {  // the last subscriber of a topic left
      subscribed_ = false;
      continue;
    }
    subscribed_ = true;
    greet_pending_ = true;
  }
  // At most one greeting per kGreetInterval, however many subscribe: a snapshot is megabytes, and
  // a flood of subscriptions must not turn into a flood of sends.
  if (!greet_pending_ || last_published_.empty()) return Status::Ok();
  const auto now = Clock::now();
  if (last_greet_ && now - *last_greet_ < kGreetInterval) return Status::Ok();
  auto sent =
      publisher_.Send({transport::kSnapshotTopic, last_published_}, transport::Wait::kDontWait);
  if (!sent.ok()) return sent.status();
  greet_pending_ = false;
  last_greet_ = now;
  if (final_published_) final_seen_ = true;
  spdlog::info("event=subscriber_greeted version={} final={}", snapshot_version_.load(),
               final_published_);
  return Status::Ok();
}

Status Training::Checkpoint() {
  const auto start = Clock::now();
  const CommitPoint point = commit_point_();
  // Nothing new since the last one (e.g. at shutdown right after the final epoch's): a
  // checkpoint of the separated network is 78 MB, not worth writing twice.
  const WrittenCheckpoint now{trainer_->steps(), snapshot_version_.load(), point.records,
                              point.bytes, point.cursors};
  if (last_checkpoint_ && *last_checkpoint_ == now) return Status::Ok();
  net::TrainerState state;
  trainer_->SaveState(&state);
  proto::WeightSnapshot average;
  const bool averaged = options_.average_decay > 0 && !average_.empty();
  if (averaged) average_.Save(&average);
  const proto::Checkpoint c = MakeCheckpoint(std::move(state), point, snapshot_version_.load(),
                                             averaged ? &average : nullptr);
  MIMIC_RETURN_IF_ERROR(folder_->WriteCheckpoint(c));
  last_checkpoint_ = now;
  spdlog::info(
      "event=checkpoint epoch={} epoch_position={} samples_seen={} dataset_records={} "
      "bytes={} ms={:.1f}",
      trainer_->epochs_done(), trainer_->epoch_position(), trainer_->samples_seen(), point.records,
      c.ByteSizeLong(), std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  return Status::Ok();
}

Status Training::Run(const std::atomic<bool>& stop) {
  const bool fixed_epochs = options_.epochs > 0;
  // A resumed run has started already, whatever the dataset holds.
  bool started = trainer_->samples_seen() > 0 || trainer_->epochs_done() > 0;
  samples_trained_.store(trainer_->samples_seen());
  epochs_trained_.store(trainer_->epochs_done());
  bool finished = false;
  bool logged_no_samples = false;
  int64_t since_snapshot = 0;
  auto last_checkpoint = Clock::now();
  const auto checkpoint_due = [&] {
    return options_.checkpoint_every_s > 0 &&
           std::chrono::duration<double>(Clock::now() - last_checkpoint).count() >=
               options_.checkpoint_every_s;
  };
  const auto checkpoint_if_due = [&]() -> Status {
    if (!checkpoint_due()) return Status::Ok();
    MIMIC_RETURN_IF_ERROR(Checkpoint());
    last_checkpoint = Clock::now();
    return Status::Ok();
  };
  std::optional<Clock::time_point> final_at;
  int64_t logged_round_wait = -1;  // the round whose wait was logged
  // The training rate since the last epoch line: time inside the trainer's steps (its held-out
  // evaluation included), against all the time since the first step or that line, and the
  // samples trained meanwhile.
  Clock::duration rate_train_time{};
  std::optional<Clock::time_point> rate_since;
  net::TeamWaits rate_waits_from;
  uint64_t rate_steps_from = 0;
  uint64_t rate_samples_from = 0;
  while (!stop.load()) {
    MIMIC_RETURN_IF_ERROR(GreetSubscribers());
    if (!started) {
      if (dataset_->size() < options_.min_samples) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      started = true;
      spdlog::info("event=training_start dataset={} min_samples={}", dataset_->size(),
                   options_.min_samples);
    }
    if (finished) {
      // A resumed run that had finished: its final snapshot is published once more.
      if (!final_published_) MIMIC_RETURN_IF_ERROR(Publish(/*final=*/true));
      if (!final_at) final_at = Clock::now();
      const double waited = std::chrono::duration<double>(Clock::now() - *final_at).count();
      // A collection limit ends the run only once it is reached (training may start earlier,
      // with --min-samples below it), so no actor is left without a learner mid-collection.
      const bool collected =
          options_.stop_after_tuples == 0 || dataset_->size() >= options_.stop_after_tuples;
      if (options_.exit_when_done && collected &&
          (final_seen_ || waited >= options_.final_wait_s)) {
        if (!final_seen_) {
          spdlog::warn("event=final_unseen waited_s={:.1f} reason=no_subscriber", waited);
        }
        done_.store(true);
        return Status::Ok();
      }
      MIMIC_RETURN_IF_ERROR(checkpoint_if_due());
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    if (dagger_.on() && !trainer_->in_epoch()) {
      // DAgger: a round's epochs start once its tuples are in (the actors collect meanwhile).
      const uint32_t round = dagger_.RoundOf(trainer_->epochs_done());
      const uint64_t until = dagger_.CollectUntil(round);
      if (dataset_->size() < until) {
        if (logged_round_wait != round) {
          spdlog::info("event=round_wait round={} dataset={} until={}", round, dataset_->size(),
                       until);
          logged_round_wait = round;
        }
        MIMIC_RETURN_IF_ERROR(checkpoint_if_due());
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      if (logged_round_wait == round) {
        spdlog::info("event=round_start round={} dataset={} epochs_done={}", round,
                     dataset_->size(), trainer_->epochs_done());
        logged_round_wait = -1;
      }
    }
    const int64_t steps = dagger_.on()
                              ? kStepsPerCall
                              : std::min(kStepsPerCall, options_.snapshot_every - since_snapshot);
    const auto step_start = Clock::now();
    if (!rate_since) {
      rate_since = step_start;
      rate_samples_from = trainer_->samples_seen();
      rate_waits_from = trainer_->team_waits();
      rate_steps_from = trainer_->steps();
    }
    Result<net::StepReport> r = trainer_->TrainSteps(std::max<int64_t>(steps, 1));
    rate_train_time += Clock::now() - step_start;
    if (!r.ok()) {
      if (r.status().code() != Status::Code::kFailedPrecondition) return r.status();
      // No training samples yet (everything so far is held out): wait for more.
      if (!logged_no_samples) {
        spdlog::info("event=training_wait reason={}", LogValue(r.status().message()));
        logged_no_samples = true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    since_snapshot += r->steps;
    finished = r->finished;
    samples_trained_.store(trainer_->samples_seen());
    epochs_trained_.store(trainer_->epochs_done());
    // DAgger: one snapshot per round, the policy the next round collects with.
    const bool round_done =
        dagger_.on() && r->epoch_done &&
        dagger_.RoundOf(trainer_->epochs_done()) != dagger_.RoundOf(trainer_->epochs_done() - 1);
    const bool publish =
        dagger_.on() ? round_done : r->epoch_done || since_snapshot >= options_.snapshot_every;
    // Publish folds the weights it exports anyway; fold here only between snapshots.
    if (!publish && options_.average_decay > 0 &&
        trainer_->steps() >= average_.step() + static_cast<uint64_t>(options_.average_every)) {
      FoldAverage(/*exported=*/false);
    }
    if (r->epoch_done) {
      const net::EpochReport& e = r->epoch;
      last_epoch_ = e;
      MIMIC_RETURN_IF_ERROR(AppendEpochLine(e));
      // The rate the trainer reached here, to hold against mimic-net-bench's on as many threads
      // (docs/BENCHMARKS.md); train_share is how much of the wall time went to training.
      const auto now = Clock::now();
      const double train_s = std::chrono::duration<double>(rate_train_time).count();
      const double wall_s = std::chrono::duration<double>(now - *rate_since).count();
      const double rate =
          train_s > 0 ? static_cast<double>(e.samples_seen - rate_samples_from) / train_s : 0.0;
      // The threads' waits for each other: their share of the threads' training time, and how
      // often one outlasted the spin and slept (docs/SERVICE.md).
      const net::TeamWaits waits = trainer_->team_waits();
      const uint64_t steps_now = trainer_->steps();
      const double wait_share =
          train_s > 0 ? (waits.seconds - rate_waits_from.seconds) / (train_s * options_.threads)
                      : 0.0;
      const double sleeps_per_step =
          steps_now > rate_steps_from ? static_cast<double>(waits.sleeps - rate_waits_from.sleeps) /
                                            static_cast<double>(steps_now - rate_steps_from)
                                      : 0.0;
      // epoch=k/N and the time left at this epoch's pace, for a person watching; a run without
      // a last epoch says epoch=k.
      const int total_epochs = dagger_.on() ? dagger_.total_epochs() : options_.epochs;
      const std::string epoch_text =
          total_epochs > 0
              ? fmt::format("{}/{} eta_s={:.0f}", e.epoch, total_epochs,
                            std::max(0, total_epochs - static_cast<int>(e.epoch)) * wall_s)
              : std::to_string(e.epoch);
      spdlog::info(
          "event=epoch epoch={} samples_seen={} dataset={} train_softmax={:.5f} "
          "train_euclidean={:.5f} heldout_softmax={:.5f} heldout_euclidean={:.5f} "
          "heldout_accuracy={:.4f} train_samples_per_s={:.0f} threads={} train_share={:.2f} "
          "team_wait_share={:.3f} team_sleeps_per_step={:.3f}",
          epoch_text, e.samples_seen, e.dataset_size, e.train.softmax_loss, e.train.euclidean_loss,
          e.heldout.softmax_loss, e.heldout.euclidean_loss, e.heldout.accuracy, rate,
          options_.threads, wall_s > 0 ? train_s / wall_s : 0.0, wait_share, sleeps_per_step);
      rate_train_time = {};
      rate_since = now;
      rate_samples_from = e.samples_seen;
      rate_waits_from = waits;
      rate_steps_from = steps_now;
    }
    if (round_done) {
      const uint32_t next = dagger_.RoundOf(trainer_->epochs_done());
      spdlog::info("event=round_done round={} dataset={} epochs_done={} samples_seen={}", next - 1,
                   dataset_->size(), trainer_->epochs_done(), trainer_->samples_seen());
      dagger_round_.store(next);
    }
    if (publish) {
      MIMIC_RETURN_IF_ERROR(Publish(/*final=*/fixed_epochs && finished && r->epoch_done));
      since_snapshot = 0;
    }
    if (r->epoch_done || checkpoint_due()) {
      MIMIC_RETURN_IF_ERROR(Checkpoint());
      last_checkpoint = Clock::now();
    }
  }
  return Status::Ok();
}

}  // namespace mimic::learner
