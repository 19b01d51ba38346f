#include "common/improve/pa_ddpg.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "common/core/rng.h"
#include "common/improve/exploration.h"
#include "common/net/network.h"
#include "tests/improve/tiny_networks.h"
#include "tests/testing/status.h"

namespace mimic::improve {
namespace {

constexpr int kStateSize = 6;

net::Network TinyActor(uint64_t seed, int direction_bins = 0) {
  return TinyMimic(kStateSize, seed, direction_bins);
}

PaDdpgOptions TinyOptions() {
  PaDdpgOptions o;
  o.critic_hidden = {12, 8};
  o.critic_seed = 7;
  o.codec.invert_gradients = false;
  return o;
}

// A replay of random transitions over the tiny state (tiny_networks.h), with random action
// inputs, fixed teacher parameters and ten transitions per policy version.
Replay RandomReplay(int count, uint64_t seed) {
  return RandomTransitions(kStateSize, count, seed, [](Rng& rng, int i, Transition* t) {
    for (float& v : t->action) v = static_cast<float>(rng.Uniform(-1, 1));
    t->teacher_params[world::kDashPower] = 80.0f;
    t->teacher_params[world::kDashDirection] = 10.0f;
    t->teacher_params[world::kTurnDirection] = -30.0f;
    t->teacher_params[world::kTackleDirection] = 5.0f;
    t->teacher_params[world::kKickPower] = 100.0f;
    t->teacher_params[world::kKickDirection] = 20.0f;
    t->policy_version = static_cast<uint64_t>(i / 10);
  });
}

// n transitions sampled (seed sample_seed) from RandomReplay(count, replay_seed).
ReplayBatch SampleOf(int count, uint64_t replay_seed, uint64_t sample_seed, int n) {
  return SampleBatch(RandomReplay(count, replay_seed), sample_seed, n);
}

double ActorObjective(PaDdpg& ddpg, const net::Network& actor, const ReplayBatch& b) {
  // -mean Q(s, enc(mu(s))) with this actor's parameters, from scratch.
  net::Workspace ws(actor, b.n);
  std::memcpy(ws.input(), b.states.data(), b.states.size() * sizeof(float));
  net::ForwardOutputs(actor, ws, b.n);
  std::vector<float> actions(static_cast<size_t>(kCriticActionSize) * b.n);
  const size_t stride = static_cast<size_t>(ws.output_size());
  for (int j = 0; j < b.n; ++j) {
    EncodeOutputs(ws.outputs() + j * stride, actor.spec().outputs(),
                  b.states.data() + j * kStateSize, ddpg.options().codec,
                  actions.data() + j * kCriticActionSize);
  }
  std::vector<float> inputs, q(b.n);
  ddpg.CriticInputs(b.states.data(), actions.data(), b.n, &inputs);
  CriticPass pass;
  ddpg.critic().Forward(inputs.data(), b.n, q.data(), &pass);
  double sum = 0.0;
  for (float v : q) sum += v;
  return -sum / b.n;
}

// Q(s, x) of a critic on one state (kStateSize features) and action input.
float QOf(const Critic& c, const float* state, const float* a) {
  std::vector<float> in(state, state + kStateSize);
  in.insert(in.end(), a, a + kCriticActionSize);
  float q = 0.0f;
  CriticPass pass;
  c.Forward(in.data(), 1, &q, &pass);
  return q;
}

// Q'_i(s'_j, x) of a target critic on one sample.
float TargetQ(const Critic& c, const ReplayBatch& b, int j, const float* a) {
  return QOf(c, b.next_states.data() + j * kStateSize, a);
}

// enc(mu(s)): the critic's action input for the actor's own action on one state.
std::vector<float> OwnAction(const PaDdpg& ddpg, const net::Network& actor, const float* state) {
  net::Workspace ws(actor, 1);
  std::memcpy(ws.input(), state, kStateSize * sizeof(float));
  net::ForwardOutputs(actor, ws, 1);
  std::vector<float> a(kCriticActionSize);
  EncodeOutputs(ws.outputs(), actor.spec().outputs(), state, ddpg.options().codec, a.data());
  return a;
}

TEST(PaDdpg, TargetsByHand) {
  net::Network actor = TinyActor(1);
  Result<PaDdpg> ddpg = PaDdpg::Create(actor, TinyOptions(), 32);
  ASSERT_OK(ddpg);
  ScaleCriticOutput(ddpg->mutable_critic(), 300.0f);
  const ReplayBatch b = SampleOf(40, 2, 3, 16);
  std::vector<float> y(16);
  ddpg->Targets(b, y.data());
  // Q'(s', mu'(s')) by hand: the target networks start as copies (the critic's before scaling).
  net::Workspace ws(ddpg->target_actor(), 16);
  std::memcpy(ws.input(), b.next_states.data(), b.next_states.size() * sizeof(float));
  net::ForwardOutputs(ddpg->target_actor(), ws, 16);
  int terminals = 0;
  for (int j = 0; j < 16; ++j) {
    float a[kCriticActionSize];
    EncodeOutputs(ws.outputs() + j * ws.output_size(), actor.spec().outputs(), nullptr,
                  ddpg->options().codec, a);
    const float q = TargetQ(ddpg->target_critic(), b, j, a);
    const float expected = b.terminals[j] ? b.rewards[j] : b.rewards[j] + 0.99f * q;
    EXPECT_NEAR(y[j], expected, 1e-6) << "sample " << j;
    terminals += b.terminals[j];
  }
  EXPECT_GT(terminals, 0);
  EXPECT_LT(terminals, 16);
  // The mixed target: mc_mix R + (1 - mc_mix) y.
  PaDdpgOptions mixed = TinyOptions();
  mixed.mc_mix = 0.5f;
  Result<PaDdpg> m = PaDdpg::Create(actor, mixed, 32);
  ASSERT_OK(m);
  std::vector<float> ym(16);
  m->Targets(b, ym.data());
  std::vector<float> y0(16);
  Result<PaDdpg> plain = PaDdpg::Create(actor, TinyOptions(), 32);
  plain->Targets(b, y0.data());
  for (int j = 0; j < 16; ++j) EXPECT_NEAR(ym[j], 0.5f * b.mc_returns[j] + 0.5f * y0[j], 1e-6);
}

TEST(PaDdpg, CriticStepLowersItsLoss) {
  net::Network actor = TinyActor(1);
  Result<PaDdpg> ddpg = PaDdpg::Create(actor, TinyOptions(), 64);
  ASSERT_OK(ddpg);
  const ReplayBatch b = SampleOf(64, 5, 6, 64);
  const double first = ddpg->UpdateCritic(b, /*monte_carlo=*/true).critic_loss;
  double last = first;
  for (int i = 0; i < 300; ++i) last = ddpg->UpdateCritic(b, true).critic_loss;
  EXPECT_LT(last, 0.5 * first);
  EXPECT_EQ(ddpg->critic_updates(), 301u);
  EXPECT_EQ(ddpg->actor_updates(), 0u);
}

// The Monte Carlo pretraining carries the target critics along, so the TD targets that follow
// bootstrap from the pretrained values (left behind at their initial weights, Q about 0, they
// undid the pretraining within a thousand updates); TD steps then move them by tau alone.
TEST(PaDdpg, PretrainingCarriesTheTargetCriticsAlong) {
  for (bool twin : {false, true}) {
    PaDdpgOptions o = TinyOptions();
    o.twin_critics = twin;
    Result<PaDdpg> ddpg = PaDdpg::Create(TinyActor(1), o, 32);
    ASSERT_OK(ddpg);
    const ReplayBatch b = SampleOf(64, 5, 6, 32);
    const std::vector<float> initial(
        ddpg->target_critic().parameters(),
        ddpg->target_critic().parameters() + ddpg->target_critic().num_parameters());
    for (int i = 0; i < 20; ++i) ddpg->UpdateCritic(b, /*monte_carlo=*/true);
    const auto same = [](const Critic& a, const Critic& c) {
      return std::memcmp(a.parameters(), c.parameters(), a.num_parameters() * sizeof(float)) == 0;
    };
    EXPECT_TRUE(same(ddpg->critic(), ddpg->target_critic())) << "twin " << twin;
    if (twin) EXPECT_TRUE(same(ddpg->critic2(), ddpg->target_critic2()));
    EXPECT_NE(std::memcmp(initial.data(), ddpg->target_critic().parameters(),
                          initial.size() * sizeof(float)),
              0);
    ddpg->Update(b);  // a TD step: the critic moves, its target by tau of the way
    EXPECT_FALSE(same(ddpg->critic(), ddpg->target_critic()));
  }
}

// The value check: Q of the played actions and of the actor's own against the Monte Carlo
// returns, by hand, over a batch larger than the object's batch capacity, NaN returns left out.
TEST(PaDdpg, TheValueCheckComparesQWithTheReturnsByHand) {
  net::Network actor = TinyActor(3);
  Result<PaDdpg> ddpg = PaDdpg::Create(actor, TinyOptions(), 8);
  ASSERT_OK(ddpg);
  ScaleCriticOutput(ddpg->mutable_critic(), 300.0f);
  ReplayBatch b = SampleOf(60, 21, 22, 20);
  b.mc_returns[7] = std::nanf("");
  const ValueCheck check = ddpg->CheckValues(b);
  double played = 0.0, policy = 0.0, returns = 0.0;
  for (int j = 0; j < b.n; ++j) {
    if (j == 7) continue;
    const float* s = b.states.data() + j * kStateSize;
    played += QOf(ddpg->critic(), s, b.actions.data() + j * kCriticActionSize);
    policy += QOf(ddpg->critic(), s, OwnAction(*ddpg, actor, s).data());
    returns += b.mc_returns[j];
  }
  EXPECT_EQ(check.n, 19);
  EXPECT_NEAR(check.q_played, played / 19, 1e-4 * (1 + std::fabs(played / 19)));
  EXPECT_NEAR(check.q_policy, policy / 19, 1e-4 * (1 + std::fabs(policy / 19)));
  EXPECT_NEAR(check.mc_return, returns / 19, 1e-6);
  EXPECT_NE(check.q_played, check.q_policy);
  EXPECT_DOUBLE_EQ(check.bias(), check.q_played - check.mc_return);
  EXPECT_EQ(ddpg->critic_updates(), 0u);  // a measurement, not a step
}

// Where the critic pushes the actor: the batch's mean dQ/dx at the actor's own action, by central
// differences on each of the ten action inputs; the same whatever the Q weight, and not
// measured without one.
TEST(PaDdpg, TheQPushIsTheMeanCriticGradientAtTheActorsAction) {
  net::Network actor = TinyActor(4);
  const ReplayBatch b = SampleOf(60, 23, 24, 16);
  std::vector<std::array<double, kCriticActionSize>> pushes;
  for (float w : {1.0f, 3.0f, 0.0f}) {
    PaDdpgOptions o = TinyOptions();
    o.q_weight = w;
    Result<PaDdpg> ddpg = PaDdpg::Create(actor, o, 16);
    ASSERT_OK(ddpg);
    ScaleCriticOutput(ddpg->mutable_critic(), 300.0f);
    std::vector<float> grads(actor.layout().total_floats());
    UpdateStats stats;
    ddpg->ActorGradient(b, 0.0, grads.data(), &stats);
    EXPECT_EQ(stats.q_push_measured, w != 0.0f);
    if (w == 0.0f) continue;
    pushes.push_back(stats.q_push);
    if (w != 1.0f) continue;
    for (int k = 0; k < kCriticActionSize; ++k) {
      double numeric = 0.0;
      for (int j = 0; j < b.n; ++j) {
        const float* s = b.states.data() + j * kStateSize;
        std::vector<float> a = OwnAction(*ddpg, actor, s);
        const float h = 1e-3f, x = a[k];
        a[k] = x + h;
        const float up = QOf(ddpg->critic(), s, a.data());
        a[k] = x - h;
        const float down = QOf(ddpg->critic(), s, a.data());
        numeric += (double{up} - down) / (2.0 * h);
      }
      numeric /= b.n;
      EXPECT_NEAR(stats.q_push[k], numeric, 2e-2 * std::fabs(numeric) + 2e-3) << "input " << k;
    }
  }
  ASSERT_EQ(pushes.size(), 2u);
  for (int k = 0; k < kCriticActionSize; ++k) {
    EXPECT_NEAR(pushes[0][k], pushes[1][k], 1e-5 * (1 + std::fabs(pushes[0][k]))) << k;
  }
}

// q_to_param narrows the Q term to some parameter slots: none of them is q_to_params off, bit for
// bit; and since the backward pass is linear in dQ/dx, the six slots' gradients (each over the
// weights' share) add up to the whole one.
TEST(PaDdpg, TheQTermReachesOnlyTheParameterSlotsAskedFor) {
  net::Network actor = TinyActor(51);
  const ReplayBatch b = SampleOf(60, 52, 53, 16);
  const auto gradient = [&](std::array<bool, net::kNumParams> slots, bool to_params,
                            bool to_weights) {
    PaDdpgOptions o = TinyOptions();
    o.q_to_param = slots;
    o.q_to_params = to_params;
    o.q_to_weights = to_weights;
    Result<PaDdpg> ddpg = PaDdpg::Create(actor, o, 16);
    EXPECT_OK(ddpg);
    ScaleCriticOutput(ddpg->mutable_critic(), 300.0f);
    std::vector<float> grads(actor.layout().total_floats(), 0.0f);
    UpdateStats stats;
    ddpg->ActorGradient(b, 0.0, grads.data(), &stats);
    return grads;
  };
  const std::array<bool, net::kNumParams> none{}, all = {true, true, true, true, true, true};
  EXPECT_EQ(gradient(none, true, true), gradient(all, false, true));
  const std::vector<float> weights_only = gradient(none, true, true);
  const std::vector<float> whole = gradient(all, true, true);
  std::vector<double> sum(weights_only.begin(), weights_only.end());
  for (int k = 0; k < net::kNumParams; ++k) {
    std::array<bool, net::kNumParams> one{};
    one[k] = true;
    const std::vector<float> g = gradient(one, true, true);
    EXPECT_NE(g, weights_only) << "slot " << k << " adds nothing";
    for (size_t i = 0; i < sum.size(); ++i) sum[i] += double{g[i]} - weights_only[i];
  }
  for (size_t i = 0; i < sum.size(); ++i) {
    EXPECT_NEAR(sum[i], whole[i], 1e-5 + 1e-4 * std::fabs(whole[i])) << i;
  }
  // With the weights off too, a slot's gradient alone.
  std::array<bool, net::kNumParams> kick{};
  kick[world::kKickPower] = true;
  EXPECT_NE(gradient(kick, true, false), std::vector<float>(whole.size(), 0.0f));
  EXPECT_EQ(gradient(none, true, false), std::vector<float>(whole.size(), 0.0f));
}

TEST(PaDdpg, ActorGradientMatchesFiniteDifferences) {
  for (int bins : {0, 4}) {
    net::Network actor = TinyActor(11, bins);
    Result<PaDdpg> ddpg = PaDdpg::Create(actor, TinyOptions(), 16);
    ASSERT_OK(ddpg);
    ScaleCriticOutput(ddpg->mutable_critic(), 300.0f);
    const ReplayBatch b = SampleOf(40, 12, 13, 8);
    std::vector<float> grads(actor.layout().total_floats(), 0.0f);
    UpdateStats stats;
    ddpg->ActorGradient(b, 0.0, grads.data(), &stats);
    EXPECT_NEAR(stats.actor_q, -ActorObjective(*ddpg, actor, b), 1e-5);
    SCOPED_TRACE(bins);
    int nonzero = 0;
    const int checked = ExpectGradientMatches(
        actor, grads, [&](const net::Network& n) { return ActorObjective(*ddpg, n, b); }, 1e-4,
        3e-2, &nonzero);
    EXPECT_GT(checked, 40);
    EXPECT_GT(nonzero, checked / 2);
  }
}

// The dual loss's gradient over the batch's samples `which` (their teacher labels), divided by
// `divisor`, through net::Backward: what the BC term should be.
std::vector<float> DualLossGradientOver(const net::Network& actor, const ReplayBatch& b,
                                        const std::vector<int>& which, int divisor) {
  const int m = static_cast<int>(which.size());
  net::Workspace ws(actor, m);
  std::vector<uint8_t> actions(m);
  std::vector<float> params(static_cast<size_t>(net::kNumParams) * m);
  for (int k = 0; k < m; ++k) {
    const int j = which[k];
    std::memcpy(ws.input() + k * kStateSize, b.states.data() + j * kStateSize,
                kStateSize * sizeof(float));
    actions[k] = b.teacher_actions[j];
    std::memcpy(params.data() + k * net::kNumParams, b.teacher_params.data() + j * net::kNumParams,
                net::kNumParams * sizeof(float));
  }
  net::Forward(actor, ws, m, net::Worker{});
  net::DualLossGradient(ws.outputs(), ws.output_layout(), actions.data(), params.data(), m, divisor,
                        net::LossOptions{}, ws.d_outputs());
  std::vector<float> expected(actor.layout().total_floats(), 0.0f);
  net::Backward(actor, ws, m, expected.data(), net::Worker{});
  return expected;
}

TEST(PaDdpg, BehaviourCloningTermIsTheDualLossGradient) {
  // With a critic that is constant in the action (its first layer's action columns zero), the
  // actor's gradient is lambda times the dual loss's over the labelled samples.
  net::Network actor = TinyActor(21);
  Result<PaDdpg> ddpg = PaDdpg::Create(actor, TinyOptions(), 16);
  ASSERT_OK(ddpg);
  Critic& c = ddpg->mutable_critic();
  const Critic::Layer& first = c.layers().front();
  for (int col = kStateSize; col < first.in; ++col) {
    for (int r = 0; r < first.out; ++r) {
      c.parameters()[first.weight_offset + static_cast<size_t>(col) * first.out + r] = 0.0f;
    }
  }
  const ReplayBatch b = SampleOf(40, 22, 23, 12);
  std::vector<float> grads(actor.layout().total_floats(), 0.0f);
  UpdateStats stats;
  ddpg->ActorGradient(b, 0.25, grads.data(), &stats);
  ASSERT_GT(stats.labelled, 0);
  ASSERT_LT(stats.labelled, 12);
  // The dual loss on the labelled samples alone, through net::Backward.
  std::vector<int> labelled;
  for (int j = 0; j < b.n; ++j) {
    if (b.teacher_actions[j] != kNoTeacherLabel) labelled.push_back(j);
  }
  const int m = static_cast<int>(labelled.size());
  const std::vector<float> expected = DualLossGradientOver(actor, b, labelled, m);
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(grads[i], 0.25f * expected[i], 1e-6 + 1e-4 * std::fabs(expected[i])) << i;
  }
  EXPECT_GT(stats.bc_loss, 0.0);
  EXPECT_EQ(stats.bc_weight, 0.25);
}

// Self-imitation by hand: with the Q and BC terms off, the actor's gradient is, over the samples
// whose return beats Q(s, enc(mu(s))), sil_weight min(A_j, clip) times the dual loss's gradient
// toward the action played (the argmax of its stored weights, its parameters denormalized),
// divided by the batch size; the others add nothing.
TEST(PaDdpg, SelfImitationIsTheDualLossTowardTheBetterThanExpectedPlays) {
  net::Network actor = TinyActor(41);
  PaDdpgOptions o = TinyOptions();
  o.q_weight = 0.0f;
  o.sil_weight = 0.5f;
  o.sil_clip = 1.0f;
  Result<PaDdpg> ddpg = PaDdpg::Create(actor, o, 16);
  ASSERT_OK(ddpg);
  ScaleCriticOutput(ddpg->mutable_critic(), 100.0f);
  const ReplayBatch b = SampleOf(60, 42, 43, 16);
  std::vector<float> grads(actor.layout().total_floats(), 0.0f);
  UpdateStats stats;
  ddpg->ActorGradient(b, 0.0, grads.data(), &stats);
  // The played actions as labels, and the advantages by hand.
  ReplayBatch played = b;
  std::vector<float> expected(grads.size(), 0.0f);
  int kept = 0, clipped = 0;
  for (int j = 0; j < b.n; ++j) {
    const float* x = b.actions.data() + j * kCriticActionSize;
    played.teacher_actions[j] = static_cast<uint8_t>(std::max_element(x, x + kActionWeights) - x);
    for (int k = 0; k < net::kNumParams; ++k) {
      played.teacher_params[j * net::kNumParams + k] =
          static_cast<float>(DenormalizeParam(k, x[kActionWeights + k]));
    }
    const float* s = b.states.data() + j * kStateSize;
    const double q = QOf(ddpg->critic(), s, OwnAction(*ddpg, actor, s).data());
    const double advantage = b.mc_returns[j] - q;
    if (!(advantage > 0.0)) continue;
    ++kept;
    clipped += advantage > 1.0;
    const std::vector<float> g = DualLossGradientOver(actor, played, {j}, b.n);
    for (size_t i = 0; i < g.size(); ++i) {
      expected[i] += static_cast<float>(0.5 * std::min(advantage, 1.0) * g[i]);
    }
  }
  ASSERT_GT(kept, 2);
  ASSERT_LT(kept, b.n);
  ASSERT_GT(clipped, 0);
  EXPECT_EQ(stats.sil_kept, kept);
  int nonzero = 0;
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(grads[i], expected[i], 1e-5 + 1e-3 * std::fabs(expected[i])) << i;
    nonzero += expected[i] != 0.0f;
  }
  EXPECT_GT(nonzero, static_cast<int>(expected.size()) / 2);
  // Off, nothing of it.
  PaDdpgOptions off = o;
  off.sil_weight = 0.0f;
  Result<PaDdpg> plain = PaDdpg::Create(actor, off, 16);
  ASSERT_OK(plain);
  ScaleCriticOutput(plain->mutable_critic(), 100.0f);
  std::vector<float> none(grads.size(), 0.0f);
  UpdateStats none_stats;
  plain->ActorGradient(b, 0.0, none.data(), &none_stats);
  EXPECT_EQ(none_stats.sil_kept, 0);
  for (float v : none) EXPECT_EQ(v, 0.0f);
}

