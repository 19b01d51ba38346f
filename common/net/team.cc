#include "common/net/team.h"

#include <cassert>
#include <chrono>
#include <cstdlib>
#include <string>

#include "common/core/cpu.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace mimic::net {
namespace {

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

inline int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Pauses between two looks at the clock: a few hundred nanoseconds on any x86 core, so the spin
// ends within that of its budget while the clock costs little.
constexpr int kPausesPerClockRead = 8;

}  // namespace

int64_t Team::DefaultSpinNs(int size) {
  const int cpus = ThisCpu().logical_cpus;
  if (cpus > 0 && size > cpus) return 0;
  if (const char* env = std::getenv("MIMIC_TEAM_SPIN_US"); env != nullptr && *env != '\0') {
    char* end = nullptr;
    const long long us = std::strtoll(env, &end, 10);
    // An unreadable value keeps the default; the learner logs the spin it uses.
    if (end != env && *end == '\0' && us >= 0 && us <= kMaxSpinNs / 1000) return us * 1000;
  }
  return kDefaultSpinNs;
}

Team::Team(int size, int64_t spin_ns)
    : size_(size),
      spin_ns_(spin_ns < 0 ? DefaultSpinNs(size) : spin_ns),
      counters_(new WaitCounters[static_cast<size_t>(size)]) {
  assert(size >= 1 && size <= 64);
  assert(spin_ns_ <= kMaxSpinNs);
  workers_.reserve(static_cast<size_t>(size - 1));
  for (int m = 1; m < size; ++m) workers_.emplace_back([this, m] { WorkerLoop(m); });
}

Team::~Team() {
  stopping_.store(true, std::memory_order_relaxed);
  task_generation_.fetch_add(1, std::memory_order_release);
  task_generation_.notify_all();
  for (std::thread& t : workers_) t.join();
}

template <typename Done>
void Team::Await(const std::atomic<uint32_t>& word, Done done, WaitCounters* counters) const {
  uint32_t seen = word.load(std::memory_order_acquire);
  if (done(seen)) return;
  const int64_t start = NowNs();
  const int64_t deadline = start + spin_ns_;
  bool slept = false;
  for (int64_t now = start; !done(seen);) {
    if (now < deadline) {
      for (int i = 0; i < kPausesPerClockRead && !done(seen); ++i) {
        CpuRelax();
        seen = word.load(std::memory_order_acquire);
      }
      now = NowNs();
    } else {
      slept = true;
      word.wait(seen, std::memory_order_acquire);
      seen = word.load(std::memory_order_acquire);
    }
  }
  if (counters != nullptr) {
    ++counters->waits;
    counters->sleeps += slept ? 1 : 0;
    counters->ns += NowNs() - start;
  }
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
  Await(
      task_done_, [others](uint32_t done) { return done == others; }, &counters_[0]);
}

void Team::WorkerLoop(int member) {
  uint32_t seen = 0;
  while (true) {
    Await(
        task_generation_, [seen](uint32_t generation) { return generation != seen; }, nullptr);
    seen = task_generation_.load(std::memory_order_acquire);
    if (stopping_.load(std::memory_order_relaxed)) return;
    task_trampoline_(task_fn_, member);
    task_done_.fetch_add(1, std::memory_order_acq_rel);
    task_done_.notify_all();
  }
}

void Team::Sync(int member) {
  const uint32_t round = barrier_round_.load(std::memory_order_acquire);
  if (barrier_arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 ==
      static_cast<uint32_t>(size_)) {
    barrier_arrived_.store(0, std::memory_order_relaxed);
    barrier_round_.fetch_add(1, std::memory_order_release);
    barrier_round_.notify_all();
    return;
  }
  Await(
      barrier_round_, [round](uint32_t r) { return r != round; }, &counters_[member]);
}

TeamWaits Team::waits() const {
  TeamWaits w;
  int64_t ns = 0;
  for (int m = 0; m < size_; ++m) {
    w.waits += counters_[m].waits;
    w.sleeps += counters_[m].sleeps;
    ns += counters_[m].ns;
  }
  w.seconds = static_cast<double>(ns) * 1e-9;
  return w;
}

}  // namespace mimic::net
