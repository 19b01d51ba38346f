// Critic-chosen kick bins (pa_ddpg.h, bin_q_weight): by hand on a tiny mimic that always kicks
// and a hand-made critic that prefers known bins; the margin; weight 0 bit for bit; determinism;
// the CE term's gradient against finite differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "common/core/rng.h"
#include "common/improve/pa_ddpg.h"
#include "common/net/loss.h"
#include "common/net/network.h"
#include "tests/improve/tiny_networks.h"
#include "tests/testing/status.h"

namespace mimic::improve {
namespace {

constexpr int kStateSize = 6;
constexpr int kKick = static_cast<int>(world::ActionType::kKick);
constexpr int kDirectionBins = 4;  // 90 degrees each: bin 1 is [-90, 0)
constexpr int kPowerBins = 5;      // 20 each: bin 2 is [40, 60)
constexpr int kMimicDirectionBin = 3;
constexpr int kMimicPowerBin = 0;
constexpr double kPreferredDirection = -45.0;  // bin 1's centre
constexpr double kPreferredPower = 50.0;       // bin 2's centre
constexpr int kPreferredDirectionBin = 1;
constexpr int kPreferredPowerBin = 2;

// A tiny mimic that kicks on every state, at direction bin 3 and power bin 0, with small
// residuals (their weights shrunk) so each bin decodes near its centre.
net::Network KickingMimic(uint64_t seed) {
  net::Network net = TinyMimic(kStateSize, seed, kDirectionBins, kPowerBins);
  float* p = net.parameters();
  for (const net::TensorLayout& t : net.layout().tensors()) {
    const bool direction = t.name.starts_with("kick_bins.");
    const bool power = t.name.starts_with("kick_power_bins.");
    if (t.name == "action.bias") p[net.layout().Offset(t, kKick, 0)] = 20.0f;
    if (!direction && !power) continue;
    const int bins = direction ? kDirectionBins : kPowerBins;
    for (int r = bins; r < 2 * bins; ++r) {  // the residuals
      for (int col = 0; col < (t.is_bias ? 1 : t.cols); ++col) {
        p[net.layout().Offset(t, r, col)] *= t.is_bias ? 0.0f : 0.1f;
      }
    }
    if (t.is_bias) {
      p[net.layout().Offset(t, direction ? kMimicDirectionBin : kMimicPowerBin, 0)] = 5.0f;
    }
  }
  return net;
}

PaDdpgOptions BinOptions(float weight, float margin) {
  PaDdpgOptions o;
  o.critic_hidden = {4};
  o.critic_seed = 3;
  o.codec.invert_gradients = false;
  o.q_weight = 0.0f;  // the CE term alone in the actor's gradient
  o.bin_q_weight = weight;
  o.bin_q_margin = margin;
  return o;
}

// The critic Q = -(|x_d - x_d* + 0.05 s_0| + |x_p - x_p*|) x 0.99 on the normalised kick
// direction and power (two leaky units each; every other input's weight 0): its best bins known.
void PreferKnownBins(Critic& c) {
  std::fill(c.parameters(), c.parameters() + c.num_parameters(), 0.0f);
  const Critic::Layer& first = c.layers().front();
  const Critic::Layer& last = c.layers().back();
  const int columns[2] = {kStateSize + kActionWeights + world::kKickDirection,
                          kStateSize + kActionWeights + world::kKickPower};
  const float centres[2] = {NormalizeParam(world::kKickDirection, kPreferredDirection),
                            NormalizeParam(world::kKickPower, kPreferredPower)};
  for (int k = 0; k < 2; ++k) {
    for (int sign = 0; sign < 2; ++sign) {
      const int unit = 2 * k + sign;
      const float w = sign == 0 ? 1.0f : -1.0f;
      c.parameters()[first.weight_offset + static_cast<size_t>(columns[k]) * first.out + unit] = w;
      c.parameters()[first.bias_offset + unit] = -w * centres[k];
      // The direction's centre moves a little with the state's first feature (at most 9 degrees:
      // bin 1 stays the best), so the gains depend on the state the critic is given.
      if (k == 0) c.parameters()[first.weight_offset + unit] = 0.05f * w;
      c.parameters()[last.weight_offset + unit] = -1.0f;
    }
  }
}

// A batch of n random states (half of them with a teacher's kick label) and random transitions.
ReplayBatch RandomBatch(int n, uint64_t seed) {
  Rng rng(seed);
  ReplayBatch b;
  b.n = n;
  auto uniform = [&](size_t count, double lo, double hi) {
    std::vector<float> v(count);
    for (float& x : v) x = static_cast<float>(rng.Uniform(lo, hi));
    return v;
  };
  b.states = uniform(static_cast<size_t>(kStateSize) * n, -1, 1);
  b.next_states = uniform(static_cast<size_t>(kStateSize) * n, -1, 1);
  b.actions = uniform(static_cast<size_t>(kCriticActionSize) * n, -1, 1);
  b.rewards = uniform(n, -1, 1);
  b.mc_returns = uniform(n, -2, 2);
  b.terminals.assign(n, 0);
  b.teacher_actions.assign(n, kNoTeacherLabel);
  b.teacher_params.assign(static_cast<size_t>(net::kNumParams) * n, 0.0f);
  for (int j = 0; j < n; ++j) {
    b.terminals[j] = j % 4 == 3;
    if (j % 2 == 0) continue;
    b.teacher_actions[j] = static_cast<uint8_t>(kKick);
    b.teacher_params[j * net::kNumParams + world::kKickPower] = 100.0f;
    b.teacher_params[j * net::kNumParams + world::kKickDirection] = 20.0f;
  }
  b.policy_versions.assign(n, 0);
  b.indices.assign(n, 0);
  return b;
}

// The network's outputs on the batch's states.
std::vector<float> OutputsOf(const net::Network& actor, const ReplayBatch& b) {
  net::Workspace ws(actor, b.n);
  std::memcpy(ws.input(), b.states.data(), b.states.size() * sizeof(float));
  net::ForwardOutputs(actor, ws, b.n);
  const size_t stride = static_cast<size_t>(ws.output_size());
  return std::vector<float>(ws.outputs(), ws.outputs() + stride * b.n);
}

// Q of a state with only the kick's direction (degrees) and power set, by the hand-made critic.
float HandQ(const Critic& c, const float* state, double direction, double power) {
  std::vector<float> in(state, state + kStateSize);
  in.resize(c.spec().input_size(), 0.0f);
  in[kStateSize + kActionWeights + world::kKickDirection] = static_cast<float>(direction / 180.0);
  in[kStateSize + kActionWeights + world::kKickPower] = static_cast<float>((power - 50.0) / 50.0);
  float q = 0.0f;
  CriticPass pass;
  c.Forward(in.data(), 1, &q, &pass);
  return q;
}

// One sample's critic-chosen bins worked out by hand: each bin decoded as -180 + (b + 0.5 + r) W
// (the power (b + 0.5 + r) V), the other parameter at the mimic's own bin; among every bin, or
// (top_k > 0) the top_k bins of largest logit.
struct HandChoice {
  int direction_bin = 0, power_bin = 0;
  double direction_gain = 0.0, power_gain = 0.0;
};
std::vector<int> Likeliest(const float* logits, int bins, int top_k) {
  std::vector<int> order(bins);
  for (int b = 0; b < bins; ++b) order[b] = b;
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return logits[x] > logits[y]; });
  order.resize(top_k > 0 ? top_k : bins);
  return order;
}
HandChoice ChooseByHand(const Critic& c, const float* o, const net::OutputLayout& l,
                        const float* state, int top_k = 0) {
  auto direction_of = [&](int bin) {
    const double r = std::clamp(double{o[l.bin_residuals() + bin]}, -0.5, 0.5);
    return -180.0 + (bin + 0.5 + r) * 90.0;
  };
  auto power_of = [&](int bin) {
    const double r = std::clamp(double{o[l.power_bin_residuals() + bin]}, -0.5, 0.5);
    return (bin + 0.5 + r) * 20.0;
  };
  const double own_direction = direction_of(kMimicDirectionBin);
  const double own_power = power_of(kMimicPowerBin);
  const float own_q = HandQ(c, state, own_direction, own_power);
  HandChoice h;
  float best = -1e30f;
  for (int bin : Likeliest(o + l.bin_logits(), kDirectionBins, top_k)) {
    const float q = HandQ(c, state, direction_of(bin), own_power);
    if (q > best) best = q, h.direction_bin = bin;
  }
  h.direction_gain = best - own_q;
  best = -1e30f;
  for (int bin : Likeliest(o + l.power_bin_logits(), kPowerBins, top_k)) {
    const float q = HandQ(c, state, own_direction, power_of(bin));
    if (q > best) best = q, h.power_bin = bin;
  }
  h.power_gain = best - own_q;
  return h;
}

