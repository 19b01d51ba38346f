// Trains a mimic network on a growing Dataset as in the paper (section 6): dual loss with
// beta = 0.5, AdaDelta (decay 0.95, learning rate 1, epsilon 1e-6), minibatches of 32, Gaussian
// initialisation (std 0.01), shuffled epochs with a held-out split.
//
// Epochs: an epoch starts when TrainSteps finds none in progress. It trains on the non-held-out
// samples among the first dataset.size() samples present at that moment, in an order shuffled
// from (seed, epoch number) alone (EpochOrder::kFile: in dataset order, as Caffe read the paper's
// file); samples added later join the next epoch. The last minibatch of an epoch may be short.
// When the epoch's last minibatch is done the trainer evaluates the held-out samples of the same
// prefix and returns an EpochReport.
//
// Held-out split (HoldoutSplit::kBlocks, the default): samples are grouped in blocks of
// `holdout_block` consecutive samples (about an episode, so neighbouring frames do not straddle
// the split); block b is held out when the Weyl sequence frac((b + 1) / golden ratio) <
// holdout_fraction. The split never changes as the dataset grows, and does not depend on the
// seed. HoldoutSplit::kTail, the paper's: the last floor(holdout_fraction * n) of the n samples
// an epoch draws from. Meant for a dataset complete before training; if it grows, samples held
// out earlier may join training later, but a sample once trained on is never held out.
//
// Determinism: with the same options, dataset and binary, results are bit-identical run to run,
// and identical on any number of threads (see network.h). A checkpoint taken at any
// step boundary resumes bit-exactly (weights, optimizer, epoch order and the epoch's metrics).
//
// Steady state: a training step allocates nothing (buffers are made at Create and at the start of
// an epoch).
//
// Usage (the learner):
//   Dataset data(58, 10'000'000);               // capacity is cheap: memory comes per 16384
//   samples TrainerOptions options;                     // the paper's defaults; set threads = 2
//   auto trainer = Trainer::Create(options, &data);
//   data.Add(features, action, params);         // from the ingest thread, at any time
//   Result<StepReport> r = (*trainer)->TrainSteps(200);
//   if (r.ok() && r->epoch_done) log(r->epoch.train, r->epoch.heldout);
//   (*trainer)->ExportSnapshot(++version, now_ms, &snapshot);   // publish
//   TrainerState state;
//   (*trainer)->SaveState(&state);              // the learner checkpoints it with its own fields
//
// Thread safety: a Trainer is used by one thread at a time. The Dataset may grow concurrently
// (one writer), see dataset.h.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/core/status.h"
#include "common/net/adadelta.h"
#include "common/net/dataset.h"
#include "common/net/loss.h"
#include "common/net/network.h"
#include "common/net/snapshot.h"
#include "common/net/team.h"
#include "proto/mimic.pb.h"

