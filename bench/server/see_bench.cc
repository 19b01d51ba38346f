// The visual sensor's cost: building one see message (struct and text) for a player among 22 on
// the field, and one synch-mode cycle of Match's messages for 22 players (sense_body, fullstate
// off or on, sees as due), protocol 15 (real-time ticks) or 19 (synch_see).
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "sim/protocol/match.h"

namespace mimic::protocol {
namespace {

// 22 connected players spread over the pitch, facing the centre, the ball near it, in play.
void Fill(Match& m, int version) {
  std::vector<Outgoing> out;
  for (int i = 0; i < 22; ++i) {
    const std::string init = std::string("(init ") + (i < 11 ? "Left" : "Right") + " (version " +
                             std::to_string(version) + "))" + '\0';
    m.ConnectPlayer(init, &out);
  }
  m.ConnectTrainer(std::string("(init (version 15))") + '\0', &out);
  bool done = false;
  m.HandleTrainer(std::string("(start)") + '\0', &out, &done);
  m.HandleTrainer(std::string("(change_mode play_on)") + '\0', &out, &done);
  m.world().MoveBall({3.0, -2.0}, {0.5, 0.2});
  for (int u = 1; u <= 11; ++u) {
    const double x = -48.0 + 4.0 * u, y = -30.0 + 5.5 * u;
    m.world().MovePlayer(soccer::Side::kLeft, u, {x, y}, 0.0, Vec2{});
    m.world().MovePlayer(soccer::Side::kRight, u, {-x + 1.0, -y + 1.5}, 180.0, Vec2{});
  }
  m.Step(&out);
}

soccer::ServerParams Params(bool fullstate = false) {
  soccer::ServerParams p;  // rcssserver's defaults, noise on
  p.synch_mode = true;
  p.coach_w_referee = true;
  p.fullstate_l = p.fullstate_r = fullstate;
  return p;
}

void BM_BuildSee(benchmark::State& state) {
  Match m(Params(), 1);
  Fill(m, static_cast<int>(state.range(0)));
  rcss::See see;
  std::string text;
  int id = 0;
  for (auto _ : state) {
    m.visual().Build(m.world(), id, "Left", "Right", &see);
    text.clear();
    rcss::Write(see, &text);
    benchmark::DoNotOptimize(text.data());
    id = (id + 1) % 22;
  }
  state.counters["sees_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["bytes"] = static_cast<double>(text.size());
}
BENCHMARK(BM_BuildSee)->Arg(15)->Arg(19)->ArgName("version");

void BM_CycleMessages(benchmark::State& state) {
  Match m(Params(state.range(1) != 0), 1);
  Fill(m, static_cast<int>(state.range(0)));
  std::vector<Outgoing> out;
  int64_t sees = 0;
  for (auto _ : state) {
    out.clear();
    m.Step(&out);
    m.CycleMessages(&out);
    for (const Outgoing& o : out) sees += o.text.rfind("(see ", 0) == 0;
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["cycles_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["sees_per_cycle"] =
      static_cast<double>(sees) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_CycleMessages)
    ->Args({15, 0})
    ->Args({19, 0})
    ->Args({19, 1})
    ->ArgNames({"version", "fullstate"});

}  // namespace
}  // namespace mimic::protocol

BENCHMARK_MAIN();
