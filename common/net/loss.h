// The paper's dual loss (Eqs. 1-3) and the Table 1 metrics.
//
//   L_A = -1/N sum_n log softmax(logits_n)[a_n]
//   L_P = 1/(2N) sum_n sum_{j in slots(a_n)} w_j e(p_hat_nj, p_nj)^2     (raw units)
//   L   = beta L_A + (1 - beta) L_P
//
// Only the slots of the teacher's action enter L_P; the other four parameters get zero gradient.
// The paper's loss has every w_j = 1 and e = p_hat - p; LossOptions can weigh the slots and take
// the directions' error on the circle (see there).
//
// A network with binned kick directions (OutputLayout, B bins of W degrees) learns a kick's
// direction p_5 as the bin b* that holds it (wrapped into [-180, 180)) and its place in the bin,
// r* = (p_5 + 180) / W - (b* + 0.5):
//   L_B = -1/N sum_{kicks n} log softmax(bin logits_n)[b*_n], a classification beside L_A
//   e_5 = W (r_hat_{n,b*} - r*_n)  (degrees: the error of the label's bin), in L_P as slot 5
//   L   = beta (L_A + L_B) + (1 - beta) L_P
// Output 9 (the regressed kick direction) then gets zero gradient; the metrics' kick-direction
// deviation is that of the decoded direction (InferenceNet::Decide), on the circle.
//
// Binned kick powers (P bins of V = 100/P) work alike: the label p_4, clamped to [0, 100], falls
// in bin c* (100 in the last), r* = p_4 / V - (c* + 0.5); L_C is the bins' cross-entropy over the
// kicks, e_4 = V (r_hat_{n,c*} - r*_n) enters L_P as slot 4, output 8 gets zero gradient, and
//   L   = beta (L_A + L_B + L_C) + (1 - beta) L_P
#pragma once

#include <array>
#include <cstdint>

#include "common/net/spec.h"

namespace mimic::proto {
class TrainMetrics;
}

namespace mimic::net {

// The parameter slot's action (Dash for slots 0-1, Turn 2, Tackle 3, Kick 4-5).
constexpr int OwnerOfParam(int slot) {
  return slot < 2 ? 0 : slot == 2 ? 1 : slot == 3 ? 2 : 3;
}

// The four direction slots (dash, turn, tackle and kick direction, degrees); the other two are
// powers.
constexpr bool IsDirectionSlot(int slot) {
  return slot == world::kDashDirection || slot == world::kTurnDirection ||
         slot == world::kTackleDirection || slot == world::kKickDirection;
}

// The largest weight a parameter slot may have in LossOptions (trainer and learner flag alike).
inline constexpr float kMaxParamLossWeight = 1e6f;

// How the dual loss weighs and measures the parameters' error. The defaults are the paper's.
struct LossOptions {
  float beta = 0.5f;  // weight of the softmax loss, in [0, 1]
  // Per slot, a factor on its squared error in the gradient and in BatchLoss::total. The
  // reported Euclidean loss and the metrics stay unweighted, so runs with other weights compare.
  std::array<float, kNumParams> param_weight{1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f};
  // A direction's error taken on the circle, (p_hat - p) wrapped into [-180, 180): a prediction
  // of 179 for a label of -179 is 2 degrees off, not 358. One in six of the stochastic teacher's
  // empty-goal turns and one in twenty of its keeper kicks have |direction| > 150, where the raw
  // difference pulls the mimic to the mean of -179 and 179, the opposite way. The metrics
  // measure the error as the loss does.
  //
  // A wrapped error does not grow with the raw output, so on its own nothing holds that output
  // near the circle: the separated network's turn tower random-walked to 1e10 degrees, where
  // float32 no longer resolves a degree and the wrapped error is noise (docs/RESULTS.md). So with
  // circular directions the loss also has an anchor, 1/2 kCircleAnchor (|p_hat| - 180)^2 for a
  // raw output beyond [-180, 180] (in L_P, unweighted, not in the reported Euclidean loss): it
  // pulls a drifting output back (past 180 + 180 / kCircleAnchor, 18,180 degrees, whatever the
  // wrapped error says; there float32 still resolves 0.002 degree) and moves an output for a label
  // near the seam by about kCircleAnchor of its excess, 0.1 degree at 10 past 180.
  bool circular_directions = false;
};

inline constexpr double kCircleAnchor = 0.01;

// An angle in degrees onto [-180, 180), exactly (fmod), for any finite input; NaN stays NaN.
double WrapDegrees(double deg);

// The error of a prediction for slot s as `options` measures it (raw, or wrapped for a direction).
double ParamError(double predicted, double target, int slot, const LossOptions& options);

// The action with the largest logit; the lowest index on ties (and when logits are NaN).
int ArgmaxAction(const float* logits);

// Running sums behind the metrics; adding two is exact bookkeeping (the sums are doubles).
struct MetricSums {
  double softmax_loss = 0.0;    // sum over samples of -log p(teacher action)
  double euclidean_loss = 0.0;  // sum over samples of 1/2 sum_{teacher slots} error^2
  std::array<uint64_t, kNumActions> action_count{};    // samples per teacher action
  std::array<uint64_t, kNumActions> action_correct{};  // of those, predicted correctly
  // Per slot: sum of |p_hat - p| over samples whose teacher action owns the slot and was predicted.
  std::array<double, kNumParams> param_abs_error{};
  // Per slot: sum over samples whose teacher action owns the slot of 1/2 error^2 (whether or not
  // the action was predicted); the six add up to euclidean_loss. Not in a checkpoint's
  // TrainMetricSums: after a mid-epoch resume the training epoch's count only what followed.
  std::array<double, kNumParams> param_sq_error{};
  uint64_t samples = 0;

