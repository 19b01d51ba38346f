// The learner's DAgger schedule: which round an epoch trains, where each round's collection ends,
// and the options that refuse a schedule that cannot run.
#include "learner/dagger_schedule.h"

#include <gtest/gtest.h>

#include "learner/options.h"

namespace mimic::learner {
namespace {

DaggerSchedule Schedule() {
  DaggerSchedule d;
  d.rounds = 3;
  d.first_tuples = 1000;
  d.round_tuples = 500;
  d.bc_epochs = 4;
  d.round_epochs = 2;
  return d;
}

TEST(DaggerSchedule, EpochsMapToRoundsAndRoundsToTupleCounts) {
  const DaggerSchedule d = Schedule();
  EXPECT_TRUE(d.on());
  EXPECT_EQ(d.total_epochs(), 4 + 3 * 2);
  // Epochs 0-3 are behaviour cloning (round 0), then two per round.
  const uint32_t expected[] = {0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4};
  for (uint32_t e = 0; e <= 10; ++e) EXPECT_EQ(d.RoundOf(e), expected[e]) << "epoch " << e;
  EXPECT_EQ(d.CollectUntil(0), 1000u);
  EXPECT_EQ(d.CollectUntil(1), 1500u);
  EXPECT_EQ(d.CollectUntil(3), 2500u);
  // After the last round nothing more is collected.
  EXPECT_EQ(d.CollectUntil(4), 2500u);
  EXPECT_FALSE(DaggerSchedule{}.on());
}

TEST(DaggerSchedule, OptionsRefuseAScheduleThatCannotRun) {
  LearnerOptions o;
  o.dir = "/tmp/unused";
  o.dagger_rounds = 2;
  EXPECT_TRUE(o.Validate().ok()) << o.Validate().ToString();
  EXPECT_EQ(o.Dagger().first_tuples, o.min_samples);
  EXPECT_EQ(o.Dagger().bc_epochs, o.epochs);
  for (auto breaks : std::vector<void (*)(LearnerOptions&)>{
           [](LearnerOptions& b) { b.epochs = 0; }, [](LearnerOptions& b) { b.round_epochs = 0; },
           [](LearnerOptions& b) { b.round_tuples = 0; },
           [](LearnerOptions& b) { b.min_samples = 0; },
           [](LearnerOptions& b) { b.dagger_rounds = -1; }}) {
    LearnerOptions bad = o;
    breaks(bad);
    const Status st = bad.Validate();
    EXPECT_EQ(st.code(), Status::Code::kInvalidArgument);
    EXPECT_NE(st.message().find("-"), std::string::npos) << st.message();  // names the flag
  }
}

}  // namespace
}  // namespace mimic::learner
