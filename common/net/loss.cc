#include "common/net/loss.h"

#include <cassert>
#include <cmath>

#include "proto/mimic.pb.h"

namespace mimic::net {

int ArgmaxAction(const float* logits) {
  int best = 0;
  for (int a = 1; a < kNumActions; ++a) {
    if (logits[a] > logits[best]) best = a;
  }
  return best;
}

void MetricSums::Add(const MetricSums& o) {
  softmax_loss += o.softmax_loss;
  euclidean_loss += o.euclidean_loss;
  for (int a = 0; a < kNumActions; ++a) {
    action_count[a] += o.action_count[a];
    action_correct[a] += o.action_correct[a];
  }
  for (int j = 0; j < kNumParams; ++j) {
    param_abs_error[j] += o.param_abs_error[j];
    param_sq_error[j] += o.param_sq_error[j];
  }
  samples += o.samples;
}

Metrics Metrics::From(const MetricSums& s) {
  Metrics m;
  m.samples = s.samples;
  if (s.samples == 0) return m;
  const double n = static_cast<double>(s.samples);
  m.softmax_loss = s.softmax_loss / n;
  m.euclidean_loss = s.euclidean_loss / n;
  uint64_t correct = 0;
  for (int a = 0; a < kNumActions; ++a) {
    m.action_count[a] = s.action_count[a];
    correct += s.action_correct[a];
    if (s.action_count[a] > 0) {
      m.action_accuracy[a] =
          static_cast<double>(s.action_correct[a]) / static_cast<double>(s.action_count[a]);
    }
  }
  m.accuracy = static_cast<double>(correct) / n;
  for (int j = 0; j < kNumParams; ++j) {
    const uint64_t qualifying = s.action_correct[OwnerOfParam(j)];
    if (qualifying > 0)
      m.param_deviation[j] = s.param_abs_error[j] / static_cast<double>(qualifying);
    m.param_euclidean[j] = s.param_sq_error[j] / n;
  }
  return m;
}

void Metrics::ToProto(proto::TrainMetrics* out) const {
  out->Clear();
  out->set_softmax_loss(softmax_loss);
  out->set_euclidean_loss(euclidean_loss);
  for (double a : action_accuracy) out->add_action_accuracy(a);
  for (uint64_t c : action_count) out->add_action_count(c);
  for (double d : param_deviation) out->add_param_deviation(d);
  out->set_samples(samples);
  out->set_accuracy(accuracy);
}

double WrapDegrees(double deg) {
  // fmod is exact, so even a huge angle lands in range.
  double r = std::fmod(deg, 360.0);
  if (r >= 180.0) r -= 360.0;
  if (r < -180.0) r += 360.0;
  return r;
}

double ParamError(double predicted, double target, int slot, const LossOptions& options) {
  const double err = predicted - target;
  // A NaN stays NaN, so a diverged network still shows in the loss.
  return options.circular_directions && IsDirectionSlot(slot) ? WrapDegrees(err) : err;
}

namespace {

// DualLoss over n samples with the gradient scaled for a batch of batch_n.
BatchLoss Loss(const float* outputs, const uint8_t* actions, const float* params, int n,
               int batch_n, const LossOptions& options, float* d_outputs, MetricSums* sums) {
  assert(n >= 1 && batch_n >= n);
  const double beta = options.beta;
  const double inv_n = 1.0 / batch_n;
  const double action_scale = beta * inv_n;
  const double param_scale = (1.0 - beta) * inv_n;
  double softmax_sum = 0.0;
  double euclidean_sum = 0.0;
  double weighted_sum = 0.0;
  for (int j = 0; j < n; ++j) {
    const float* out = outputs + static_cast<size_t>(j) * kNumOutputs;
    const float* target = params + static_cast<size_t>(j) * kNumParams;
    const int a = actions[j];
    assert(a >= 0 && a < kNumActions);

    // Log-softmax with the max subtracted, in double.
    double max_logit = out[0];
    for (int k = 1; k < kNumActions; ++k) max_logit = std::fmax(max_logit, double{out[k]});
    double exp_sum = 0.0;
    double e[kNumActions];
    for (int k = 0; k < kNumActions; ++k) {
      e[k] = std::exp(double{out[k]} - max_logit);
      exp_sum += e[k];
    }
    softmax_sum += -(double{out[a]} - max_logit - std::log(exp_sum));

    double err[kNumParams] = {};
    double squared = 0.0;
    double weighted = 0.0;
    for (int s = 0; s < kNumParams; ++s) {
      if (OwnerOfParam(s) != a) continue;
      err[s] = ParamError(out[kNumActions + s], target[s], s, options);
      squared += err[s] * err[s];
      weighted += options.param_weight[s] * (err[s] * err[s]);
      if (sums != nullptr) sums->param_sq_error[s] += 0.5 * (err[s] * err[s]);
    }
    euclidean_sum += 0.5 * squared;
    weighted_sum += 0.5 * weighted;

    if (d_outputs != nullptr) {
      float* d = d_outputs + static_cast<size_t>(j) * kNumOutputs;
      for (int k = 0; k < kNumActions; ++k) {
        const double p = e[k] / exp_sum;
        d[k] = static_cast<float>(action_scale * (p - (k == a ? 1.0 : 0.0)));
      }
      for (int s = 0; s < kNumParams; ++s) {
        d[kNumActions + s] =
            OwnerOfParam(s) == a
                ? static_cast<float>(param_scale * options.param_weight[s] * err[s])
                : 0.0f;
      }
    }
    if (sums != nullptr) {
      ++sums->action_count[a];
      if (ArgmaxAction(out) == a) {
        ++sums->action_correct[a];
        for (int s = 0; s < kNumParams; ++s) {
          if (OwnerOfParam(s) == a) {
            sums->param_abs_error[s] += std::fabs(err[s]);
          }
        }
      }
    }
  }
  if (sums != nullptr) {
    sums->softmax_loss += softmax_sum;
    sums->euclidean_loss += euclidean_sum;
    sums->samples += static_cast<uint64_t>(n);
  }
  BatchLoss loss;
  loss.softmax = softmax_sum * inv_n;
  loss.euclidean = euclidean_sum * inv_n;
  loss.total = beta * loss.softmax + (1.0 - beta) * (weighted_sum * inv_n);
  return loss;
}

}  // namespace

BatchLoss DualLoss(const float* outputs, const uint8_t* actions, const float* params, int n,
                   const LossOptions& options, float* d_outputs, MetricSums* sums) {
  return Loss(outputs, actions, params, n, n, options, d_outputs, sums);
}

void DualLossGradient(const float* outputs, const uint8_t* actions, const float* params, int n,
                      int batch_n, const LossOptions& options, float* d_outputs) {
  Loss(outputs, actions, params, n, batch_n, options, d_outputs, nullptr);
}

}  // namespace mimic::net
