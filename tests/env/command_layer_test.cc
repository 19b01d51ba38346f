// The agent-side command layer (SPEC.md 12.2).
#include "common/env/command_layer.h"

#include <gtest/gtest.h>

namespace mimic::env {
namespace {

world::WorldState AtRest() {
  world::WorldState s;
  s.self.pos = {10, 0};
  s.ball.pos = {30, 0};
  return s;
}

TEST(CommandLayer, TurnCompensatesInertia) {
  soccer::ServerParams p;
  world::WorldState s = AtRest();
  s.self.vel = {0.2, 0};  // k = 1 + 5 * 0.2 = 2
  const ServerCommand c = ToServerCommand(world::Action::Turn(30), s, p);
  EXPECT_EQ(c.kind, ServerCommand::Kind::kTurn);
  EXPECT_DOUBLE_EQ(c.direction, 60);
  EXPECT_DOUBLE_EQ(ToServerCommand(world::Action::Turn(120), s, p).direction, 180);  // clamped
}

TEST(CommandLayer, DashIsClampedQuantizedAndConserved) {
  soccer::ServerParams p;
  world::WorldState s = AtRest();
  ServerCommand c = ToServerCommand(world::Action::Dash(150, 37.4), s, p);
  EXPECT_DOUBLE_EQ(c.power, 100);
  EXPECT_DOUBLE_EQ(c.direction, 37);
  EXPECT_DOUBLE_EQ(ToServerCommand(world::Action::Dash(-50, 0), s, p).power, 0);  // min_dash_power 0
  s.self.stamina = 20;  // + extra_stamina 50 = 70 available
  EXPECT_DOUBLE_EQ(ToServerCommand(world::Action::Dash(100, 0), s, p).power, 70);
  s.self.stamina = 8000;
  s.self.vel = {0.9, 0};  // 0.9 + 0.6 > 1.05: reduce to reach 1.05 exactly
  c = ToServerCommand(world::Action::Dash(100, 0), s, p);
  EXPECT_NEAR(c.power, 0.15 / 0.006, 1e-3);
}

TEST(CommandLayer, KickOnlyWhenKickable) {
  soccer::ServerParams p;
  world::WorldState s = AtRest();
  bool ok = true;
  EXPECT_EQ(ToServerCommand(world::Action::Kick(100, 0), s, p, &ok).kind, ServerCommand::Kind::kNone);
  EXPECT_FALSE(ok);
  s.ball.pos = {11.0, 0};
  const ServerCommand c = ToServerCommand(world::Action::Kick(150, 200), s, p, &ok);
  EXPECT_TRUE(ok);
  EXPECT_EQ(c.kind, ServerCommand::Kind::kKick);
  EXPECT_DOUBLE_EQ(c.power, 100);
  EXPECT_DOUBLE_EQ(c.direction, -160);
}

TEST(CommandLayer, NothingWhenFrozen) {
  soccer::ServerParams p;
  world::WorldState s = AtRest();
  s.tackle_expires = 3;
  bool ok = true;
  EXPECT_EQ(ToServerCommand(world::Action::Dash(100, 0), s, p, &ok).kind, ServerCommand::Kind::kNone);
  EXPECT_FALSE(ok);
}

TEST(CommandLayer, FormatsAsTheProtocol) {
  EXPECT_EQ(FormatCommand({ServerCommand::Kind::kDash, 100, -45, false}), "(dash 100 -45)");
  EXPECT_EQ(FormatCommand({ServerCommand::Kind::kTurn, 0, 33.5, false}), "(turn 33.5)");
  EXPECT_EQ(FormatCommand({ServerCommand::Kind::kKick, 55.25, 10, false}), "(kick 55.25 10)");
  EXPECT_EQ(FormatCommand({}), "");
}

}  // namespace
}  // namespace mimic::env