  void Add(const MetricSums& other);
};

// Means, as Table 1 prints them.
struct Metrics {
  double softmax_loss = 0.0;
  double euclidean_loss = 0.0;
  double accuracy = 0.0;                              // over all samples
  std::array<double, kNumActions> action_accuracy{};  // 0 for an action the teacher never took
  std::array<uint64_t, kNumActions> action_count{};
  std::array<double, kNumParams> param_deviation{};  // 0 when no sample qualifies
  // Per slot: its share of euclidean_loss (1/2 error^2 summed over the samples whose teacher
  // action owns it, divided by all samples), in raw units squared; the six add up to it.
  std::array<double, kNumParams> param_euclidean{};
  uint64_t samples = 0;

  static Metrics From(const MetricSums& sums);
  void ToProto(proto::TrainMetrics* out) const;
};

struct BatchLoss {
  double softmax = 0.0;    // L_A of the batch
  double euclidean = 0.0;  // L_P of the batch
  double kick_bins = 0.0;  // L_B of the batch (0 without direction bins)
  double kick_power_bins = 0.0;  // L_C of the batch (0 without power bins)
  double circle_anchor = 0.0;    // the circular directions' anchor of the batch (in total's L_P)
  double total = 0.0;  // beta (L_A + L_B + L_C) + (1 - beta) L_P, L_P with the slot weights
};

// The bin a direction (degrees, any finite value) falls in, and its place in the bin in bin
// widths, in [-0.5, 0.5). REQUIRES: layout.kick_direction_bins > 0.
int KickDirectionBin(double direction, const OutputLayout& layout, double* residual);
// The power bin a kick power falls in (clamped to [0, 100], NaN as 0; 100 in the last bin) and
// its place in the bin, in [-0.5, 0.5]. REQUIRES: layout.kick_power_bins > 0.
int KickPowerBin(double power, const OutputLayout& layout, double* residual);
// The kick power binned outputs decode to (in [0, 100]): the bin with the largest logit (the
// lowest on ties and NaN) and its residual, clamped to the bin (NaN: its centre).
double DecodeKickPower(const float* outputs, const OutputLayout& layout);
// The bin with the largest of logits[0, bins), the lowest on ties and NaN: the bin binned outputs
// decode from (DecodeKickDirection, DecodeKickPower).
int ChosenBin(const float* logits, int bins);
// Adds the softmax cross-entropy of logits[0, k) at `target` to *loss and, when d is not null,
// writes its gradient times scale, scale (softmax - onehot(target)), to d[0, k). In double, the
// largest logit subtracted. The dual loss's action and bin terms.
void SoftmaxCrossEntropy(const float* logits, int k, int target, double scale, double* loss,
                         float* d);
// The kick direction binned outputs decode to (degrees in [-180, 180)): the bin with the largest
// logit (the lowest on ties and NaN) and its residual, clamped to the bin (NaN: its centre).
double DecodeKickDirection(const float* outputs, const OutputLayout& layout);

// The direction (degrees from the body's heading) that the layout's kick-direction frame measures
// from: 0 in the body frame; in the goal frame the goal centre's, atan2 of the features' sine and
// cosine (features::kGoalCenterSin/Cos), or 0 when they give no angle (both 0, or not finite).
// features: the sample's network input.
double KickFrameDirection(const float* features, const OutputLayout& layout);
// A kick direction label (degrees) in the layout's frame: wrap(direction - frame) in the goal
// frame; in the body frame the label itself, to the bit.
float KickDirectionLabel(float direction, const float* features, const OutputLayout& layout);

// Loss of n samples. outputs: layout.size() x n column-major (4 logits, 6 parameters, then any
// bins, per sample); actions: n ids in [0, 4); params: kNumParams x n column-major teacher
// parameters, the kick direction in the layout's frame (KickDirectionLabel). Writes dL/d(outputs)
// to d_outputs (same shape) unless null, adds to *sums unless null. REQUIRES: n >= 1; actions in
// range.
BatchLoss DualLoss(const float* outputs, const OutputLayout& layout, const uint8_t* actions,
                   const float* params, int n, const LossOptions& options, float* d_outputs,
                   MetricSums* sums);

// DualLoss's d_outputs for n samples of a batch of batch_n (the gradient's 1 / N), bit for bit, so
// members of a team can each take their own samples. REQUIRES: 1 <= n <= batch_n.
void DualLossGradient(const float* outputs, const OutputLayout& layout, const uint8_t* actions,
                      const float* params, int n, int batch_n, const LossOptions& options,
                      float* d_outputs);

}  // namespace mimic::net
