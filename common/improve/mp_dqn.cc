#include "common/improve/mp_dqn.h"

#include <algorithm>
#include <cassert>
#include <cstring>

#include "common/world/action.h"

namespace mimic::improve {

void MaskedAction(int k, const float* params, float* action) {
  std::fill(action, action + kCriticActionSize, 0.0f);
  action[k] = 1.0f;
  const auto type = static_cast<world::ActionType>(k);
  for (int p = 0; p < net::kNumParams; ++p) {
    if (world::ParamBelongsTo(type, p)) action[kActionWeights + p] = params[p];
  }
}

int ChosenAction(const float* weights) {
  int best = 0;
  for (int a = 1; a < kActionWeights; ++a) {
    if (weights[a] > weights[best]) best = a;
  }
  return best;
}

void MultiPassInputs(const float* states, int state_size, const float* params, int n,
                     std::vector<float>* out) {
  const size_t s = static_cast<size_t>(state_size);
  const size_t in = s + kCriticActionSize;
  out->resize(in * kPasses * n);
  for (int j = 0; j < n; ++j) {
    for (int k = 0; k < kPasses; ++k) {
      float* dst = out->data() + (static_cast<size_t>(j) * kPasses + k) * in;
      std::copy(states + j * s, states + (j + 1) * s, dst);
      MaskedAction(k, params + static_cast<size_t>(j) * net::kNumParams, dst + s);
    }
  }
}

void PlayedParams(const float* outputs, const net::OutputLayout& layout, const float* features,
                  float* params) {
  float action[kCriticActionSize];
  EncodeOutputs(outputs, layout, features, CodecOptions{}, action);
  std::copy(action + kActionWeights, action + kCriticActionSize, params);
}

Result<MpDqn> MpDqn::Create(const net::Network& param_net, const MpDqnOptions& options,
                            int batch_capacity) {
  if (batch_capacity < 1) return Status::InvalidArgument("batch capacity must be >= 1");
  CriticSpec spec;
  spec.state_size = param_net.spec().input_size;
  spec.hidden_sizes = options.q_hidden;
  Result<Critic> q = Critic::Create(spec);
  if (!q.ok()) return q.status();
  Rng rng(options.q_seed);
  q->InitUniform(rng);
  return MpDqn(param_net, options, std::move(*q), batch_capacity);
}

MpDqn::MpDqn(const net::Network& param_net, const MpDqnOptions& options, Critic q, int capacity)
    : options_(options),
      capacity_(capacity),
      param_net_(param_net),
      target_param_net_(param_net),
      q_(q),
      target_q_(q),
      q_adam_(q.num_parameters(), options.q_adam),
      param_adam_(param_net.layout().total_floats(), options.param_adam),
      param_ws_(param_net_, capacity),
      target_ws_(target_param_net_, capacity),
      q_grads_(q.num_parameters(), 0.0f),
      param_grads_(param_net.layout().total_floats(), 0.0f) {}

void MpDqn::Targets(const ReplayBatch& b, float* y) {
  const int n = b.n;
  assert(n >= 1 && n <= capacity_);
  const int s = q_.spec().state_size;
  std::memcpy(target_ws_.input(), b.next_states.data(), sizeof(float) * s * n);
  net::ForwardOutputs(target_param_net_, target_ws_, n);
  const net::OutputLayout layout = target_param_net_.spec().outputs();
  const size_t stride = static_cast<size_t>(target_ws_.output_size());
  params_.resize(static_cast<size_t>(net::kNumParams) * n);
  for (int j = 0; j < n; ++j) {
    PlayedParams(target_ws_.outputs() + j * stride, layout, b.next_states.data() + j * s,
                 params_.data() + j * net::kNumParams);
  }
  MultiPassInputs(b.next_states.data(), s, params_.data(), n, &inputs_);
  q_values_.resize(static_cast<size_t>(kPasses) * n);
  target_q_.Forward(inputs_.data(), kPasses * n, q_values_.data(), &target_pass_);
  for (int j = 0; j < n; ++j) {
    const float* qj = q_values_.data() + j * kPasses;
    const float best = *std::max_element(qj, qj + kPasses);
    y[j] = b.rewards[j] + (b.terminals[j] ? 0.0f : options_.gamma * best);
  }
}

void MpDqn::QGradient(const ReplayBatch& b, bool monte_carlo, double margin_weight, float* grads,
                      MpDqnStats* stats) {
  const int n = b.n;
  assert(n >= 1 && n <= capacity_);
  y_.resize(n);
  if (monte_carlo) {
    std::copy(b.mc_returns.begin(), b.mc_returns.begin() + n, y_.begin());
  } else {
    Targets(b, y_.data());
  }
  // One row per transition: the stored action's pass alone.
  const size_t s = static_cast<size_t>(q_.spec().state_size);
  const size_t in = s + kCriticActionSize;
  inputs_.resize(in * n);
  for (int j = 0; j < n; ++j) {
    float* dst = inputs_.data() + j * in;
    std::copy(b.states.data() + j * s, b.states.data() + (j + 1) * s, dst);
    const float* stored = b.actions.data() + j * kCriticActionSize;
    MaskedAction(ChosenAction(stored), stored + kActionWeights, dst + s);
  }
  q_values_.resize(n);
  q_.Forward(inputs_.data(), n, q_values_.data(), &pass_);
  dq_.resize(n);
  const RegressionLoss regression =
      SquaredErrorGradient(q_values_.data(), y_.data(), n, dq_.data());
  stats->q_loss = regression.loss;
  stats->mean_q = regression.mean_q;
  stats->mean_target = regression.mean_target;
  q_.Backward(pass_, dq_.data(), grads, nullptr);
  stats->margin_weight = margin_weight;
  if (margin_weight > 0.0) MarginGradient(b, margin_weight, grads, stats);
}

void MpDqn::MarginGradient(const ReplayBatch& b, double weight, float* grads, MpDqnStats* stats) {
  const int n = b.n;
  const int s = q_.spec().state_size;
  std::memcpy(param_ws_.input(), b.states.data(), sizeof(float) * s * n);
  net::ForwardOutputs(param_net_, param_ws_, n);
  const net::OutputLayout layout = param_net_.spec().outputs();
  const size_t stride = static_cast<size_t>(param_ws_.output_size());
  params_.resize(static_cast<size_t>(net::kNumParams) * n);
  for (int j = 0; j < n; ++j) {
    PlayedParams(param_ws_.outputs() + j * stride, layout, b.states.data() + j * s,
                 params_.data() + j * net::kNumParams);
  }
  MultiPassInputs(b.states.data(), s, params_.data(), n, &inputs_);
  const int rows = kPasses * n;
  q_values_.resize(rows);
  q_.Forward(inputs_.data(), rows, q_values_.data(), &margin_pass_);
  dq_.assign(rows, 0.0f);
  const float w = static_cast<float>(weight / n);
  double loss = 0.0;
  for (int j = 0; j < n; ++j) {
    const uint8_t a = b.teacher_actions[j];
    if (a == kNoTeacherLabel) continue;
    ++stats->labelled;
    const float* q = q_values_.data() + j * kPasses;
    int best = 0;
    float best_value = q[0] + (a == 0 ? 0.0f : options_.margin);
    for (int k = 1; k < kPasses; ++k) {
      const float v = q[k] + (a == k ? 0.0f : options_.margin);
      if (v > best_value) {
        best = k;
        best_value = v;
      }
    }
    stats->ranked_first += ChosenAction(q) == a ? 1 : 0;
    loss += double{best_value} - q[a];
    if (best == a) continue;  // the margin already holds: no gradient
    dq_[j * kPasses + best] += w;
    dq_[j * kPasses + a] -= w;
  }
  stats->margin_loss = loss / n;
  margin_grads_.resize(q_.num_parameters());
  q_.Backward(margin_pass_, dq_.data(), margin_grads_.data(), nullptr);
  for (size_t i = 0; i < margin_grads_.size(); ++i) grads[i] += margin_grads_[i];
}

MpDqnStats MpDqn::UpdateQ(const ReplayBatch& b, bool monte_carlo) {
  MpDqnStats stats;
  QGradient(b, monte_carlo, options_.margin_weight.At(update_calls_), q_grads_.data(), &stats);
  q_adam_.Step(q_.parameters(), q_grads_.data());
  stats.q_grad_norm = q_adam_.last_norm();
  // As PaDdpg's pretraining: the target Q follows it, so TD starts from the pretrained values.
  if (monte_carlo) {
    std::copy(q_.parameters(), q_.parameters() + q_.num_parameters(), target_q_.parameters());
  }
  ++q_updates_;
  return stats;
}

void MpDqn::ParamGradient(const ReplayBatch& b, float* grads, MpDqnStats* stats) {
  const int n = b.n;
  assert(n >= 1 && n <= capacity_);
  const int s = q_.spec().state_size;
  std::memcpy(param_ws_.input(), b.states.data(), sizeof(float) * s * n);
  net::Forward(param_net_, param_ws_, n, net::Worker{});
  const net::OutputLayout layout = param_net_.spec().outputs();
  const size_t stride = static_cast<size_t>(param_ws_.output_size());
  const float* outputs = param_ws_.outputs();
  params_.resize(static_cast<size_t>(net::kNumParams) * n);
  for (int j = 0; j < n; ++j) {
    PlayedParams(outputs + j * stride, layout, b.states.data() + j * s,
                 params_.data() + j * net::kNumParams);
  }
  MultiPassInputs(b.states.data(), s, params_.data(), n, &inputs_);
  const int rows = kPasses * n;
  q_values_.resize(rows);
  q_.Forward(inputs_.data(), rows, q_values_.data(), &param_pass_);
  double q_sum = 0.0;
  for (int r = 0; r < rows; ++r) q_sum += q_values_[r];
  stats->param_q = q_sum / n;
  // L_x = -1/N sum_j sum_k Q: dL/dq = -1/N on every row.
  dq_.assign(rows, -1.0f / static_cast<float>(n));
  const size_t in = static_cast<size_t>(s) + kCriticActionSize;
  d_inputs_.resize(in * rows);
  q_.Backward(param_pass_, dq_.data(), nullptr, d_inputs_.data());
  float* d_outputs = param_ws_.d_outputs();
  for (int j = 0; j < n; ++j) {
    // Each parameter slot belongs to one action, so it takes that pass's input gradient alone:
    // the other passes saw a constant 0 there, not x. The action weights get none (one-hot k is
    // no output of the network), so OutputGradient gives the logits exactly 0.
    float d_action[kCriticActionSize] = {};
    for (int k = 0; k < kPasses; ++k) {
      const float* d = d_inputs_.data() + (static_cast<size_t>(j) * kPasses + k) * in + s;
      const auto type = static_cast<world::ActionType>(k);
      for (int p = 0; p < net::kNumParams; ++p) {
        if (world::ParamBelongsTo(type, p)) d_action[kActionWeights + p] = d[kActionWeights + p];
      }
    }
    OutputGradient(outputs + j * stride, layout, d_action, options_.codec, d_outputs + j * stride);
  }
  net::Backward(param_net_, param_ws_, n, grads, net::Worker{});
}

MpDqnStats MpDqn::UpdateParams(const ReplayBatch& b) {
  MpDqnStats stats;
  ParamGradient(b, param_grads_.data(), &stats);
  param_adam_.Step(param_net_.parameters(), param_grads_.data());
  stats.param_grad_norm = param_adam_.last_norm();
  stats.param_stepped = true;
  ++param_updates_;
  return stats;
}

MpDqnStats MpDqn::Update(const ReplayBatch& b) {
  MpDqnStats stats = UpdateQ(b);
  if (update_calls_++ >= options_.param_start) {
    const MpDqnStats x = UpdateParams(b);
    stats.param_q = x.param_q;
    stats.param_grad_norm = x.param_grad_norm;
    stats.param_stepped = true;
  }
  SoftUpdate(q_.parameters(), target_q_.parameters(), q_.num_parameters(), options_.tau);
  SoftUpdate(param_net_.parameters(), target_param_net_.parameters(),
             param_net_.layout().total_floats(), options_.tau);
  return stats;
}

MpDqnPolicy::MpDqnPolicy(const net::Network& param_net, const Critic& q)
    : param_net_(net::InferenceNet::FromNetwork(param_net, {}, 1)),
      q_(q),
      layout_(param_net.spec().outputs()),
      outputs_(layout_.size()),
      decided_(layout_.size()) {}

void MpDqnPolicy::QValues(const float* features, float* q) {
  param_net_.Outputs(features, 1, outputs_.data());
  float params[net::kNumParams];
  PlayedParams(outputs_.data(), layout_, features, params);
  MultiPassInputs(features, q_.spec().state_size, params, 1, &inputs_);
  q_.Forward(inputs_.data(), kPasses, q, &pass_);
}

void MpDqnPolicy::Outputs(const float* features, float* outputs) {
  float q[kPasses];
  QValues(features, q);  // leaves the parameter network's outputs in outputs_
  std::copy(outputs_.begin(), outputs_.end(), outputs);
  std::copy(q, q + kPasses, outputs);
}

net::Decision MpDqnPolicy::Act(const float* features) {
  Outputs(features, decided_.data());
  return net::InferenceNet::Decide(decided_.data(), layout_, features);
}

}  // namespace mimic::improve