TEST(PaDdpg, QFilterKeepsTheBcTermWhereTheTeacherWins) {
  // q_weight 0 isolates the BC term; the kept samples are those with Q(s, teacher) > Q(s, mu(s))
  // by hand, and the gradient is the dual loss's over them, divided by all labelled samples.
  net::Network actor = TinyActor(95);
  PaDdpgOptions o = TinyOptions();
  o.q_weight = 0.0f;
  o.q_filter = true;
  Result<PaDdpg> ddpg = PaDdpg::Create(actor, o, 32);
  ASSERT_OK(ddpg);
  ScaleCriticOutput(ddpg->mutable_critic(), 300.0f);
  ReplayBatch b = SampleOf(60, 96, 97, 32);
  Rng rng(98);  // teachers' parameters that differ by sample, so the critic prefers some
  for (float& p : b.teacher_params) p = static_cast<float>(rng.Uniform(-90.0, 90.0));
  std::vector<float> grads(actor.layout().total_floats(), 0.0f);
  UpdateStats stats;
  ddpg->ActorGradient(b, 0.25, grads.data(), &stats);
  net::Workspace all(actor, b.n);
  std::memcpy(all.input(), b.states.data(), b.states.size() * sizeof(float));
  net::ForwardOutputs(actor, all, b.n);
  auto q_of = [&](int j, const float* a) {
    std::vector<float> in(b.states.begin() + j * kStateSize,
                          b.states.begin() + (j + 1) * kStateSize);
    in.insert(in.end(), a, a + kCriticActionSize);
    float q = 0.0f;
    CriticPass pass;
    ddpg->critic().Forward(in.data(), 1, &q, &pass);
    return q;
  };
  std::vector<int> kept;
  int labelled = 0;
  for (int j = 0; j < b.n; ++j) {
    if (b.teacher_actions[j] == kNoTeacherLabel) continue;
    ++labelled;
    float mine[kCriticActionSize], teacher[kCriticActionSize] = {};
    EncodeOutputs(all.outputs() + j * all.output_size(), actor.spec().outputs(), nullptr, o.codec,
                  mine);
    teacher[b.teacher_actions[j]] = 1.0f;
    for (int k = 0; k < net::kNumParams; ++k) {
      teacher[kActionWeights + k] = NormalizeParam(k, b.teacher_params[j * net::kNumParams + k]);
    }
    if (q_of(j, teacher) > q_of(j, mine)) kept.push_back(j);
  }
  const int m = static_cast<int>(kept.size());
  ASSERT_GT(m, 0);
  ASSERT_LT(m, labelled);
  EXPECT_EQ(stats.bc_kept, m);
  const std::vector<float> expected = DualLossGradientOver(actor, b, kept, labelled);
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(grads[i], 0.25f * expected[i], 1e-6 + 1e-4 * std::fabs(expected[i])) << i;
  }
}