std::vector<double> Softmax(const float* z, int k) {
  double most = z[0];
  for (int i = 1; i < k; ++i) most = std::max(most, double{z[i]});
  std::vector<double> p(k);
  double sum = 0.0;
  for (int i = 0; i < k; ++i) sum += p[i] = std::exp(z[i] - most);
  for (double& v : p) v /= sum;
  return p;
}

TEST(BinQ, CriticsBinRaisesItsLogitAndTheMarginGates) {
  const net::Network actor = KickingMimic(5);
  const net::OutputLayout l = actor.spec().outputs();
  const ReplayBatch b = RandomBatch(12, 6);
  const std::vector<float> out = OutputsOf(actor, b);
  const size_t stride = static_cast<size_t>(l.size());
  // The setting's premises: every sample kicks at the mimic's bins; the critic prefers bins 1, 2.
  Result<PaDdpg> probe = PaDdpg::Create(actor, BinOptions(0.5f, 0.0f), 16);
  ASSERT_OK(probe);
  PreferKnownBins(probe->mutable_critic());
  std::vector<HandChoice> hand;
  std::vector<double> gains;
  for (int j = 0; j < b.n; ++j) {
    const float* o = out.data() + j * stride;
    ASSERT_EQ(net::ArgmaxAction(o), kKick);
    ASSERT_EQ(net::ChosenBin(o + l.bin_logits(), kDirectionBins), kMimicDirectionBin);
    ASSERT_EQ(net::ChosenBin(o + l.power_bin_logits(), kPowerBins), kMimicPowerBin);
    hand.push_back(ChooseByHand(probe->critic(), o, l, b.states.data() + j * kStateSize));
    ASSERT_EQ(hand.back().direction_bin, kPreferredDirectionBin);
    ASSERT_EQ(hand.back().power_bin, kPreferredPowerBin);
    gains.push_back(hand.back().direction_gain);
  }
  std::sort(gains.begin(), gains.end());
  // Between two samples' gains, so rounding cannot move a sample across it.
  const size_t half = gains.size() / 2;
  ASSERT_GT(gains[half] - gains[half - 1], 1e-5);
  const float median = static_cast<float>(0.5 * (gains[half - 1] + gains[half]));
  for (float margin : {0.0f, median, 1e9f}) {
    Result<PaDdpg> ddpg = PaDdpg::Create(actor, BinOptions(0.5f, margin), 16);
    ASSERT_OK(ddpg);
    PreferKnownBins(ddpg->mutable_critic());
    std::vector<float> grads(actor.layout().total_floats(), 0.0f);
    UpdateStats stats;
    ddpg->ActorGradient(b, 0.0, grads.data(), &stats);
    EXPECT_EQ(stats.bin_q_kicks, b.n);
    EXPECT_EQ(stats.bin_q_differs, b.n);
    EXPECT_EQ(stats.power_q_differs, b.n);
    // dL/d(bin logits) = w/N (softmax - onehot(b_Q)) on the samples past the margin; the bins'
    // head bias sums it over the samples.
    std::vector<double> direction(kDirectionBins, 0.0), power(kPowerBins, 0.0);
    int applied = 0, power_applied = 0;
    double gain_sum = 0.0;
    for (int j = 0; j < b.n; ++j) {
      const float* o = out.data() + j * stride;
      gain_sum += hand[j].direction_gain;
      if (hand[j].direction_gain > margin) {
        ++applied;
        const std::vector<double> p = Softmax(o + l.bin_logits(), kDirectionBins);
        for (int k = 0; k < kDirectionBins; ++k) {
          direction[k] += 0.5 / b.n * (p[k] - (k == hand[j].direction_bin ? 1.0 : 0.0));
        }
      }
      if (hand[j].power_gain > margin) {
        ++power_applied;
        const std::vector<double> p = Softmax(o + l.power_bin_logits(), kPowerBins);
        for (int k = 0; k < kPowerBins; ++k) {
          power[k] += 0.5 / b.n * (p[k] - (k == hand[j].power_bin ? 1.0 : 0.0));
        }
      }
    }
    EXPECT_EQ(stats.bin_q_applied, applied) << margin;
    EXPECT_EQ(stats.power_q_applied, power_applied) << margin;
    EXPECT_NEAR(stats.bin_q_gain, gain_sum, 1e-4);
    if (margin == 0.0f) {
      EXPECT_EQ(applied, b.n);
    }
    if (margin == median) {
      EXPECT_GT(applied, 0);
      EXPECT_LT(applied, b.n);
    }
    if (margin == 1e9f) {
      EXPECT_EQ(applied + power_applied, 0);
    }
    for (const net::TensorLayout& t : actor.layout().tensors()) {
      const bool is_direction = t.name == "kick_bins.bias";
      if (!is_direction && t.name != "kick_power_bins.bias") continue;
      const std::vector<double>& expected = is_direction ? direction : power;
      const int bins = is_direction ? kDirectionBins : kPowerBins;
      for (int k = 0; k < bins; ++k) {
        const float g = grads[actor.layout().Offset(t, k, 0)];
        EXPECT_NEAR(g, expected[k], 1e-6) << t.name << " " << k << " margin " << margin;
        // Descent raises the critic's bin and lowers the others.
        const int preferred = is_direction ? kPreferredDirectionBin : kPreferredPowerBin;
        if (margin == 0.0f) {
          EXPECT_EQ(g < 0.0f, k == preferred) << t.name << " " << k;
        }
      }
      for (int k = bins; k < 2 * bins; ++k) {  // the residuals: the Q term is off
        EXPECT_EQ(grads[actor.layout().Offset(t, k, 0)], 0.0f) << t.name << " " << k;
      }
    }
  }
}

