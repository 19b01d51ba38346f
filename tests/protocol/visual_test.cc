// The visual sensor's rules one by one (timing, view modes, visibility, draws); the comparison
// with rcssserver 19.0.0 itself is see_replay_test.cc.
#include "sim/protocol/visual.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sim/protocol/match.h"

namespace mimic::protocol {
namespace {

std::string Z(std::string s) {
  return s + '\0';
}

soccer::ServerParams SynchParams() {
  soccer::ServerParams p;
  p.synch_mode = true;
  p.coach_w_referee = true;
  p.DisableNoise();
  return p;
}

// Counts the sees `id` gets over `cycles` cycles (Step then CycleMessages, as mimic-server).
int SeesOver(Match& m, sim::PlayerId id, int cycles) {
  int sees = 0;
  std::vector<Outgoing> out;
  for (int c = 0; c < cycles; ++c) {
    out.clear();
    m.Step(&out);
    m.CycleMessages(&out);
    for (const Outgoing& o : out) sees += o.to == id && o.text.rfind("(see ", 0) == 0;
  }
  return sees;
}

TEST(VisualTimeline, RcssserverDefaultsGiveEightTicksPerThreeCycles) {
  const VisualTimeline t = MakeVisualTimeline(SynchParams());
  ASSERT_EQ(t.phases.size(), 3u);  // lcm(100, 150, ...) = 300 ms
  // Ticks at 40, 80 | 120, 150, 190 | 230, 270, 300 ms; steps at 100, 200, 300; thinks 60 after.
  EXPECT_EQ(t.phases[0].ticks_before_think, 2);  // 300 (after the step), 40
  EXPECT_EQ(t.phases[0].ticks_after_think, 1);   // 80
  EXPECT_EQ(t.phases[1].ticks_before_think, 2);  // 120, 150
  EXPECT_EQ(t.phases[1].ticks_after_think, 1);   // 190
  EXPECT_EQ(t.phases[2].ticks_before_think, 1);  // 230
  EXPECT_EQ(t.phases[2].ticks_after_think, 1);   // 270
  EXPECT_TRUE(t.synch_see_before_think);         // synch_see_offset 0
}

TEST(VisualSensor, SendIntervalsByViewMode) {
  Match m(SynchParams(), 1);
  std::vector<Outgoing> out;
  const auto v15 = m.ConnectPlayer(Z("(init A (version 15))"), &out);
  const auto v19 = m.ConnectPlayer(Z("(init B (version 19))"), &out);
  ASSERT_TRUE(v15 && v19);
  // Normal: every 4th of 8 ticks per 3 cycles (v15), every 2nd cycle (synch_see, v19).
  EXPECT_EQ(SeesOver(m, *v15, 30), 20);
  EXPECT_EQ(SeesOver(m, *v19, 30), 15);
  bool done = false, bye = false;
  m.HandlePlayer(*v15, Z("(change_view narrow low)"), &out, &done, &bye);  // every tick
  m.HandlePlayer(*v19, Z("(change_view narrow)"), &out, &done, &bye);      // every cycle
  EXPECT_EQ(SeesOver(m, *v15, 30), 80);
  EXPECT_EQ(SeesOver(m, *v19, 30), 30);
  m.HandlePlayer(*v15, Z("(change_view wide high)"), &out, &done, &bye);  // every 8th tick
  m.HandlePlayer(*v19, Z("(change_view wide high)"), &out, &done, &bye);  // every 3rd cycle
  EXPECT_EQ(SeesOver(m, *v15, 30), 10);
  EXPECT_EQ(SeesOver(m, *v19, 30), 10);
  // Low quality in synch_see mode: ignored, not even counted.
  m.HandlePlayer(*v19, Z("(change_view narrow low)"), &out, &done, &bye);
  EXPECT_EQ(m.world().player(*v19).view_width, 2);
  EXPECT_TRUE(m.world().player(*v19).view_quality_high);
  EXPECT_EQ(m.world().player(*v19).counts.change_view, 2);
  EXPECT_EQ(SeesOver(m, *v19, 30), 10);
  // (synch_see) puts a v15 client on the cycle timer.
  m.HandlePlayer(*v15, Z("(synch_see)"), &out, &done, &bye);
  EXPECT_EQ(SeesOver(m, *v15, 30), 10);
  // Switched off (mimic-server --no-see): nobody sees.
  m.visual().set_enabled(false);
  EXPECT_EQ(SeesOver(m, *v15, 30) + SeesOver(m, *v19, 30), 0);
}

TEST(VisualSensor, ConeCloseObjectsAndLowQuality) {
  Match m(SynchParams(), 1);
  std::vector<Outgoing> out;
  const auto a = m.ConnectPlayer(Z("(init A (version 15))"), &out);
  const auto b = m.ConnectPlayer(Z("(init B (version 15))"), &out);
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(m.ConnectTrainer(Z("(init (version 15))"), &out));
  bool done = false, bye = false;
  m.HandleTrainer(Z("(start)"), &out, &done);
  m.HandleTrainer(Z("(change_mode play_on)"), &out, &done);
  m.world().MoveBall({10.0, 0.0}, {});  // first: a player moved onto the ball is pushed off it
  m.world().MovePlayer(soccer::Side::kLeft, 1, {0.0, 0.0}, 0.0, Vec2{});
  m.world().MovePlayer(soccer::Side::kRight, 1, {-2.0, 0.0}, 0.0, Vec2{});  // 2 m behind
  std::vector<Outgoing> step;
  m.Step(&step);
  rcss::See see;
  m.visual().Build(m.world(), *a, "A", "B", &see);
  std::string text = rcss::ToText(see);
  EXPECT_NE(text.find(" ((b) 10 0 0 0)"), std::string::npos) << text;    // ahead, near: changes
  EXPECT_NE(text.find(" ((P) 2 180)"), std::string::npos) << text;       // behind, within 3 m
  EXPECT_NE(text.find(" ((f r 0) 57.4 0)"), std::string::npos) << text;  // far: no changes
  EXPECT_EQ(text.find("(f l 0)"), std::string::npos) << text;            // behind, far
  EXPECT_NE(text.find(" ((l r) 52.5 90))"), std::string::npos) << text;  // one line inside
  m.HandlePlayer(*a, Z("(change_view normal low)"), &out, &done, &bye);
  m.visual().Build(m.world(), *a, "A", "B", &see);
  text = rcss::ToText(see);
  EXPECT_NE(text.find(" ((b) 0)"), std::string::npos) << text;
  EXPECT_NE(text.find(" ((P) 180)"), std::string::npos) << text;
  EXPECT_NE(text.find(" ((l r) 90))"), std::string::npos) << text;
}

TEST(VisualSensor, PointingArmDirectionIsNoisyNearTheTruth) {
  // A teammate 10 m ahead points 30 degrees to its left: the see tells a direction around 30 with
  // rcssserver's sigma, 1.25 degrees plus almost nothing at 10 m.
  Match m(SynchParams(), 5);
  std::vector<Outgoing> out;
  const auto a = m.ConnectPlayer(Z("(init A (version 19))"), &out);
  const auto b = m.ConnectPlayer(Z("(init A (version 19))"), &out);
  ASSERT_TRUE(a && b);
  m.world().MovePlayer(soccer::Side::kLeft, 1, {0.0, 10.0}, 0.0, Vec2{});
  m.world().MovePlayer(soccer::Side::kLeft, 2, {10.0, 10.0}, 0.0, Vec2{});
  m.Step(&out);
  bool done = false, bye = false;
  m.HandlePlayer(*b, Z("(pointto 20 30)"), &out, &done, &bye);
  rcss::See see;
  const int n = 4000;
  double sum = 0.0, sum2 = 0.0;
  int seen = 0;
  for (int i = 0; i < n; ++i) {
    m.visual().Build(m.world(), *a, "A", "", &see);
    for (const rcss::SeenObject& o : see.objects) {
      if (!o.player || o.unum != 2) continue;
      ASSERT_TRUE(o.point_direction.has_value());
      sum += *o.point_direction;
      sum2 += static_cast<double>(*o.point_direction) * *o.point_direction;
      ++seen;
    }
  }
  ASSERT_EQ(seen, n);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 30.0, 0.2);
  EXPECT_GT(sd, 1.0);  // 1.25 degrees, and the rounding to whole degrees
  EXPECT_LT(sd, 1.6);
}

TEST(VisualSensor, FarLengthDrawsAtRcssserversProbability) {
  // A flag at 30 m: its changes are told with probability 1 - (30 - 20) / (40 - 20) = 0.5.
  Match m(SynchParams(), 7);
  std::vector<Outgoing> out;
  const auto a = m.ConnectPlayer(Z("(init A (version 19))"), &out);
  ASSERT_TRUE(a);
  m.world().MovePlayer(soccer::Side::kLeft, 1, {-30.0, 0.0}, 0.0, Vec2{});
  m.Step(&out);
  rcss::See see;
  const int n = 20000;
  int told = 0;
  for (int i = 0; i < n; ++i) {
    m.visual().Build(m.world(), *a, "A", "", &see);
    for (const rcss::SeenObject& o : see.objects) {
      if (o.name == std::string_view("(f c)")) told += o.has_change;
    }
  }
  const double se = std::sqrt(0.25 / n);
  EXPECT_NEAR(told / static_cast<double>(n), 0.5, 5 * se);
}

TEST(VisualSensor, GaussianSeeDistances) {
  // (gaussian_see): N(d, d * (land_dist_noise_rate + land_focus_dist_noise_rate)) for a flag,
  // the focus point being the player itself.
  soccer::ServerParams p = SynchParams();
  Match m(p, 3);
  std::vector<Outgoing> out;
  const auto a = m.ConnectPlayer(Z("(init A (version 19))"), &out);
  ASSERT_TRUE(a);
  bool done = false, bye = false;
  m.HandlePlayer(*a, Z("(gaussian_see)"), &out, &done, &bye);
  m.world().MovePlayer(soccer::Side::kLeft, 1, {-30.0, 0.0}, 0.0, Vec2{});
  m.Step(&out);
  rcss::See see;
  const int n = 20000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    m.visual().Build(m.world(), *a, "A", "", &see);
    for (const rcss::SeenObject& o : see.objects) {
      if (o.name != std::string_view("(f c)")) continue;
      sum += o.distance;
      sum2 += o.distance * o.distance;
    }
  }
  const double sd = 30.0 * (p.land_dist_noise_rate + p.land_focus_dist_noise_rate);
  const double mean = sum / n;
  const double var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 30.0, 5 * sd / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(var), sd, 5 * sd / std::sqrt(2.0 * n));
}

