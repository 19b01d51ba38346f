#include "common/improve/critic.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/core/rng.h"
#include "common/improve/adam.h"
#include "tests/testing/status.h"

namespace mimic::improve {
namespace {

Critic MakeCritic(int state_size, std::vector<int> hidden, uint64_t seed) {
  CriticSpec spec;
  spec.state_size = state_size;
  spec.hidden_sizes = std::move(hidden);
  spec.leaky_slope = 0.1f;
  Result<Critic> c = Critic::Create(spec);
  EXPECT_OK(c);
  Rng rng(seed);
  c->InitUniform(rng);
  // A larger output layer than DDPG's 3e-3, so the differences below are well above rounding.
  const Critic::Layer& last = c->layers().back();
  for (int i = 0; i < last.in; ++i) c->parameters()[last.weight_offset + i] *= 300.0f;
  return std::move(*c);
}

std::vector<float> RandomInputs(const Critic& c, int n, uint64_t seed) {
  Rng rng(seed);
  std::vector<float> x(static_cast<size_t>(c.spec().input_size()) * n);
  for (float& v : x) v = static_cast<float>(rng.Uniform(-1.0, 1.0));
  return x;
}

// L = sum_j c_j q_j in double.
double Objective(const Critic& critic, const std::vector<float>& x, int n,
                 const std::vector<float>& weights) {
  std::vector<float> q(n);
  CriticPass pass;
  critic.Forward(x.data(), n, q.data(), &pass);
  double l = 0.0;
  for (int j = 0; j < n; ++j) l += double{weights[j]} * q[j];
  return l;
}

TEST(Critic, RefusesBadSpecs) {
  CriticSpec spec;
  spec.state_size = 0;
  EXPECT_FALSE(Critic::Create(spec).ok());
  spec.state_size = 4;
  spec.hidden_sizes = {8, 0};
  EXPECT_FALSE(Critic::Create(spec).ok());
  spec.hidden_sizes = {8};
  spec.leaky_slope = 1.5f;
  EXPECT_FALSE(Critic::Create(spec).ok());
}

TEST(Critic, LinearCriticByHand) {
  // No hidden layer: Q = w . x + b, so dQ/dw = x, dQ/db = 1, dQ/dx = w.
  Critic c = MakeCritic(2, {}, 1);
  ASSERT_EQ(c.num_parameters(), 13u);  // 12 weights, 1 bias
  for (size_t i = 0; i < 12; ++i) c.parameters()[i] = 0.5f * static_cast<float>(i) - 2.0f;
  c.parameters()[12] = 0.25f;
  std::vector<float> x(12);
  for (int i = 0; i < 12; ++i) x[i] = 1.0f / static_cast<float>(i + 1);
  float q = 0.0f;
  CriticPass pass;
  c.Forward(x.data(), 1, &q, &pass);
  double expected = 0.25;
  for (int i = 0; i < 12; ++i) expected += (0.5 * i - 2.0) * (1.0 / (i + 1));
  EXPECT_NEAR(q, expected, 1e-5);
  const float dq = 2.0f;
  std::vector<float> grads(c.num_parameters()), dx(12);
  c.Backward(pass, &dq, grads.data(), dx.data());
  for (int i = 0; i < 12; ++i) {
    EXPECT_FLOAT_EQ(grads[i], 2.0f * x[i]);
    EXPECT_FLOAT_EQ(dx[i], 2.0f * c.parameters()[i]);
  }
  EXPECT_FLOAT_EQ(grads[12], 2.0f);
}

TEST(Critic, OneHiddenUnitByHand) {
  // state 1 + 10 action inputs, one hidden unit: Q = v leaky(w . x + b) + c.
  Critic c = MakeCritic(1, {1}, 2);
  std::fill(c.parameters(), c.parameters() + c.num_parameters(), 0.0f);
  const Critic::Layer& h = c.layers()[0];
  const Critic::Layer& o = c.layers()[1];
  c.parameters()[h.weight_offset + 0] = 1.0f;   // on the state
  c.parameters()[h.weight_offset + 1] = -2.0f;  // on the first action weight
  c.parameters()[h.bias_offset] = 0.5f;
  c.parameters()[o.weight_offset] = 3.0f;
  c.parameters()[o.bias_offset] = -1.0f;
  std::vector<float> x(11, 0.0f);
  // Positive pre-activation: z = 1 * 2 - 2 * 0.25 + 0.5 = 2, Q = 3 * 2 - 1 = 5.
  x[0] = 2.0f;
  x[1] = 0.25f;
  float q = 0.0f;
  CriticPass pass;
  c.Forward(x.data(), 1, &q, &pass);
  EXPECT_FLOAT_EQ(q, 5.0f);
  const float one = 1.0f;
  std::vector<float> grads(c.num_parameters()), dx(11);
  c.Backward(pass, &one, grads.data(), dx.data());
  EXPECT_FLOAT_EQ(grads[o.weight_offset], 2.0f);  // dQ/dv = h
  EXPECT_FLOAT_EQ(grads[o.bias_offset], 1.0f);
  EXPECT_FLOAT_EQ(grads[h.weight_offset], 3.0f * 2.0f);  // v x_0
  EXPECT_FLOAT_EQ(dx[1], 3.0f * -2.0f);                  // v w_1
  // Negative pre-activation: z = -2 + 0.5 = -1.5, h = 0.1 * -1.5, the slope scales the gradient.
  x[0] = -2.0f;
  x[1] = 0.0f;
  c.Forward(x.data(), 1, &q, &pass);
  EXPECT_FLOAT_EQ(q, 3.0f * -0.15f - 1.0f);
  c.Backward(pass, &one, grads.data(), dx.data());
  EXPECT_FLOAT_EQ(dx[0], 3.0f * 0.1f * 1.0f);
  EXPECT_FLOAT_EQ(grads[h.bias_offset], 3.0f * 0.1f);
}

TEST(Critic, GradientsMatchFiniteDifferences) {
  Critic c = MakeCritic(5, {7, 6}, 3);
  const int n = 4;
  std::vector<float> x = RandomInputs(c, n, 4);
  std::vector<float> weights = {0.5f, -1.0f, 2.0f, 0.25f};
  std::vector<float> q(n);
  CriticPass pass;
  c.Forward(x.data(), n, q.data(), &pass);
  std::vector<float> grads(c.num_parameters()), dx(x.size());
  c.Backward(pass, weights.data(), grads.data(), dx.data());
  const double h = 1e-2;
  int checked = 0;
  for (size_t i = 0; i < c.num_parameters(); i += 3) {
    const float keep = c.parameters()[i];
    c.parameters()[i] = static_cast<float>(keep + h);
    const double up = Objective(c, x, n, weights);
    c.parameters()[i] = static_cast<float>(keep - h);
    const double down = Objective(c, x, n, weights);
    c.parameters()[i] = keep;
    const double numeric = (up - down) / (2 * h);
    EXPECT_NEAR(grads[i], numeric, 2e-3 + 2e-2 * std::fabs(numeric)) << "parameter " << i;
    ++checked;
  }
  for (size_t i = 0; i < x.size(); ++i) {
    std::vector<float> xp = x, xm = x;
    xp[i] += static_cast<float>(h);
    xm[i] -= static_cast<float>(h);
    const double numeric = (Objective(c, xp, n, weights) - Objective(c, xm, n, weights)) / (2 * h);
    EXPECT_NEAR(dx[i], numeric, 2e-3 + 2e-2 * std::fabs(numeric)) << "input " << i;
  }
  EXPECT_GT(checked, 20);
}

TEST(Critic, BackwardWithoutInputGradientGivesTheSameWeightGradients) {
  Critic c = MakeCritic(3, {5}, 5);
  std::vector<float> x = RandomInputs(c, 3, 6);
  std::vector<float> q(3), dq = {1.0f, 2.0f, -1.0f};
  CriticPass pass;
  c.Forward(x.data(), 3, q.data(), &pass);
  std::vector<float> a(c.num_parameters()), b(c.num_parameters()), dx(x.size());
  c.Backward(pass, dq.data(), a.data(), dx.data());
  c.Backward(pass, dq.data(), b.data(), nullptr);
  EXPECT_EQ(a, b);
}

TEST(Critic, SquaredErrorGradientByHand) {
  const float q[2] = {1.0f, 2.0f};
  const float y[2] = {0.0f, 4.0f};
  float dq[2];
  const RegressionLoss r = SquaredErrorGradient(q, y, 2, dq);
  EXPECT_DOUBLE_EQ(r.loss, (0.5 * 1 + 0.5 * 4) / 2);
  EXPECT_DOUBLE_EQ(r.mean_q, 1.5);
  EXPECT_DOUBLE_EQ(r.mean_target, 2.0);
  EXPECT_EQ(dq[0], 0.5f);
  EXPECT_EQ(dq[1], -1.0f);
}

TEST(Critic, SoftUpdateByHand) {
  std::vector<float> source = {1.0f, 2.0f, -4.0f};
  std::vector<float> target = {0.0f, 2.0f, 4.0f};
  SoftUpdate(source.data(), target.data(), 3, 0.25f);
  EXPECT_FLOAT_EQ(target[0], 0.25f);
  EXPECT_FLOAT_EQ(target[1], 2.0f);
  EXPECT_FLOAT_EQ(target[2], -1.0f + 3.0f);
  SoftUpdate(source.data(), target.data(), 3, 1.0f);
  EXPECT_EQ(target, source);
}

TEST(Critic, ResultsDoNotDependOnWhereItsBuffersLie) {
  // The same critic copied into buffers at every float offset modulo 16 (64 bytes), each with its
  // own pass and gradient buffer at that offset: Q, the parameters' and the inputs' gradients
  // are the same bits (the demo gave other results when its path's length moved the heap).
  const Critic base = MakeCritic(58, {64, 32}, 5);
  const std::vector<float> inputs = RandomInputs(base, 32, 6);
  std::vector<float> dq(32);
  for (int j = 0; j < 32; ++j) dq[j] = 0.01f * static_cast<float>(j % 7) - 0.02f;
  std::vector<float> q0, g0, d0;
  for (int shift = 0; shift < 16; ++shift) {
    std::vector<std::vector<float>> pad(1, std::vector<float>(static_cast<size_t>(shift) + 1));
    Critic c = base;  // a fresh parameter buffer after the pad
    std::vector<float> in(inputs.size() + 16), grads(c.num_parameters() + 16);
    std::vector<float> d_in(inputs.size() + 16);
    std::copy(inputs.begin(), inputs.end(), in.begin() + shift);
    CriticPass pass;
    std::vector<float> q(32);
    c.Forward(in.data() + shift, 32, q.data(), &pass);
    c.Backward(pass, dq.data(), grads.data() + shift, d_in.data() + shift);
    std::vector<float> g(grads.begin() + shift, grads.begin() + shift + c.num_parameters());
    std::vector<float> d(d_in.begin() + shift, d_in.begin() + shift + inputs.size());
    if (shift == 0) {
      q0 = q, g0 = g, d0 = d;
      continue;
    }
    EXPECT_EQ(q, q0) << "shift " << shift;
    EXPECT_EQ(g, g0) << "shift " << shift;
    EXPECT_EQ(d, d0) << "shift " << shift;
  }
}

TEST(Adam, FirstStepsByHand) {
  // After the first step m / c1 = g and v / c2 = g^2: each weight moves lr g / (|g| + eps).
  Adam adam(3, AdamOptions{0.1f, 0.9f, 0.999f, 1e-8f});
  std::vector<float> w = {1.0f, 1.0f, 1.0f};
  std::vector<float> g = {2.0f, -0.5f, 0.0f};
  adam.Step(w.data(), g.data());
  EXPECT_NEAR(w[0], 0.9f, 1e-6);
  EXPECT_NEAR(w[1], 1.1f, 1e-6);
  EXPECT_FLOAT_EQ(w[2], 1.0f);
  // Second step with g2: m = 0.9 0.1 g1 + 0.1 g2, c1 = 1 - 0.81; v likewise.
  std::vector<float> g2 = {1.0f, -0.5f, 0.0f};
  adam.Step(w.data(), g2.data());
  const double m = (0.9 * 0.1 * 2.0 + 0.1 * 1.0) / (1 - 0.81);
  const double v = (0.999 * 0.001 * 4.0 + 0.001 * 1.0) / (1 - 0.999 * 0.999);
  EXPECT_NEAR(w[0], 0.9 - 0.1 * m / std::sqrt(v), 1e-5);
  EXPECT_NEAR(w[1], 1.2f, 1e-5);
  EXPECT_EQ(adam.steps(), 2u);
}

TEST(Adam, ClipsTheWholeGradientsNorm) {
  // clip_norm 1: g1 = (3, 4) has norm 5 and is scaled to (0.6, 0.8); g2 = (0.3, 0.4), norm 0.5,
  // is left alone. Adam's first step does not see the scale, its second does.
  AdamOptions o{0.1f, 0.95f, 0.999f, 1e-8f};
  o.clip_norm = 1.0f;
  Adam adam(2, o);
  std::vector<float> w = {0.0f, 0.0f};
  const std::vector<float> g1 = {3.0f, 4.0f}, g2 = {0.3f, 0.4f};
  adam.Step(w.data(), g1.data());
  EXPECT_NEAR(adam.last_norm(), 5.0, 1e-6);
  EXPECT_NEAR(w[0], -0.1f, 1e-6);
  adam.Step(w.data(), g2.data());
  EXPECT_NEAR(adam.last_norm(), 0.5, 1e-6);
  const double c1 = 1 - 0.95 * 0.95, c2 = 1 - 0.999 * 0.999;
  for (int i = 0; i < 2; ++i) {
    const double a = i == 0 ? 0.6 : 0.8, b = i == 0 ? 0.3 : 0.4;
    const double m = (0.95 * 0.05 * a + 0.05 * b) / c1;
    const double v = (0.999 * 0.001 * a * a + 0.001 * b * b) / c2;
    EXPECT_NEAR(w[i], -0.1 - 0.1 * m / std::sqrt(v), 1e-5) << i;
  }
  // Without clipping the second step differs (g1 unscaled), and clip_norm 0 is no clipping.
  Adam plain(2, AdamOptions{0.1f, 0.95f, 0.999f, 1e-8f});
  std::vector<float> p = {0.0f, 0.0f};
  plain.Step(p.data(), g1.data());
  plain.Step(p.data(), g2.data());
  EXPECT_GT(std::fabs(p[0] - w[0]), 1e-3);
  AdamOptions huge = o;
  huge.clip_norm = 100.0f;
  Adam loose(2, huge);
  std::vector<float> q = {0.0f, 0.0f};
  loose.Step(q.data(), g1.data());
  loose.Step(q.data(), g2.data());
  EXPECT_EQ(q, p);  // below the clip: bit for bit the unclipped step
}

}  // namespace
}  // namespace mimic::improve