TEST(PaDdpg, TheQTermScalesWithItsWeight) {
  const ReplayBatch b = SampleOf(40, 24, 25, 12);
  auto gradient = [&](float q_weight) {
    PaDdpgOptions o = TinyOptions();
    o.q_weight = q_weight;
    Result<PaDdpg> ddpg = PaDdpg::Create(TinyActor(26), o, 16);
    EXPECT_OK(ddpg);
    ScaleCriticOutput(ddpg->mutable_critic(), 300.0f);
    std::vector<float> grads(ddpg->actor().layout().total_floats(), 0.0f);
    UpdateStats stats;
    ddpg->ActorGradient(b, 0.0, grads.data(), &stats);
    return grads;
  };
  const std::vector<float> one = gradient(1.0f), two = gradient(2.0f), none = gradient(0.0f);
  int nonzero = 0;
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_NEAR(two[i], 2.0f * one[i], 1e-6f + 1e-5f * std::fabs(one[i])) << i;
    EXPECT_EQ(none[i], 0.0f) << i;  // no BC term either: nothing moves the actor
    nonzero += one[i] != 0.0f;
  }
  EXPECT_GT(nonzero, 10);
}

TEST(PaDdpg, BehaviourCloningWeightFollowsItsSchedule) {
  PaDdpgOptions o = TinyOptions();
  o.bc_weight = LinearSchedule{1.0, 0.0, 4};
  Result<PaDdpg> ddpg = PaDdpg::Create(TinyActor(31), o, 16);
  ASSERT_OK(ddpg);
  Replay replay = RandomReplay(40, 32);
  Rng rng(33);
  ReplayBatch b;
  std::vector<double> weights;
  for (int i = 0; i < 6; ++i) {
    replay.Sample(16, rng, &b);
    weights.push_back(ddpg->Update(b).bc_weight);
  }
  EXPECT_EQ(weights, (std::vector<double>{1.0, 0.75, 0.5, 0.25, 0.0, 0.0}));
}

