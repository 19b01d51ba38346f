#include "learner/improve_checkpoint.h"

#include <gtest/gtest.h>

#include <string>

#include "common/core/rng.h"
#include "common/improve/replay.h"
#include "common/net/network.h"
#include "tests/testing/files.h"
#include "tests/testing/status.h"

namespace mimic::learner {
namespace {

constexpr int kStateSize = 6;

net::Network Actor(uint64_t seed) {
  Result<net::Network> net = net::Network::Create(net::NetworkSpec::Unified(kStateSize, {8}));
  EXPECT_OK(net);
  Rng rng(seed);
  net->InitGaussian(0.3f, rng);
  return std::move(*net);
}

improve::PaDdpgOptions Options() {
  improve::PaDdpgOptions o;
  o.critic_hidden = {12, 8};
  o.twin_critics = true;
  o.target_noise = 0.2f;
  o.bc_weight = improve::LinearSchedule{1.0, 0.0, 10};
  return o;
}

improve::ReplayBatch Batch(uint64_t seed) {
  improve::Replay replay(kStateSize, 64);
  Rng rng(seed);
  std::vector<float> s(kStateSize), s2(kStateSize);
  for (int i = 0; i < 30; ++i) {
    for (float& v : s) v = static_cast<float>(rng.Uniform(-1, 1));
    for (float& v : s2) v = static_cast<float>(rng.Uniform(-1, 1));
    improve::Transition t;
    t.state = s.data();
    t.next_state = s2.data();
    for (float& v : t.action) v = static_cast<float>(rng.Uniform(-1, 1));
    t.reward = static_cast<float>(rng.Uniform(-1, 1));
    t.terminal = i % 7 == 6;
    t.mc_return = static_cast<float>(rng.Uniform(-2, 2));
    t.teacher_action = static_cast<uint8_t>(i % 2 == 0 ? improve::kNoTeacherLabel : i % 4);
    replay.Insert(t);
  }
  improve::ReplayBatch b;
  replay.Sample(16, rng, &b);
  return b;
}

struct Fixture {
  test::TempDir dir;
  StateFolder folder = std::move(*StateFolder::Create(dir.path(), /*fsync=*/false));
  improve::PaDdpg ddpg = std::move(*improve::PaDdpg::Create(Actor(1), Options(), 16));
  ImproveLearnerState learner{{1, 2, 3, 4}, 5, 6, true, 70, 80};

  Fixture() {
    for (int i = 0; i < 4; ++i) ddpg.Update(Batch(10 + i));
    EXPECT_OK(WriteImproveCheckpoint(folder, MakeImproveCheckpoint(ddpg, learner)));
  }
};

TEST(ImproveCheckpoint, FileRoundTripContinuesBitForBit) {
  Fixture f;
  auto read = ReadImproveCheckpoint(f.folder);
  ASSERT_OK(read);
  ASSERT_TRUE(read->has_value());
  Result<improve::PaDdpg> fresh = improve::PaDdpg::Create(Actor(2), Options(), 16);
  ASSERT_OK(fresh);
  ImproveLearnerState got;
  ASSERT_OK(RestoreImproveCheckpoint(**read, &*fresh, &got));
  EXPECT_EQ(got.sample_rng, f.learner.sample_rng);
  EXPECT_EQ(got.updates, 5u);
  EXPECT_EQ(got.snapshot_version, 6u);
  EXPECT_TRUE(got.pretrained);
  EXPECT_EQ(got.rate_base, 70u);
  EXPECT_EQ(got.rate_sampled, 80u);
  for (int i = 0; i < 5; ++i) {
    const improve::ReplayBatch b = Batch(100 + i);
    EXPECT_EQ(f.ddpg.Update(b).critic_loss, fresh->Update(b).critic_loss) << i;
  }
  const improve::PaDdpgState a = f.ddpg.SaveState(), b = fresh->SaveState();
  EXPECT_EQ(a.actor, b.actor);
  EXPECT_EQ(a.critic, b.critic);
  EXPECT_EQ(a.target_critic2, b.target_critic2);
  EXPECT_EQ(a.critic_adam.m, b.critic_adam.m);
  EXPECT_EQ(a.noise_rng, b.noise_rng);
}

TEST(ImproveCheckpoint, NoFileIsNullopt) {
  test::TempDir dir;
  Result<StateFolder> folder = StateFolder::Create(dir.path(), false);
  ASSERT_OK(folder);
  auto read = ReadImproveCheckpoint(*folder);
  ASSERT_OK(read);
  EXPECT_FALSE(read->has_value());
}

TEST(ImproveCheckpoint, DamagedFileIsCorruption) {
  Fixture f;
  const std::string path = ImproveCheckpointPath(f.folder);
  const std::string good = test::ReadAll(path);
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x10;
  test::WriteAll(path, flipped);
  auto read = ReadImproveCheckpoint(f.folder);
  EXPECT_EQ(read.status().code(), Status::Code::kCorruption);
  EXPECT_NE(read.status().message().find("improve_checkpoint.pb"), std::string::npos);
  test::WriteAll(path, good.substr(0, good.size() - 9));
  EXPECT_EQ(ReadImproveCheckpoint(f.folder).status().code(), Status::Code::kCorruption);
  test::WriteAll(path, "");
  EXPECT_EQ(ReadImproveCheckpoint(f.folder).status().code(), Status::Code::kCorruption);
}

TEST(ImproveCheckpoint, MismatchIsInvalidArgumentAndChangesNothing) {
  Fixture f;
  const proto::ImproveCheckpoint c = MakeImproveCheckpoint(f.ddpg, f.learner);
  improve::PaDdpgOptions wider = Options();
  wider.critic_hidden = {16, 8};
  Result<improve::PaDdpg> other = improve::PaDdpg::Create(Actor(2), wider, 16);
  ASSERT_OK(other);
  const improve::PaDdpgState before = other->SaveState();
  ImproveLearnerState got;
  Status s = RestoreImproveCheckpoint(c, &*other, &got);
  EXPECT_EQ(s.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(s.message().find("critic hidden layers [12,8]"), std::string::npos) << s.message();
  EXPECT_EQ(other->SaveState().critic, before.critic);

  Result<improve::PaDdpg> same = improve::PaDdpg::Create(Actor(2), Options(), 16);
  ASSERT_OK(same);
  proto::ImproveCheckpoint bad = c;
  bad.set_schema_version(9);
  EXPECT_EQ(RestoreImproveCheckpoint(bad, &*same, &got).code(), Status::Code::kInvalidArgument);
  bad = c;
  bad.set_feature_size(58);
  s = RestoreImproveCheckpoint(bad, &*same, &got);
  EXPECT_NE(s.message().find("feature size 58"), std::string::npos) << s.message();
  bad = c;
  bad.mutable_critic()->RemoveLast();
  s = RestoreImproveCheckpoint(bad, &*same, &got);
  EXPECT_EQ(s.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(s.message().find("the critic has"), std::string::npos) << s.message();
  bad = c;
  bad.clear_sample_rng();
  EXPECT_EQ(RestoreImproveCheckpoint(bad, &*same, &got).code(), Status::Code::kCorruption);
  EXPECT_OK(RestoreImproveCheckpoint(c, &*same, &got));
}

}  // namespace
}  // namespace mimic::learner