namespace mimic::net {

// Everything a Trainer needs to resume bit-exactly. The learner keeps it in its checkpoint,
// beside its own fields (learner/state_folder.h); nothing here knows that file's format.
struct TrainerState {
  proto::WeightSnapshot weights;  // version 0 (not checksummed; a holder may set it)
  proto::OptimizerState optimizer;
  uint32_t epoch = 0;                       // epochs done
  uint64_t epoch_position = 0;              // minibatches done in the epoch in progress
  uint64_t epoch_dataset_size = 0;          // samples the epoch in progress draws from; 0: none
  proto::TrainMetricSums epoch_train_sums;  // the epoch in progress so far
  uint64_t seed = 0;                        // an epoch's order is drawn from (seed, epoch)
};

enum class EpochOrder { kShuffled, kFile };
enum class HoldoutSplit { kBlocks, kTail };

struct TrainerOptions {
  NetworkSpec network;  // default: the paper's unified network on 58 inputs
  int batch_size = 32;  // >= 1
  LossOptions loss;     // beta (the softmax loss's weight), slot weights, circular directions
  AdaDeltaOptions adadelta;
  float init_stddev = 0.01f;      // Gaussian weight initialisation (biases start at 0)
  uint64_t seed = 1;              // initial weights and every epoch's order
  int epochs = 30;                // TrainSteps reports finished after this many; 0 = no limit
  double holdout_fraction = 0.1;  // in [0, 1)
  int holdout_block = 100;        // >= 1 consecutive samples per split unit (kBlocks)
  HoldoutSplit holdout_split = HoldoutSplit::kBlocks;
  EpochOrder epoch_order = EpochOrder::kShuffled;
  int threads = 1;                // 1 or more (2 on the paper-reproduction machine)
  int eval_batch = 256;           // minibatch of the held-out pass (forward only)
  // Learning-rate steps, Caffe's "step" policy counted in epochs: epoch e (from 0) trains at
  // adadelta.learning_rate * lr_gamma^floor(e / lr_step_epochs). 0: the paper's fixed rate.
  int lr_step_epochs = 0;  // >= 0
  float lr_gamma = 0.1f;   // in (0, 1]
  // Warm restarts of that schedule (DAgger rounds, learner/dagger_schedule.h): from epoch
  // lr_restart_first on, every lr_restart_every epochs the step count starts again from 0.
  // 0: no restarts.
  int lr_restart_first = 0;  // >= 0
  int lr_restart_every = 0;  // >= 0
  // Training samples (the first ones outside the held-out split, the same every epoch) whose
  // per-head gradients EpochReport::tensors measures; 0 skips those two norms.
  int probe_samples = 256;  // in [0, eval_batch]
};

// One snapshot tensor's statistics at the end of an epoch, measured off the training loop (from
// the weights, AdaDelta's accumulators and one probe batch), for diagnosing training.
struct TensorDiagnostics {
  std::string name;          // as in a WeightSnapshot: "trunk.0.weight", "param.bias", ...
  size_t size = 0;           // values
  double weight_norm = 0.0;  // ||w||, L2 over the tensor
  // ||w - w at the epoch's start|| (after a mid-epoch resume: since the resume).
  double update_norm = 0.0;
  // sqrt(mean E[g^2]) and sqrt(mean E[dx^2]): AdaDelta's running RMS gradient and RMS step per
  // value (over about the last 1 / (1 - decay) = 20 minibatches), the step before the rate.
  double grad_rms = 0.0;
  double delta_rms = 0.0;
  // AdaDelta's per-value step factor sqrt((E[dx^2] + eps) / (E[g^2] + eps)): mean and maximum.
  double rate_mean = 0.0;
  double rate_max = 0.0;
  // ||beta dL_A / dw|| and ||(1 - beta) dL_P / dw|| on the probe batch: what each head's loss
  // asks of the tensor (0 when probe_samples is 0).
  double softmax_grad_norm = 0.0;
  double euclidean_grad_norm = 0.0;
};

struct EpochReport {
  uint32_t epoch = 0;         // 1 for the first epoch
  uint64_t samples_seen = 0;  // training samples processed since initialisation
  uint64_t dataset_size = 0;  // the prefix this epoch drew from
  Metrics train;              // accumulated during the epoch's minibatches (before each update)
  Metrics heldout;            // one forward pass after the epoch
  float learning_rate = 0.0f;  // the rate the epoch trained at
};

struct StepReport {
  int64_t steps = 0;        // minibatches trained by this call
  bool finished = false;    // `epochs` epochs are done; further calls train nothing
  bool epoch_done = false;  // this call finished an epoch; `epoch` is its report
  EpochReport epoch;
};

class Trainer {
 public:
  // A trainer with freshly initialised weights. InvalidArgument for bad options or a dataset
  // whose feature size differs from the network's input size.
  // REQUIRES: `dataset` outlives the trainer.
  static Result<std::unique_ptr<Trainer>> Create(const TrainerOptions& options,
                                                 const Dataset* dataset);

  // Trains up to max_steps minibatches, stopping early at the end of the epoch (then the report
  // holds the epoch's metrics). FailedPrecondition when an epoch would start with no training
  // samples.
  Result<StepReport> TrainSteps(int64_t max_steps);
  // Trains to the end of the current epoch (a whole one if none is in progress).
  Result<EpochReport> TrainEpoch();

