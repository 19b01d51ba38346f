#include "common/net/loss.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "common/features/feature_index.h"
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

int KickDirectionBin(double direction, const OutputLayout& layout, double* residual) {
  const int bins = layout.kick_direction_bins;
  const double place = (WrapDegrees(direction) + 180.0) / layout.bin_width();  // in [0, bins]
  const int b = std::clamp(static_cast<int>(std::floor(place)), 0, bins - 1);
  // place can round to `bins` itself for a direction just below 180: the last bin's edge.
  *residual = std::clamp(place - (b + 0.5), -0.5, std::nextafter(0.5, 0.0));
  return b;
}

int ChosenBin(const float* logits, int bins) {
  int best = 0;
  for (int b = 1; b < bins; ++b) {
    if (logits[b] > logits[best]) best = b;
  }
  return best;
}

namespace {

// Where binned outputs point, in bin widths from the range's start: the chosen bin (ChosenBin)
// plus 0.5 plus its residual, clamped to the bin (NaN: its centre).
double BinPlace(const float* logits, const float* residuals, int bins) {
  const int best = ChosenBin(logits, bins);
  const float r = residuals[best];
  const double residual = std::isnan(r) ? 0.0 : std::clamp(double{r}, -0.5, 0.5);
  return best + 0.5 + residual;
}

}  // namespace

int KickPowerBin(double power, const OutputLayout& layout, double* residual) {
  const int bins = layout.kick_power_bins;
  // NaN would make floor undefined behaviour in the cast: it goes to bin 0.
  const double clamped = std::isnan(power) ? 0.0 : std::clamp(power, 0.0, kKickPowerRange);
  const double place = clamped / layout.power_bin_width();  // in [0, bins]
  const int b = std::clamp(static_cast<int>(std::floor(place)), 0, bins - 1);
  *residual = std::clamp(place - (b + 0.5), -0.5, 0.5);  // full power: the last bin's top, 0.5
  return b;
}

double DecodeKickPower(const float* outputs, const OutputLayout& layout) {
  return BinPlace(outputs + layout.power_bin_logits(), outputs + layout.power_bin_residuals(),
                  layout.kick_power_bins) *
         layout.power_bin_width();
}

double DecodeKickDirection(const float* outputs, const OutputLayout& layout) {
  return WrapDegrees(-180.0 + BinPlace(outputs + layout.bin_logits(),
                                       outputs + layout.bin_residuals(),
                                       layout.kick_direction_bins) *
                                  layout.bin_width());
}

double KickFrameDirection(const float* features, const OutputLayout& layout) {
  if (layout.kick_direction_frame == KickDirectionFrame::kBody) return 0.0;
  // A landmark's angle in the features is body-relative with the kick command's sign (features
  // test FacingBottomPutsGoalToTheLeft), so a kick of this direction goes at the goal centre.
  const double sin = features[features::kGoalCenterSin];
  const double cos = features[features::kGoalCenterCos];
  if (!std::isfinite(sin) || !std::isfinite(cos) || (sin == 0.0 && cos == 0.0)) return 0.0;
  return std::atan2(sin, cos) * (180.0 / std::numbers::pi);
}

float KickDirectionLabel(float direction, const float* features, const OutputLayout& layout) {
  if (layout.kick_direction_frame == KickDirectionFrame::kBody) return direction;
  return static_cast<float>(WrapDegrees(direction - KickFrameDirection(features, layout)));
}

void SoftmaxCrossEntropy(const float* logits, int k, int target, double scale, double* loss,
                         float* d) {
  double max_logit = logits[0];
  for (int i = 1; i < k; ++i) max_logit = std::fmax(max_logit, double{logits[i]});
  double exp_sum = 0.0;
  for (int i = 0; i < k; ++i) exp_sum += std::exp(double{logits[i]} - max_logit);
  *loss += -(double{logits[target]} - max_logit - std::log(exp_sum));
  if (d == nullptr) return;
  for (int i = 0; i < k; ++i) {
    const double p = std::exp(double{logits[i]} - max_logit) / exp_sum;
    d[i] = static_cast<float>(scale * (p - (i == target ? 1.0 : 0.0)));
  }
}

