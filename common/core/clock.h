// The clock seam: code that times out, retries or paces itself reads the time through a Clock,
// so a test can drive it with a ManualClock instead of sleeping. Clock::Steady() is
// std::chrono::steady_clock.
//
// Thread safety: Now() may be called from any thread; so may ManualClock::Advance.
#pragma once

#include <atomic>
#include <chrono>

namespace mimic {

class Clock {
 public:
  using Duration = std::chrono::steady_clock::duration;
  using TimePoint = std::chrono::steady_clock::time_point;

  virtual ~Clock() = default;
  virtual TimePoint Now() const = 0;

  // The process's steady clock (a process-wide object that is never destroyed).
  static Clock* Steady();
};

// A clock that stands still until told to move.
class ManualClock final : public Clock {
 public:
  // Starts at an arbitrary but fixed point (not 0: code may subtract durations from it).
  ManualClock() : now_(std::chrono::duration_cast<Duration>(std::chrono::hours(24)).count()) {}
  TimePoint Now() const override { return TimePoint(Duration(now_.load())); }
  void Advance(Duration d) { now_.fetch_add(d.count()); }

 private:
  std::atomic<Duration::rep> now_;
};

}  // namespace mimic
