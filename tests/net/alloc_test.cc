// No heap allocation in the steady state: a training step (1 and 2 threads, both networks) and an
// inference call. Counted by malloc_counter.cc, which this binary links.
#include <gtest/gtest.h>

#include <vector>

#include "common/core/rng.h"
#include "common/net/inference.h"
#include "common/net/trainer.h"
#include "proto/mimic.pb.h"
#include "tests/net/malloc_counter.h"
#include "tests/testing/status.h"

namespace mimic::net {
namespace {

using mimic::testing::StartCountingAllocations;
using mimic::testing::StopCountingAllocations;

void Fill(Dataset& data, size_t n) {
  Rng rng(1);
  std::vector<float> f(static_cast<size_t>(data.feature_size()));
  float p[kNumParams];
  for (size_t i = 0; i < n; ++i) {
    for (float& v : f) v = static_cast<float>(rng.Uniform(-1, 1));
    for (float& v : p) v = static_cast<float>(rng.Uniform(-90, 90));
    ASSERT_OK(data.Add(f.data(), static_cast<int>(rng.UniformInt(4)), p));
  }
}

int* volatile escaped = nullptr;

TEST(AllocTest, TheCounterSeesAllocations) {
  StartCountingAllocations();
  std::vector<int> v(100, 1);
  escaped = v.data();
  const uint64_t n = StopCountingAllocations();
  EXPECT_GE(n, 1u);
  EXPECT_EQ(escaped[99], 1);
}

TEST(AllocTest, TrainingStepsAllocateNothing) {
  // Wide enough that Eigen's products block and pack as in the paper's network.
  for (NetworkKind kind : {NetworkKind::kUnified, NetworkKind::kSeparated}) {
    for (int threads : {1, 2}) {
      Dataset data(58, 2000);
      Fill(data, 2000);
      TrainerOptions o;
      o.network = kind == NetworkKind::kUnified ? NetworkSpec::Unified(58, {300, 200, 64})
                                                : NetworkSpec::Separated(58, {64, 32});
      o.threads = threads;
      o.epochs = 0;
      Result<std::unique_ptr<Trainer>> t = Trainer::Create(o, &data);
      ASSERT_OK(t);
      ASSERT_OK((*t)->TrainEpoch());  // the first epoch sizes its index buffers
      StartCountingAllocations();
      // The rest of a second epoch, its end (held-out pass) and the start of a third.
      Result<StepReport> r = (*t)->TrainSteps(100000);
      Result<StepReport> r2 = (*t)->TrainSteps(10);
      const uint64_t n = StopCountingAllocations();
      ASSERT_OK(r);
      ASSERT_OK(r2);
      EXPECT_TRUE(r->epoch_done);
      EXPECT_EQ(n, 0u) << "threads " << threads;
    }
  }
}

TEST(AllocTest, InferenceCallsAllocateNothing) {
  Result<Network> net = Network::Create(NetworkSpec::Unified(58, {1000, 512, 200, 64}));
  ASSERT_OK(net);
  Rng rng(2);
  net->InitGaussian(0.01f, rng);
  InferenceNet inf = InferenceNet::FromNetwork(std::move(*net), {}, 32);
  std::vector<float> x(58 * 100, 0.25f);
  std::vector<Decision> out(100);
  inf.Act(x.data());
  StartCountingAllocations();
  for (int i = 0; i < 10; ++i) inf.Act(x.data() + 58 * i);
  inf.ActBatch(x.data(), 100, out.data());
  const uint64_t n = StopCountingAllocations();
  EXPECT_EQ(n, 0u);
}

}  // namespace
}  // namespace mimic::net