TEST(PaDdpg, UpdatesAreDeterministicUnderASeed) {
  auto run = [](uint64_t critic_seed, uint64_t sample_seed) {
    PaDdpgOptions o = TinyOptions();
    o.critic_seed = critic_seed;
    o.codec.invert_gradients = true;
    o.bc_weight = LinearSchedule{0.5, 0.0, 10};
    o.actor_adam.learning_rate = 1e-3f;
    Result<PaDdpg> ddpg = PaDdpg::Create(TinyActor(41), o, 32);
    EXPECT_OK(ddpg);
    Replay replay = RandomReplay(100, 42);
    Rng rng(sample_seed);
    ReplayBatch b;
    for (int i = 0; i < 20; ++i) {
      replay.Sample(32, rng, &b);
      ddpg->Update(b);
    }
    const net::Network& a = ddpg->actor();
    std::vector<float> out(a.parameters(), a.parameters() + a.layout().total_floats());
    const Critic& c = ddpg->target_critic();
    out.insert(out.end(), c.parameters(), c.parameters() + c.num_parameters());
    return out;
  };
  const std::vector<float> first = run(1, 2);
  EXPECT_EQ(first, run(1, 2));  // bit for bit
  EXPECT_NE(first, run(3, 2));
  EXPECT_NE(first, run(1, 4));
  // And the actor moved from the mimic.
  net::Network start = TinyActor(41);
  EXPECT_NE(
      std::vector<float>(first.begin(), first.begin() + start.layout().total_floats()),
      std::vector<float>(start.parameters(), start.parameters() + start.layout().total_floats()));
}

