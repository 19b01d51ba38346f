// mimic-evaluator's daemon mode: a SUB socket on the learner's snapshots (topic "snapshot");
// whenever snapshots are waiting, all of them are taken and only the newest is kept (under DAgger
// the newest of each round, so every round's mimic is scored, in order); it is played
// greedily (the mimic policy) on K trials, and the evaluation is written out four ways: one
// event=eval log line, one evaluations.jsonl record, an EvalReport pushed to the learner (when a
// reports endpoint is given), and the two pictures (learning_curve.svg over every evaluation so
// far, trials.svg with a few trials of this snapshot).
//
// Every snapshot is played on the same trials (ids 0..K-1 of the evaluation stream of the seed,
// env/task.h), so goal rates of different snapshots compare directly and equal
// `mimic-evaluator --once --policy mimic:PATH` with the same seed. Anything on the SUB socket that
// is not a valid snapshot (wrong frames or topic, not a WeightSnapshot, a network the policy
// refuses) is counted, logged and skipped.
//
// Thread safety: one thread at a time.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/core/status.h"
#include "common/env/task_environment.h"
#include "common/metrics/metrics.h"
#include "common/storage/file_system.h"
#include "common/transport/snapshot_feed.h"
#include "common/transport/zmq_socket.h"
#include "common/world/policy.h"
#include "evaluator/report.h"
#include "evaluator/svg.h"
#include "proto/mimic.pb.h"

namespace mimic::evaluator {

// Asked between trials and waits whether to stop; the daemon passes mimic::ShutdownRequested.
using StopFn = std::function<bool()>;
// The policy a snapshot plays: policies::MakeMimicPolicy unless a test puts in another.
using PolicyLoader =
    std::function<Result<std::unique_ptr<world::Policy>>(const proto::WeightSnapshot&)>;

struct DaemonOptions {
  std::string snapshots = "tcp://127.0.0.1:5556";  // SUB connects here
  std::string reports = "tcp://127.0.0.1:5557";    // PUSH connects here; empty: no reports
  env::TaskOptions environment;                    // task, seed, server
  int trials = 100;                                // K trials per snapshot
  std::string out_dir = ".";                       // evaluations.jsonl, learning_curve.svg, trials.svg
  bool exit_on_final = false;                      // Run returns after a snapshot marked final
  int drawn_trials = 5;                            // trials of each snapshot drawn in trials.svg
  std::string evaluator_id;                        // in EvalReports; empty: host:pid
  bool wake_on_shutdown = false;                   // waits also wake on SIGINT/SIGTERM
  PolicyLoader policy_loader;                      // empty: the greedy mimic policy
  storage::FileSystem* file_system = nullptr;      // under every file written; null: POSIX
  // CURVE client options of both sockets (role kNone: plain TCP). With them only a learner that
  // holds the secret key of server_public_key reaches this evaluator, and only if it admits
  // this evaluator's key.
  transport::CurveOptions curve;
  // Until the first snapshot arrives, Run logs event=waiting_for_snapshot this often (a learner
  // greets each new subscriber with its latest snapshot at once, so a long wait means none is
  // publishing there yet: not trained up to --min-samples, or not running).
  std::chrono::milliseconds waiting_log_every{30'000};
  // --metrics: the board the counters and the latest evaluation are copied to (null: none).
  std::shared_ptr<metrics::Board> metrics;
  // The learning curve's references: a teacher (a --policy name) Run plays once on the same
  // trials before the first snapshot, and the paper's figure (percent).
  std::string teacher;
  std::optional<double> paper_goal_pct;
};

struct DaemonCounters {
  uint64_t received = 0;       // valid snapshots received
  uint64_t superseded = 0;     // received but a newer one came before they were played
  uint64_t repeats = 0;        // the snapshot last evaluated, again: skipped
  uint64_t garbage = 0;        // messages that were not a valid snapshot
  uint64_t bad_snapshots = 0;  // decoded, but the policy refused the network
  uint64_t evaluated = 0;
  uint64_t reports_sent = 0;
  uint64_t reports_dropped = 0;  // the learner was not taking them
  uint64_t waiting_logs = 0;     // event=waiting_for_snapshot lines (none after the first snapshot)
};

class Daemon {
 public:
  // Connects the sockets, creates out_dir and reads earlier evaluations from evaluations.jsonl
  // (a restarted evaluator goes on drawing the same curve). kInvalidArgument for bad options.
  static Result<std::unique_ptr<Daemon>> Create(transport::Context& context, DaemonOptions options);
  ~Daemon();

