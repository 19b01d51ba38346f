// A fixed team of threads for one training step: the caller is member 0, the others are persistent
// workers. Run() hands every member the same function and returns when all have finished; inside
// it, Sync() is a barrier. Nothing allocates after construction.
//
// Waiting spins for a set time, then sleeps on a futex, so an idle team costs no CPU. The spin is
// measured on the clock, not in pause instructions: a pause takes about 25 ns on one x86 core and
// 140 cycles on another, and a sleep that the partner must wake costs a system call there and, in
// a virtual machine, an interrupt between virtual CPUs (tens of microseconds on some hosts), which
// a step's phases, microseconds apart, cannot afford. So a member spins longer than a step's
// phases take to meet, and sleeps only when its partner is truly gone (preempted, or no step is
// running). A team with more members than the machine has logical CPUs never spins: a spinning
// member there would hold the CPU its partner needs.
//
// What waiting cost is counted (waits()), so a log can say how much of a step went to it.
//
// Thread safety: Run() must be called from one thread at a time (the owner); Sync() only from
// inside the function Run() is executing, by every member the same number of times.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <type_traits>
#include <vector>

namespace mimic::net {

// Waiting inside Run(), summed over the members since the team was made: at a Sync(), and the
// owner's wait for the others at the end of Run() (a worker's wait for its next task is idle
// time, not counted).
struct TeamWaits {
  uint64_t waits = 0;   // a member arrived and had to wait
  uint64_t sleeps = 0;  // of those, the wait outlasted the spin and slept
  double seconds = 0.0;
};

class Team {
 public:
  // The spin before sleeping, when neither the constructor nor MIMIC_TEAM_SPIN_US says:
  // 200 microseconds.
  static constexpr int64_t kDefaultSpinNs = 200'000;
  // At most 100 ms.
  static constexpr int64_t kMaxSpinNs = 100'000'000;
  // The spin a team of `size` uses: 0 when size exceeds the logical CPUs; else MIMIC_TEAM_SPIN_US
  // (microseconds, in [0, 100000]) when it is set and valid, else kDefaultSpinNs.
  static int64_t DefaultSpinNs(int size);

  // REQUIRES: 1 <= size <= 64; 0 <= spin_ns <= kMaxSpinNs or spin_ns < 0 (DefaultSpinNs). A
  // team of 1 runs everything on the caller.
  explicit Team(int size, int64_t spin_ns = -1);
  ~Team();
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;

  int size() const { return size_; }
  int64_t spin_ns() const { return spin_ns_; }

  // Runs fn(member) for member = 0 .. size()-1, member 0 on the calling thread.
  template <typename Fn>
  void Run(Fn& fn) {
    RunImpl(&fn, [](void* f, int member) { (*static_cast<Fn*>(f))(member); });
  }

  // Barrier among all members; only inside Run(), by member `member`.
  void Sync(int member);

  // REQUIRES: no Run() in progress (the counters are read without synchronising with it).
  TeamWaits waits() const;

 private:
  using Trampoline = void (*)(void*, int);
  // One member's wait counters, on a cache line of its own.
  struct alignas(64) WaitCounters {
    uint64_t waits = 0;
    uint64_t sleeps = 0;
    int64_t ns = 0;
  };
  void RunImpl(void* fn, Trampoline trampoline);
  void WorkerLoop(int member);
  // Returns once `done(word)` holds, spinning up to spin_ns_ and then sleeping on `word`;
  // counts the wait in *counters unless null.
  template <typename Done>
  void Await(const std::atomic<uint32_t>& word, Done done, WaitCounters* counters) const;

  const int size_;
  const int64_t spin_ns_;
  std::vector<std::thread> workers_;
  std::unique_ptr<WaitCounters[]> counters_;  // one per member
  // Run(): the task and its generation (workers run when it changes), then the count of members
  // that finished it.
  void* task_fn_ = nullptr;
  Trampoline task_trampoline_ = nullptr;
  alignas(64) std::atomic<uint32_t> task_generation_{0};
  alignas(64) std::atomic<uint32_t> task_done_{0};
  // Sync(): arrivals in the current round, and the round number (members wait for it to change).
  alignas(64) std::atomic<uint32_t> barrier_arrived_{0};
  alignas(64) std::atomic<uint32_t> barrier_round_{0};
  std::atomic<bool> stopping_{false};
};

// One member's view of a team while it runs a task: its index, the team size and the barrier.
// A Worker of size 1 without a team is the plain single-threaded case.
struct Worker {
  Team* team = nullptr;
  int index = 0;
  int count = 1;
  void Sync() const {
    if (team != nullptr && count > 1) team->Sync(index);
  }
};

}  // namespace mimic::net