TEST(BinQ, TopKChoosesAmongTheMimicsLikeliestBins) {
  const net::Network actor = KickingMimic(5);
  const net::OutputLayout l = actor.spec().outputs();
  const ReplayBatch b = RandomBatch(12, 6);
  const std::vector<float> out = OutputsOf(actor, b);
  for (int k : {1, 2, 3}) {
    PaDdpgOptions o = BinOptions(0.5f, 0.0f);
    o.bin_q_top_k = k;
    Result<PaDdpg> ddpg = PaDdpg::Create(actor, o, 16);
    ASSERT_OK(ddpg);
    PreferKnownBins(ddpg->mutable_critic());
    std::vector<float> grads(actor.layout().total_floats(), 0.0f);
    UpdateStats stats;
    ddpg->ActorGradient(b, 0.0, grads.data(), &stats);
    std::vector<double> direction(kDirectionBins, 0.0);
    int differs = 0, power_differs = 0, elsewhere = 0;
    for (int j = 0; j < b.n; ++j) {
      const float* v = out.data() + j * l.size();
      const HandChoice h = ChooseByHand(ddpg->critic(), v, l, b.states.data() + j * kStateSize, k);
      differs += h.direction_bin != kMimicDirectionBin;
      power_differs += h.power_bin != kMimicPowerBin;
      elsewhere += h.direction_bin != kPreferredDirectionBin;
      if (!(h.direction_gain > 0.0)) continue;
      const std::vector<double> p = Softmax(v + l.bin_logits(), kDirectionBins);
      for (int c = 0; c < kDirectionBins; ++c) {
        direction[c] += 0.5 / b.n * (p[c] - (c == h.direction_bin ? 1.0 : 0.0));
      }
    }
    EXPECT_EQ(stats.bin_q_differs, differs) << k;
    EXPECT_EQ(stats.power_q_differs, power_differs) << k;
    if (k == 1) {
      EXPECT_EQ(differs + power_differs, 0);  // the mimic's own bin alone
      EXPECT_EQ(stats.bin_q_applied + stats.power_q_applied, 0);
    } else {
      EXPECT_GT(differs, 0) << k;
      // Bin 1, the best of all, is not always among the candidates: the choice was restricted.
      if (k == 2) {
        EXPECT_GT(elsewhere, 0);
      }
    }
    for (const net::TensorLayout& t : actor.layout().tensors()) {
      if (t.name != "kick_bins.bias") continue;
      for (int c = 0; c < kDirectionBins; ++c) {
        EXPECT_NEAR(grads[actor.layout().Offset(t, c, 0)], direction[c], 1e-6) << k << " " << c;
      }
    }
  }
}