TEST(PaDdpg, ActorClimbsAFixedCritic) {
  // With the critic held (actor steps only), the batch's mean Q(s, enc(mu(s))) rises.
  PaDdpgOptions o = TinyOptions();
  o.actor_adam.learning_rate = 1e-2f;
  o.codec.invert_gradients = true;
  Result<PaDdpg> ddpg = PaDdpg::Create(TinyActor(51), o, 32);
  ASSERT_OK(ddpg);
  ScaleCriticOutput(ddpg->mutable_critic(), 300.0f);
  const ReplayBatch b = SampleOf(64, 52, 53, 32);
  const std::vector<float> critic(ddpg->critic().parameters(),
                                  ddpg->critic().parameters() + ddpg->critic().num_parameters());
  const double before = -ActorObjective(*ddpg, ddpg->actor(), b);
  for (int i = 0; i < 50; ++i) ddpg->UpdateActor(b);
  const double after = -ActorObjective(*ddpg, ddpg->actor(), b);
  EXPECT_GT(after, before + 1e-3);
  EXPECT_EQ(std::vector<float>(ddpg->critic().parameters(),
                               ddpg->critic().parameters() + ddpg->critic().num_parameters()),
            critic);
  EXPECT_EQ(ddpg->actor_updates(), 50u);
}

