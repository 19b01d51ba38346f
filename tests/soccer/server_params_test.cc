#include "common/soccer/server_params.h"

#include <gtest/gtest.h>

#include "tests/testing/status.h"

namespace mimic::soccer {
namespace {

TEST(ServerParams, DefaultsOfRcssserver19) {
  ServerParams p;
  EXPECT_DOUBLE_EQ(p.kickable_area(), 1.085);
  EXPECT_DOUBLE_EQ(p.back_dash_rate, 0.7);
  EXPECT_DOUBLE_EQ(p.min_dash_power, 0.0);
  EXPECT_DOUBLE_EQ(p.dash_angle_step, 1.0);
  EXPECT_EQ(p.half_time_cycles(), 3000);
  EXPECT_TRUE(p.referees_on());
}

TEST(ServerParams, SetByName) {
  ServerParams p;
  ASSERT_OK(SetServerParam(p, "player_rand", "0"));
  EXPECT_DOUBLE_EQ(p.player_rand, 0.0);
  ASSERT_OK(SetServerParam(p, "synch_mode", "true"));
  EXPECT_TRUE(p.synch_mode);
  ASSERT_OK(SetServerParam(p, "synch_mode", "0"));
  EXPECT_FALSE(p.synch_mode);
  ASSERT_OK(SetServerParam(p, "port", "7000"));
  EXPECT_EQ(p.port, 7000);
}

TEST(ServerParams, RefusesBadInputAndKeepsTheOldValue) {
  ServerParams p;
  const Status unknown = SetServerParam(p, "no_such_param", "1");
  EXPECT_EQ(unknown.code(), Status::Code::kNotFound);
  EXPECT_NE(unknown.message().find("no_such_param"), std::string::npos);
  EXPECT_FALSE(SetServerParam(p, "port", "60x0").ok());
  EXPECT_FALSE(SetServerParam(p, "ball_decay", "nan").ok());
  EXPECT_FALSE(SetServerParam(p, "ball_decay", "1.5").ok());
  EXPECT_FALSE(SetServerParam(p, "synch_mode", "maybe").ok());
  EXPECT_FALSE(SetServerParam(p, "port", "70000").ok());
  EXPECT_EQ(p.port, 6000);
  EXPECT_DOUBLE_EQ(p.ball_decay, 0.94);
}

TEST(ServerParams, ListHasEveryParameterOnce) {
  ServerParams p;
  const auto list = ListServerParams(p);
  EXPECT_GT(list.size(), 100u);
  for (size_t i = 0; i < list.size(); ++i) {
    for (size_t j = i + 1; j < list.size(); ++j) EXPECT_NE(list[i].name, list[j].name);
  }
}

}  // namespace
}  // namespace mimic::soccer
