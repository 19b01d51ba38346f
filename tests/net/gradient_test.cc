// The Eigen passes against the double-precision reference: forward outputs, and gradients against
// central finite differences of the paper's loss, for both networks and both loss terms; the mask.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "common/net/adadelta.h"
#include "common/net/loss.h"
#include "common/net/network.h"
#include "tests/net/reference.h"
#include "tests/testing/status.h"

namespace mimic::net {
namespace {

using testing::RandomBatch;
using testing::RefBatch;

Network MakeNetwork(NetworkKind kind, std::vector<int> hidden, uint64_t seed, int bins = 0,
                    int power_bins = 0) {
  NetworkSpec spec = NetworkSpec::Unified(5, std::move(hidden));
  spec.kind = kind;
  spec.kick_direction_bins = bins;
  spec.kick_power_bins = power_bins;
  spec.leaky_slope = 0.1f;  // larger than the paper's so the negative side is exercised visibly
  Result<Network> net = Network::Create(spec);
  EXPECT_OK(net);
  Rng rng(seed);
  net->InitGaussian(0.6f, rng);
  for (const TensorLayout& t : net->layout().tensors()) {
    if (!t.is_bias) continue;
    for (int r = 0; r < t.rows; ++r) {
      net->parameters()[net->layout().Offset(t, r, 0)] = static_cast<float>(rng.Uniform(-0.3, 0.3));
    }
  }
  return std::move(*net);
}

// Engine gradient of beta L_A + (1 - beta) L_P over the batch.
std::vector<float> EngineGradient(const Network& net, const RefBatch& b, const LossOptions& loss,
                                  Workspace* ws_out = nullptr) {
  Workspace ws(net, b.n);
  std::copy(b.features.begin(), b.features.end(), ws.input());
  Forward(net, ws, b.n, Worker{});
  DualLoss(ws.outputs(), ws.output_layout(), b.actions.data(), b.params.data(), b.n, loss,
           ws.d_outputs(), nullptr);
  FloatBuffer grads(net.layout().total_floats());
  Backward(net, ws, b.n, grads.data(), Worker{});
  if (ws_out != nullptr) *ws_out = ws;
  return std::vector<float>(grads.data(), grads.data() + grads.size());
}

struct Case {
  NetworkKind kind;
  std::vector<int> hidden;
  LossOptions loss;
  std::string name;
  int bins = 0;        // kick-direction bins
  int power_bins = 0;  // kick-power bins
  // When not 0, the direction outputs' biases are +-this, so circular directions' anchor acts.
  float direction_bias = 0.0f;
};

// Sets the bias of every direction output (5, 6, 7, 9) to +-bias, alternating.
void MoveDirectionOutputs(Network& net, float bias) {
  int sign = 1;
  for (const TowerLayout& tower : net.layout().towers()) {
    const LayerLayout& head = tower.layers.back();
    for (int r = 0; r < head.out; ++r) {
      const int k = tower.spec.output_offset + r;
      if (k == 5 || k == 6 || k == 7 || k == 9) {
        net.parameters()[head.bias_offset + r] = sign * bias;
        sign = -sign;
      }
    }
  }
}

LossOptions Beta(float beta) {
  return LossOptions{.beta = beta};
}

// Slot weights and circular directions. The direction labels of this case's batches are moved by
// 200-300 degrees, so most of their errors wrap.
LossOptions WeightedCircular() {
  return LossOptions{.beta = 0.5f,
                     .param_weight = {0.5f, 2.0f, 1.0f, 3.0f, 0.25f, 4.0f},
                     .circular_directions = true};
}

RefBatch BatchFor(const Case& c, int n, uint64_t seed) {
  RefBatch b = RandomBatch(5, n, seed, 2.0);
  if (c.bins > 0) {
    // Kick directions all round the circle, so the labels fall in many bins; half of them Kick.
    Rng rng(seed + 2);
    for (int j = 0; j < n; ++j) {
      if (j % 2 == 0) b.actions[j] = 3;
      b.params[j * 6 + 5] = static_cast<float>(rng.Uniform(-179.0, 179.0));
    }
  }
  if (c.power_bins > 0) {
    // Kick powers over the whole range, the teacher's full power among them; more of them Kick.
    Rng rng(seed + 3);
    for (int j = 0; j < n; ++j) {
      if (j % 4 == 1) b.actions[j] = 3;
      b.params[j * 6 + 4] = j % 3 == 0 ? 100.0f : static_cast<float>(rng.Uniform(0.5, 99.5));
    }
  }
  if (c.loss.circular_directions) {
    Rng rng(seed + 1);
    for (int j = 0; j < n; ++j) {
      for (int s : {1, 2, 3, 5}) {
        b.params[j * 6 + s] +=
            static_cast<float>((rng.Bernoulli(0.5) ? 1 : -1) * rng.Uniform(200.0, 300.0));
      }
    }
  }
  return b;
}

class GradientTest : public ::testing::TestWithParam<Case> {};

TEST_P(GradientTest, ForwardMatchesReference) {
  const Case& c = GetParam();
  const Network net = MakeNetwork(c.kind, c.hidden, 11, c.bins, c.power_bins);
  const RefBatch b = RandomBatch(5, 9, 12, 2.0);
  const int outputs = net.spec().outputs().size();
  Workspace ws(net, b.n);
  std::copy(b.features.begin(), b.features.end(), ws.input());
  Forward(net, ws, b.n, Worker{});
  const std::vector<double> p = testing::ParamsOf(net);
  for (int j = 0; j < b.n; ++j) {
    const std::vector<double> ref = testing::RefOutputs(net, p, b, j);
    ASSERT_EQ(ref.size(), static_cast<size_t>(outputs));
    for (int k = 0; k < outputs; ++k) {
      EXPECT_NEAR(ws.outputs()[j * outputs + k], ref[k], 1e-5 * (1.0 + std::fabs(ref[k])))
          << "sample " << j << " output " << k;
    }
  }
}

TEST_P(GradientTest, MatchesFiniteDifferences) {
  const Case& c = GetParam();
  Network net = MakeNetwork(c.kind, c.hidden, 21, c.bins, c.power_bins);
  if (c.direction_bias != 0.0f) MoveDirectionOutputs(net, c.direction_bias);
  const RefBatch b = BatchFor(c, 7, 22);
  const std::vector<float> g = EngineGradient(net, b, c.loss);
  std::vector<double> p = testing::ParamsOf(net);

  const double h = 1e-5;
  std::vector<double> fd(p.size(), 0.0);
  double scale = 0.0;
  for (const TensorLayout& t : net.layout().tensors()) {
    for (int r = 0; r < t.rows; ++r) {
      for (int col = 0; col < (t.is_bias ? 1 : t.cols); ++col) {
        const size_t i = net.layout().Offset(t, r, col);
        const double saved = p[i];
        p[i] = saved + h;
        const double up = testing::RefLoss(net, p, b, c.loss);
        p[i] = saved - h;
        const double down = testing::RefLoss(net, p, b, c.loss);
        p[i] = saved;
        fd[i] = (up - down) / (2 * h);
        scale = std::max(scale, std::fabs(fd[i]));
      }
    }
  }
  ASSERT_GT(scale, 1e-3) << "the loss should depend on the parameters";
  int checked = 0;
  for (const TensorLayout& t : net.layout().tensors()) {
    for (int r = 0; r < t.rows; ++r) {
      for (int col = 0; col < (t.is_bias ? 1 : t.cols); ++col) {
        const size_t i = net.layout().Offset(t, r, col);
        EXPECT_NEAR(g[i], fd[i], 1e-3 * std::fabs(fd[i]) + 2e-5 * scale)
            << t.name << " (" << r << ", " << col << ")";
        ++checked;
      }
    }
  }
  EXPECT_EQ(static_cast<size_t>(checked), net.layout().num_parameters());
}

INSTANTIATE_TEST_SUITE_P(
    Networks, GradientTest,
    ::testing::Values(
        Case{NetworkKind::kUnified, {7, 6}, Beta(0.5f), "UnifiedDual"},
        Case{NetworkKind::kUnified, {7, 6}, Beta(1.0f), "UnifiedSoftmaxOnly"},
        Case{NetworkKind::kUnified, {7, 6}, Beta(0.0f), "UnifiedEuclideanOnly"},
        Case{NetworkKind::kUnified, {}, Beta(0.5f), "UnifiedLinear"},
        Case{NetworkKind::kUnified, {33, 18, 6}, Beta(0.5f), "UnifiedWideEnoughToSplit"},
        Case{NetworkKind::kUnified, {7, 6}, WeightedCircular(), "UnifiedWeightedCircular"},
        Case{NetworkKind::kSeparated, {6, 5}, Beta(0.5f), "SeparatedDual"},
        Case{NetworkKind::kSeparated, {6, 5}, Beta(1.0f), "SeparatedSoftmaxOnly"},
        Case{NetworkKind::kSeparated, {6, 5}, Beta(0.0f), "SeparatedEuclideanOnly"},
        Case{NetworkKind::kSeparated, {6, 5}, WeightedCircular(), "SeparatedWeightedCircular"},
        Case{NetworkKind::kUnified, {7, 6}, Beta(0.5f), "UnifiedKickBins", 6},
        Case{NetworkKind::kUnified, {7, 6}, Beta(1.0f), "UnifiedKickBinsSoftmaxOnly", 6},
        Case{NetworkKind::kUnified, {7, 6}, WeightedCircular(), "UnifiedKickBinsWeighted", 12},
        Case{NetworkKind::kSeparated, {6, 5}, Beta(0.5f), "SeparatedKickBins", 6},
        Case{NetworkKind::kKickTower, {7, 6}, Beta(0.5f), "KickTowerDual"},
        Case{NetworkKind::kKickTower, {7, 6}, WeightedCircular(), "KickTowerWeightedCircular"},
        Case{NetworkKind::kKickTower, {7, 6}, Beta(0.5f), "KickTowerBins", 6},
        Case{NetworkKind::kUnified, {7, 6}, Beta(0.5f), "UnifiedKickPowerBins", 0, 5},
        Case{NetworkKind::kUnified, {7, 6}, WeightedCircular(), "UnifiedBothBinsWeighted", 6, 4},
        Case{NetworkKind::kKickTower, {7, 6}, Beta(0.5f), "KickTowerBothBins", 6, 5},
        Case{NetworkKind::kUnified, {7, 6}, WeightedCircular(), "UnifiedCircleAnchor", 0, 0, 400},
        Case{NetworkKind::kSeparated,
             {6, 5},
             WeightedCircular(),
             "SeparatedCircleAnchor",
             0,
             0,
             -500}),
    [](const ::testing::TestParamInfo<Case>& p) { return p.param.name; });

// The trainer's fused pass applies exactly the gradient checked above: same bits as Backward
// followed by a whole-buffer AdaDelta step, on 1 to 4 threads (3 and 4: members share a half).
TEST(FusedUpdateTest, EqualsBackwardThenOptimizerStep) {
  for (NetworkKind kind : {NetworkKind::kUnified, NetworkKind::kSeparated}) {
    for (int threads : {1, 2, 3, 4}) {
      // Wider than kChunkRows (1008) in the unified trunk, so a weight gradient's columns are cut
      // into row chunks; the 5 inputs all fall in one column half, the hidden layers fill both.
      Network a = MakeNetwork(
          kind,
          kind == NetworkKind::kUnified ? std::vector<int>{1100, 40} : std::vector<int>{100, 20},
          51);
      Network b = a;
      const RefBatch batch = RandomBatch(5, 12, 52, 30.0);
      AdaDelta opt_a(a.layout(), AdaDeltaOptions{}), opt_b(b.layout(), AdaDeltaOptions{});
      Team team(threads);
      Workspace ws_a(a, batch.n), ws_b(b, batch.n);
      FloatBuffer grads(a.layout().total_floats());
      for (int step = 0; step < 3; ++step) {
        for (Workspace* ws : {&ws_a, &ws_b}) {
          std::copy(batch.features.begin(), batch.features.end(), ws->input());
        }
        auto run = [&](int member) {
          const Worker w{&team, member, threads};
          Forward(a, ws_a, batch.n, w);
          Forward(b, ws_b, batch.n, w);
          if (member == 0) {
            DualLoss(ws_a.outputs(), OutputLayout{}, batch.actions.data(), batch.params.data(),
                     batch.n, LossOptions{}, ws_a.d_outputs(), nullptr);
            DualLoss(ws_b.outputs(), OutputLayout{}, batch.actions.data(), batch.params.data(),
                     batch.n, LossOptions{}, ws_b.d_outputs(), nullptr);
          }
          w.Sync();
          Backward(a, ws_a, batch.n, grads.data(), w);
          BackwardAndUpdate(b, ws_b, batch.n, opt_b, w);
        };
        team.Run(run);
        opt_a.UpdateRange(a.parameters(), grads.data(), 0, grads.size());
        opt_a.FinishStep();
        opt_b.FinishStep();
        ASSERT_EQ(std::memcmp(a.parameters(), b.parameters(), grads.size() * sizeof(float)), 0)
            << "step " << step << " threads " << threads;
      }
      EXPECT_EQ(std::memcmp(opt_a.mean_square_delta(), opt_b.mean_square_delta(),
                            grads.size() * sizeof(float)),
                0);
    }
  }
}

// Slots whose action no sample in the batch took get exactly zero gradient, whatever their targets.
TEST(MaskTest, OtherActionsParametersGetNoGradient) {
  for (NetworkKind kind : {NetworkKind::kUnified, NetworkKind::kSeparated}) {
    const Network net = MakeNetwork(kind, {6, 5}, 31);
    RefBatch b = RandomBatch(5, 8, 32, 3.0);
    std::fill(b.actions.begin(), b.actions.end(), uint8_t{3});  // all Kick: slots 4 and 5 only
    Workspace ws(net, b.n);
    const std::vector<float> g = EngineGradient(net, b, LossOptions{}, &ws);
    for (int j = 0; j < b.n; ++j) {
      for (int s = 0; s < 4; ++s) EXPECT_EQ(ws.d_outputs()[j * kNumOutputs + 4 + s], 0.0f);
      EXPECT_NE(ws.d_outputs()[j * kNumOutputs + 4 + 4], 0.0f);
    }
    // Wild targets on the masked slots change nothing.
    RefBatch wild = b;
    for (int j = 0; j < b.n; ++j) {
      for (int s = 0; s < 4; ++s) wild.params[j * 6 + s] = 1e6f;
    }
    EXPECT_EQ(EngineGradient(net, wild, LossOptions{}), g);

    for (const TensorLayout& t : net.layout().tensors()) {
      // The parameter-head rows (unified) or towers (separated) of slots 0-3.
      std::vector<int> masked_rows;
      if (kind == NetworkKind::kUnified && t.name.rfind("param.", 0) == 0)
        masked_rows = {0, 1, 2, 3};
      if (kind == NetworkKind::kSeparated && t.tower >= 1 && t.tower <= 4) {
        for (int r = 0; r < t.rows; ++r) masked_rows.push_back(r);
      }
      for (int r : masked_rows) {
        for (int col = 0; col < (t.is_bias ? 1 : t.cols); ++col) {
          EXPECT_EQ(g[net.layout().Offset(t, r, col)], 0.0f) << t.name << " row " << r;
        }
      }
    }
  }
}

TEST(MaskTest, KickSlotsLearnOnlyFromKickSamples) {
  const Network net = MakeNetwork(NetworkKind::kUnified, {6, 5}, 41);
  RefBatch b = RandomBatch(5, 8, 42, 3.0);
  // Perturbing the kick targets of a dash sample changes nothing; of a kick sample, something.
  b.actions[0] = 0;
  b.actions[1] = 3;
  const std::vector<float> g = EngineGradient(net, b, LossOptions{});
  RefBatch dash_changed = b;
  dash_changed.params[0 * 6 + 4] += 50.0f;
  EXPECT_EQ(EngineGradient(net, dash_changed, LossOptions{}), g);
  RefBatch kick_changed = b;
  kick_changed.params[1 * 6 + 4] += 50.0f;
  EXPECT_NE(EngineGradient(net, kick_changed, LossOptions{}), g);
}

}  // namespace
}  // namespace mimic::net