TEST(PaDdpg, NormalizedQTermIsDividedByMeanAbsoluteQ) {
  // TD3+BC's lambda = alpha / mean |Q|: the gradient is the plain one over mean |Q|.
  const ReplayBatch b = SampleOf(40, 61, 62, 12);
  auto gradient = [&](bool normalize, UpdateStats* stats) {
    PaDdpgOptions o = TinyOptions();
    o.normalize_q = normalize;
    o.q_weight = 2.5f;
    Result<PaDdpg> ddpg = PaDdpg::Create(TinyActor(63), o, 16);
    EXPECT_OK(ddpg);
    ScaleCriticOutput(ddpg->mutable_critic(), 300.0f);
    std::vector<float> grads(ddpg->actor().layout().total_floats(), 0.0f);
    ddpg->ActorGradient(b, 0.0, grads.data(), stats);
    return grads;
  };
  UpdateStats plain_stats, norm_stats;
  const std::vector<float> plain = gradient(false, &plain_stats);
  const std::vector<float> norm = gradient(true, &norm_stats);
  // mean |Q| by hand from the critic's values.
  PaDdpgOptions o = TinyOptions();
  Result<PaDdpg> ddpg = PaDdpg::Create(TinyActor(63), o, 16);
  ScaleCriticOutput(ddpg->mutable_critic(), 300.0f);
  net::Workspace ws(ddpg->actor(), b.n);
  std::memcpy(ws.input(), b.states.data(), b.states.size() * sizeof(float));
  net::ForwardOutputs(ddpg->actor(), ws, b.n);
  double abs_sum = 0.0;
  for (int j = 0; j < b.n; ++j) {
    float a[kCriticActionSize];
    EncodeOutputs(ws.outputs() + j * ws.output_size(), ddpg->actor().spec().outputs(), nullptr,
                  o.codec, a);
    std::vector<float> in(b.states.begin() + j * kStateSize,
                          b.states.begin() + (j + 1) * kStateSize);
    in.insert(in.end(), a, a + kCriticActionSize);
    float q = 0.0f;
    CriticPass pass;
    ddpg->critic().Forward(in.data(), 1, &q, &pass);
    abs_sum += std::fabs(q);
  }
  const double mean_abs = abs_sum / b.n;
  ASSERT_GT(mean_abs, 1e-3);
  EXPECT_NEAR(plain_stats.q_scale, 2.5, 1e-9);
  EXPECT_NEAR(norm_stats.q_scale, 2.5 / mean_abs, 1e-4 * (2.5 / mean_abs));
  int nonzero = 0;
  for (size_t i = 0; i < plain.size(); ++i) {
    EXPECT_NEAR(norm[i], plain[i] / mean_abs, 1e-6 + 1e-4 * std::fabs(plain[i] / mean_abs)) << i;
    nonzero += plain[i] != 0.0f;
  }
  EXPECT_GT(nonzero, 10);
}

