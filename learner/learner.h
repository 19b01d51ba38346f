// mimic-learner as a library: opens the state folder (dataset log up to its last commit marker,
// checkpoint), binds the actors' ROUTER, the snapshots' PUB and the reports' PULL, and runs two
// threads: ingest (ingest.h) and training (training.h). Stopping stops ingest first (what was
// drained is committed and acknowledged), then training, then writes a last checkpoint.
//
// Restart after a crash, even kill -9: the dataset log gives back every acknowledged tuple and
// each actor's cursor; the checkpoint gives the trainer's state (see docs/SERVICE.md).
//
// A damaged dataset log: Open reads the checkpoint, then scans the log (writing nothing), then
// decides. With --paranoid, any damage refuses the start and leaves the file as it was found.
// Otherwise the log keeps every intact record (those the checkpoint covers even without their
// commit marker), the original is kept beside it (storage::DatasetLog), event=dataset_recovered
// says what was lost, and a checkpoint whose records moved restarts its epoch in progress.
//
// Usage (main.cc):
//   auto learner = Learner::Open(options);
//   Status st = (*learner)->Run(ShutdownFd());   // until SIGINT/SIGTERM or --exit-when-done
//
// Thread safety: Open, Start, Run and Stop from one thread; RequestStop and the accessors from any.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>

#include "common/core/status.h"
#include "common/net/dataset.h"
#include "common/storage/dataset_log.h"
#include "common/transport/curve.h"
#include "common/transport/zmq_socket.h"
#include "learner/improvement.h"
#include "learner/ingest.h"
#include "learner/options.h"
#include "learner/state_folder.h"
#include "learner/training.h"

namespace mimic::learner {

class Learner {
 public:
  // Errors: kInvalidArgument for bad options or endpoints; kUnavailable when an address is in
  // use; the dataset log's errors (kCorruption, kFailedPrecondition when another learner holds
  // it); kFailedPrecondition when the log holds tuples of another feature size or the checkpoint
  // does not fit the options (another network); kCorruption with --paranoid when the dataset
  // log is damaged (nothing written).
  static Result<std::unique_ptr<Learner>> Open(const LearnerOptions& options);
  ~Learner();  // Stop()
  Learner(const Learner&) = delete;
  Learner& operator=(const Learner&) = delete;

  // The endpoints as bound (a "*" port replaced by the real one); reports is empty when off.
  const std::string& ingest_endpoint() const { return ingest_endpoint_; }
  const std::string& publish_endpoint() const { return publish_endpoint_; }
  const std::string& reports_endpoint() const { return reports_endpoint_; }

  // Starts the ingest and training threads.
  void Start();
  // Start, then wait until RequestStop, wake_fd readable (>= 0, e.g. ShutdownFd()), training done
  // (--exit-when-done) or a thread failed; then Stop. The first error of any of it.
  Status Run(int wake_fd = -1);
  void RequestStop();
  // Stops ingest (its last group committed and acknowledged), then training, then checkpoints.
  // Idempotent; returns the first error of the threads or the checkpoint.
  Status Stop();

  // Handshakes of CURVE clients admitted and refused (0 with CURVE off).
  uint64_t curve_accepted() const { return authenticator_ ? authenticator_->accepted() : 0; }
  uint64_t curve_refused() const { return authenticator_ ? authenticator_->refused() : 0; }

  IngestCounters counters() const { return ingest_->counters(); }
  std::map<std::string, uint64_t> refusals() const { return ingest_->refusals(); }
  CommitPoint committed() const { return ingest_->committed(); }
  size_t dataset_size() const { return dataset_->size(); }
  size_t dataset_capacity() const { return dataset_->capacity(); }
  uint64_t snapshot_version() const {
    return improvement_ ? improvement_->snapshot_version() : training_->snapshot_version();
  }
  bool training_done() const { return improvement_ ? improvement_->done() : training_->done(); }
  // --improve: the improvement mode's trainer (null otherwise).
  const Improvement* improvement() const { return improvement_.get(); }

 private:
  struct Sockets {
    std::optional<transport::Socket> router, publisher, reports;
  };

  Learner() = default;
  // The dataset log replayed into the in-memory Dataset of `capacity` tuples; per actor, one past
  // its last trial id and its stored batch sequences. Scans the dataset log with what the
  // checkpoint (may be empty) covers, decides, and only then applies the recovery; *checkpoint
  // loses its epoch in progress when the records it drew from moved.
  Status OpenDataset(size_t capacity, std::optional<proto::Checkpoint>* checkpoint,
                     IngestState* state);
  Status BindSockets(Sockets* out);
  // Copies the counters to options_.metrics (when set): every second from Run, and at Stop.
  void ExportMetrics();

  LearnerOptions options_;
  std::unique_ptr<StateFolder> folder_;
  std::unique_ptr<transport::Context> context_;  // before the sockets' owners: destroyed after them
  std::unique_ptr<transport::CurveAuthenticator> authenticator_;  // with CURVE only
  std::unique_ptr<net::Dataset> dataset_;
  std::unique_ptr<storage::DatasetLog> log_;
  std::unique_ptr<Ingest> ingest_;
  std::unique_ptr<Training> training_;        // imitation (null with --improve)
  std::unique_ptr<Improvement> improvement_;  // --improve (null otherwise)
  std::string ingest_endpoint_, publish_endpoint_, reports_endpoint_;

  std::thread ingest_thread_, training_thread_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> stop_ingest_{false}, stop_training_{false};
  std::atomic<bool> thread_failed_{false};
  Status ingest_status_, training_status_;
  bool started_ = false, stopped_ = false;
  // The training rate between two exports.
  std::chrono::steady_clock::time_point exported_at_{};
  uint64_t exported_samples_ = 0;
};

}  // namespace mimic::learner