namespace {

// DualLoss over n samples with the gradient scaled for a batch of batch_n.
BatchLoss Loss(const float* outputs, const OutputLayout& layout, const uint8_t* actions,
               const float* params, int n, int batch_n, const LossOptions& options,
               float* d_outputs, MetricSums* sums) {
  assert(n >= 1 && batch_n >= n);
  const double beta = options.beta;
  const double inv_n = 1.0 / batch_n;
  const double action_scale = beta * inv_n;
  const double param_scale = (1.0 - beta) * inv_n;
  double softmax_sum = 0.0;
  double bins_sum = 0.0;
  double power_bins_sum = 0.0;
  double anchor_sum = 0.0;
  double euclidean_sum = 0.0;
  double weighted_sum = 0.0;
  const int bins = layout.kick_direction_bins;
  const int power_bins = layout.kick_power_bins;
  const size_t stride = static_cast<size_t>(layout.size());
  for (int j = 0; j < n; ++j) {
    const float* out = outputs + static_cast<size_t>(j) * stride;
    const float* target = params + static_cast<size_t>(j) * kNumParams;
    float* d = d_outputs != nullptr ? d_outputs + static_cast<size_t>(j) * stride : nullptr;
    const int a = actions[j];
    assert(a >= 0 && a < kNumActions);

    SoftmaxCrossEntropy(out, kNumActions, a, action_scale, &softmax_sum, d);
    if (d != nullptr && layout.binned()) {
      std::fill(d + layout.bin_logits(), d + layout.size(), 0.0f);
    }

    double err[kNumParams] = {};
    double anchor[kNumParams] = {};  // d(anchor)/d(output) per slot
    double squared = 0.0;
    double weighted = 0.0;
    // With bins, the kick direction's (and power's) error is that of its label's bin (loss.h).
    const bool is_kick = a == OwnerOfParam(world::kKickDirection);
    const bool binned_kick = bins > 0 && is_kick;
    const bool binned_power = power_bins > 0 && is_kick;
    int label_bin = 0;
    int power_label_bin = 0;
    if (binned_kick) {
      double residual = 0.0;
      label_bin = KickDirectionBin(target[world::kKickDirection], layout, &residual);
      const double r_hat = out[layout.bin_residuals() + label_bin];
      err[world::kKickDirection] = layout.bin_width() * (r_hat - residual);
      SoftmaxCrossEntropy(out + layout.bin_logits(), bins, label_bin, action_scale, &bins_sum,
                          d != nullptr ? d + layout.bin_logits() : nullptr);
    }
    if (binned_power) {
      double residual = 0.0;
      power_label_bin = KickPowerBin(target[world::kKickPower], layout, &residual);
      const double r_hat = out[layout.power_bin_residuals() + power_label_bin];
      err[world::kKickPower] = layout.power_bin_width() * (r_hat - residual);
      SoftmaxCrossEntropy(out + layout.power_bin_logits(), power_bins, power_label_bin,
                          action_scale, &power_bins_sum,
                          d != nullptr ? d + layout.power_bin_logits() : nullptr);
    }
    for (int s = 0; s < kNumParams; ++s) {
      if (OwnerOfParam(s) != a) continue;
      if (!(binned_kick && s == world::kKickDirection) &&
          !(binned_power && s == world::kKickPower)) {
        err[s] = ParamError(out[kNumActions + s], target[s], s, options);
        const double o = out[kNumActions + s];
        const double excess = std::fabs(o) - 180.0;
        if (options.circular_directions && IsDirectionSlot(s) && excess > 0.0) {
          anchor_sum += 0.5 * kCircleAnchor * excess * excess;
          anchor[s] = kCircleAnchor * std::copysign(excess, o);
        }
      }
      squared += err[s] * err[s];
      weighted += options.param_weight[s] * (err[s] * err[s]);
      if (sums != nullptr) sums->param_sq_error[s] += 0.5 * (err[s] * err[s]);
    }
    euclidean_sum += 0.5 * squared;
    weighted_sum += 0.5 * weighted;

    if (d != nullptr) {
      for (int s = 0; s < kNumParams; ++s) {
        d[kNumActions + s] =
            OwnerOfParam(s) == a
                ? static_cast<float>(anchor[s] != 0.0
                                         ? param_scale *
                                               (options.param_weight[s] * err[s] + anchor[s])
                                         : param_scale * options.param_weight[s] * err[s])
                : 0.0f;
      }
      if (binned_kick) {
        // The error lives on the label bin's residual (in bin widths), not on output 9.
        d[kNumActions + world::kKickDirection] = 0.0f;
        d[layout.bin_residuals() + label_bin] =
            static_cast<float>(param_scale * options.param_weight[world::kKickDirection] *
                               err[world::kKickDirection] * layout.bin_width());
      }
      if (binned_power) {
        d[kNumActions + world::kKickPower] = 0.0f;
        d[layout.power_bin_residuals() + power_label_bin] =
            static_cast<float>(param_scale * options.param_weight[world::kKickPower] *
                               err[world::kKickPower] * layout.power_bin_width());
      }
    }
    if (sums != nullptr) {
      ++sums->action_count[a];
      if (ArgmaxAction(out) == a) {
        ++sums->action_correct[a];
        for (int s = 0; s < kNumParams; ++s) {
          if (OwnerOfParam(s) != a) continue;
          double deviation = err[s];
          if (binned_kick && s == world::kKickDirection) {
            deviation = WrapDegrees(DecodeKickDirection(out, layout) - target[s]);
          } else if (binned_power && s == world::kKickPower) {
            deviation = DecodeKickPower(out, layout) - target[s];
          }
          sums->param_abs_error[s] += std::fabs(deviation);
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
  loss.kick_bins = bins_sum * inv_n;
  loss.kick_power_bins = power_bins_sum * inv_n;
  loss.circle_anchor = anchor_sum * inv_n;
  loss.total = beta * (loss.softmax + loss.kick_bins + loss.kick_power_bins) +
               (1.0 - beta) * (weighted_sum * inv_n + loss.circle_anchor);
  return loss;
}

}  // namespace

BatchLoss DualLoss(const float* outputs, const OutputLayout& layout, const uint8_t* actions,
                   const float* params, int n, const LossOptions& options, float* d_outputs,
                   MetricSums* sums) {
  return Loss(outputs, layout, actions, params, n, n, options, d_outputs, sums);
}

void DualLossGradient(const float* outputs, const OutputLayout& layout, const uint8_t* actions,
                      const float* params, int n, int batch_n, const LossOptions& options,
                      float* d_outputs) {
  Loss(outputs, layout, actions, params, n, batch_n, options, d_outputs, nullptr);
}

}  // namespace mimic::net