TEST(PaDdpg, TheQTermThroughWeightsAndThroughParametersAddUp) {
  // The Q term's gradient through the action weights alone plus the one through the parameters
  // alone is the whole (the critic's input gradient split in two); each is nonzero.
  const ReplayBatch b = SampleOf(40, 91, 92, 12);
  auto gradient = [&](bool weights, bool params) {
    PaDdpgOptions o = TinyOptions();
    o.q_to_weights = weights;
    o.q_to_params = params;
    Result<PaDdpg> ddpg = PaDdpg::Create(TinyActor(93), o, 16);
    EXPECT_OK(ddpg);
    ScaleCriticOutput(ddpg->mutable_critic(), 300.0f);
    std::vector<float> grads(ddpg->actor().layout().total_floats(), 0.0f);
    UpdateStats stats;
    ddpg->ActorGradient(b, 0.0, grads.data(), &stats);
    return grads;
  };
  const std::vector<float> all = gradient(true, true), w = gradient(true, false),
                           p = gradient(false, true), none = gradient(false, false);
  int w_nonzero = 0, p_nonzero = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    EXPECT_NEAR(w[i] + p[i], all[i], 1e-6f + 1e-5f * std::fabs(all[i])) << i;
    EXPECT_EQ(none[i], 0.0f) << i;
    w_nonzero += w[i] != 0.0f;
    p_nonzero += p[i] != 0.0f;
  }
  EXPECT_GT(w_nonzero, 10);
  EXPECT_GT(p_nonzero, 10);
}

TEST(PaDdpg, ActorWaitsForItsStartAndStepsEveryDth) {
  PaDdpgOptions o = TinyOptions();
  o.actor_start = 3;
  o.actor_every = 2;
  o.actor_adam.learning_rate = 1e-3f;
  const net::Network start = TinyActor(71);
  Result<PaDdpg> ddpg = PaDdpg::Create(start, o, 16);
  ASSERT_OK(ddpg);
  Replay replay = RandomReplay(40, 72);
  Rng rng(73);
  ReplayBatch b;
  const size_t count = start.layout().total_floats();
  std::vector<bool> stepped;
  for (int i = 0; i < 10; ++i) {
    replay.Sample(16, rng, &b);
    stepped.push_back(ddpg->Update(b).actor_stepped);
    if (i == 2) {  // three calls: the actor has not moved, the critic has
      EXPECT_EQ(std::vector<float>(ddpg->actor().parameters(), ddpg->actor().parameters() + count),
                std::vector<float>(start.parameters(), start.parameters() + count));
    }
  }
  EXPECT_EQ(stepped,
            (std::vector<bool>{false, false, false, true, false, true, false, true, false, true}));
  EXPECT_EQ(ddpg->actor_updates(), 4u);
  EXPECT_EQ(ddpg->critic_updates(), 10u);
  o.actor_every = 0;
  EXPECT_FALSE(PaDdpg::Create(start, o, 16).ok());
}

TEST(PaDdpg, TwinTargetsTakeTheSmallerQAndSmoothingIsClipped) {
  net::Network actor = TinyActor(81);
  PaDdpgOptions o = TinyOptions();
  o.twin_critics = true;
  o.target_noise = 0.3f;
  o.target_noise_clip = 0.2f;
  o.noise_seed = 82;
  Result<PaDdpg> ddpg = PaDdpg::Create(actor, o, 32);
  ASSERT_OK(ddpg);
  const ReplayBatch b = SampleOf(40, 83, 84, 16);
  std::vector<float> y(16);
  ddpg->Targets(b, y.data());
  // By hand: the target action plus the same draws (sample by sample, parameter by parameter).
  net::Workspace ws(ddpg->target_actor(), 16);
  std::memcpy(ws.input(), b.next_states.data(), b.next_states.size() * sizeof(float));
  net::ForwardOutputs(ddpg->target_actor(), ws, 16);
  Rng noise(82);
  int first_smaller = 0, clipped = 0;
  for (int j = 0; j < 16; ++j) {
    float a[kCriticActionSize];
    EncodeOutputs(ws.outputs() + j * ws.output_size(), actor.spec().outputs(), nullptr, o.codec, a);
    for (int p = 0; p < net::kNumParams; ++p) {
      double e = 0.3 * StandardNormal(noise);
      if (std::fabs(e) > 0.2) ++clipped;
      e = std::max(-0.2, std::min(0.2, e));
      a[kActionWeights + p] =
          static_cast<float>(std::max(-1.0, std::min(1.0, double{a[kActionWeights + p]} + e)));
    }
    const float q1 = TargetQ(ddpg->target_critic(), b, j, a);
    const float q2 = TargetQ(ddpg->target_critic2(), b, j, a);
    first_smaller += q1 < q2;
    const float q = std::min(q1, q2);
    const float expected = b.terminals[j] ? b.rewards[j] : b.rewards[j] + 0.99f * q;
    EXPECT_NEAR(y[j], expected, 1e-6) << "sample " << j;
  }
  EXPECT_GT(clipped, 0);  // the clip acted
  // Here Q'_2 is the smaller on every sample: a target of Q'_1 alone, or of the larger, fails.
  EXPECT_LT(first_smaller, 16);
  // Both critics learn from the targets.
  const std::vector<float> c2(ddpg->critic2().parameters(),
                              ddpg->critic2().parameters() + ddpg->critic2().num_parameters());
  ddpg->UpdateCritic(b);
  EXPECT_NE(c2,
            std::vector<float>(ddpg->critic2().parameters(),
                               ddpg->critic2().parameters() + ddpg->critic2().num_parameters()));
  // A zero clip is no smoothing: the targets of the unsmoothed twin, bit for bit.
  o.target_noise_clip = 0.0f;
  Result<PaDdpg> zero = PaDdpg::Create(actor, o, 32);
  o.target_noise = 0.0f;
  Result<PaDdpg> off = PaDdpg::Create(actor, o, 32);
  std::vector<float> yz(16), yo(16);
  zero->Targets(b, yz.data());
  off->Targets(b, yo.data());
  EXPECT_EQ(yz, yo);
}

