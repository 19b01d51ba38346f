// The moving average of the weights: its warm-up, the fold of several steps, export with a valid
// checksum, save/restore, and refusal of a damaged saved average.
#include "common/net/weight_average.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/net/snapshot.h"
#include "common/net/spec.h"
#include "proto/mimic.pb.h"
#include "tests/testing/status.h"

namespace mimic::net {
namespace {

// A small network's snapshot with every weight equal to `value`.
proto::WeightSnapshot Filled(float value, uint64_t version = 1) {
  Result<Network> n = Network::Create(NetworkSpec::Unified(5, {4, 3}));
  EXPECT_OK(n);
  proto::WeightSnapshot s;
  WriteSnapshot(*n, SnapshotInfo{version, 0, 0, 0}, &s);
  for (auto& t : *s.mutable_tensors()) {
    for (float& x : *t.mutable_data()) x = value;
  }
  s.set_checksum(SnapshotChecksum(s));
  return s;
}

float First(const proto::WeightSnapshot& s) { return s.tensors(0).data(0); }

TEST(WeightAverage, FirstFoldCopiesThenBlendsWithWarmup) {
  WeightAverage avg(0.9997);
  EXPECT_TRUE(avg.empty());
  avg.Update(Filled(1.0f), 10);
  EXPECT_FALSE(avg.empty());
  proto::WeightSnapshot out;
  avg.Export(Filled(7.0f), &out);
  EXPECT_FLOAT_EQ(First(out), 1.0f);
  // At step 20 the per-step decay is min(0.9997, 21/30) = 0.7; 10 steps keep 0.7^10 of the old.
  avg.Update(Filled(0.0f), 20);
  avg.Export(Filled(7.0f), &out);
  EXPECT_NEAR(First(out), std::pow(0.7, 10), 1e-6);
}

TEST(WeightAverage, LateInTrainingTheCapHolds) {
  WeightAverage avg(0.99);
  avg.Update(Filled(1.0f), 100000);
  avg.Update(Filled(0.0f), 100001);  // (1+t)/(10+t) ~ 0.99991 > 0.99: the cap applies
  proto::WeightSnapshot out;
  avg.Export(Filled(5.0f, 9), &out);
  EXPECT_NEAR(First(out), 0.99, 1e-6);
  EXPECT_EQ(out.version(), 9u);  // bookkeeping comes from the current snapshot
  EXPECT_OK(ReadSnapshot(out)) << "the exported checksum covers the averaged tensors";
}

TEST(WeightAverage, ZeroDecayFollowsTheWeights) {
  WeightAverage avg(0.0);
  avg.Update(Filled(1.0f), 1);
  avg.Update(Filled(3.0f), 2);
  proto::WeightSnapshot out;
  avg.Export(Filled(3.0f), &out);
  EXPECT_FLOAT_EQ(First(out), 3.0f);
}

TEST(WeightAverage, SaveRestoreContinuesIdentically) {
  WeightAverage a(0.999), b(0.999);
  a.Update(Filled(1.0f), 50);
  a.Update(Filled(2.0f), 250);
  proto::WeightSnapshot saved;
  a.Save(&saved);
  ASSERT_OK(b.Restore(saved));
  EXPECT_EQ(b.step(), 250u);
  a.Update(Filled(4.0f), 450);
  b.Update(Filled(4.0f), 450);
  proto::WeightSnapshot oa, ob;
  a.Export(Filled(0.0f), &oa);
  b.Export(Filled(0.0f), &ob);
  EXPECT_EQ(oa.SerializeAsString(), ob.SerializeAsString());
}

TEST(WeightAverage, DamagedSavedAverageIsRefused) {
  WeightAverage a(0.999);
  a.Update(Filled(1.0f), 50);
  proto::WeightSnapshot saved;
  a.Save(&saved);
  saved.mutable_tensors(0)->set_data(0, 42.0f);  // checksum no longer matches
  WeightAverage b(0.999);
  const Status s = b.Restore(saved);
  EXPECT_EQ(s.code(), Status::Code::kCorruption);
  EXPECT_TRUE(b.empty());
}

TEST(WeightAverage, ArchitectureChangeRestartsTheAverage) {
  WeightAverage avg(0.999);
  avg.Update(Filled(1.0f), 10);
  Result<Network> other = Network::Create(NetworkSpec::Unified(5, {6}));
  ASSERT_OK(other);
  proto::WeightSnapshot s;
  WriteSnapshot(*other, SnapshotInfo{}, &s);
  avg.Update(s, 20);
  proto::WeightSnapshot out;
  avg.Export(s, &out);
  EXPECT_EQ(out.tensors_size(), s.tensors_size());
}

}  // namespace
}  // namespace mimic::net
