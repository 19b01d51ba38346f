#include "common/net/trainer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "common/core/rng.h"
#include "common/net/tensor_io.h"
#include "proto/mimic.pb.h"

namespace mimic::net {
namespace {

// Seed streams: the initial weights, then one per epoch.
constexpr uint64_t kInitStream = 0;
constexpr uint64_t kFirstEpochStream = 1;
// 2^64 / golden ratio: the Weyl sequence frac(k / phi) in fixed point.
constexpr uint64_t kGoldenFraction = 0x9E3779B97F4A7C15ULL;

Status CheckOptions(const TrainerOptions& o) {
  MIMIC_RETURN_IF_ERROR(ValidateSpec(o.network));
  if (o.batch_size < 1 || o.batch_size > 65536) {
    return Status::InvalidArgument("batch size must be in [1, 65536]");
  }
  if (o.eval_batch < 1 || o.eval_batch > 65536) {
    return Status::InvalidArgument("eval batch must be in [1, 65536]");
  }
  if (!(o.loss.beta >= 0.0f && o.loss.beta <= 1.0f)) {
    return Status::InvalidArgument("beta must be in [0, 1]");
  }
  for (float w : o.loss.param_weight) {
    if (!(w >= 0.0f && w <= kMaxParamLossWeight)) {
      return Status::InvalidArgument("parameter loss weights must be in [0, 1e6]");
    }
  }
  if (!(o.adadelta.decay >= 0.0f && o.adadelta.decay < 1.0f)) {
    return Status::InvalidArgument("adadelta decay must be in [0, 1)");
  }
  if (!(o.adadelta.epsilon > 0.0f) || !std::isfinite(o.adadelta.epsilon)) {
    return Status::InvalidArgument("adadelta epsilon must be positive");
  }
  if (!std::isfinite(o.adadelta.learning_rate) || o.adadelta.learning_rate < 0.0f) {
    return Status::InvalidArgument("learning rate must be finite and >= 0");
  }
  if (!std::isfinite(o.init_stddev) || o.init_stddev < 0.0f) {
    return Status::InvalidArgument("init stddev must be finite and >= 0");
  }
  if (o.epochs < 0) return Status::InvalidArgument("epochs must be >= 0");
  if (!(o.holdout_fraction >= 0.0 && o.holdout_fraction < 1.0)) {
    return Status::InvalidArgument("holdout fraction must be in [0, 1)");
  }
  if (o.holdout_block < 1) return Status::InvalidArgument("holdout block must be >= 1");
  if (o.lr_step_epochs < 0) return Status::InvalidArgument("lr step epochs must be >= 0");
  if (o.lr_restart_first < 0 || o.lr_restart_every < 0) {
    return Status::InvalidArgument("lr restart epochs must be >= 0");
  }
  if (!(o.lr_gamma > 0.0f && o.lr_gamma <= 1.0f)) {
    return Status::InvalidArgument("lr gamma must be in (0, 1]");
  }
  if (o.probe_samples < 0 || o.probe_samples > o.eval_batch) {
    return Status::InvalidArgument("probe samples must be in [0, eval batch]");
  }
  if (o.threads < 1 || o.threads > 64) return Status::InvalidArgument("threads must be in [1, 64]");
  return Status::Ok();
}

bool SameNetwork(const NetworkSpec& a, const NetworkSpec& b) {
  return a.kind == b.kind && a.input_size == b.input_size && a.hidden_sizes == b.hidden_sizes &&
         a.leaky_slope == b.leaky_slope && a.kick_direction_bins == b.kick_direction_bins &&
         a.kick_power_bins == b.kick_power_bins && a.kick_direction_frame == b.kick_direction_frame;
}

void SumsToProto(const MetricSums& s, proto::TrainMetricSums* out) {
  out->Clear();
  out->set_softmax_loss(s.softmax_loss);
  out->set_euclidean_loss(s.euclidean_loss);
  for (uint64_t c : s.action_count) out->add_action_count(c);
  for (uint64_t c : s.action_correct) out->add_action_correct(c);
  for (double e : s.param_abs_error) out->add_param_abs_error(e);
  out->set_samples(s.samples);
}

Result<MetricSums> SumsFromProto(const proto::TrainMetricSums& in) {
  if (in.action_count_size() != kNumActions || in.action_correct_size() != kNumActions ||
      in.param_abs_error_size() != kNumParams) {
    return Status::InvalidArgument(
        "checkpoint: epoch metric sums need 4 counts, 4 correct counts "
        "and 6 parameter errors");
  }
  MetricSums s;
  s.softmax_loss = in.softmax_loss();
  s.euclidean_loss = in.euclidean_loss();
  for (int a = 0; a < kNumActions; ++a) {
    s.action_count[a] = in.action_count(a);
    s.action_correct[a] = in.action_correct(a);
    if (s.action_correct[a] > s.action_count[a]) {
      return Status::InvalidArgument("checkpoint: more correct predictions than samples");
    }
  }
  for (int j = 0; j < kNumParams; ++j) s.param_abs_error[j] = in.param_abs_error(j);
  s.samples = in.samples();
  return s;
}

}  // namespace

Result<std::unique_ptr<Trainer>> Trainer::Create(const TrainerOptions& options,
                                                 const Dataset* dataset) {
  MIMIC_RETURN_IF_ERROR(CheckOptions(options));
  if (dataset == nullptr) return Status::InvalidArgument("trainer needs a dataset");
  if (dataset->feature_size() != options.network.input_size) {
    return Status::InvalidArgument("dataset has " + std::to_string(dataset->feature_size()) +
                                   " features per sample, the network takes " +
                                   std::to_string(options.network.input_size));
  }
  if (dataset->capacity() > UINT32_MAX) {
    return Status::InvalidArgument("dataset capacity above 2^32 samples");
  }
  Result<Network> net = Network::Create(options.network);
  if (!net.ok()) return net.status();
  Rng rng(Rng::DeriveSeed(options.seed, kInitStream));
  net->InitGaussian(options.init_stddev, rng);
  return std::unique_ptr<Trainer>(new Trainer(options, dataset, std::move(*net)));
}

Trainer::Trainer(const TrainerOptions& options, const Dataset* dataset, Network network)
    : options_(options),
      dataset_(dataset),
      network_(std::move(network)),
      optimizer_(network_.layout(), options.adadelta),
      team_(options.threads),
      workspace_(network_, std::max(options.batch_size, options.eval_batch)),
      batch_actions_(static_cast<size_t>(workspace_.capacity())),
      batch_params_(static_cast<size_t>(workspace_.capacity()) * kNumParams),
      epoch_start_params_(network_.layout().total_floats()),
      probe_grads_(network_.layout().total_floats()) {
  for (const TensorLayout& t : network_.layout().tensors()) {
    TensorDiagnostics d;
    d.name = t.name;
    d.size = t.size();
    diagnostics_.push_back(std::move(d));
  }
  head_norms_[0].resize(diagnostics_.size());
  head_norms_[1].resize(diagnostics_.size());
}

float Trainer::LearningRate(uint32_t epoch) const {
  const float base = options_.adadelta.learning_rate;
  if (options_.lr_step_epochs <= 0) return base;
  if (options_.lr_restart_every > 0 && epoch >= static_cast<uint32_t>(options_.lr_restart_first)) {
    epoch = (epoch - static_cast<uint32_t>(options_.lr_restart_first)) %
            static_cast<uint32_t>(options_.lr_restart_every);
  }
  const uint32_t steps = epoch / static_cast<uint32_t>(options_.lr_step_epochs);
  return static_cast<float>(base * std::pow(double{options_.lr_gamma}, double(steps)));
}

bool Trainer::IsHeldOut(size_t i, uint64_t size) const {
  if (options_.holdout_fraction <= 0.0) return false;
  if (options_.holdout_split == HoldoutSplit::kTail) {
    const auto held = static_cast<uint64_t>(options_.holdout_fraction * static_cast<double>(size));
    return i >= size - held;
  }
  const uint64_t block = i / static_cast<size_t>(options_.holdout_block);
  const uint64_t weyl = (block + 1) * kGoldenFraction;
  // weyl / 2^64 < fraction, in double (exact enough: 53 bits of the threshold).
  return static_cast<double>(weyl) * 0x1.0p-64 < options_.holdout_fraction;
}

Status Trainer::StartEpoch(uint64_t dataset_size) {
  order_.clear();
  for (uint64_t i = 0; i < dataset_size; ++i) {
    if (!IsHeldOut(i, dataset_size)) order_.push_back(static_cast<uint32_t>(i));
  }
  if (order_.empty()) {
    return Status::FailedPrecondition("no training samples: the dataset holds " +
                                      std::to_string(dataset_size) +
                                      " samples, none outside the held-out split");
  }
  if (options_.epoch_order == EpochOrder::kShuffled) {
    Rng rng(Rng::DeriveSeed(options_.seed, kFirstEpochStream + epoch_));
    rng.Shuffle(order_.data(), static_cast<int>(order_.size()));
  }
  epoch_dataset_size_ = dataset_size;
  position_ = 0;
  num_batches_ = static_cast<int64_t>((order_.size() + options_.batch_size - 1) /
                                      static_cast<size_t>(options_.batch_size));
  epoch_sums_ = MetricSums{};
  std::memcpy(epoch_start_params_.data(), network_.parameters(),
              network_.layout().total_floats() * sizeof(float));
  return Status::Ok();
}

void Trainer::Gather(const Dataset& data, size_t i, int j) {
  const size_t in = static_cast<size_t>(data.feature_size());
  float* x = workspace_.input() + static_cast<size_t>(j) * in;
  std::memcpy(x, data.features(i), in * sizeof(float));
  batch_actions_[j] = static_cast<uint8_t>(data.action(i));
  float* label = batch_params_.data() + static_cast<size_t>(j) * kNumParams;
  std::memcpy(label, data.params(i), kNumParams * sizeof(float));
  label[world::kKickDirection] =
      KickDirectionLabel(label[world::kKickDirection], x, workspace_.output_layout());
}

void Trainer::Step(const uint32_t* indices, int n) {
  for (int j = 0; j < n; ++j) Gather(*dataset_, indices[j], j);
  auto step = [&](int member) {
    TrainStep(network_, workspace_, n, batch_actions_.data(), batch_params_.data(), options_.loss,
              optimizer_, Worker{&team_, member, team_.size()});
  };
  team_.Run(step);
  // The metrics of the outputs the step learned from (the same bits as a DualLoss before it).
  DualLoss(workspace_.outputs(), workspace_.output_layout(), batch_actions_.data(),
           batch_params_.data(), n, options_.loss, nullptr, &epoch_sums_);
  optimizer_.FinishStep();
  samples_seen_ += static_cast<uint64_t>(n);
}

Metrics Trainer::EvaluateIndices(const Dataset& data, const uint32_t* indices, size_t count) {
  MetricSums sums;
  const size_t cap = static_cast<size_t>(workspace_.capacity());
  for (size_t start = 0; start < count; start += cap) {
    const int n = static_cast<int>(std::min(cap, count - start));
    for (int j = 0; j < n; ++j) Gather(data, indices[start + j], j);
    auto forward = [&](int member) {
      Forward(network_, workspace_, n, Worker{&team_, member, team_.size()});
    };
    team_.Run(forward);
    DualLoss(workspace_.outputs(), workspace_.output_layout(), batch_actions_.data(),
             batch_params_.data(), n, options_.loss, nullptr, &sums);
  }
  return Metrics::From(sums);
}

EpochReport Trainer::FinishEpoch() {
  EpochReport report;
  report.epoch = epoch_ + 1;
  report.dataset_size = epoch_dataset_size_;
  report.train = Metrics::From(epoch_sums_);
  scratch_.clear();
  for (uint64_t i = 0; i < epoch_dataset_size_; ++i) {
    if (IsHeldOut(i, epoch_dataset_size_)) scratch_.push_back(static_cast<uint32_t>(i));
  }
  report.heldout = EvaluateIndices(*dataset_, scratch_.data(), scratch_.size());
  report.learning_rate = LearningRate(epoch_);
  Diagnose();
  ++epoch_;
  epoch_dataset_size_ = 0;
  position_ = 0;
  num_batches_ = 0;
  epoch_sums_ = MetricSums{};
  report.samples_seen = samples_seen_;
  return report;
}

void Trainer::Diagnose() {
  const ParamLayout& layout = network_.layout();
  const float* w = network_.parameters();
  const float* w0 = epoch_start_params_.data();
  const float* eg = optimizer_.mean_square_grad();
  const float* ed = optimizer_.mean_square_delta();
  const double eps = optimizer_.options().epsilon;

  // The probe batch: per-head gradients of a fixed set of training samples.
  int probe = 0;
  if (options_.probe_samples > 0) {
    for (size_t i = 0; i < epoch_dataset_size_ && probe < options_.probe_samples; ++i) {
      if (IsHeldOut(i, epoch_dataset_size_)) continue;
      Gather(*dataset_, i, probe++);
    }
  }
  for (int head = 0; head < 2 && probe > 0; ++head) {
    auto forward = [&](int member) {
      Forward(network_, workspace_, probe, Worker{&team_, member, team_.size()});
    };
    team_.Run(forward);
    // beta 1: the softmax loss's gradient alone; beta 0: the Euclidean loss's alone.
    LossOptions one_head = options_.loss;
    one_head.beta = head == 0 ? 1.0f : 0.0f;
    DualLossGradient(workspace_.outputs(), workspace_.output_layout(), batch_actions_.data(),
                     batch_params_.data(), probe, probe, one_head, workspace_.d_outputs());
    auto backward = [&](int member) {
      Backward(network_, workspace_, probe, probe_grads_.data(),
               Worker{&team_, member, team_.size()});
    };
    team_.Run(backward);
    const double weight = head == 0 ? options_.loss.beta : 1.0 - options_.loss.beta;
    size_t k = 0;
    for (const TensorLayout& t : layout.tensors()) {
      double sum = 0.0;
      const int cols = t.is_bias ? 1 : t.cols;
      for (int c = 0; c < cols; ++c) {
        const float* g = probe_grads_.data() + layout.Offset(t, 0, c);
        for (int r = 0; r < t.rows; ++r) sum += double{g[r]} * g[r];
      }
      head_norms_[head][k++] = weight * std::sqrt(sum);
    }
  }

  size_t k = 0;
  for (const TensorLayout& t : layout.tensors()) {
    TensorDiagnostics& d = diagnostics_[k];
    double ww = 0.0, uu = 0.0, gg = 0.0, dd = 0.0, rate = 0.0, rate_max = 0.0;
    const int cols = t.is_bias ? 1 : t.cols;
    for (int c = 0; c < cols; ++c) {
      const size_t off = layout.Offset(t, 0, c);
      for (int r = 0; r < t.rows; ++r) {
        const size_t i = off + static_cast<size_t>(r);
        const double u = double{w[i]} - double{w0[i]};
        ww += double{w[i]} * w[i];
        uu += u * u;
        gg += eg[i];
        dd += ed[i];
        const double f = std::sqrt((double{ed[i]} + eps) / (double{eg[i]} + eps));
        rate += f;
        rate_max = std::max(rate_max, f);
      }
    }
    const double n = static_cast<double>(std::max<size_t>(d.size, 1));
    d.weight_norm = std::sqrt(ww);
    d.update_norm = std::sqrt(uu);
    d.grad_rms = std::sqrt(gg / n);
    d.delta_rms = std::sqrt(dd / n);
    d.rate_mean = rate / n;
    d.rate_max = rate_max;
    d.softmax_grad_norm = probe > 0 ? head_norms_[0][k] : 0.0;
    d.euclidean_grad_norm = probe > 0 ? head_norms_[1][k] : 0.0;
    ++k;
  }
}

Result<StepReport> Trainer::TrainSteps(int64_t max_steps) {
  StepReport report;
  if (options_.epochs > 0 && epoch_ >= static_cast<uint32_t>(options_.epochs)) {
    report.finished = true;
    return report;
  }
  if (max_steps <= 0) return report;
  if (!in_epoch()) MIMIC_RETURN_IF_ERROR(StartEpoch(dataset_->size()));
  optimizer_.set_learning_rate(LearningRate(epoch_));
  const int64_t batch = options_.batch_size;
  const int64_t size = static_cast<int64_t>(order_.size());
  while (report.steps < max_steps && position_ < num_batches_) {
    const int64_t start = position_ * batch;
    Step(order_.data() + start, static_cast<int>(std::min(batch, size - start)));
    ++position_;
    ++report.steps;
  }
  if (position_ == num_batches_) {
    report.epoch = FinishEpoch();
    report.epoch_done = true;
    report.finished = options_.epochs > 0 && epoch_ >= static_cast<uint32_t>(options_.epochs);
  }
  return report;
}

Result<EpochReport> Trainer::TrainEpoch() {
  while (true) {
    Result<StepReport> r = TrainSteps(INT64_MAX);
    if (!r.ok()) return r.status();
    if (r->epoch_done) return r->epoch;
    if (r->finished) {
      return Status::OutOfRange("all " + std::to_string(options_.epochs) + " epochs are done");
    }
  }
}

Result<Metrics> Trainer::Evaluate(const Dataset& data, size_t begin, size_t end) {
  if (data.feature_size() != options_.network.input_size) {
    return Status::InvalidArgument("dataset has " + std::to_string(data.feature_size()) +
                                   " features per sample, the network takes " +
                                   std::to_string(options_.network.input_size));
  }
  if (begin > end || end > data.size()) {
    return Status::OutOfRange("evaluation range [" + std::to_string(begin) + ", " +
                              std::to_string(end) + ") outside the dataset's " +
                              std::to_string(data.size()) + " samples");
  }
  scratch_.clear();
  for (size_t i = begin; i < end; ++i) scratch_.push_back(static_cast<uint32_t>(i));
  return EvaluateIndices(data, scratch_.data(), scratch_.size());
}

void Trainer::ExportSnapshot(uint64_t version, uint64_t created_unix_ms,
                             proto::WeightSnapshot* out) const {
  SnapshotInfo info;
  info.version = version;
  info.samples_seen = samples_seen_;
  info.epoch = epoch_;
  info.created_unix_ms = created_unix_ms;
  WriteSnapshot(network_, info, out);
}

void Trainer::SaveOptimizer(proto::OptimizerState* out) const {
  optimizer_.Save(out);
}

Status Trainer::RestoreOptimizer(const proto::OptimizerState& in) {
  return optimizer_.Restore(in);
}

void Trainer::SaveState(TrainerState* out) const {
  ExportSnapshot(0, 0, &out->weights);
  optimizer_.Save(&out->optimizer);
  out->epoch = epoch_;
  out->epoch_position = static_cast<uint64_t>(position_);
  out->epoch_dataset_size = epoch_dataset_size_;
  SumsToProto(epoch_sums_, &out->epoch_train_sums);
  out->seed = options_.seed;
}

Status Trainer::RestoreState(const TrainerState& in) {
  if (in.weights.tensors_size() == 0) return Status::InvalidArgument("checkpoint: no weights");
  Result<Network> net = ReadSnapshot(in.weights);
  if (!net.ok()) return Prefixed("checkpoint: ", net.status());
  if (!SameNetwork(net->spec(), options_.network)) {
    return Status::FailedPrecondition(
        "checkpoint: its network architecture differs from the trainer's");
  }
  AdaDelta optimizer(net->layout(), options_.adadelta);
  MIMIC_RETURN_IF_ERROR(Prefixed("checkpoint: ", optimizer.Restore(in.optimizer)));
  Result<MetricSums> sums = SumsFromProto(in.epoch_train_sums);
  if (!sums.ok()) return sums.status();
  if (in.epoch_dataset_size > dataset_->size()) {
    return Status::FailedPrecondition(
        "checkpoint: the epoch in progress drew from " + std::to_string(in.epoch_dataset_size) +
        " samples, the dataset holds " + std::to_string(dataset_->size()));
  }
  if (in.epoch_dataset_size == 0 && in.epoch_position != 0) {
    return Status::InvalidArgument("checkpoint: an epoch position without an epoch in progress");
  }

  // Everything checked but the epoch order; rebuild it in a copy of the cursor state.
  const TrainerOptions saved_options = options_;
  const uint32_t saved_epoch = epoch_;
  std::vector<uint32_t> saved_order = order_;
  const uint64_t saved_dataset_size = epoch_dataset_size_;
  const int64_t saved_position = position_, saved_batches = num_batches_;
  options_.seed = in.seed;
  epoch_ = in.epoch;
  epoch_dataset_size_ = 0;
  position_ = 0;
  num_batches_ = 0;
  Status st = Status::Ok();
  if (in.epoch_dataset_size > 0) {
    st = StartEpoch(in.epoch_dataset_size);
    if (st.ok() && static_cast<int64_t>(in.epoch_position) > num_batches_) {
      st = Status::InvalidArgument("checkpoint: epoch position " +
                                   std::to_string(in.epoch_position) + " beyond the epoch's " +
                                   std::to_string(num_batches_) + " minibatches");
    }
  }
  if (!st.ok()) {
    options_ = saved_options;
    epoch_ = saved_epoch;
    order_ = std::move(saved_order);
    epoch_dataset_size_ = saved_dataset_size;
    position_ = saved_position;
    num_batches_ = saved_batches;
    return st;
  }
  position_ = static_cast<int64_t>(in.epoch_position);
  std::memcpy(network_.parameters(), net->parameters(),
              network_.layout().total_floats() * sizeof(float));
  std::memcpy(epoch_start_params_.data(), network_.parameters(),
              network_.layout().total_floats() * sizeof(float));
  optimizer_ = std::move(optimizer);
  epoch_sums_ = *sums;
  samples_seen_ = in.weights.samples_seen();
  return Status::Ok();
}

}  // namespace mimic::net
