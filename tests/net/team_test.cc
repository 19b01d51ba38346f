// The thread team: every member runs once per Run, and Sync separates phases.
#include "common/net/team.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>
#include <vector>

#include "common/core/cpu.h"

namespace mimic::net {
namespace {

TEST(TeamTest, EveryMemberRunsOncePerRun) {
  for (int size : {1, 2, 3}) {
    Team team(size);
    std::vector<std::atomic<int>> runs(static_cast<size_t>(size));
    std::atomic<bool> caller_is_member0{false};
    const std::thread::id caller = std::this_thread::get_id();
    auto fn = [&](int member) {
      runs[member].fetch_add(1);
      if (member == 0) caller_is_member0 = std::this_thread::get_id() == caller;
    };
    for (int i = 0; i < 200; ++i) team.Run(fn);
    for (int m = 0; m < size; ++m) EXPECT_EQ(runs[m].load(), 200);
    EXPECT_TRUE(caller_is_member0);
  }
}

TEST(TeamTest, SyncSeparatesPhases) {
  Team team(2);
  int slot[2] = {0, 0};
  int seen[2] = {0, 0};
  bool ok = true;
  for (int round = 1; round <= 500; ++round) {
    auto fn = [&](int member) {
      Worker w{&team, member, 2};
      slot[member] = round;  // phase 1: each writes its own slot
      w.Sync();
      seen[member] = slot[1 - member];  // phase 2: reads the other's
      w.Sync();
      slot[member] = -round;  // phase 3 overwrites; phase 2 must have finished everywhere
    };
    team.Run(fn);
    ok = ok && seen[0] == round && seen[1] == round;
  }
  EXPECT_TRUE(ok);
}

TEST(TeamTest, IdleTeamCanBeDestroyedAfterSleeping) {
  Team team(2);
  int count = 0;
  auto fn = [&](int member) {
    if (member == 1) ++count;
  };
  team.Run(fn);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the worker goes to sleep
  team.Run(fn);
  EXPECT_EQ(count, 2);
}

// A member that waits longer than the spin sleeps, and the wait is counted with its time; one
// within the spin does not sleep.
TEST(TeamTest, WaitsAreCountedAndSleepOnlyPastTheSpin) {
  using std::chrono::milliseconds;
  auto late_partner = [](Team& team, milliseconds delay) {
    auto fn = [&](int member) {
      if (member == 1) std::this_thread::sleep_for(delay);
      Worker{&team, member, 2}.Sync();
    };
    team.Run(fn);
  };
  Team sleeper(2, /*spin_ns=*/500'000);
  EXPECT_EQ(sleeper.spin_ns(), 500'000);
  EXPECT_EQ(sleeper.waits().waits, 0u);
  late_partner(sleeper, milliseconds(20));
  const TeamWaits slept = sleeper.waits();
  EXPECT_GE(slept.waits, 1u);
  EXPECT_GE(slept.sleeps, 1u);
  EXPECT_GE(slept.seconds, 0.019);
  EXPECT_LT(slept.seconds, 5.0);

  Team spinner(2, /*spin_ns=*/Team::kMaxSpinNs);
  late_partner(spinner, milliseconds(3));
  const TeamWaits spun = spinner.waits();
  EXPECT_GE(spun.waits, 1u);
  EXPECT_EQ(spun.sleeps, 0u);
  EXPECT_GE(spun.seconds, 0.0029);
}

// With no spin every wait sleeps, and the phases still separate.
TEST(TeamTest, NoSpinSleepsAtEveryWaitAndStaysCorrect) {
  Team team(2, /*spin_ns=*/0);
  int slot[2] = {0, 0};
  bool ok = true;
  for (int round = 1; round <= 200; ++round) {
    auto fn = [&](int member) {
      Worker w{&team, member, 2};
      slot[member] = round;
      w.Sync();
      ok = ok && slot[1 - member] == round;
      w.Sync();
    };
    team.Run(fn);
  }
  EXPECT_TRUE(ok);
  const TeamWaits w = team.waits();
  EXPECT_GT(w.waits, 0u);
  EXPECT_EQ(w.sleeps, w.waits);
}

// The default spin: none when the team outnumbers the CPUs; MIMIC_TEAM_SPIN_US when it is a
// whole number of microseconds in range, else the default.
TEST(TeamTest, DefaultSpinFollowsTheCpusAndTheEnvironment) {
  const int cpus = ThisCpu().logical_cpus;
  ASSERT_GT(cpus, 0);
  unsetenv("MIMIC_TEAM_SPIN_US");
  EXPECT_EQ(Team::DefaultSpinNs(1), Team::kDefaultSpinNs);
  EXPECT_EQ(Team::DefaultSpinNs(cpus), Team::kDefaultSpinNs);
  EXPECT_EQ(Team::DefaultSpinNs(cpus + 1), 0);
  setenv("MIMIC_TEAM_SPIN_US", "50", 1);
  EXPECT_EQ(Team::DefaultSpinNs(1), 50'000);
  EXPECT_EQ(Team::DefaultSpinNs(cpus + 1), 0);
  {
    Team team(1);
    EXPECT_EQ(team.spin_ns(), 50'000);
  }
  for (const char* bad : {"abc", "-5", "12us", "100001", "99999999999999999999"}) {
    setenv("MIMIC_TEAM_SPIN_US", bad, 1);
    EXPECT_EQ(Team::DefaultSpinNs(1), Team::kDefaultSpinNs) << bad;
  }
  unsetenv("MIMIC_TEAM_SPIN_US");
}

}  // namespace
}  // namespace mimic::net