  // Forward-only metrics of samples [begin, end) of any dataset with the right feature size.
  Result<Metrics> Evaluate(const Dataset& data, size_t begin, size_t end);
  // Whether sample i is held out of an epoch that draws from the first `size` samples.
  bool IsHeldOut(size_t i, uint64_t size) const;

  // The current weights. created_unix_ms is the caller's clock.
  void ExportSnapshot(uint64_t version, uint64_t created_unix_ms, proto::WeightSnapshot* out) const;

  // The AdaDelta accumulators and step count.
  void SaveOptimizer(proto::OptimizerState* out) const;
  Status RestoreOptimizer(const proto::OptimizerState& in);

  // Everything needed to resume bit-exactly.
  void SaveState(TrainerState* out) const;
  // Resumes from a saved state. Refused, changing nothing, when it is invalid (InvalidArgument /
  // Corruption), when its architecture differs from options.network, or when the dataset holds
  // fewer samples than the epoch in progress drew from (FailedPrecondition). The state's seed
  // replaces options.seed.
  Status RestoreState(const TrainerState& in);

  const Network& network() const { return network_; }
  const TrainerOptions& options() const { return options_; }
  uint64_t samples_seen() const { return samples_seen_; }
  uint64_t steps() const { return optimizer_.steps(); }
  // What the training threads spent waiting for each other (between calls, not during one).
  TeamWaits team_waits() const { return team_.waits(); }
  int64_t team_spin_ns() const { return team_.spin_ns(); }
  uint32_t epochs_done() const { return epoch_; }
  // Per snapshot tensor (in order), the statistics of the last epoch finished (zeros before the
  // first). Kept here rather than in EpochReport so that finishing an epoch allocates nothing.
  const std::vector<TensorDiagnostics>& epoch_diagnostics() const { return diagnostics_; }
  bool in_epoch() const { return epoch_dataset_size_ > 0; }
  // Minibatches done and total in the current epoch (0, 0 between epochs).
  int64_t epoch_position() const { return position_; }
  int64_t epoch_batches() const { return num_batches_; }
  // The epoch in progress's training samples, in the order they are trained.
  const std::vector<uint32_t>& epoch_samples() const { return order_; }

  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

 private:
  Trainer(const TrainerOptions& options, const Dataset* dataset, Network network);
  // Builds the epoch's order over the first dataset_size samples. FailedPrecondition when empty.
  Status StartEpoch(uint64_t dataset_size);
  // Sample i of `data` into the batch's slot j: its features, action and label, the kick
  // direction in the network's frame (KickDirectionLabel).
  void Gather(const Dataset& data, size_t i, int j);
  void Step(const uint32_t* indices, int n);
  // Metrics of the samples listed; uses the training workspace.
  Metrics EvaluateIndices(const Dataset& data, const uint32_t* indices, size_t count);
  EpochReport FinishEpoch();
  // The schedule's rate for epoch e (from 0).
  float LearningRate(uint32_t epoch) const;
  void Diagnose();

  TrainerOptions options_;
  const Dataset* dataset_;
  Network network_;
  AdaDelta optimizer_;
  Team team_;
  Workspace workspace_;
  std::vector<uint8_t> batch_actions_;
  FloatBuffer batch_params_;
  std::vector<uint32_t> order_;    // the epoch's training samples, shuffled
  std::vector<uint32_t> scratch_;  // held-out or evaluation indices

  uint64_t samples_seen_ = 0;
  uint32_t epoch_ = 0;               // epochs completed
  uint64_t epoch_dataset_size_ = 0;  // 0 between epochs
  int64_t position_ = 0;
  int64_t num_batches_ = 0;
  MetricSums epoch_sums_;
  FloatBuffer epoch_start_params_;  // the weights when the epoch (or the resume) started
  FloatBuffer probe_grads_;         // Diagnose's gradients
  std::vector<TensorDiagnostics> diagnostics_;
  std::vector<double> head_norms_[2];  // Diagnose's per-tensor gradient norms of each head
};

}  // namespace mimic::net
