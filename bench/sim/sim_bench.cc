// Simulator core speed (issue 2, benchmark a): cycles per second with one offense player, a
// goalie and the ball, embedded (no sockets), noise on. Each cycle both players send a main
// command, as agents do, and the world steps once.
#include <benchmark/benchmark.h>

#include "sim/world.h"

namespace mimic::sim {
namespace {

void BM_CoreCycle(benchmark::State& state) {
  ServerParams params;  // rcssserver defaults: all noise on
  params.coach = state.range(0) == 0;  // 0: referees off (as HFO runs), 1: referees on
  World world(params, 1);
  const PlayerId striker = *world.AddPlayer(Side::kLeft, false);
  const PlayerId keeper = *world.AddPlayer(Side::kRight, true);
  world.ChangePlayMode(PlayMode::kPlayOn);
  auto reset = [&] {
    world.MovePlayer(Side::kLeft, 1, {30, 5}, 0.0, Vec2{});
    world.MovePlayer(Side::kRight, 1, {50, 0}, 180.0, Vec2{});
    world.MoveBall({34, 3}, {});
    if (world.play_mode() != PlayMode::kPlayOn) world.ChangePlayMode(PlayMode::kPlayOn);
  };
  reset();
  int64_t cycles = 0;
  for (auto _ : state) {
    const Player& s = world.player(striker);
    const Vec2 to_ball = world.ball().pos - s.pos;
    const double rel = Rad2Deg(NormalizeRad(to_ball.Angle() - s.body_committed));
    if (world.BallKickable(striker)) {
      world.Kick(striker, 40, Rad2Deg(NormalizeRad((Vec2(52.5, 0) - s.pos).Angle() - s.body_committed)));
    } else if (std::fabs(rel) > 10) {
      world.Turn(striker, rel);
    } else {
      world.Dash(striker, 100, 0);
    }
    const Player& k = world.player(keeper);
    world.Dash(keeper, 30, Rad2Deg(NormalizeRad((world.ball().pos - k.pos).Angle() - k.body_committed)));
    world.Step();
    if (++cycles % 200 == 0) reset();
    benchmark::DoNotOptimize(world.ball().pos);
  }
  state.SetItemsProcessed(cycles);
  state.counters["cycles_per_s"] = benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CoreCycle)->Arg(0)->Arg(1)->ArgName("referees");

}  // namespace
}  // namespace mimic::sim

BENCHMARK_MAIN();
