// A fixed team of threads for one training step: the caller is member 0, the others are persistent
// workers. Run() hands every member the same function and returns when all have finished; inside
// it, Sync() is a barrier. Nothing allocates after construction.
//
// Waiting spins briefly (a step's phases are microseconds apart) and then sleeps on a futex, so an
// idle team costs no CPU.
//
// Thread safety: Run() must be called from one thread at a time (the owner); Sync() only from
// inside the function Run() is executing, by every member the same number of times.
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>
#include <type_traits>
#include <vector>

namespace mimic::net {

class Team {
 public:
  // REQUIRES: 1 <= size <= 64. A team of 1 runs everything on the caller.
  explicit Team(int size);
  ~Team();
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;

  int size() const { return size_; }

  // Runs fn(member) for member = 0 .. size()-1, member 0 on the calling thread.
  template <typename Fn>
  void Run(Fn& fn) {
    RunImpl(&fn, [](void* f, int member) { (*static_cast<Fn*>(f))(member); });
  }

  // Barrier among all members; only inside Run().
  void Sync();

 private:
  using Trampoline = void (*)(void*, int);
  void RunImpl(void* fn, Trampoline trampoline);
  void WorkerLoop(int member);
  // Waits until `word` differs from `seen`: spins, then sleeps.
  static void AwaitChange(const std::atomic<uint32_t>& word, uint32_t seen);

  const int size_;
  std::vector<std::thread> workers_;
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
    if (team != nullptr && count > 1) team->Sync();
  }
};

}  // namespace mimic::net
