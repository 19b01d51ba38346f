// The dual loss and the Table 1 metrics on outputs worked out by hand.
#include "common/net/loss.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "proto/mimic.pb.h"

namespace mimic::net {
namespace {

TEST(OwnerTest, MatchesTheActionSpace) {
  for (int s = 0; s < kNumParams; ++s) {
    for (int a = 0; a < kNumActions; ++a) {
      EXPECT_EQ(OwnerOfParam(s) == a, world::ParamBelongsTo(static_cast<world::ActionType>(a), s));
    }
  }
}

TEST(ArgmaxTest, LowestIndexWinsTies) {
  const float tie[4] = {1.0f, 3.0f, 3.0f, 0.0f};
  EXPECT_EQ(ArgmaxAction(tie), 1);
  const float kick[4] = {-1.0f, -2.0f, -3.0f, 0.5f};
  EXPECT_EQ(ArgmaxAction(kick), 3);
  const float nan[4] = {NAN, NAN, NAN, NAN};
  EXPECT_EQ(ArgmaxAction(nan), 0);
}

// One Dash sample with equal logits: L_A = log 4; dash errors (2, -3): L_P = (4 + 9) / 2.
TEST(DualLossTest, HandComputedSingleSample) {
  const float out[10] = {0, 0, 0, 0, 52.0f, 7.0f, 99.0f, -40.0f, 1.0f, 2.0f};
  const uint8_t action[1] = {0};
  const float target[6] = {50.0f, 10.0f, 0.0f, 0.0f, 0.0f, 0.0f};
  float d[10];
  MetricSums sums;
  const BatchLoss loss = DualLoss(out, OutputLayout{}, action, target, 1, LossOptions{}, d, &sums);
  EXPECT_NEAR(loss.softmax, 1.3862943611198906, 1e-12);
  EXPECT_NEAR(loss.euclidean, 6.5, 1e-12);
  EXPECT_NEAR(loss.total, 0.5 * 1.3862943611198906 + 0.5 * 6.5, 1e-12);
  // d/dlogit = beta (softmax - onehot) / N; d/dparam = (1 - beta) error / N on the dash slots.
  EXPECT_FLOAT_EQ(d[0], 0.5f * (0.25f - 1.0f));
  for (int k = 1; k < 4; ++k) EXPECT_FLOAT_EQ(d[k], 0.5f * 0.25f);
  EXPECT_FLOAT_EQ(d[4], 0.5f * 2.0f);
  EXPECT_FLOAT_EQ(d[5], 0.5f * -3.0f);
  for (int s = 2; s < 6; ++s) EXPECT_EQ(d[4 + s], 0.0f);
  // Equal logits: argmax is Dash, so it counts as correct.
  EXPECT_EQ(sums.action_count[0], 1u);
  EXPECT_EQ(sums.action_correct[0], 1u);
  EXPECT_DOUBLE_EQ(sums.param_abs_error[0], 2.0);
  EXPECT_DOUBLE_EQ(sums.param_abs_error[1], 3.0);
  // Per slot, the Euclidean loss's shares: 4 / 2 and 9 / 2, nothing elsewhere.
  EXPECT_DOUBLE_EQ(sums.param_sq_error[0], 2.0);
  EXPECT_DOUBLE_EQ(sums.param_sq_error[1], 4.5);
  for (int s = 2; s < 6; ++s) EXPECT_EQ(sums.param_sq_error[s], 0.0);
  const Metrics m = Metrics::From(sums);
  EXPECT_DOUBLE_EQ(m.param_euclidean[0] + m.param_euclidean[1], m.euclidean_loss);
}

// One Kick whose label points backwards: the raw error of 179 against -179 is 358 degrees; on the
// circle it is -2. Slot weights scale the gradient and the total, not the reported loss.
TEST(DualLossTest, CircularDirectionsAndSlotWeights) {
  const float out[10] = {0, 0, 0, 1.0f, 0, 0, 0, 0, 60.0f, 179.0f};  // Kick predicted
  const uint8_t action[1] = {3};
  const float target[6] = {0, 0, 0, 0, 50.0f, -179.0f};
  float d[10];
  MetricSums raw_sums;
  const BatchLoss raw =
      DualLoss(out, OutputLayout{}, action, target, 1, LossOptions{}, d, &raw_sums);
  EXPECT_NEAR(raw.euclidean, (100.0 + 358.0 * 358.0) / 2, 1e-9);
  EXPECT_FLOAT_EQ(d[9], 0.5f * 358.0f);
  EXPECT_DOUBLE_EQ(raw_sums.param_abs_error[5], 358.0);

  const LossOptions circular{.param_weight = {1, 1, 1, 1, 3.0f, 10.0f},
                             .circular_directions = true};
  MetricSums sums;
  const BatchLoss loss = DualLoss(out, OutputLayout{}, action, target, 1, circular, d, &sums);
  EXPECT_NEAR(loss.euclidean, (100.0 + 4.0) / 2, 1e-9);  // unweighted
  EXPECT_NEAR(loss.total, 0.5 * loss.softmax + 0.5 * (3.0 * 100.0 + 10.0 * 4.0) / 2, 1e-9);
  EXPECT_FLOAT_EQ(d[8], 0.5f * 3.0f * 10.0f);
  EXPECT_FLOAT_EQ(d[9], 0.5f * 10.0f * -2.0f);
  EXPECT_DOUBLE_EQ(sums.param_abs_error[5], 2.0);
  EXPECT_DOUBLE_EQ(sums.param_sq_error[5], 2.0);
  // Powers never wrap: an error of 300 in kick power stays 300.
  EXPECT_DOUBLE_EQ(ParamError(350.0, 50.0, 4, circular), 300.0);
  EXPECT_DOUBLE_EQ(ParamError(350.0, 50.0, 5, circular), -60.0);
  EXPECT_DOUBLE_EQ(ParamError(-170.0, 10.0, 1, circular), -180.0);
  EXPECT_DOUBLE_EQ(ParamError(190.0, 10.0, 1, circular), -180.0);
  const double huge = ParamError(1e30, 0.0, 2, circular);
  EXPECT_GE(huge, -180.0);
  EXPECT_LT(huge, 180.0);
  EXPECT_TRUE(std::isnan(ParamError(NAN, 0.0, 3, circular)));
}

// Two samples, N = 2: gradients carry 1/N; losses are batch means.
TEST(DualLossTest, NormalisesByBatchSize) {
  const float out[20] = {std::log(3.0f),
                         0,
                         0,
                         0,
                         0,
                         0,
                         5.0f,
                         0,
                         0,
                         0,  // Turn, teacher Turn
                         0,
                         0,
                         0,
                         0,
                         0,
                         0,
                         0,
                         0,
                         30.0f,
                         -20.0f};  // Kick
  const uint8_t actions[2] = {1, 3};
  const float target[12] = {0, 0, 1.0f, 0, 0, 0, 0, 0, 0, 0, 20.0f, -10.0f};
  float d[20];
  MetricSums sums;
  const BatchLoss loss =
      DualLoss(out, OutputLayout{}, actions, target, 2, LossOptions{.beta = 0.25f}, d, &sums);
  // Sample 0: p = (3, 1, 1, 1) / 6, teacher Turn: -log(1/6). Sample 1: uniform: log 4.
  EXPECT_NEAR(loss.softmax, (std::log(6.0) + std::log(4.0)) / 2, 1e-6);
  // Sample 0: turn error 4 -> 8; sample 1: kick errors (10, -10) -> 100. Sum / 2.
  EXPECT_NEAR(loss.euclidean, (8.0 + 100.0) / 2, 1e-5);
  EXPECT_NEAR(d[1], 0.25 * (1.0 / 6 - 1.0) / 2, 1e-7);
  EXPECT_NEAR(d[6], 0.75 * 4.0 / 2, 1e-6);
  EXPECT_NEAR(d[10 + 8], 0.75 * 10.0 / 2, 1e-6);
  EXPECT_NEAR(d[10 + 9], 0.75 * -10.0 / 2, 1e-6);
  // Sample 0 predicted Dash (logit log 3), so it is a Turn miss: no turn deviation recorded.
  EXPECT_EQ(sums.action_correct[1], 0u);
  EXPECT_EQ(sums.param_abs_error[2], 0.0);
  // Sample 1's equal logits predict Dash (lowest index), so the Kick is missed too.
  EXPECT_EQ(sums.action_correct[3], 0u);
  EXPECT_EQ(sums.action_count[3], 1u);
}

// Four bins of 90 degrees: [-180, -90), [-90, 0), [0, 90), [90, 180).
TEST(KickBinsTest, BinAndResidualOfADirection) {
  const OutputLayout four{4};
  double r = 0.0;
  EXPECT_EQ(KickDirectionBin(-180.0, four, &r), 0);
  EXPECT_DOUBLE_EQ(r, -0.5);
  EXPECT_EQ(KickDirectionBin(-45.0, four, &r), 1);
  EXPECT_DOUBLE_EQ(r, 0.0);
  EXPECT_EQ(KickDirectionBin(0.0, four, &r), 2);
  EXPECT_DOUBLE_EQ(r, -0.5);
  EXPECT_EQ(KickDirectionBin(135.0 + 22.5, four, &r), 3);
  EXPECT_DOUBLE_EQ(r, 0.25);
  // Just below 180 stays in the last bin, below its upper edge; 180 itself is -180.
  EXPECT_EQ(KickDirectionBin(std::nextafter(180.0, 0.0), four, &r), 3);
  EXPECT_LT(r, 0.5);
  EXPECT_EQ(KickDirectionBin(180.0, four, &r), 0);
  EXPECT_DOUBLE_EQ(r, -0.5);
  // Off the circle: 405 is 45, -225 is 135.
  EXPECT_EQ(KickDirectionBin(405.0, four, &r), 2);
  EXPECT_DOUBLE_EQ(r, 0.0);
  EXPECT_EQ(KickDirectionBin(-225.0, four, &r), 3);
  EXPECT_DOUBLE_EQ(r, 0.0);
}

TEST(KickBinsTest, DecodeTakesTheLikeliestBinAndItsResidual) {
  const OutputLayout four{4};
  float out[18] = {};
  // Regressed output 9 says 170: ignored. Bin 1's logit wins; its residual is 0.25.
  out[9] = 170.0f;
  const float logits[4] = {0.0f, 2.0f, 1.0f, -1.0f};
  const float residuals[4] = {0.4f, 0.25f, -0.3f, 0.0f};
  for (int b = 0; b < 4; ++b) {
    out[four.bin_logits() + b] = logits[b];
    out[four.bin_residuals() + b] = residuals[b];
  }
  EXPECT_DOUBLE_EQ(DecodeKickDirection(out, four), -90.0 + 0.75 * 90.0);
  // A residual beyond the bin is clamped to its edge; NaN is the bin's centre.
  out[four.bin_residuals() + 1] = 7.0f;
  EXPECT_DOUBLE_EQ(DecodeKickDirection(out, four), 0.0);
  out[four.bin_residuals() + 1] = NAN;
  EXPECT_DOUBLE_EQ(DecodeKickDirection(out, four), -45.0);
  // The last bin's top edge wraps to -180; ties go to the lowest bin.
  out[four.bin_logits() + 3] = 2.0f;
  EXPECT_DOUBLE_EQ(DecodeKickDirection(out, four), -45.0);
  out[four.bin_logits() + 1] = -5.0f;
  out[four.bin_residuals() + 3] = 0.5f;
  EXPECT_DOUBLE_EQ(DecodeKickDirection(out, four), -180.0);
}

// One Kick with 4 bins and the label 100 (bin 3, residual 280 / 90 - 3.5 = -0.389): the bin
// logits' cross-entropy joins the softmax side, the residual's error in degrees the Euclidean
// side, output 9 gets nothing.
TEST(KickBinsTest, DualLossWithBins) {
  const OutputLayout four{4};
  float out[18] = {};
  out[3] = 1.0f;                                // Kick predicted
  out[8] = 90.0f;                               // kick power, label 100: error -10
  out[9] = -120.0f;                             // the regressed direction: no gradient, no error
  out[four.bin_logits() + 3] = std::log(3.0f);  // bin 3: p = 3 / 6
  out[four.bin_residuals() + 3] = 0.0f;         // plays 135
  out[four.bin_residuals() + 0] = 5.0f;         // another bin's residual: no gradient
  const uint8_t action[1] = {3};
  const float target[6] = {0, 0, 0, 0, 100.0f, 100.0f};
  float d[18];
  std::fill(d, d + 18, 99.0f);
  MetricSums sums;
  const BatchLoss loss = DualLoss(out, four, action, target, 1, LossOptions{}, d, &sums);
  const double r_star = (100.0 + 180.0) / 90.0 - 3.5;
  const double e5 = 90.0 * (0.0 - r_star);
  EXPECT_NEAR(loss.kick_bins, -std::log(0.5), 1e-6);
  EXPECT_NEAR(loss.euclidean, 0.5 * (100.0 + e5 * e5), 1e-4);
  EXPECT_NEAR(loss.total, 0.5 * (loss.softmax + loss.kick_bins) + 0.5 * loss.euclidean, 1e-9);
  EXPECT_FLOAT_EQ(d[8], 0.5f * -10.0f);
  EXPECT_EQ(d[9], 0.0f);
  for (int b = 0; b < 3; ++b) EXPECT_FLOAT_EQ(d[four.bin_logits() + b], 0.5f * (1.0f / 6.0f));
  EXPECT_FLOAT_EQ(d[four.bin_logits() + 3], 0.5f * (0.5f - 1.0f));
  // d/dr_3 = (1 - beta) e5 * width; every other residual 0.
  EXPECT_NEAR(d[four.bin_residuals() + 3], 0.5 * e5 * 90.0, 1e-2);
  for (int b = 0; b < 3; ++b) EXPECT_EQ(d[four.bin_residuals() + b], 0.0f);
  // The deviation is the decoded direction's: 135 against 100.
  EXPECT_EQ(sums.action_correct[3], 1u);
  EXPECT_NEAR(sums.param_abs_error[5], 35.0, 1e-9);
  EXPECT_NEAR(sums.param_sq_error[5], 0.5 * e5 * e5, 1e-4);
}

// With circular directions a raw output beyond [-180, 180] is pulled back by the anchor, and far
// out (past 180 + 180 / kCircleAnchor) whatever the wrapped error says: 50,000 degrees for a turn
// label of 20 (49,980 is 300 on the circle, wrapped -60) gets a gradient of (1 - beta) / N
// (-60 + 0.01 (50,000 - 180)); inside the circle nothing changes.
TEST(DualLossTest, CircularDirectionsAnchorARawOutputThatDrifted) {
  LossOptions circular{.circular_directions = true};
  float out[10] = {};
  out[1] = 1.0f;  // Turn
  out[6] = 50000.0f;
  const uint8_t action[1] = {1};
  const float target[6] = {0, 0, 20.0f, 0, 0, 0};
  float d[10];
  const BatchLoss far = DualLoss(out, OutputLayout{}, action, target, 1, circular, d, nullptr);
  const double wrapped = WrapDegrees(50000.0 - 20.0);
  EXPECT_NEAR(wrapped, -60.0, 1e-9);
  EXPECT_NEAR(far.euclidean, 0.5 * wrapped * wrapped, 1e-6);  // the reported loss: the circle's
  EXPECT_NEAR(far.circle_anchor, 0.5 * kCircleAnchor * 49820.0 * 49820.0, 1e-3);
  EXPECT_NEAR(far.total, 0.5 * far.softmax + 0.5 * (far.euclidean + far.circle_anchor), 1e-6);
  EXPECT_NEAR(d[6], 0.5 * (wrapped + kCircleAnchor * 49820.0), 1e-3);
  EXPECT_GT(d[6], 0.0f);  // downhill is back toward the circle
  // The same on the negative side, and the raw loss (the paper's) has no anchor.
  out[6] = -50000.0f;
  const BatchLoss neg = DualLoss(out, OutputLayout{}, action, target, 1, circular, d, nullptr);
  EXPECT_NEAR(neg.circle_anchor, far.circle_anchor, 1e-3);
  EXPECT_LT(d[6], 0.0f);
  const BatchLoss raw = DualLoss(out, OutputLayout{}, action, target, 1, LossOptions{}, d, nullptr);
  EXPECT_EQ(raw.circle_anchor, 0.0);
  EXPECT_FLOAT_EQ(d[6], 0.5f * (-50000.0f - 20.0f));
  // Inside the circle: no anchor, the wrapped error alone.
  out[6] = 170.0f;
  const float seam[6] = {0, 0, -170.0f, 0, 0, 0};
  const BatchLoss in = DualLoss(out, OutputLayout{}, action, seam, 1, circular, d, nullptr);
  EXPECT_EQ(in.circle_anchor, 0.0);
  EXPECT_NEAR(d[6], 0.5 * -20.0, 1e-5);
}

// The goal frame measures a kick's direction from the goal centre's angle, atan2 of features 13
// and 14; features that give no angle measure from the body, and the body frame keeps the label's
// bits.
TEST(KickFrameTest, TheGoalCentresAngleFromTheFeatures) {
  OutputLayout goal;
  goal.kick_direction_frame = KickDirectionFrame::kGoal;
  float f[16] = {};
  f[13] = 0.5f;                    // sin 30
  f[14] = std::sqrt(3.0f) / 2.0f;  // cos 30
  EXPECT_NEAR(KickFrameDirection(f, goal), 30.0, 1e-5);
  EXPECT_EQ(KickFrameDirection(f, OutputLayout{}), 0.0);
  // A label of -170 is 160 from a goal at 30 (wrapped), and 35 is 5.
  EXPECT_NEAR(KickDirectionLabel(-170.0f, f, goal), 160.0f, 1e-4);
  EXPECT_NEAR(KickDirectionLabel(35.0f, f, goal), 5.0f, 1e-4);
  EXPECT_EQ(KickDirectionLabel(179.37f, f, OutputLayout{}), 179.37f);
  f[13] = -1.0f;  // the goal straight to the left: -90
  f[14] = 0.0f;
  EXPECT_NEAR(KickFrameDirection(f, goal), -90.0, 1e-9);
  f[13] = 0.0f;  // no angle at all
  EXPECT_EQ(KickFrameDirection(f, goal), 0.0);
  EXPECT_EQ(KickDirectionLabel(35.0f, f, goal), 35.0f);
  f[13] = NAN;
  EXPECT_EQ(KickFrameDirection(f, goal), 0.0);
  f[13] = 0.5f;
  f[14] = INFINITY;
  EXPECT_EQ(KickFrameDirection(f, goal), 0.0);
}

// Five power bins of 20: [0, 20), ..., [80, 100]; full power is the last bin's top.
TEST(KickPowerBinsTest, BinAndResidualOfAPower) {
  const OutputLayout five{0, 5};
  double r = 0.0;
  EXPECT_EQ(KickPowerBin(0.0, five, &r), 0);
  EXPECT_DOUBLE_EQ(r, -0.5);
  EXPECT_EQ(KickPowerBin(30.0, five, &r), 1);
  EXPECT_DOUBLE_EQ(r, 0.0);
  EXPECT_EQ(KickPowerBin(100.0, five, &r), 4);
  EXPECT_DOUBLE_EQ(r, 0.5);
  EXPECT_EQ(KickPowerBin(85.0, five, &r), 4);
  EXPECT_DOUBLE_EQ(r, -0.25);
  // Outside the range: clamped to its ends; NaN is power 0.
  EXPECT_EQ(KickPowerBin(-7.0, five, &r), 0);
  EXPECT_DOUBLE_EQ(r, -0.5);
  EXPECT_EQ(KickPowerBin(250.0, five, &r), 4);
  EXPECT_DOUBLE_EQ(r, 0.5);
  EXPECT_EQ(KickPowerBin(NAN, five, &r), 0);
  EXPECT_DOUBLE_EQ(r, -0.5);
}

TEST(KickPowerBinsTest, DecodeTakesTheLikeliestBinAndItsResidual) {
  const OutputLayout both{4, 5};  // direction bins first, then power bins
  float out[28] = {};
  ASSERT_EQ(both.size(), 28);
  out[8] = 12.0f;  // the regressed power: ignored
  const float logits[5] = {0.0f, 1.0f, -2.0f, 0.5f, 3.0f};
  for (int b = 0; b < 5; ++b) out[both.power_bin_logits() + b] = logits[b];
  out[both.power_bin_residuals() + 4] = 0.5f;
  EXPECT_DOUBLE_EQ(DecodeKickPower(out, both), 100.0);
  out[both.power_bin_residuals() + 4] = 9.0f;  // clamped to the bin
  EXPECT_DOUBLE_EQ(DecodeKickPower(out, both), 100.0);
  out[both.power_bin_residuals() + 4] = NAN;  // the bin's centre
  EXPECT_DOUBLE_EQ(DecodeKickPower(out, both), 90.0);
  out[both.power_bin_logits() + 1] = 3.0f;  // a tie goes to the lower bin
  out[both.power_bin_residuals() + 1] = -0.25f;
  EXPECT_DOUBLE_EQ(DecodeKickPower(out, both), 25.0);
  // The direction bins are read where they were.
  out[both.bin_logits() + 2] = 1.0f;
  EXPECT_DOUBLE_EQ(DecodeKickDirection(out, both), 45.0);
}

// One Kick with 4 direction bins and 5 power bins, power label 100 (bin 4, residual 0.5): the
// power bins' cross-entropy joins the softmax side as L_C, the residual's error in power units
// the Euclidean side as slot 4, output 8 gets nothing.
TEST(KickPowerBinsTest, DualLossWithPowerBins) {
  const OutputLayout both{4, 5};
  float out[28] = {};
  out[3] = 1.0f;                                      // Kick predicted
  out[8] = 90.0f;                                     // the regressed power: no gradient
  out[both.bin_logits() + 3] = std::log(3.0f);        // direction bin 3: p = 3 / 6
  out[both.power_bin_logits() + 4] = std::log(4.0f);  // power bin 4: p = 4 / 8
  out[both.power_bin_residuals() + 4] = 0.25f;        // plays 95
  out[both.power_bin_residuals() + 1] = 3.0f;         // another bin's residual: no gradient
  const uint8_t action[1] = {3};
  const float target[6] = {0, 0, 0, 0, 100.0f, 135.0f};  // direction: bin 3, residual 0
  float d[28];
  std::fill(d, d + 28, 99.0f);
  MetricSums sums;
  const BatchLoss loss = DualLoss(out, both, action, target, 1, LossOptions{}, d, &sums);
  const double e4 = 20.0 * (0.25 - 0.5);  // -5 power units
  EXPECT_NEAR(loss.kick_bins, -std::log(0.5), 1e-6);
  EXPECT_NEAR(loss.kick_power_bins, -std::log(0.5), 1e-6);
  EXPECT_NEAR(loss.euclidean, 0.5 * (e4 * e4), 1e-4);
  EXPECT_NEAR(loss.total,
              0.5 * (loss.softmax + loss.kick_bins + loss.kick_power_bins) + 0.5 * loss.euclidean,
              1e-9);
  EXPECT_EQ(d[8], 0.0f);
  EXPECT_EQ(d[9], 0.0f);
  for (int b = 0; b < 4; ++b) {
    EXPECT_FLOAT_EQ(d[both.power_bin_logits() + b], 0.5f * (1.0f / 8.0f)) << b;
  }
  EXPECT_FLOAT_EQ(d[both.power_bin_logits() + 4], 0.5f * (0.5f - 1.0f));
  EXPECT_NEAR(d[both.power_bin_residuals() + 4], 0.5 * e4 * 20.0, 1e-5);
  for (int b = 0; b < 4; ++b) EXPECT_EQ(d[both.power_bin_residuals() + b], 0.0f) << b;
  // The deviation is the decoded power's: 95 against 100.
  EXPECT_EQ(sums.action_correct[3], 1u);
  EXPECT_NEAR(sums.param_abs_error[4], 5.0, 1e-5);
  EXPECT_NEAR(sums.param_sq_error[4], 0.5 * e4 * e4, 1e-4);
  // A Dash touches no power bin.
  const uint8_t dash[1] = {0};
  std::fill(d, d + 28, 99.0f);
  const BatchLoss other = DualLoss(out, both, dash, target, 1, LossOptions{}, d, nullptr);
  EXPECT_EQ(other.kick_power_bins, 0.0);
  for (int k = 10; k < 28; ++k) EXPECT_EQ(d[k], 0.0f) << k;
}

// A sample that is not a Kick leaves every bin output without gradient, and the bins' loss 0.
TEST(KickBinsTest, OtherActionsTouchNoBin) {
  const OutputLayout four{4};
  float out[18] = {};
  for (int k = 10; k < 18; ++k) out[k] = static_cast<float>(k);
  const uint8_t action[1] = {1};
  const float target[6] = {0, 0, 30.0f, 0, 0, 0};
  float d[18];
  std::fill(d, d + 18, 99.0f);
  const BatchLoss loss = DualLoss(out, four, action, target, 1, LossOptions{}, d, nullptr);
  EXPECT_EQ(loss.kick_bins, 0.0);
  for (int k = 10; k < 18; ++k) EXPECT_EQ(d[k], 0.0f) << k;
  EXPECT_FLOAT_EQ(d[6], 0.5f * -30.0f);
}

TEST(MetricsTest, MeansFromSums) {
  MetricSums s;
  s.samples = 10;
  s.softmax_loss = 5.0;
  s.euclidean_loss = 40.0;
  s.action_count = {6, 2, 0, 2};
  s.action_correct = {6, 1, 0, 1};
  s.param_abs_error = {12.0, 6.0, 3.0, 0.0, 8.0, 4.0};
  const Metrics m = Metrics::From(s);
  EXPECT_DOUBLE_EQ(m.softmax_loss, 0.5);
  EXPECT_DOUBLE_EQ(m.euclidean_loss, 4.0);
  EXPECT_DOUBLE_EQ(m.accuracy, 0.8);
  EXPECT_DOUBLE_EQ(m.action_accuracy[0], 1.0);
  EXPECT_DOUBLE_EQ(m.action_accuracy[1], 0.5);
  EXPECT_DOUBLE_EQ(m.action_accuracy[2], 0.0);  // never taken: 0, not NaN
  EXPECT_DOUBLE_EQ(m.param_deviation[0], 2.0);  // over the 6 correct dashes
  EXPECT_DOUBLE_EQ(m.param_deviation[2], 3.0);  // over the 1 correct turn
  EXPECT_DOUBLE_EQ(m.param_deviation[3], 0.0);
  EXPECT_DOUBLE_EQ(m.param_deviation[4], 8.0);

  proto::TrainMetrics p;
  m.ToProto(&p);
  ASSERT_EQ(p.action_accuracy_size(), 4);
  ASSERT_EQ(p.param_deviation_size(), 6);
  EXPECT_EQ(p.action_count(0), 6u);
  EXPECT_DOUBLE_EQ(p.param_deviation(5), 4.0);
  EXPECT_EQ(p.samples(), 10u);

  MetricSums twice = s;
  twice.Add(s);
  EXPECT_EQ(twice.samples, 20u);
  EXPECT_DOUBLE_EQ(Metrics::From(twice).param_deviation[0], 2.0);
}

}  // namespace
}  // namespace mimic::net