TEST(VisualSensor, DrawsLeaveThePhysicsStreamAlone) {
  // Sees draw from the visual sensor's own generator: a match whose player sees every cycle
  // (Gaussian noise, far-length draws) steps exactly as one whose player sees nothing.
  soccer::ServerParams p;  // noise on
  p.synch_mode = true;
  p.coach_w_referee = true;
  Match seeing(p, 11), blind(p, 11);
  std::vector<Outgoing> out;
  for (Match* m : {&seeing, &blind}) {
    ASSERT_TRUE(m->ConnectPlayer(Z("(init A (version 19))"), &out));
    ASSERT_TRUE(m->ConnectTrainer(Z("(init (version 15))"), &out));
    bool done = false;
    m->HandleTrainer(Z("(start)"), &out, &done);
  }
  bool done = false, bye = false;
  seeing.HandlePlayer(0, Z("(gaussian_see)(change_view narrow)"), &out, &done, &bye);
  blind.HandlePlayer(0, Z("(change_view narrow)"), &out, &done, &bye);
  blind.visual().Disconnect(0);  // its player sees nothing
  for (int c = 0; c < 50; ++c) {
    for (Match* m : {&seeing, &blind}) {
      m->HandlePlayer(0, Z("(dash 80 30)(turn_neck 10)"), &out, &done, &bye);
      out.clear();
      m->Step(&out);
      m->CycleMessages(&out);
    }
  }
  EXPECT_EQ(rcss::ToText(seeing.BuildFullstate(0)), rcss::ToText(blind.BuildFullstate(0)));
}

}  // namespace
}  // namespace mimic::protocol
