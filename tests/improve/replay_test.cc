#include "common/improve/replay.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "common/core/rng.h"

namespace mimic::improve {
namespace {

// A transition whose every value says which insert it was.
void InsertNumbered(Replay& replay, int i, bool terminal = false) {
  std::vector<float> s(replay.state_size(), static_cast<float>(i));
  std::vector<float> s2(replay.state_size(), static_cast<float>(i) + 0.5f);
  Transition t;
  t.state = s.data();
  t.next_state = s2.data();
  for (int k = 0; k < kCriticActionSize; ++k) t.action[k] = static_cast<float>(i) + k * 0.01f;
  t.reward = static_cast<float>(-i);
  t.terminal = terminal;
  t.mc_return = static_cast<float>(2 * i);
  t.teacher_action = static_cast<uint8_t>(i % 4);
  for (int k = 0; k < net::kNumParams; ++k) t.teacher_params[k] = static_cast<float>(i * 10 + k);
  t.policy_version = static_cast<uint64_t>(i);
  replay.Insert(t);
}

TEST(Replay, StatesItsMemory) {
  EXPECT_EQ(Replay::TransitionFloats(58), 134u);
  EXPECT_EQ(Replay::BytesFor(58, 1), 546u);
  EXPECT_EQ(Replay::BytesFor(58, Replay::kDefaultCapacity), 109'200'000u);
}

// The latest transitions, oldest first, across the ring's wrap, not counted as samples.
TEST(Replay, LatestGivesTheNewestInInsertOrder) {
  Replay replay(3, 5);
  for (int i = 0; i < 7; ++i) InsertNumbered(replay, i);  // slots hold 5 6 2 3 4
  ReplayBatch b;
  replay.Latest(4, &b);
  ASSERT_EQ(b.n, 4);
  for (int j = 0; j < 4; ++j) {
    const int i = 3 + j;
    EXPECT_EQ(b.states[j * 3], static_cast<float>(i));
    EXPECT_EQ(b.next_states[j * 3 + 2], static_cast<float>(i) + 0.5f);
    EXPECT_EQ(b.mc_returns[j], static_cast<float>(2 * i));
    EXPECT_EQ(b.policy_versions[j], static_cast<uint64_t>(i));
    EXPECT_EQ(b.teacher_params[j * net::kNumParams + 1], static_cast<float>(i * 10 + 1));
  }
  replay.Latest(5, &b);
  EXPECT_EQ(b.states[0], 2.0f);
  EXPECT_EQ(b.states[4 * 3], 6.0f);
  EXPECT_EQ(replay.sampled(), 0u);
}

TEST(Replay, HoldsTheLastCapacityTransitions) {
  Replay replay(3, 5);
  for (int i = 0; i < 12; ++i) InsertNumbered(replay, i, i == 11);
  EXPECT_EQ(replay.size(), 5u);
  EXPECT_EQ(replay.capacity(), 5u);
  EXPECT_EQ(replay.inserted(), 12u);
  Rng rng(1);
  ReplayBatch b;
  replay.Sample(400, rng, &b);
  std::set<int> seen;
  for (int j = 0; j < b.n; ++j) {
    const int i = static_cast<int>(b.states[j * 3]);
    seen.insert(i);
    // Every field of a sample comes from the same transition.
    EXPECT_EQ(b.states[j * 3 + 2], static_cast<float>(i));
    EXPECT_EQ(b.next_states[j * 3 + 1], static_cast<float>(i) + 0.5f);
    EXPECT_EQ(b.actions[j * kCriticActionSize + 3], static_cast<float>(i) + 0.03f);
    EXPECT_EQ(b.rewards[j], static_cast<float>(-i));
    EXPECT_EQ(b.mc_returns[j], static_cast<float>(2 * i));
    EXPECT_EQ(b.teacher_actions[j], i % 4);
    EXPECT_EQ(b.teacher_params[j * net::kNumParams + 5], static_cast<float>(i * 10 + 5));
    EXPECT_EQ(b.policy_versions[j], static_cast<uint64_t>(i));
    EXPECT_EQ(b.terminals[j], i == 11 ? 1 : 0);
  }
  EXPECT_EQ(seen, (std::set<int>{7, 8, 9, 10, 11}));  // the oldest seven overwritten
}

TEST(Replay, SamplesUniformlyFromASeededGenerator) {
  Replay replay(1, 10);
  for (int i = 0; i < 10; ++i) InsertNumbered(replay, i);
  Rng rng(7);
  ReplayBatch b;
  std::vector<int> count(10, 0);
  const int draws = 100'000;
  for (int k = 0; k < draws / 1000; ++k) {
    replay.Sample(1000, rng, &b);
    for (int j = 0; j < b.n; ++j) ++count[static_cast<int>(b.states[j])];
  }
  // Chi-square with 9 degrees of freedom: 27.9 is its 0.999 quantile.
  double chi2 = 0.0;
  for (int c : count) chi2 += (c - draws / 10.0) * (c - draws / 10.0) / (draws / 10.0);
  EXPECT_LT(chi2, 27.9);
  // Same seed, same indices; another seed, others.
  Rng a(11), a2(11), c(12);
  ReplayBatch ba, ba2, bc;
  replay.Sample(64, a, &ba);
  replay.Sample(64, a2, &ba2);
  replay.Sample(64, c, &bc);
  EXPECT_EQ(ba.indices, ba2.indices);
  EXPECT_NE(ba.indices, bc.indices);
}

TEST(Replay, CountsSamplesPerInsertAndLimitsThem) {
  Replay replay(1, 100);
  EXPECT_EQ(replay.samples_per_insert(), 0.0);
  EXPECT_FALSE(replay.CanSample(1, 8.0));  // empty
  for (int i = 0; i < 4; ++i) InsertNumbered(replay, i);
  Rng rng(1);
  ReplayBatch b;
  EXPECT_TRUE(replay.CanSample(32, 8.0));
  EXPECT_FALSE(replay.CanSample(33, 8.0));
  replay.Sample(32, rng, &b);
  EXPECT_EQ(replay.sampled(), 32u);
  EXPECT_DOUBLE_EQ(replay.samples_per_insert(), 8.0);
  EXPECT_FALSE(replay.CanSample(1, 8.0));
  InsertNumbered(replay, 4);
  EXPECT_TRUE(replay.CanSample(8, 8.0));
  EXPECT_DOUBLE_EQ(replay.samples_per_insert(), 32.0 / 5.0);
  // Peek draws as Sample does (the same indices from the same generator) and counts nothing.
  Rng a(9), c(9);
  ReplayBatch peeked, sampled;
  replay.Peek(20, a, &peeked);
  EXPECT_EQ(replay.sampled(), 32u);
  replay.Sample(20, c, &sampled);
  EXPECT_EQ(peeked.indices, sampled.indices);
  EXPECT_EQ(peeked.states, sampled.states);
  EXPECT_EQ(replay.sampled(), 52u);
}

TEST(Replay, PolicyLagOfABatch) {
  Replay replay(1, 10);
  for (int i = 0; i < 10; ++i) InsertNumbered(replay, i);  // versions 0..9
  Rng rng(3);
  ReplayBatch b;
  replay.Sample(50, rng, &b);
  const PolicyLag lag = LagOf(b, 12);
  double sum = 0.0;
  uint64_t most = 0;
  for (uint64_t v : b.policy_versions) {
    sum += static_cast<double>(12 - v);
    most = std::max<uint64_t>(most, 12 - v);
  }
  EXPECT_DOUBLE_EQ(lag.mean, sum / 50);
  EXPECT_EQ(lag.max, most);
  EXPECT_GE(lag.max, 3u);
  EXPECT_LE(lag.max, 12u);
  // A version older than the batch's (a restarted learner) is no lag, not a wrap-around.
  EXPECT_EQ(LagOf(b, 0).max, 0u);
}

TEST(Replay, MonteCarloReturnsByHand) {
  const float rewards[] = {1.0f, 0.0f, -1.0f, 5.0f};
  float returns[4];
  MonteCarloReturns(rewards, 4, 0.5f, returns);
  EXPECT_FLOAT_EQ(returns[3], 5.0f);
  EXPECT_FLOAT_EQ(returns[2], -1.0f + 2.5f);
  EXPECT_FLOAT_EQ(returns[1], 0.75f);
  EXPECT_FLOAT_EQ(returns[0], 1.0f + 0.375f);
}

}  // namespace
}  // namespace mimic::improve