TEST(BinQ, TheActorMovesToTheCriticsBins) {
  PaDdpgOptions o = BinOptions(1.0f, 0.0f);
  o.actor_adam.learning_rate = 0.05f;
  Result<PaDdpg> ddpg = PaDdpg::Create(KickingMimic(7), o, 16);
  ASSERT_OK(ddpg);
  PreferKnownBins(ddpg->mutable_critic());
  const ReplayBatch b = RandomBatch(16, 8);
  const UpdateStats first = ddpg->UpdateActor(b);
  EXPECT_EQ(first.bin_q_differs, b.n);
  UpdateStats last;
  for (int i = 0; i < 300; ++i) last = ddpg->UpdateActor(b);
  // Once the mimic plays the critic's bins nothing is left to pull: no disagreement, no CE.
  EXPECT_EQ(last.bin_q_kicks, b.n);
  EXPECT_EQ(last.bin_q_differs, 0);
  EXPECT_EQ(last.power_q_differs, 0);
  EXPECT_EQ(last.bin_q_applied + last.power_q_applied, 0);
  const net::OutputLayout l = ddpg->actor().spec().outputs();
  const std::vector<float> out = OutputsOf(ddpg->actor(), b);
  for (int j = 0; j < b.n; ++j) {
    const float* v = out.data() + j * l.size();
    EXPECT_EQ(net::ChosenBin(v + l.bin_logits(), kDirectionBins), kPreferredDirectionBin) << j;
    EXPECT_EQ(net::ChosenBin(v + l.power_bin_logits(), kPowerBins), kPreferredPowerBin) << j;
  }
}