  // Waits up to `wait` for a message, then takes every message waiting and returns the newest
  // valid snapshot; empty when there is none or it is the one evaluated last.
  Result<std::optional<proto::WeightSnapshot>> NextSnapshot(std::chrono::milliseconds wait);

  // Plays the snapshot on K trials and writes the log line, the JSONL record, the report and the
  // pictures. The policy's error for a network it refuses (counted in bad_snapshots), the
  // environment's when it fails, kUnavailable when stop() said stop.
  Result<EvalRecord> Evaluate(const proto::WeightSnapshot& snapshot, const StopFn& stop);

  // NextSnapshot and Evaluate until stop(), or until a final snapshot is evaluated with
  // exit_on_final. An error only when a socket breaks.
  Status Run(const StopFn& stop);

  const DaemonCounters& counters() const { return counters_; }
  // Every evaluation, earlier runs' included, in order.
  const std::vector<EvalRecord>& history() const { return history_; }
  // The trials drawn for the latest evaluation.
  const std::vector<TrialPath>& drawn() const { return drawn_; }
  std::string jsonl_path() const;
  std::string learning_curve_path() const;
  std::string trials_path() const;
  // trials.svg of the best snapshot so far (best_snapshot_path()'s).
  std::string best_trials_path() const;
  // The teacher's summary on the evaluation trials, once Run has played it.
  const std::optional<EvalSummary>& teacher_summary() const { return teacher_summary_; }
  // The snapshot that has scored best so far (the later one on a tie): what a run keeps when
  // the goal rate moves from snapshot to snapshot while training goes on.
  std::string best_snapshot_path() const;

 private:
  Daemon(transport::Context& context, DaemonOptions options);
  void CountGarbage(const std::string& reason);
  // Takes every snapshot waiting on the socket into pending_ (a newer one supersedes the one
  // before it, but for DAgger rounds), without waiting. Also between an evaluation's trials.
  Status DrainFeed();
  // Copies the counters, the outcome totals and the latest evaluation to options_.metrics.
  void ExportMetrics();
  void SendReport(const EvalRecord& record);
  void WritePictures(const proto::WeightSnapshot& snapshot, bool best);
  // True when this snapshot is the best so far (and was kept).
  bool KeepIfBest(const proto::WeightSnapshot& snapshot, const EvalRecord& record);
  // Plays options_.teacher on the evaluation trials (Run, before the first snapshot).
  Status PlayTeacher();
  // The environment (made at the first use and kept), set to start from trial 0.
  Status RewindEnvironment();

  DaemonOptions options_;
  storage::FileSystem* fs_;
  std::optional<transport::SnapshotFeed> snapshots_;
  std::optional<transport::Socket> reports_;
  // Made at the first evaluation and kept (with --server: one connection for all of them).
  std::unique_ptr<env::TaskEnvironment> environment_;
  std::vector<EvalRecord> history_;
  std::vector<TrialPath> drawn_;
  std::optional<std::pair<uint64_t, uint32_t>> last_evaluated_;  // version, checksum
  // Snapshots taken but not played yet: the newest, or under DAgger the newest of each round.
  std::deque<proto::WeightSnapshot> pending_;
  DaemonCounters counters_;
  double best_goal_pct_ = -1.0;  // of best_snapshot_path(); -1 before the first
  // Outcomes of every trial this process played, for the metrics' counters.
  EvalSummary played_;
  std::optional<EvalSummary> teacher_summary_;
};

}  // namespace mimic::evaluator
