#include "common/improve/mp_dqn.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

#include "common/core/rng.h"
#include "common/improve/exploration.h"
#include "common/net/inference.h"
#include "common/net/network.h"
#include "tests/improve/tiny_networks.h"
#include "tests/testing/status.h"

namespace mimic::improve {
namespace {

constexpr int kStateSize = 6;

net::Network TinyParamNet(uint64_t seed, int direction_bins = 0) {
  return TinyMimic(kStateSize, seed, direction_bins);
}

MpDqnOptions TinyOptions() {
  MpDqnOptions o;
  o.q_hidden = {12, 8};
  o.q_seed = 7;
  o.codec.invert_gradients = false;  // the plain chain rule, which finite differences check
  return o;
}

// Random transitions over the tiny state (tiny_networks.h); stored actions one-hot (MP-DQN's) or
// a softmax-like vector whose argmax is the executed action (PA-DDPG's), with random parameters.
Replay RandomReplay(int count, uint64_t seed) {
  return RandomTransitions(kStateSize, count, seed, [](Rng& rng, int i, Transition* t) {
    const int k = static_cast<int>(rng.UniformInt(4));
    for (int a = 0; a < kActionWeights; ++a) t->action[a] = i % 2 == 0 ? 0.0f : 0.1f;
    t->action[k] = i % 2 == 0 ? 1.0f : 0.7f;
    for (int p = 0; p < net::kNumParams; ++p) {
      t->action[kActionWeights + p] = static_cast<float>(rng.Uniform(-1, 1));
    }
  });
}

ReplayBatch SampleOf(int count, uint64_t replay_seed, uint64_t sample_seed, int n) {
  return SampleBatch(RandomReplay(count, replay_seed), sample_seed, n);
}

// Q of one state and action; with `pattern`, appends which hidden units are above their kink
// (a finite difference is a derivative only where none of them flips).
float QOf(const Critic& q, const float* state, const float* action,
          std::vector<bool>* pattern = nullptr) {
  std::vector<float> in(state, state + kStateSize);
  in.insert(in.end(), action, action + kCriticActionSize);
  float v = 0.0f;
  CriticPass pass;
  q.Forward(in.data(), 1, &v, &pass);
  for (size_t l = 0; pattern != nullptr && l + 1 < pass.pre.size(); ++l) {
    for (float z : pass.pre[l]) pattern->push_back(z > 0.0f);
  }
  return v;
}

// The network's played parameters of state j, normalised, written out from Decide.
std::vector<float> ParamsByHand(const net::Network& n, const float* state) {
  net::InferenceNet inference = net::InferenceNet::FromNetwork(n, {}, 1);
  const net::Decision d = inference.Act(state);
  std::vector<float> x(net::kNumParams);
  for (int p = 0; p < net::kNumParams; ++p) x[p] = NormalizeParam(p, d.params[p]);
  return x;
}

// Action k's input written out: one-hot k, and only k's own parameters.
std::vector<float> ActionByHand(int k, const std::vector<float>& x) {
  std::vector<float> a(kCriticActionSize, 0.0f);
  a[k] = 1.0f;
  switch (k) {
    case 0:
      a[kActionWeights + world::kDashPower] = x[world::kDashPower];
      a[kActionWeights + world::kDashDirection] = x[world::kDashDirection];
      break;
    case 1:
      a[kActionWeights + world::kTurnDirection] = x[world::kTurnDirection];
      break;
    case 2:
      a[kActionWeights + world::kTackleDirection] = x[world::kTackleDirection];
      break;
    default:
      a[kActionWeights + world::kKickPower] = x[world::kKickPower];
      a[kActionWeights + world::kKickDirection] = x[world::kKickDirection];
  }
  return a;
}

// The kick direction bin each state of the batch picks (empty without bins).
std::vector<int> ChosenBins(const net::Network& n, const ReplayBatch& b) {
  const net::OutputLayout layout = n.spec().outputs();
  std::vector<int> bins;
  if (layout.kick_direction_bins == 0) return bins;
  net::InferenceNet inference = net::InferenceNet::FromNetwork(n, {}, 1);
  std::vector<float> o(layout.size());
  for (int j = 0; j < b.n; ++j) {
    inference.Outputs(b.states.data() + j * kStateSize, 1, o.data());
    const float* logits = o.data() + layout.bin_logits();
    bins.push_back(
        static_cast<int>(std::max_element(logits, logits + layout.kick_direction_bins) - logits));
  }
  return bins;
}

// -1/N sum_j sum_k Q(s_j, k, x(s_j)) with this parameter network, from scratch.
double ParamObjective(const Critic& q, const net::Network& n, const ReplayBatch& b) {
  double sum = 0.0;
  for (int j = 0; j < b.n; ++j) {
    const float* s = b.states.data() + j * kStateSize;
    const std::vector<float> x = ParamsByHand(n, s);
    for (int k = 0; k < kPasses; ++k) sum += QOf(q, s, ActionByHand(k, x).data());
  }
  return -sum / b.n;
}

// L_Q = 1/(2N) sum_j (Q(s_j, k_j, x_j masked) - y_j)^2 with these Q parameters, from scratch,
// plus DQfD's margin term of weight w with the parameter network n's parameters.
double QLoss(const Critic& q, const ReplayBatch& b, const std::vector<float>& y,
             const net::Network& n, double w = 0.0, float margin = 0.8f,
             std::vector<bool>* pattern = nullptr) {
  double loss = 0.0;
  for (int j = 0; j < b.n && w > 0.0; ++j) {
    const int a = b.teacher_actions[j];
    if (a == kNoTeacherLabel) continue;
    const float* s = b.states.data() + j * kStateSize;
    const std::vector<float> x = ParamsByHand(n, s);
    double best = -1e30, own = 0.0;
    int which = 0;
    for (int k = 0; k < kPasses; ++k) {
      const double v = QOf(q, s, ActionByHand(k, x).data(), pattern);
      if (v + (k == a ? 0.0 : margin) > best) {
        best = v + (k == a ? 0.0 : margin);
        which = k;
      }
      if (k == a) own = v;
    }
    for (int k = 0; pattern != nullptr && k < kPasses; ++k) pattern->push_back(k == which);
    loss += w * (best - own);
  }
  for (int j = 0; j < b.n; ++j) {
    const float* a = b.actions.data() + j * kCriticActionSize;
    const int k = static_cast<int>(std::max_element(a, a + kActionWeights) - a);
    const std::vector<float> x(a + kActionWeights, a + kCriticActionSize);
    const double e =
        QOf(q, b.states.data() + j * kStateSize, ActionByHand(k, x).data(), pattern) - y[j];
    loss += 0.5 * e * e;
  }
  return loss / b.n;
}

TEST(MpDqn, MaskedActionByHand) {
  const float x[net::kNumParams] = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f};
  const std::vector<float> xs(x, x + net::kNumParams);
  for (int k = 0; k < kPasses; ++k) {
    float a[kCriticActionSize];
    MaskedAction(k, x, a);
    const std::vector<float> expected = ActionByHand(k, xs);
    for (int i = 0; i < kCriticActionSize; ++i) EXPECT_EQ(a[i], expected[i]) << k << " " << i;
  }
  const float weights[kActionWeights] = {0.2f, 0.5f, 0.5f, 0.1f};
  EXPECT_EQ(ChosenAction(weights), 1);  // the first of the largest
}

TEST(MpDqn, QOfAnActionIgnoresTheOtherActionsParameters) {
  Result<Critic> q = Critic::Create(CriticSpec{kStateSize, {12, 8}, 0.01f});
  ASSERT_OK(q);
  Rng rng(3);
  q->InitUniform(rng);
  ScaleCriticOutput(*q, 300.0f);
  std::vector<float> s(kStateSize), x(net::kNumParams);
  for (float& v : s) v = static_cast<float>(rng.Uniform(-1, 1));
  for (float& v : x) v = static_cast<float>(rng.Uniform(-1, 1));
  std::vector<float> inputs;
  MultiPassInputs(s.data(), kStateSize, x.data(), 1, &inputs);
  float base[kPasses];
  CriticPass pass;
  q->Forward(inputs.data(), kPasses, base, &pass);
  for (int k = 0; k < kPasses; ++k) {
    // Every slot not k's perturbed: Q(s, k, .) bit for bit the same.
    std::vector<float> y = x;
    for (int p = 0; p < net::kNumParams; ++p) {
      if (!world::ParamBelongsTo(static_cast<world::ActionType>(k), p)) y[p] += 0.7f;
    }
    MultiPassInputs(s.data(), kStateSize, y.data(), 1, &inputs);
    float moved[kPasses];
    q->Forward(inputs.data(), kPasses, moved, &pass);
    EXPECT_EQ(moved[k], base[k]) << "action " << k;
    // And k's own slots do move it (the mask is not everything).
    std::vector<float> z = x;
    for (int p = 0; p < net::kNumParams; ++p) {
      if (world::ParamBelongsTo(static_cast<world::ActionType>(k), p)) z[p] += 0.7f;
    }
    MultiPassInputs(s.data(), kStateSize, z.data(), 1, &inputs);
    q->Forward(inputs.data(), kPasses, moved, &pass);
    EXPECT_NE(moved[k], base[k]) << "action " << k;
  }
}

TEST(MpDqn, TargetOfOneTransitionByHand) {
  for (const bool terminal : {false, true}) {
    const net::Network n = TinyParamNet(1);
    Result<MpDqn> dqn = MpDqn::Create(n, TinyOptions(), 4);
    ASSERT_OK(dqn);
    ScaleCriticOutput(dqn->mutable_q(), 300.0f);  // the online Q only: the targets must not see it
    Replay replay(kStateSize, 4);
    const float s[kStateSize] = {0.1f, -0.2f, 0.3f, 0.4f, -0.5f, 0.6f};
    const float s2[kStateSize] = {-0.3f, 0.2f, 0.5f, -0.1f, 0.7f, 0.0f};
    Transition t;
    t.state = s;
    t.next_state = s2;
    t.action[2] = 1.0f;
    t.reward = 0.75f;
    t.terminal = terminal;
    replay.Insert(t);
    Rng rng(1);
    ReplayBatch b;
    replay.Sample(1, rng, &b);
    float y = 0.0f;
    dqn->Targets(b, &y);
    // r + gamma max_k Q'(s', k, x'(s')) with x' the target network's played parameters.
    const std::vector<float> x = ParamsByHand(dqn->target_param_net(), s2);
    float best = -1e30f;
    for (int k = 0; k < kPasses; ++k) {
      best = std::max(best, QOf(dqn->target_q(), s2, ActionByHand(k, x).data()));
    }
    const float expected = terminal ? 0.75f : 0.75f + 0.99f * best;
    EXPECT_NEAR(y, expected, 1e-6) << "terminal " << terminal;
    if (!terminal) {
      EXPECT_NE(y, 0.75f);
    }
  }
}

TEST(MpDqn, QGradientMatchesFiniteDifferences) {
  for (const auto& [monte_carlo, w] : {std::pair{true, 0.0}, {false, 0.0}, {true, 0.5}}) {
    const net::Network n = TinyParamNet(5);
    Result<MpDqn> dqn = MpDqn::Create(n, TinyOptions(), 16);
    ASSERT_OK(dqn);
    ScaleCriticOutput(dqn->mutable_q(), 300.0f);
    const ReplayBatch b = SampleOf(40, 6, 7, 8);
    std::vector<float> y(b.n);
    if (monte_carlo) {
      std::copy(b.mc_returns.begin(), b.mc_returns.begin() + b.n, y.begin());
    } else {
      dqn->Targets(b, y.data());
    }
    std::vector<float> grads(dqn->q().num_parameters());
    MpDqnStats stats;
    dqn->QGradient(b, monte_carlo, w, grads.data(), &stats);
    EXPECT_NEAR(stats.q_loss + w * stats.margin_loss, QLoss(dqn->q(), b, y, n, w), 1e-5);
    if (w > 0.0) {
      EXPECT_GT(stats.labelled, 0);
      EXPECT_GT(stats.margin_loss, 0.0);
    }
    Critic probe = dqn->q();
    const double h = 1e-3;
    std::vector<bool> base, moved;
    QLoss(probe, b, y, n, w, 0.8f, &base);
    int checked = 0, nonzero = 0, kinks = 0;
    for (size_t i = 0; i < probe.num_parameters(); i += 3) {
      const float keep = probe.parameters()[i];
      bool kink = false;
      probe.parameters()[i] = static_cast<float>(keep + h);
      moved.clear();
      const double up = QLoss(probe, b, y, n, w, 0.8f, &moved);
      kink |= moved != base;
      probe.parameters()[i] = static_cast<float>(keep - h);
      moved.clear();
      const double down = QLoss(probe, b, y, n, w, 0.8f, &moved);
      kink |= moved != base;
      probe.parameters()[i] = keep;
      if (kink) {  // a leaky ReLU's kink or the margin's max switched within h: no derivative
        ++kinks;
        continue;
      }
      const double numeric = (up - down) / (2 * h);
      EXPECT_NEAR(grads[i], numeric, 1e-4 + 3e-2 * std::fabs(numeric))
          << "parameter " << i << " monte carlo " << monte_carlo << " margin weight " << w;
      ++checked;
      nonzero += grads[i] != 0.0f;
    }
    EXPECT_GT(checked, 50);
    EXPECT_LT(kinks, checked / 5);
    EXPECT_GT(nonzero, checked / 2);
  }
}

TEST(MpDqn, ParamGradientMatchesFiniteDifferencesThroughTheParameterSlotsOnly) {
  for (int bins : {0, 4}) {
    const net::Network n = TinyParamNet(11, bins);
    Result<MpDqn> dqn = MpDqn::Create(n, TinyOptions(), 16);
    ASSERT_OK(dqn);
    ScaleCriticOutput(dqn->mutable_q(), 300.0f);
    const ReplayBatch b = SampleOf(40, 12, 13, 8);
    std::vector<float> grads(n.layout().total_floats(), 0.0f);
    MpDqnStats stats;
    dqn->ParamGradient(b, grads.data(), &stats);
    EXPECT_NEAR(stats.param_q, -ParamObjective(dqn->q(), n, b), 1e-4);
    net::Network probe = n;
    int checked = 0, nonzero = 0, action_head = 0, flips = 0;
    const double h = 1e-3;
    const std::vector<int> chosen = ChosenBins(n, b);
    for (const net::TensorLayout& t : n.layout().tensors()) {
      for (int r = 0; r < t.rows; ++r) {
        for (int col = 0; col < (t.is_bias ? 1 : t.cols); col += 2) {
          const size_t i = n.layout().Offset(t, r, col);
          if (t.name.rfind("action.", 0) == 0) {
            // The action head decides nothing in MP-DQN: exactly no gradient.
            EXPECT_EQ(grads[i], 0.0f) << t.name << " row " << r;
            ++action_head;
            continue;
          }
          const float keep = probe.parameters()[i];
          probe.parameters()[i] = static_cast<float>(keep + h);
          const double up = ParamObjective(dqn->q(), probe, b);
          const bool flipped_up = ChosenBins(probe, b) != chosen;
          probe.parameters()[i] = static_cast<float>(keep - h);
          const double down = ParamObjective(dqn->q(), probe, b);
          const bool flipped_down = ChosenBins(probe, b) != chosen;
          probe.parameters()[i] = keep;
          if (flipped_up || flipped_down) {
            ++flips;  // a bin's choice is discrete: no derivative there
            continue;
          }
          const double numeric = (up - down) / (2 * h);
          EXPECT_NEAR(grads[i], numeric, 1e-4 + 3e-2 * std::fabs(numeric))
              << t.name << " row " << r << " col " << col << " bins " << bins;
          ++checked;
          nonzero += grads[i] != 0.0f;
        }
      }
    }
    EXPECT_GT(action_head, 0);
    EXPECT_LT(flips, checked / 10);
    EXPECT_GT(checked, 30);
    EXPECT_GT(nonzero, checked / 3);
  }
}

TEST(MpDqn, TheMarginTermRanksTheTeachersActionFirst) {
  MpDqnOptions o = TinyOptions();
  o.margin_weight = LinearSchedule{5.0, 5.0, 1};
  Result<MpDqn> dqn = MpDqn::Create(TinyParamNet(61), o, 32);
  ASSERT_OK(dqn);
  const ReplayBatch b = SampleOf(64, 62, 63, 32);
  MpDqnStats first = dqn->UpdateQ(b, /*monte_carlo=*/true), last;
  for (int i = 0; i < 500; ++i) last = dqn->UpdateQ(b, /*monte_carlo=*/true);
  EXPECT_EQ(last.margin_weight, 5.0);
  EXPECT_LT(first.ranked_first, first.labelled * 6 / 10);
  // Random states and labels, with the Monte Carlo regression pulling the other way: most, not
  // all (24 of 27 here; without the margin 4).
  EXPECT_GE(last.ranked_first, last.labelled * 8 / 10);
  EXPECT_LT(last.margin_loss, first.margin_loss);
}

TEST(MpDqn, ExplorationOffPlaysArgmaxQWithTheParameterNetworksParameters) {
  const net::Network n = TinyParamNet(21);
  Result<MpDqn> dqn = MpDqn::Create(n, TinyOptions(), 4);
  ASSERT_OK(dqn);
  ScaleCriticOutput(dqn->mutable_q(), 300.0f);
  MpDqnPolicy policy(dqn->param_net(), dqn->q());
  net::InferenceNet params = net::InferenceNet::FromNetwork(n, {}, 1);
  Rng states(22), explore(23);
  std::vector<float> s(kStateSize), outputs(policy.layout().size());
  int picked[kPasses] = {};
  for (int i = 0; i < 200; ++i) {
    for (float& v : s) v = static_cast<float>(states.Uniform(-2, 2));
    float q[kPasses];
    policy.QValues(s.data(), q);
    const int best = static_cast<int>(std::max_element(q, q + kPasses) - q);
    ++picked[best];
    const net::Decision d = params.Act(s.data());
    policy.Outputs(s.data(), outputs.data());
    const Explored e =
        Explore(outputs.data(), policy.layout(), s.data(), CodecOptions{}, 0.0, 0.0, explore);
    const net::Decision greedy = policy.Act(s.data());
    EXPECT_EQ(static_cast<int>(e.action.type), best);
    EXPECT_EQ(static_cast<int>(greedy.action), best);
    for (int p = 0; p < net::kNumParams; ++p) {
      EXPECT_EQ(greedy.params[p], d.params[p]) << "slot " << p;
      const bool own = world::ParamBelongsTo(e.action.type, p);
      EXPECT_EQ(e.action.params[p], own ? double{d.params[p]} : 0.0) << "slot " << p;
    }
  }
  // The states reach more than one argmax (otherwise the test could not tell Q from a constant).
  EXPECT_GT(std::count_if(picked, picked + kPasses, [](int c) { return c > 0; }), 1);
}

// As PA-DDPG's: the Monte Carlo pretraining sets the target Q to Q, so TD starts from it.
TEST(MpDqn, PretrainingCarriesTheTargetQAlong) {
  Result<MpDqn> dqn = MpDqn::Create(TinyParamNet(31), TinyOptions(), 16);
  ASSERT_OK(dqn);
  Replay replay = RandomReplay(100, 32);
  Rng rng(33);
  ReplayBatch b;
  for (int u = 0; u < 10; ++u) {
    replay.Sample(16, rng, &b);
    dqn->UpdateQ(b, /*monte_carlo=*/true);
  }
  const Critic& q = dqn->q();
  EXPECT_EQ(
      std::memcmp(q.parameters(), dqn->target_q().parameters(), q.num_parameters() * sizeof(float)),
      0);
  dqn->Update(b);
  EXPECT_NE(
      std::memcmp(q.parameters(), dqn->target_q().parameters(), q.num_parameters() * sizeof(float)),
      0);
}

TEST(MpDqn, SameSeedSameBitsAfterUpdates) {
  MpDqnOptions o = TinyOptions();
  o.codec.invert_gradients = true;
  o.param_adam.learning_rate = 1e-3f;
  const auto run = [&](uint64_t q_seed) {
    MpDqnOptions oo = o;
    oo.q_seed = q_seed;
    Result<MpDqn> dqn = MpDqn::Create(TinyParamNet(31), oo, 16);
    EXPECT_OK(dqn);
    Replay replay = RandomReplay(100, 32);
    Rng rng(33);
    ReplayBatch b;
    for (int u = 0; u < 20; ++u) {
      replay.Sample(16, rng, &b);
      if (u < 5) {
        dqn->UpdateQ(b, /*monte_carlo=*/true);
      } else {
        dqn->Update(b);
      }
    }
    EXPECT_EQ(dqn->param_updates(), 15u);
    std::vector<float> all(
        dqn->param_net().parameters(),
        dqn->param_net().parameters() + TinyParamNet(31).layout().total_floats());
    all.insert(all.end(), dqn->q().parameters(), dqn->q().parameters() + dqn->q().num_parameters());
    all.insert(all.end(), dqn->target_q().parameters(),
               dqn->target_q().parameters() + dqn->target_q().num_parameters());
    return all;
  };
  const std::vector<float> a = run(7), b = run(7), c = run(8);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
  EXPECT_NE(std::memcmp(a.data(), c.data(), a.size() * sizeof(float)), 0);
  // The parameter network moved (the updates did something).
  const net::Network start = TinyParamNet(31);
  EXPECT_NE(
      std::memcmp(a.data(), start.parameters(), start.layout().total_floats() * sizeof(float)), 0);
}

TEST(MpDqn, ParameterNetworkFrozenBeforeItsStartAndClimbsAFixedQ) {
  MpDqnOptions o = TinyOptions();
  o.param_start = 3;
  o.param_adam.learning_rate = 1e-2f;
  const net::Network n = TinyParamNet(41);
  Result<MpDqn> dqn = MpDqn::Create(n, o, 32);
  ASSERT_OK(dqn);
  ScaleCriticOutput(dqn->mutable_q(), 300.0f);
  const ReplayBatch b = SampleOf(64, 42, 43, 32);
  for (int u = 0; u < 3; ++u) EXPECT_FALSE(dqn->Update(b).param_stepped);
  EXPECT_EQ(std::memcmp(dqn->param_net().parameters(), n.parameters(),
                        n.layout().total_floats() * sizeof(float)),
            0);
  EXPECT_TRUE(dqn->Update(b).param_stepped);
  // With Q held, steps of the parameter network alone raise sum_k Q(s, k, x(s)).
  const std::vector<float> q(dqn->q().parameters(),
                             dqn->q().parameters() + dqn->q().num_parameters());
  const double before = -ParamObjective(dqn->q(), dqn->param_net(), b);
  for (int i = 0; i < 30; ++i) dqn->UpdateParams(b);
  EXPECT_EQ(std::memcmp(q.data(), dqn->q().parameters(), q.size() * sizeof(float)), 0);
  EXPECT_GT(-ParamObjective(dqn->q(), dqn->param_net(), b), before + 1e-3);
}

}  // namespace
}  // namespace mimic::improve
