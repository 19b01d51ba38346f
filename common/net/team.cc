#include "common/net/team.h"

#include <cassert>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace mimic::net {
namespace {

// About 10 microseconds of spinning (a pause is ~25 ns on the benchmark machine) before sleeping:
// longer than the gap between two phases of a step, short enough that a member whose partner was
// preempted gives its core back quickly.
constexpr int kSpinsBeforeSleep = 400;

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

}  // namespace

Team::Team(int size) : size_(size) {
  assert(size >= 1 && size <= 64);
  workers_.reserve(static_cast<size_t>(size - 1));
  for (int m = 1; m < size; ++m) workers_.emplace_back([this, m] { WorkerLoop(m); });
}

Team::~Team() {
  stopping_.store(true, std::memory_order_relaxed);
  task_generation_.fetch_add(1, std::memory_order_release);
  task_generation_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void Team::AwaitChange(const std::atomic<uint32_t>& word, uint32_t seen) {
  for (int i = 0; i < kSpinsBeforeSleep; ++i) {
    if (word.load(std::memory_order_acquire) != seen) return;
    CpuRelax();
  }
  while (word.load(std::memory_order_acquire) == seen) word.wait(seen, std::memory_order_acquire);
}

void Team::RunImpl(void* fn, Trampoline trampoline) {
  if (size_ == 1) {
    trampoline(fn, 0);
    return;
  }
  task_fn_ = fn;
  task_trampoline_ = trampoline;
  task_done_.store(0, std::memory_order_relaxed);
  task_generation_.fetch_add(1, std::memory_order_release);
  task_generation_.notify_all();
  trampoline(fn, 0);
  // Workers count themselves in task_done_; wait for all of them.
  const uint32_t others = static_cast<uint32_t>(size_ - 1);
  for (int i = 0; i < kSpinsBeforeSleep; ++i) {
    if (task_done_.load(std::memory_order_acquire) == others) return;
    CpuRelax();
  }
  for (uint32_t done = task_done_.load(std::memory_order_acquire); done != others;
       done = task_done_.load(std::memory_order_acquire)) {
    task_done_.wait(done, std::memory_order_acquire);
  }
}

void Team::WorkerLoop(int member) {
  uint32_t seen = 0;
  while (true) {
    AwaitChange(task_generation_, seen);
    seen = task_generation_.load(std::memory_order_acquire);
    if (stopping_.load(std::memory_order_relaxed)) return;
    task_trampoline_(task_fn_, member);
    task_done_.fetch_add(1, std::memory_order_acq_rel);
    task_done_.notify_all();
  }
}

void Team::Sync() {
  const uint32_t round = barrier_round_.load(std::memory_order_acquire);
  if (barrier_arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 ==
      static_cast<uint32_t>(size_)) {
    barrier_arrived_.store(0, std::memory_order_relaxed);
    barrier_round_.fetch_add(1, std::memory_order_release);
    barrier_round_.notify_all();
    return;
  }
  AwaitChange(barrier_round_, round);
}

}  // namespace mimic::net
