// The thread team: every member runs once per Run, and Sync separates phases.
#include "common/net/team.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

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

}  // namespace
}  // namespace mimic::net
