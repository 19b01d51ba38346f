// AdaDelta against steps worked out by hand (in double, decay 0.95, epsilon 1e-6, rate 1), and its
// state's save / restore.
#include "common/net/adadelta.h"

#include <gtest/gtest.h>

#include <vector>

#include "proto/mimic.pb.h"
#include "tests/testing/status.h"

namespace mimic::net {
namespace {

ParamLayout TinyLayout() {
  return ParamLayout(NetworkSpec::Unified(1, {}));
}

TEST(AdaDeltaTest, MatchesHandComputedSteps) {
  const ParamLayout layout = TinyLayout();
  AdaDelta opt(layout, AdaDeltaOptions{});
  std::vector<float> w(layout.total_floats(), 0.0f), g(layout.total_floats(), 0.0f);
  w[0] = 1.0f;
  // Step k: E[g^2], delta, E[dx^2] and w from the formulas by hand.
  const float grads[3] = {2.0f, -1.0f, 0.5f};
  const double expect_w[3] = {0.9955278752252984, 0.9984146169487841, 0.9968461353882254};
  const double expect_sg[3] = {0.2, 0.24, 0.2405};
  const double expect_sd[3] = {9.999950000249996e-07, 1.3666591389294206e-06,
                               1.4213329022735834e-06};
  for (int k = 0; k < 3; ++k) {
    g[0] = grads[k];
    opt.UpdateRange(w.data(), g.data(), 0, w.size());
    opt.FinishStep();
    EXPECT_NEAR(w[0], expect_w[k], 2e-7) << "step " << k;
    EXPECT_NEAR(opt.mean_square_grad()[0], expect_sg[k], 1e-6 * expect_sg[k]) << "step " << k;
    EXPECT_NEAR(opt.mean_square_delta()[0], expect_sd[k], 1e-5 * expect_sd[k]) << "step " << k;
  }
  EXPECT_EQ(opt.steps(), 3u);
  // Zero gradient: nothing moves (and padding stays zero).
  for (size_t i = 1; i < w.size(); ++i) EXPECT_EQ(w[i], 0.0f);
}

TEST(AdaDeltaTest, LearningRateScalesTheStepNotTheAccumulator) {
  const ParamLayout layout = TinyLayout();
  AdaDeltaOptions half;
  half.learning_rate = 0.5f;
  AdaDelta a(layout, AdaDeltaOptions{}), b(layout, half);
  std::vector<float> wa(layout.total_floats(), 0.0f), wb = wa, g = wa;
  g[3] = 4.0f;
  a.UpdateRange(wa.data(), g.data(), 0, g.size());
  b.UpdateRange(wb.data(), g.data(), 0, g.size());
  EXPECT_FLOAT_EQ(wb[3], 0.5f * wa[3]);
  EXPECT_EQ(a.mean_square_delta()[3], b.mean_square_delta()[3]);
}

TEST(AdaDeltaTest, RangesSplitWithoutChangingABit) {
  const ParamLayout layout(NetworkSpec::Unified(7, {9}));
  AdaDelta whole(layout, AdaDeltaOptions{}), split(layout, AdaDeltaOptions{});
  std::vector<float> w1(layout.total_floats()), g(layout.total_floats());
  for (size_t i = 0; i < g.size(); ++i) {
    w1[i] = 0.01f * static_cast<float>(i % 13);
    g[i] = 0.1f * static_cast<float>(static_cast<int>(i % 7) - 3);
  }
  std::vector<float> w2 = w1;
  for (int step = 0; step < 3; ++step) {
    whole.UpdateRange(w1.data(), g.data(), 0, g.size());
    split.UpdateRange(w2.data(), g.data(), 0, 48);
    split.UpdateRange(w2.data(), g.data(), 48, g.size());
  }
  EXPECT_EQ(w1, w2);
}

TEST(AdaDeltaTest, SaveRestoreRoundTrip) {
  const ParamLayout layout(NetworkSpec::Unified(3, {4}));
  AdaDelta opt(layout, AdaDeltaOptions{});
  std::vector<float> w(layout.total_floats(), 0.0f), g(layout.total_floats(), 0.0f);
  // Gradients only where parameters are: alignment padding never gets any.
  for (const TensorLayout& t : layout.tensors()) {
    for (int r = 0; r < t.rows; ++r) {
      for (int c = 0; c < (t.is_bias ? 1 : t.cols); ++c) {
        const size_t i = layout.Offset(t, r, c);
        g[i] = static_cast<float>(i) * 0.37f - 5.0f;
      }
    }
  }
  opt.UpdateRange(w.data(), g.data(), 0, g.size());
  opt.FinishStep();
  proto::OptimizerState state;
  opt.Save(&state);
  EXPECT_EQ(state.kind(), "adadelta");
  EXPECT_EQ(state.step(), 1u);
  ASSERT_EQ(static_cast<size_t>(state.accumulators_size()), 2 * layout.tensors().size());
  EXPECT_EQ(state.accumulators(0).name(), "trunk.0.weight.mean_square_grad");
  EXPECT_EQ(state.accumulators(1).name(), "trunk.0.weight.mean_square_delta");

  AdaDelta restored(layout, AdaDeltaOptions{});
  ASSERT_OK(restored.Restore(state));
  EXPECT_EQ(restored.steps(), 1u);
  // Both continue identically.
  std::vector<float> w2 = w;
  opt.UpdateRange(w.data(), g.data(), 0, g.size());
  restored.UpdateRange(w2.data(), g.data(), 0, g.size());
  EXPECT_EQ(w, w2);
}

TEST(AdaDeltaTest, RestoreRefusesStatesOfOtherNetworksOrDamaged) {
  const ParamLayout layout(NetworkSpec::Unified(3, {4}));
  AdaDelta opt(layout, AdaDeltaOptions{});
  proto::OptimizerState good;
  opt.Save(&good);

  proto::OptimizerState wrong_kind = good;
  wrong_kind.set_kind("adam");
  EXPECT_EQ(opt.Restore(wrong_kind).code(), Status::Code::kInvalidArgument);

  AdaDelta other(ParamLayout(NetworkSpec::Unified(3, {5})), AdaDeltaOptions{});
  proto::OptimizerState other_state;
  other.Save(&other_state);
  const Status mismatch = opt.Restore(other_state);
  EXPECT_EQ(mismatch.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(mismatch.message().find("shape"), std::string::npos) << mismatch.message();

  proto::OptimizerState negative = good;
  negative.mutable_accumulators(2)->set_data(0, -1.0f);
  EXPECT_EQ(opt.Restore(negative).code(), Status::Code::kCorruption);

  proto::OptimizerState short_data = good;
  short_data.mutable_accumulators(1)->mutable_data()->RemoveLast();
  EXPECT_EQ(opt.Restore(short_data).code(), Status::Code::kCorruption);

  proto::OptimizerState missing = good;
  missing.mutable_accumulators()->RemoveLast();
  EXPECT_EQ(opt.Restore(missing).code(), Status::Code::kInvalidArgument);
}

}  // namespace
}  // namespace mimic::net