// The actor and critic after 20 updates of a binned kicking mimic under these options.
std::vector<float> TwentyUpdates(const PaDdpgOptions& o, UpdateStats* last = nullptr) {
  Result<PaDdpg> ddpg = PaDdpg::Create(KickingMimic(9), o, 16);
  EXPECT_OK(ddpg);
  for (int i = 0; i < 20; ++i) {
    const UpdateStats s = ddpg->Update(RandomBatch(16, 100 + i));
    if (last != nullptr) *last = s;
  }
  const net::Network& a = ddpg->actor();
  std::vector<float> out(a.parameters(), a.parameters() + a.layout().total_floats());
  const Critic& c = ddpg->critic();
  out.insert(out.end(), c.parameters(), c.parameters() + c.num_parameters());
  return out;
}

PaDdpgOptions UpdateOptions() {
  PaDdpgOptions o;
  o.critic_hidden = {12, 8};
  o.critic_seed = 4;
  o.actor_adam.learning_rate = 1e-3f;
  o.bc_weight = LinearSchedule{0.5, 0.0, 10};
  return o;
}

TEST(BinQ, WeightZeroIsTheUpdateBitForBit) {
  const std::vector<float> plain = TwentyUpdates(UpdateOptions());
  PaDdpgOptions off = UpdateOptions();
  off.bin_q_stats = true;  // scored and counted, changing nothing
  UpdateStats counted;
  EXPECT_EQ(TwentyUpdates(off, &counted), plain);
  EXPECT_EQ(counted.bin_q_kicks, 16);
  EXPECT_GT(counted.bin_q_differs + counted.power_q_differs, 0);  // the critic has an opinion
  EXPECT_EQ(counted.bin_q_applied + counted.power_q_applied, 0);  // but no CE at weight 0
  off.bin_q_margin = 0.3f;
  EXPECT_EQ(TwentyUpdates(off), plain);
  UpdateStats silent;
  TwentyUpdates(UpdateOptions(), &silent);
  EXPECT_EQ(silent.bin_q_kicks, 0);  // not scored when off
  PaDdpgOptions on = UpdateOptions();
  on.bin_q_weight = 0.5f;
  UpdateStats pulled;
  EXPECT_NE(TwentyUpdates(on, &pulled), plain);
  EXPECT_GT(pulled.bin_q_applied + pulled.power_q_applied, 0);
}