// A checkpoint: SaveState then RestoreState into a fresh object (created from another actor of
// the same architecture) continues bit for bit, with every stability option that keeps state on.
TEST(PaDdpg, RestoredStateContinuesBitForBit) {
  PaDdpgOptions o = TinyOptions();
  o.twin_critics = true;
  o.target_noise = 0.3f;
  o.actor_every = 2;
  o.actor_start = 1;
  o.normalize_q = true;
  o.bc_weight = LinearSchedule{1.0, 0.1, 6};
  o.critic_adam.clip_norm = 1.0f;
  Result<PaDdpg> a = PaDdpg::Create(TinyActor(1), o, 16);
  ASSERT_OK(a);
  for (int i = 0; i < 5; ++i) a->Update(SampleOf(40, 2, 10 + i, 16));
  const PaDdpgState saved = a->SaveState();
  Result<PaDdpg> b = PaDdpg::Create(TinyActor(99), o, 16);
  ASSERT_OK(b);
  ASSERT_OK(b->RestoreState(saved));
  EXPECT_EQ(b->actor_updates(), a->actor_updates());
  EXPECT_EQ(b->critic_updates(), a->critic_updates());
  for (int i = 0; i < 6; ++i) {
    const ReplayBatch batch = SampleOf(40, 2, 100 + i, 16);
    const UpdateStats sa = a->Update(batch);
    const UpdateStats sb = b->Update(batch);
    EXPECT_EQ(sa.critic_loss, sb.critic_loss) << "update " << i;
    EXPECT_EQ(sa.actor_q, sb.actor_q) << "update " << i;
    EXPECT_EQ(sa.bc_weight, sb.bc_weight) << "update " << i;
    EXPECT_EQ(sa.actor_stepped, sb.actor_stepped) << "update " << i;
  }
  const PaDdpgState ea = a->SaveState(), eb = b->SaveState();
  EXPECT_EQ(ea.actor, eb.actor);
  EXPECT_EQ(ea.target_actor, eb.target_actor);
  EXPECT_EQ(ea.critic, eb.critic);
  EXPECT_EQ(ea.target_critic, eb.target_critic);
  EXPECT_EQ(ea.critic2, eb.critic2);
  EXPECT_EQ(ea.target_critic2, eb.target_critic2);
  EXPECT_EQ(ea.actor_adam.m, eb.actor_adam.m);
  EXPECT_EQ(ea.critic_adam.v, eb.critic_adam.v);
  EXPECT_EQ(ea.critic2_adam.steps, eb.critic2_adam.steps);
  EXPECT_EQ(ea.noise_rng, eb.noise_rng);
  EXPECT_EQ(ea.update_calls, eb.update_calls);
  // And the saved state differs from the fresh one's: the test compares something.
  EXPECT_NE(saved.critic, eb.critic);
}

TEST(PaDdpg, RestoreRefusesAnotherArchitecture) {
  Result<PaDdpg> a = PaDdpg::Create(TinyActor(1), TinyOptions(), 16);
  ASSERT_OK(a);
  a->Update(SampleOf(40, 2, 3, 16));
  const PaDdpgState saved = a->SaveState();
  PaDdpgOptions wider = TinyOptions();
  wider.critic_hidden = {16, 8};
  Result<PaDdpg> b = PaDdpg::Create(TinyActor(1), wider, 16);
  ASSERT_OK(b);
  const PaDdpgState before = b->SaveState();
  const Status status = b->RestoreState(saved);
  EXPECT_EQ(status.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(status.message().find("the critic has"), std::string::npos) << status.message();
  EXPECT_EQ(b->SaveState().critic, before.critic);  // untouched

  PaDdpgState truncated = saved;
  truncated.actor_adam.v.pop_back();
  Result<PaDdpg> c = PaDdpg::Create(TinyActor(1), TinyOptions(), 16);
  ASSERT_OK(c);
  const Status s2 = c->RestoreState(truncated);
  EXPECT_EQ(s2.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(s2.message().find("actor's Adam second moments"), std::string::npos) << s2.message();

  PaDdpgState zero_rng = saved;
  zero_rng.noise_rng = {0, 0, 0, 0};
  EXPECT_EQ(c->RestoreState(zero_rng).code(), Status::Code::kInvalidArgument);
  EXPECT_OK(c->RestoreState(saved));
}

}  // namespace
}  // namespace mimic::improve
