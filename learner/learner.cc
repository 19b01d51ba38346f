#include "learner/learner.h"

#include <poll.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <unordered_map>
#include <utility>

#include "common/core/cpu.h"
#include "common/core/logging.h"
#include "common/env/proto_enums.h"
#include "common/net/kernels.h"
#include "common/net/team.h"
#include "learner/capacity.h"

namespace mimic::learner {
namespace {

using transport::Socket;
using transport::SocketOptions;
using transport::SocketType;

// The ZAP domains of the three sockets (CurveOptions::zap_domain).
constexpr const char* kIngestDomain = "ingest";
constexpr const char* kPublishDomain = "snapshots";
constexpr const char* kReportsDomain = "reports";

Result<Socket> BindSocket(transport::Context& context, SocketType type,
                          const SocketOptions& options, const std::string& spec,
                          std::string* bound) {
  auto endpoint = transport::ResolveEndpoint(spec);
  if (!endpoint.ok()) return endpoint.status();
  auto socket = Socket::Create(context, type, options);
  if (!socket.ok()) return socket.status();
  MIMIC_RETURN_IF_ERROR(socket->Bind(*endpoint));
  auto last = socket->LastEndpoint();
  if (!last.ok()) return last.status();
  *bound = *last;
  return socket;
}

}  // namespace

Result<std::unique_ptr<Learner>> Learner::Open(const LearnerOptions& options) {
  MIMIC_RETURN_IF_ERROR(options.Validate());
  std::unique_ptr<Learner> l(new Learner());
  l->options_ = options;
  auto folder = StateFolder::Create(options.dir, options.fsync, options.file_system);
  if (!folder.ok()) return folder.status();
  l->folder_ = std::make_unique<StateFolder>(std::move(*folder));

  std::string capacity_source;
  auto capacity = options.DatasetCapacity(&capacity_source);
  if (!capacity.ok()) return capacity.status();
  // The checkpoint first: what it covers decides what the dataset log's tail was.
  auto checkpoint = l->folder_->ReadCheckpoint();
  if (!checkpoint.ok()) return checkpoint.status();
  if (options.improve.on) {
    // Before the dataset log is read: its records refill the replay.
    auto improvement = Improvement::Create(options, l->folder_.get());
    if (!improvement.ok()) return improvement.status();
    l->improvement_ = std::move(*improvement);
  }
  IngestState state;
  MIMIC_RETURN_IF_ERROR(l->OpenDataset(*capacity, &*checkpoint, &state));
  auto last_assigned = l->folder_->ReadLastAssignedActorId();
  if (!last_assigned.ok()) return last_assigned.status();
  state.last_assigned_actor_id = *last_assigned;
  if (checkpoint->has_value() && !l->log_->recovery().damaged()) {
    MIMIC_RETURN_IF_ERROR(CheckCommitPoint(*l->folder_, **checkpoint, *l->log_));
  }

  l->context_ = std::make_unique<transport::Context>();
  if (!options.curve_secret_key.empty()) {
    // Before the sockets bind, so no client ever meets a CURVE server without its allow-list.
    auto auth = transport::CurveAuthenticator::StartPerDomain(
        *l->context_, {{kIngestDomain, options.curve_actor_keys},
                       {kPublishDomain, options.curve_evaluator_keys},
                       {kReportsDomain, options.curve_evaluator_keys}});
    if (!auth.ok()) return auth.status();
    l->authenticator_ = std::move(*auth);
  }
  Sockets sockets;
  MIMIC_RETURN_IF_ERROR(l->BindSockets(&sockets));

  IngestOptions ingest;
  ingest.expect.feature_size = options.Features().Size();
  ingest.expect.profile = options.ProtoProfile();
  ingest.expect.task = env::ToProto(options.task);
  ingest.expect.sequence_window = options.sequence_window;
  ingest.sessions.timeout = std::chrono::duration_cast<Clock::Duration>(
      std::chrono::duration<double>(options.session_timeout_s));
  ingest.sessions.max_sessions = options.max_sessions;
  ingest.clock = options.clock;
  ingest.max_message_bytes = options.max_message_bytes;
  ingest.max_group_batches = options.max_group_batches;
  ingest.stats_every_s = options.stats_every_s;
  ingest.dagger = options.Dagger();
  ingest.collect_until = options.stop_after_tuples;
  if (Improvement* improvement = l->improvement_.get()) {
    ingest.on_stored = [improvement](const proto::TransitionBatch& b) { improvement->Offer(b); };
  }
  Learner* self = l.get();
  ingest.dagger_round = [self] { return self->training_ ? self->training_->dagger_round() : 0; };
  l->ingest_ = std::make_unique<Ingest>(ingest, l->folder_.get(), l->log_.get(), l->dataset_.get(),
                                        std::move(state), std::move(*sockets.router),
                                        std::move(sockets.reports));
  Ingest* ingest_ptr = l->ingest_.get();
  if (l->improvement_) {
    l->improvement_->Attach(std::move(*sockets.publisher));
  } else {
    auto training = Training::Create(options, l->folder_.get(), l->dataset_.get(),
                                     std::move(*sockets.publisher),
                                     [ingest_ptr] { return ingest_ptr->committed(); });
    if (!training.ok()) return training.status();
    l->training_ = std::move(*training);
    MIMIC_RETURN_IF_ERROR(l->training_->Resume(*checkpoint));
  }

  spdlog::info(
      "event=start mode={} dir={} ingest={} publish={} reports={} dataset={} input_size={} "
      "network={} epochs={} epoch_order={} holdout_split={} min_samples={} capacity={} "
      "capacity_from={} bytes_per_tuple={} stop_after_tuples={} exit_when_done={} "
      "session_timeout_s={} sequence_window={} last_assigned_actor_id={} curve={}",
      l->improvement_ ? "improve" : "imitation", LogValue(options.dir), l->ingest_endpoint_,
      l->publish_endpoint_, l->reports_endpoint_.empty() ? "off" : l->reports_endpoint_,
      l->dataset_->size(), ingest.expect.feature_size,
      // Improving, the network is --improve-from's and there are no epochs (event=improve_start).
      l->improvement_ ? "improve_from" : net::NetworkKindName(options.network),
      l->improvement_ ? 0 : options.epochs, EpochOrderName(options.epoch_order),
      HoldoutSplitName(options.holdout_split), options.min_samples, l->dataset_->capacity(),
      capacity_source, BytesPerTuple(ingest.expect.feature_size), options.stop_after_tuples,
      options.exit_when_done, options.session_timeout_s, options.sequence_window, *last_assigned,
      l->authenticator_ ? "on" : "off");
  spdlog::info("event=cpu {} {} team_spin_us={}", DescribeCpu(ThisCpu()), net::DescribeKernels(),
               net::Team::DefaultSpinNs(options.threads) / 1000);
  const auto& w = options.param_loss_weights;
  spdlog::info(
      "event=loss param_loss_weights={},{},{},{},{},{} directions={} kick_direction_bins={} "
      "kick_power_bins={} kick_direction_frame={}",
      w[0], w[1], w[2], w[3], w[4], w[5], DirectionsName(options.circular_directions),
      options.kick_direction_bins, options.kick_power_bins,
      net::KickDirectionFrameName(options.kick_direction_frame));
  if (l->authenticator_) {
    spdlog::info("event=curve allowed_actors={} allowed_evaluators={}",
                 options.curve_actor_keys.size(), options.curve_evaluator_keys.size());
  }
  return l;
}

Status Learner::OpenDataset(size_t capacity, std::optional<proto::Checkpoint>* checkpoint,
                            IngestState* state) {
  // The dataset: every committed tuple of the log, in log order (index i of the log is sample i
  // of the Dataset, which the trainer's held-out split and epoch order depend on).
  const int feature_size = options_.Features().Size();
  const std::string path = folder_->dataset_log();
  dataset_ = std::make_unique<net::Dataset>(feature_size, capacity);
  storage::DatasetLogOptions log_options;
  log_options.fsync = options_.fsync;
  const uint64_t covered = checkpoint->has_value() ? (*checkpoint)->dataset_records() : 0;
  log_options.acknowledged_records = covered;
  auto log = storage::DatasetLog::Scan(
      path, log_options,
      [&](const proto::DatasetRecord& record) -> Status {
        const proto::Transition& t = record.transition();
        if (t.features_size() != feature_size) {
          return Status::FailedPrecondition(
              path + " holds tuples of " + std::to_string(t.features_size()) +
              " features; this learner (--task, --profile) takes " + std::to_string(feature_size));
        }
        if (dataset_->size() >= dataset_->capacity()) {
          return Status::FailedPrecondition(
              path + " holds more tuples than the dataset's capacity of " +
              std::to_string(dataset_->capacity()) +
              "; give a larger --capacity or --memory-budget (the log is untouched)");
        }
        if (Status st =
                dataset_->Add(t.features().data(), static_cast<int>(t.action()), t.params().data());
            !st.ok()) {
          return Status::Corruption(path + ": record " + std::to_string(record.index()) + ": " +
                                    st.message());
        }
        uint64_t& next = state->next_trial_ids[t.actor_id()];
        next = std::max(next, t.trial_id() + 1);
        // Records of one batch share its sequence; the log keeps each actor's ascending.
        if (record.batch_sequence() > state->stored.Highest(t.actor_id())) {
          state->stored.Add(t.actor_id(), record.batch_sequence());
        }
        if (improvement_) improvement_->Refill(t);
        return Status::Ok();
      },
      folder_->fs());
  if (!log.ok()) return log.status();
  // Decided before a byte is written.
  const storage::DatasetLogRecovery& rec = (*log)->recovery();
  if (rec.damaged() && options_.paranoid) {
    return Status::Corruption(path + " is damaged and --paranoid refuses to start; nothing was " +
                              "written. " + rec.DescribeDamage() +
                              ". Without --paranoid the learner keeps every intact record and " +
                              "the damaged file beside the log");
  }
  MIMIC_RETURN_IF_ERROR((*log)->ApplyRecovery());
  log_ = std::move(*log);
  if (rec.damaged()) {
    const bool lost = rec.lost_records + rec.acknowledged_missing > 0;
    spdlog::log(
        lost ? spdlog::level::err : spdlog::level::warn,
        "event=dataset_recovered path={} records={} lost_ranges={} lost_bytes={} lost_records={} "
        "tail_bytes={} tail_records={} tail_is_damage={} acknowledged={} kept_as_acknowledged={} "
        "acknowledged_missing={} renumbered_from={} kept_original={} reason={}",
        LogValue(path), rec.records, rec.LostRanges().empty() ? "none" : rec.LostRanges(),
        rec.lost_bytes, rec.lost_records, rec.dropped_bytes, rec.dropped_records,
        rec.tail_is_damage, covered, rec.kept_as_acknowledged, rec.acknowledged_missing,
        rec.renumbered_from, LogValue(rec.kept_original.empty() ? "none" : rec.kept_original),
        LogValue(rec.DescribeDamage()));
    // An epoch in progress drew its order from record indices that moved (or are gone): it
    // starts again over the recovered dataset (its sums are reset then); the weights and the
    // optimizer stay.
    if (checkpoint->has_value() && (*checkpoint)->epoch_dataset_size() > 0 &&
        (rec.renumbered_from < covered || rec.records < covered)) {
      proto::Checkpoint& c = **checkpoint;
      spdlog::warn(
          "event=checkpoint_epoch_restarted epoch={} epoch_position={} "
          "checkpoint_records={} dataset_records={}",
          c.epoch(), c.epoch_position(), covered, rec.records);
      c.set_epoch_position(0);
      c.set_epoch_dataset_size(0);
    }
  }
  spdlog::info(
      "event=dataset_open path={} records={} bytes={} actors={} created={} "
      "dropped_bytes={} dropped_records={}",
      path, rec.records, log_->size_bytes(), log_->cursors().size(), rec.created, rec.dropped_bytes,
      rec.dropped_records);
  return Status::Ok();
}

Status Learner::BindSockets(Sockets* out) {
  // Each socket is a CURVE server under its own ZAP domain, so the authenticator admits actors
  // on ingest only and evaluators on snapshots and reports only.
  auto secure = [&](SocketOptions o, const char* domain) {
    if (!options_.curve_secret_key.empty()) {
      o.curve.role = transport::CurveOptions::Role::kServer;
      o.curve.secret_key = options_.curve_secret_key;
      o.curve.zap_domain = domain;
    }
    return o;
  };
  // Without CURVE an address other hosts reach lets them store tuples, read every snapshot or
  // write reports: say so once at start.
  auto warn_if_exposed = [&](const char* socket, const std::string& endpoint, const char* risk) {
    if (options_.curve_secret_key.empty() && !transport::IsLoopbackOnly(endpoint)) {
      spdlog::warn(
          "event=insecure_bind socket={} endpoint={} curve=off risk={} "
          "fix={}",
          socket, endpoint, LogValue(risk),
          LogValue("bind 127.0.0.1, or turn CURVE on (--curve-key, docs/SERVICE.md)"));
    }
  };
  SocketOptions router_options;
  // Frames a little above the message limit still arrive, so an oversized batch gets a refusing
  // Ack; far larger ones are dropped by libzmq with the connection.
  router_options.max_frame_bytes = static_cast<int64_t>(options_.max_message_bytes) * 2;
  auto router = BindSocket(*context_, SocketType::kRouter, secure(router_options, kIngestDomain),
                           options_.ingest_endpoint, &ingest_endpoint_);
  if (!router.ok()) return router.status();
  out->router = std::move(*router);
  warn_if_exposed("ingest", ingest_endpoint_, "anyone who reaches it can store tuples");
  SocketOptions pub_options;
  pub_options.send_hwm = 16;      // snapshots are large; subscribers keep only the latest
  pub_options.linger_ms = 1000;  // so the final snapshot leaves before an --exit-when-done exit
  auto publisher = BindSocket(*context_, SocketType::kXpub, secure(pub_options, kPublishDomain),
                              options_.publish_endpoint, &publish_endpoint_);
  if (!publisher.ok()) return publisher.status();
  out->publisher = std::move(*publisher);
  warn_if_exposed("publish", publish_endpoint_, "anyone who reaches it can read every snapshot");
  if (!options_.reports_endpoint.empty()) {
    auto pull = BindSocket(*context_, SocketType::kPull, secure({}, kReportsDomain),
                           options_.reports_endpoint, &reports_endpoint_);
    if (!pull.ok()) return pull.status();
    out->reports = std::move(*pull);
    warn_if_exposed("reports", reports_endpoint_, "anyone who reaches it can write reports.jsonl");
  }
  return Status::Ok();
}

Learner::~Learner() { Stop(); }

void Learner::Start() {
  if (started_) return;
  started_ = true;
  ingest_thread_ = std::thread([this] {
    ingest_status_ = ingest_->Run(stop_ingest_);
    if (!ingest_status_.ok()) {
      spdlog::error("event=ingest_failed error={}", LogValue(ingest_status_.ToString()));
      thread_failed_.store(true);
    }
  });
  training_thread_ = std::thread([this] {
    training_status_ =
        improvement_ ? improvement_->Run(stop_training_) : training_->Run(stop_training_);
    if (!training_status_.ok()) {
      spdlog::error("event=training_failed error={}", LogValue(training_status_.ToString()));
      thread_failed_.store(true);
    }
  });
}

void Learner::RequestStop() { stop_requested_.store(true); }

void Learner::ExportMetrics() {
  metrics::Board* board = options_.metrics.get();
  if (board == nullptr) return;
  using metrics::Kind;
  if (exported_at_ == std::chrono::steady_clock::time_point{}) {
    // The families, once (help text is what a Prometheus user reads; docs/DEPLOY.md too).
    board->Define("mimic_learner_tuples_received_total", Kind::kCounter,
                  "Tuples in batches received on actor sessions, stored or not");
    board->Define("mimic_learner_tuples_stored_total", Kind::kCounter,
                  "Tuples appended to the dataset log, fsynced and acknowledged, by this process");
    board->Define("mimic_learner_batches_total", Kind::kCounter,
                  "Batches answered, by outcome: stored, duplicate (stored before, acknowledged "
                  "again), refused");
    board->Define("mimic_learner_refused_total", Kind::kCounter,
                  "Messages refused, by reason (docs/SERVICE.md)");
    board->Define("mimic_learner_acks_lost_total", Kind::kCounter,
                  "Acks that could not be sent (the actor resends)");
    board->Define("mimic_learner_eval_reports_total", Kind::kCounter, "EvalReports received");
    board->Define("mimic_learner_dataset_tuples", Kind::kGauge,
                  "Tuples the dataset holds (all runs of this state folder)");
    board->Define("mimic_learner_sessions", Kind::kGauge, "Actor sessions live now");
    board->Define("mimic_learner_collection_done", Kind::kGauge,
                  "1 once --stop-after-tuples is reached");
    board->Define("mimic_learner_training_samples_total", Kind::kCounter,
                  "Samples trained on (minibatch rows), resumed runs included");
    board->Define("mimic_learner_training_samples_per_second", Kind::kGauge,
                  "Training rate over the last export interval (about a second)");
    board->Define("mimic_learner_epochs", Kind::kGauge, "Epochs trained");
    board->Define("mimic_learner_snapshot_version", Kind::kGauge, "Latest snapshot published");
  }
  const auto now = std::chrono::steady_clock::now();
  const IngestCounters c = ingest_->counters();
  board->Set("mimic_learner_tuples_received_total", static_cast<double>(c.tuples_received));
  board->Set("mimic_learner_tuples_stored_total", static_cast<double>(c.tuples));
  board->Set("mimic_learner_batches_total", {{"outcome", "stored"}},
             static_cast<double>(c.batches));
  board->Set("mimic_learner_batches_total", {{"outcome", "duplicate"}},
             static_cast<double>(c.duplicates));
  uint64_t refused_batches = 0;
  for (const auto& [reason, n] : ingest_->refusals()) {
    board->Set("mimic_learner_refused_total", {{"reason", reason}}, static_cast<double>(n));
    refused_batches += n;
  }
  board->Set("mimic_learner_batches_total", {{"outcome", "refused"}},
             static_cast<double>(refused_batches));
  board->Set("mimic_learner_acks_lost_total", static_cast<double>(c.acks_lost));
  board->Set("mimic_learner_eval_reports_total", static_cast<double>(c.reports));
  board->Set("mimic_learner_dataset_tuples", static_cast<double>(dataset_->size()));
  board->Set("mimic_learner_sessions", static_cast<double>(c.sessions));
  board->Set("mimic_learner_collection_done", c.collection_done ? 1.0 : 0.0);
  const uint64_t samples = training_
                               ? training_->samples_trained()
                               : improvement_->updates() * static_cast<uint64_t>(options_.batch);
  board->Set("mimic_learner_training_samples_total", static_cast<double>(samples));
  if (exported_at_ != std::chrono::steady_clock::time_point{}) {
    const double dt = std::chrono::duration<double>(now - exported_at_).count();
    if (dt > 0) {
      board->Set("mimic_learner_training_samples_per_second",
                 static_cast<double>(samples - std::min(samples, exported_samples_)) / dt);
    }
  }
  board->Set("mimic_learner_epochs",
             training_ ? static_cast<double>(training_->epochs_trained()) : 0.0);
  board->Set("mimic_learner_snapshot_version", static_cast<double>(snapshot_version()));
  exported_at_ = now;
  exported_samples_ = samples;
}

Status Learner::Run(int wake_fd) {
  Start();
  ExportMetrics();
  auto next_export = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  std::optional<std::chrono::steady_clock::time_point> done_at;
  while (!stop_requested_.load() && !thread_failed_.load()) {
    if (training_done()) {
      // --improve: improvement actors play until they see the final snapshot, so batches may
      // still be on their way; the learner stores and acknowledges them until every actor said
      // Bye (or its session lapsed), at most --final-wait more.
      if (!improvement_) break;
      const auto now = std::chrono::steady_clock::now();
      if (!done_at) done_at = now;
      if (ingest_->counters().sessions == 0 ||
          std::chrono::duration<double>(now - *done_at).count() >= options_.final_wait_s) {
        break;
      }
    }
    if (std::chrono::steady_clock::now() >= next_export) {
      ExportMetrics();
      next_export += std::chrono::seconds(1);
    }
    if (wake_fd >= 0) {
      pollfd p{wake_fd, POLLIN, 0};
      if (poll(&p, 1, 100) > 0) break;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  return Stop();
}

Status Learner::Stop() {
  if (stopped_) return ingest_status_.ok() ? training_status_ : ingest_status_;
  stopped_ = true;
  if (!started_) return Status::Ok();  // also a Learner whose Open failed half way
  // Ingest first: whatever it drained is committed and acknowledged before it returns.
  stop_ingest_.store(true);
  if (ingest_thread_.joinable()) ingest_thread_.join();
  stop_training_.store(true);
  if (training_thread_.joinable()) training_thread_.join();
  ExportMetrics();  // the final counts, for a scrape before the process exits
  Status checkpoint = Status::Ok();
  // A failed commit stops the learner without a new checkpoint: the last one stays valid.
  // (--improve writes none: learner/improvement.h, not built.)
  if (ingest_status_.ok() && training_) checkpoint = training_->Checkpoint();
  const IngestCounters c = ingest_->counters();
  spdlog::info(
      "event=stopped dataset={} tuples={} batches={} refused={} duplicates={} "
      "snapshot_version={}",
      log_->record_count(), c.tuples, c.batches, c.refused, c.duplicates, snapshot_version());
  if (!ingest_status_.ok()) return ingest_status_;
  if (!training_status_.ok()) return training_status_;
  return checkpoint;
}

}  // namespace mimic::learner