TEST(BinQ, DeterministicUnderASeed) {
  PaDdpgOptions on = UpdateOptions();
  on.bin_q_weight = 0.5f;
  on.bin_q_margin = 1e-4f;
  UpdateStats a, b;
  const std::vector<float> first = TwentyUpdates(on, &a);
  EXPECT_EQ(TwentyUpdates(on, &b), first);
  EXPECT_EQ(a.bin_q_differs, b.bin_q_differs);
  EXPECT_EQ(a.bin_q_gain, b.bin_q_gain);
  on.critic_seed = 5;
  EXPECT_NE(TwentyUpdates(on), first);
}

TEST(BinQ, CeGradientMatchesFiniteDifferences) {
  // With the Q term off, the actor's gradient is that of w/N sum_j CE(logits_j, b_Q_j) over both
  // bin sets, b_Q_j held at the critic's choices.
  const net::Network actor = KickingMimic(11);
  const ReplayBatch b = RandomBatch(8, 12);
  Result<PaDdpg> ddpg = PaDdpg::Create(actor, BinOptions(0.7f, 0.0f), 16);
  ASSERT_OK(ddpg);
  PreferKnownBins(ddpg->mutable_critic());
  std::vector<float> grads(actor.layout().total_floats(), 0.0f);
  UpdateStats stats;
  ddpg->ActorGradient(b, 0.0, grads.data(), &stats);
  ASSERT_EQ(stats.bin_q_applied, b.n);
  ASSERT_EQ(stats.power_q_applied, b.n);
  const net::OutputLayout l = actor.spec().outputs();
  auto objective = [&](const net::Network& n) {
    const std::vector<float> out = OutputsOf(n, b);
    double sum = 0.0;
    for (int j = 0; j < b.n; ++j) {
      const float* o = out.data() + j * l.size();
      const std::vector<double> p = Softmax(o + l.bin_logits(), kDirectionBins);
      const std::vector<double> q = Softmax(o + l.power_bin_logits(), kPowerBins);
      sum -= std::log(p[kPreferredDirectionBin]) + std::log(q[kPreferredPowerBin]);
    }
    return 0.7 * sum / b.n;
  };
  int nonzero = 0;
  const int checked = ExpectGradientMatches(actor, grads, objective, 2e-4, 2e-2, &nonzero);
  EXPECT_GT(checked, 60);
  EXPECT_GT(nonzero, 20);
}

TEST(BinQ, NegativeWeightOrMarginIsRefused) {
  EXPECT_FALSE(PaDdpg::Create(KickingMimic(1), BinOptions(-0.1f, 0.0f), 4).ok());
  EXPECT_FALSE(PaDdpg::Create(KickingMimic(1), BinOptions(0.1f, -1.0f), 4).ok());
  EXPECT_FALSE(PaDdpg::Create(KickingMimic(1), BinOptions(std::nanf(""), 0.0f), 4).ok());
  PaDdpgOptions o = BinOptions(0.1f, 0.0f);
  o.bin_q_top_k = -1;
  EXPECT_FALSE(PaDdpg::Create(KickingMimic(1), o, 4).ok());
}

}  // namespace
}  // namespace mimic::improve
