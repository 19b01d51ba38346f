#include "evaluator/daemon.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <utility>

#include "common/core/cpu.h"
#include "common/core/logging.h"
#include "common/core/signals.h"
#include "common/env/proto_enums.h"
#include "common/env/task.h"
#include "common/net/kernels.h"
#include "common/policies/mimic_policy.h"
#include "common/storage/atomic_file.h"
#include "common/transport/snapshot_feed.h"
#include "proto/codec.h"

namespace mimic::evaluator {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

// Snapshots are megabytes: hold only a few in the socket; the learner's PUB buffers the rest.
constexpr int kSnapshotQueue = 16;

bool WorthLogging(uint64_t count) { return count <= 10 || count % 1000 == 0; }

std::string DefaultEvaluatorId() {
  char host[256] = {};
  if (gethostname(host, sizeof(host) - 1) != 0) host[0] = '\0';
  return std::string(host) + ":" + std::to_string(getpid());
}

uint64_t UnixMs() {
  return static_cast<uint64_t>(std::chrono::duration_cast<milliseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}

// The greedy mimic of a snapshot trained for this task's field; one of another task is a bad
// snapshot (the empty goal's mimic would play the keeper blind).
PolicyLoader GreedyMimic(env::Task task) {
  const policies::Field field = env::FieldOf(task);
  return [field](const proto::WeightSnapshot& snapshot) -> Result<std::unique_ptr<world::Policy>> {
    auto policy = policies::MakeMimicPolicy(snapshot, policies::MimicPrecision::kExact, field);
    if (!policy.ok()) return policy.status();
    return std::unique_ptr<world::Policy>(std::move(*policy));
  };
}

}  // namespace

Daemon::Daemon(transport::Context&, DaemonOptions options)
    : options_(std::move(options)),
      fs_(options_.file_system ? options_.file_system : storage::FileSystem::Default()) {
  if (options_.evaluator_id.empty()) options_.evaluator_id = DefaultEvaluatorId();
  if (!options_.policy_loader) options_.policy_loader = GreedyMimic(options_.environment.task);
}

Daemon::~Daemon() = default;

std::string Daemon::jsonl_path() const { return options_.out_dir + "/evaluations.jsonl"; }
std::string Daemon::learning_curve_path() const { return options_.out_dir + "/learning_curve.svg"; }
std::string Daemon::trials_path() const { return options_.out_dir + "/trials.svg"; }
std::string Daemon::best_trials_path() const {
  return options_.out_dir + "/best-trials.svg";
}
std::string Daemon::best_snapshot_path() const { return options_.out_dir + "/best-snapshot.pb"; }

Result<std::unique_ptr<Daemon>> Daemon::Create(transport::Context& context, DaemonOptions options) {
  if (options.trials < 1) return Status::InvalidArgument("--trials must be at least 1");
  if (options.drawn_trials < 0) return Status::InvalidArgument("drawn trials must be >= 0");
  MIMIC_RETURN_IF_ERROR(env::CheckTaskOptions(options.environment));
  std::unique_ptr<Daemon> d(new Daemon(context, std::move(options)));
  const DaemonOptions& o = d->options_;
  if (Status made = d->fs_->CreateDirs(o.out_dir); !made.ok()) {
    return Status::IoError("cannot create --out " + o.out_dir + ": " + made.message());
  }

  auto feed = transport::SnapshotFeed::Connect(context, o.snapshots, o.curve, kSnapshotQueue);
  if (!feed.ok()) return feed.status();
  d->snapshots_.emplace(std::move(*feed));

  if (!o.reports.empty()) {
    auto reports_endpoint = transport::ResolveEndpoint(o.reports);
    if (!reports_endpoint.ok()) return reports_endpoint.status();
    transport::SocketOptions push;
    push.linger_ms = 1000;  // the last report (of the final snapshot) gets a moment to leave
    push.send_hwm = 100;
    push.curve = o.curve;
    auto reports = transport::Socket::Create(context, transport::SocketType::kPush, push);
    if (!reports.ok()) return reports.status();
    MIMIC_RETURN_IF_ERROR(reports->Connect(*reports_endpoint));
    d->reports_.emplace(std::move(*reports));
  }

  int bad_lines = 0;
  auto history = LoadRecords(d->jsonl_path(), &bad_lines, d->fs_);
  if (!history.ok()) return history.status();
  d->history_ = std::move(*history);
  // A restarted evaluator keeps the best snapshot of its earlier life unless a new one beats it.
  if (d->fs_->FileExists(d->best_snapshot_path()).ok()) {
    for (const EvalRecord& r : d->history_) d->best_goal_pct_ = std::max(d->best_goal_pct_, r.summary.goal_pct());
  }
  if (bad_lines > 0) {
    spdlog::warn("event=history_bad_lines path={} bad_lines={}", d->jsonl_path(), bad_lines);
  }
  const bool curve = o.curve.role != transport::CurveOptions::Role::kNone;
  spdlog::info(
      "event=start snapshots={} reports={} task={} trials={} seed={} server={} out={} "
      "history={} curve={}",
      d->snapshots_->endpoint(), o.reports.empty() ? "off" : o.reports,
      env::TaskName(o.environment.task), o.trials, o.environment.seed,
      o.environment.server.empty() ? "embedded" : o.environment.server, o.out_dir,
      d->history_.size(), curve ? "on" : "off");
  spdlog::info("event=cpu {} {}", DescribeCpu(ThisCpu()), net::DescribeKernels());
  return d;
}

void Daemon::CountGarbage(const std::string& reason) {
  ++counters_.garbage;
  if (WorthLogging(counters_.garbage)) {
    spdlog::warn("event=garbage garbage={} reason={}", counters_.garbage, LogValue(reason));
  }
}

Result<std::optional<proto::WeightSnapshot>> Daemon::NextSnapshot(milliseconds wait) {
  transport::Poller poller;
  poller.Add(snapshots_->socket());
  if (options_.wake_on_shutdown && !ShutdownRequested()) poller.AddFd(ShutdownFd());
  auto ready = poller.Wait(pending_.empty() ? wait : milliseconds(0));
  if (!ready.ok()) return ready.status();
  MIMIC_RETURN_IF_ERROR(DrainFeed());
  if (pending_.empty()) return std::optional<proto::WeightSnapshot>();
  std::optional<proto::WeightSnapshot> next(std::move(pending_.front()));
  pending_.pop_front();
  if (last_evaluated_ && *last_evaluated_ == std::make_pair(next->version(), next->checksum())) {
    ++counters_.repeats;
    return std::optional<proto::WeightSnapshot>();
  }
  return next;
}

Status Daemon::DrainFeed() {
  auto taken = snapshots_->TakeAll([this](const std::string& reason) { CountGarbage(reason); });
  if (!taken.ok()) return taken.status();
  // The feed is this daemon's alone: its received count is the daemon's.
  counters_.received = snapshots_->counters().received;
  // A newer snapshot supersedes the one waiting before it, except that DAgger's one snapshot
  // per round is never dropped for the next round's: each round's mimic gets its score even
  // when the rounds come faster than the evaluations.
  const auto dagger = [](const proto::WeightSnapshot& s) { return s.round_collect_until() > 0; };
  for (proto::WeightSnapshot& s : *taken) {
    if (!pending_.empty()) {
      const proto::WeightSnapshot& last = pending_.back();
      if (!(dagger(last) && dagger(s) && last.dagger_round() != s.dagger_round())) {
        pending_.pop_back();
        ++counters_.superseded;
      }
    }
    pending_.push_back(std::move(s));
  }
  return Status::Ok();
}

Result<EvalRecord> Daemon::Evaluate(const proto::WeightSnapshot& snapshot, const StopFn& stop) {
  auto policy = options_.policy_loader(snapshot);
  if (!policy.ok()) {
    ++counters_.bad_snapshots;
    spdlog::warn("event=bad_snapshot version={} reason={}", snapshot.version(),
                 LogValue(policy.status().ToString()));
    return policy.status();
  }
  const auto failed = [&](const Status& st) {
    spdlog::error("event=eval_failed version={} reason={}", snapshot.version(),
                  LogValue(st.ToString()));
    return st;
  };
  // Every snapshot plays the same trials.
  if (Status st = RewindEnvironment(); !st.ok()) return failed(st);
  environment_->set_record_prefix(fmt::format("snapshot-{:06d}/", snapshot.version()));

  const Clock::time_point started = Clock::now();
  EvalSummary summary;
  PathRecorder drawn(options_.drawn_trials);
  const StepObserver on_step = [&](const world::WorldState& s, const world::Action& a) {
    summary.Observe(a);
    drawn.OnStep(s);
  };
  const TrialObserver on_end = [&](const world::WorldState& s, const TrialRecord& r) {
    summary.Add(r);
    drawn.OnEnd(s, r.status, r.steps);
  };
  for (int t = 0; t < options_.trials; ++t) {
    if (stop && stop()) return Status::Unavailable("stopped during an evaluation");
    // Snapshots that come meanwhile are taken now, not left in the sockets' queues (16 on each
    // side of the learner's XPUB): a learner publishing faster than one evaluation would fill
    // them, and the one ZeroMQ then drops may be the final snapshot, which an --exit-on-final
    // evaluator would wait for forever.
    if (Status st = DrainFeed(); !st.ok()) return failed(st);
    auto played = RunTrials(*environment_, **policy, 1, on_step, on_end);
    if (!played.ok()) {
      environment_.reset();  // a server that failed is reconnected for the next snapshot
      return failed(played.status());
    }
  }

  EvalRecord record = RecordOf(snapshot);
  record.summary = summary;
  record.eval_s = std::chrono::duration<double>(Clock::now() - started).count();
  record.unix_ms = UnixMs();
  ++counters_.evaluated;
  last_evaluated_ = {snapshot.version(), snapshot.checksum()};
  spdlog::info("{}", LogLine(record));
  if (Status st = AppendRecord(jsonl_path(), record, fs_); !st.ok()) {
    spdlog::error("event=write_failed path={} reason={}", jsonl_path(), LogValue(st.message()));
  }
  SendReport(record);
  const bool best = KeepIfBest(snapshot, record);
  history_.push_back(record);
  drawn_ = std::move(drawn.paths());
  WritePictures(snapshot, best);
  played_.trials += summary.trials;
  played_.goals += summary.goals;
  played_.captured += summary.captured;
  played_.out_of_bounds += summary.out_of_bounds;
  played_.out_of_time += summary.out_of_time;
  played_.server_down += summary.server_down;
  ExportMetrics();
  return record;
}

void Daemon::ExportMetrics() {
  metrics::Board* board = options_.metrics.get();
  if (board == nullptr) return;
  using metrics::Kind;
  board->Define("mimic_evaluator_snapshots_received_total", Kind::kCounter,
                "Valid snapshots received (played or superseded)");
  board->Define("mimic_evaluator_evaluations_total", Kind::kCounter, "Snapshots evaluated");
  board->Define("mimic_evaluator_bad_messages_total", Kind::kCounter,
                "Messages on the snapshot socket skipped, by kind: garbage (not a snapshot), "
                "bad_snapshot (a network the policy refuses)");
  board->Define("mimic_evaluator_reports_total", Kind::kCounter,
                "EvalReports, by outcome: sent, dropped (the learner was not taking them)");
  board->Define("mimic_evaluator_trials_total", Kind::kCounter,
                "Trials played, by outcome: goal, captured, out_of_bounds, out_of_time, "
                "server_down");
  board->Define("mimic_evaluator_last_snapshot_version", Kind::kGauge,
                "Version of the snapshot evaluated last");
  board->Define("mimic_evaluator_last_goal_ratio", Kind::kGauge,
                "Goals per trial of the snapshot evaluated last (0..1)");
  board->Define("mimic_evaluator_last_trials", Kind::kGauge,
                "Trials per outcome of the snapshot evaluated last");
  const DaemonCounters& c = counters_;
  board->Set("mimic_evaluator_snapshots_received_total", static_cast<double>(c.received));
  board->Set("mimic_evaluator_evaluations_total", static_cast<double>(c.evaluated));
  board->Set("mimic_evaluator_bad_messages_total", {{"kind", "garbage"}},
             static_cast<double>(c.garbage));
  board->Set("mimic_evaluator_bad_messages_total", {{"kind", "bad_snapshot"}},
             static_cast<double>(c.bad_snapshots));
  board->Set("mimic_evaluator_reports_total", {{"outcome", "sent"}},
             static_cast<double>(c.reports_sent));
  board->Set("mimic_evaluator_reports_total", {{"outcome", "dropped"}},
             static_cast<double>(c.reports_dropped));
  const auto outcomes = [](const EvalSummary& s) {
    return std::vector<std::pair<const char*, int>>{{"goal", s.goals},
                                                    {"captured", s.captured},
                                                    {"out_of_bounds", s.out_of_bounds},
                                                    {"out_of_time", s.out_of_time},
                                                    {"server_down", s.server_down}};
  };
  for (const auto& [outcome, n] : outcomes(played_)) {
    board->Set("mimic_evaluator_trials_total", {{"outcome", outcome}}, n);
  }
  if (history_.empty()) return;
  const EvalRecord& last = history_.back();
  board->Set("mimic_evaluator_last_snapshot_version", static_cast<double>(last.version));
  board->Set("mimic_evaluator_last_goal_ratio", last.summary.goal_pct() / 100.0);
  for (const auto& [outcome, n] : outcomes(last.summary)) {
    board->Set("mimic_evaluator_last_trials", {{"outcome", outcome}}, n);
  }
}

bool Daemon::KeepIfBest(const proto::WeightSnapshot& snapshot, const EvalRecord& record) {
  const double goal_pct = record.summary.goal_pct();
  if (goal_pct < best_goal_pct_) return false;
  std::string bytes;
  Status st = proto::Encode(snapshot, &bytes);
  if (st.ok()) st = storage::ReplaceFileAtomically(best_snapshot_path(), bytes, {}, fs_);
  if (!st.ok()) {
    spdlog::error("event=write_failed path={} reason={}", best_snapshot_path(), LogValue(st.message()));
    return false;
  }
  best_goal_pct_ = goal_pct;
  spdlog::info("event=best version={} goal_pct={:.2f} path={}", record.version, goal_pct,
               best_snapshot_path());
  return true;
}

Status Daemon::RewindEnvironment() {
  if (!environment_) {
    auto made = env::TaskEnvironment::Create(options_.environment);
    if (!made.ok()) return made.status();
    environment_ = std::move(*made);
  }
  environment_->set_next_trial_id(0);
  return Status::Ok();
}

Status Daemon::PlayTeacher() {
  if (options_.teacher.empty() || teacher_summary_) return Status::Ok();
  // Seeded as mimic-evaluator --once seeds it, so the figure is the --once figure of the seed.
  auto policy = EvaluationPolicy(options_.teacher, options_.environment);
  if (!policy.ok()) return policy.status();
  MIMIC_RETURN_IF_ERROR(RewindEnvironment());
  environment_->set_record_prefix("teacher/");
  auto summary = RunTrials(*environment_, **policy, options_.trials);
  if (!summary.ok()) return summary.status();
  teacher_summary_ = *summary;
  spdlog::info("event=teacher policy={} {}", options_.teacher, summary->ToLine());
  return Status::Ok();
}

void Daemon::SendReport(const EvalRecord& record) {
  if (!reports_) return;
  std::string bytes;
  Status st = proto::Encode(
      ToEvalReport(record, env::ToProto(options_.environment.task), options_.evaluator_id), &bytes);
  bool sent = false;
  if (st.ok()) {
    auto r = reports_->Send({bytes});
    if (r.ok()) {
      sent = *r;
    } else {
      st = r.status();
    }
  }
  if (sent) {
    ++counters_.reports_sent;
  } else {
    ++counters_.reports_dropped;
    spdlog::warn("event=report_dropped version={} reason={}", record.version,
                 st.ok() ? "the learner is not taking reports" : LogValue(st.message()));
  }
}

void Daemon::WritePictures(const proto::WeightSnapshot& snapshot, bool best) {
  storage::AtomicFileOptions no_sync;
  no_sync.sync = false;  // pictures are redrawn at the next snapshot anyway
  const std::string title = "snapshot " + std::to_string(snapshot.version()) + " (epoch " +
                            std::to_string(snapshot.epoch()) + ", " +
                            std::to_string(snapshot.samples_seen()) +
                            " samples): " + std::string(env::TaskName(options_.environment.task));
  CurveReferences references;
  if (teacher_summary_) {
    references.teacher_goal_pct = teacher_summary_->goal_pct();
    references.teacher_label = options_.teacher;
  }
  references.paper_goal_pct = options_.paper_goal_pct;
  std::vector<std::pair<std::string, std::string>> pictures = {
      {learning_curve_path(), LearningCurveSvg(history_, references)},
      {trials_path(), TrialsSvg(drawn_, title)}};
  if (best) pictures.push_back({best_trials_path(), TrialsSvg(drawn_, "best so far: " + title)});
  for (const auto& [path, svg] : pictures) {
    if (Status st = storage::ReplaceFileAtomically(path, svg, no_sync, fs_); !st.ok()) {
      spdlog::error("event=write_failed path={} reason={}", path, LogValue(st.message()));
    }
  }
}

Status Daemon::Run(const StopFn& stop) {
  const auto started = std::chrono::steady_clock::now();
  auto next_waiting_log = started + options_.waiting_log_every;
  ExportMetrics();
  if (Status st = PlayTeacher(); !st.ok()) {
    spdlog::warn("event=teacher_failed policy={} reason={}", options_.teacher,
                 LogValue(st.ToString()));
  }
  while (!(stop && stop())) {
    auto next = NextSnapshot(milliseconds(200));
    if (!next.ok()) return next.status();
    const auto now = std::chrono::steady_clock::now();
    if (counters_.received == 0 && now >= next_waiting_log) {
      ++counters_.waiting_logs;
      spdlog::info(
          "event=waiting_for_snapshot snapshots={} waited_s={} reason={}", snapshots_->endpoint(),
          std::chrono::duration_cast<std::chrono::seconds>(now - started).count(),
          LogValue("no snapshot yet: the learner publishes once it trains (--min-samples); is "
                   "one running there?"));
      next_waiting_log += options_.waiting_log_every;
    }
    if (!next->has_value()) continue;
    const bool final = (*next)->final();
    auto record = Evaluate(**next, stop);
    if (!record.ok()) continue;  // logged; the next snapshot may do better
    if (final && options_.exit_on_final) {
      spdlog::info("event=final version={} goal_pct={:.2f}", record->version,
                   record->summary.goal_pct());
      return Status::Ok();
    }
  }
  return Status::Ok();
}

}  // namespace mimic::evaluator
