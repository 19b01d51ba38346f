#include "common/core/clock.h"

namespace mimic {
namespace {

class SteadyClock final : public Clock {
 public:
  TimePoint Now() const override { return std::chrono::steady_clock::now(); }
};

}  // namespace

Clock* Clock::Steady() {
  static Clock* const clock = new SteadyClock;  // never destroyed: usable from static destructors
  return clock;
}

}  // namespace mimic
