// Simulator core speed (issue 2, benchmark a): cycles per second with one offense player, a
// goalie and the ball, embedded (no sockets), noise on. Each cycle both players send a main
// command, as agents do, and the world steps once.
#include <benchmark/benchmark.h>

#include "sim/world.h"
#include "tests/testing/scenarios.h"

namespace mimic::sim {
namespace {

void BM_CoreCycle(benchmark::State& state) {
  ServerParams params;  // rcssserver defaults: all noise on
  params.coach = state.range(0) == 0;  // 0: referees off (as HFO runs), 1: referees on
  test::StrikerVsGoalie scene(params, 1, {34, 3});
  int64_t cycles = 0;
  for (auto _ : state) {
    scene.StrikerActs(40);
    scene.world.Dash(scene.goalie, 30, scene.GoalieToBall());
    scene.world.Step();
    if (++cycles % 200 == 0) scene.Reset();
    benchmark::DoNotOptimize(scene.world.ball().pos);
  }
  state.SetItemsProcessed(cycles);
  state.counters["cycles_per_s"] = benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CoreCycle)->Arg(0)->Arg(1)->ArgName("referees");

}  // namespace
}  // namespace mimic::sim

BENCHMARK_MAIN();
