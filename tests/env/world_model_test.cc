// The world model without fullstate (common/env/world_model.h) against the simulator's truth,
// with the real visual sensor (sim/protocol/visual.h): localisation from flags on scripted poses,
// the mirrored frame of a right-side agent, the ball and players, forgetting, and the embedded
// environment observing through the sensor (seeded: the same trajectory bit for bit).
#include "common/env/world_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "common/core/hash.h"
#include "common/env/embedded_environment.h"
#include "common/policies/factory.h"
#include "sim/protocol/observation.h"
#include "sim/protocol/visual.h"
#include "tests/testing/status.h"

namespace mimic::env {
namespace {

// One agent in a World, seen through the visual sensor as mimic's client asks (protocol 15,
// synch_see, narrow), and its world model.
class Scene {
 public:
  explicit Scene(soccer::Side side = soccer::Side::kLeft, bool noise = false)
      : params_(Params(noise)), world_(params_, 7), sensor_(params_, 7) {
    if (side == soccer::Side::kRight) (void)*world_.AddPlayer(soccer::Side::kLeft, false);
    me_ = *world_.AddPlayer(side, side == soccer::Side::kRight);
    world_.ChangePlayMode(soccer::PlayMode::kPlayOn);
    sensor_.Connect(me_, 15.0, world_.steps());
    sensor_.SynchSee(me_, 0);
    world_.ChangeView(me_, 0, true, sensor_.visible_angle(me_));
    WorldModelOptions o;
    o.side = side;
    o.unum = world_.player(me_).unum;
    o.goalie = side == soccer::Side::kRight;
    o.team = side == soccer::Side::kLeft ? left_ : right_;
    model_.emplace(world_.params(), o);
  }
  static soccer::ServerParams Params(bool noise) {
    soccer::ServerParams p;
    p.coach = true;
    p.coach_w_referee = false;
    if (!noise) p.DisableNoise();
    return p;
  }
  sim::World& world() { return world_; }
  sim::PlayerId me() const { return me_; }
  const sim::Player& truth() const { return world_.player(me_); }
  WorldModel& model() { return *model_; }
  const world::WorldState& state() const { return state_; }

  // Places the agent (global pose; neck relative to the body), then one step so that the pose
  // is committed, as after a trainer's move.
  void Place(Vec2 pos, double body_deg, double neck_deg) {
    world_.MovePlayer(truth().side, truth().unum, pos, body_deg, Vec2{});
    world_.TurnNeck(me_, neck_deg - Rad2Deg(truth().neck_committed));
    model_->Commanded(ServerCommand{});
    Step(true);
  }
  // A step (the agent's command already given), then the cycle's senses into the model.
  void Step(bool see) {
    world_.Step();
    Observe(see);
  }
  void Observe(bool see) {
    protocol::MakeSenseBody(world_, me_, 15.0, &sense_body_);
    if (see) sensor_.Build(world_, me_, left_, right_, &see_);
    model_->Update(sense_body_, see ? &see_ : nullptr, world::GameMode::kPlayOn, &state_);
  }
  const rcss::See& see() const { return see_; }

 private:
  soccer::ServerParams params_;
  sim::World world_;
  protocol::VisualSensor sensor_;
  const std::string left_ = "base_left";
  const std::string right_ = "base_right";
  sim::PlayerId me_ = -1;
  std::optional<WorldModel> model_;
  rcss::SenseBody sense_body_;
  rcss::See see_;
  world::WorldState state_;
};

TEST(WorldModelTest, LandmarkNamesOfRcssserverSees) {
  // Every landmark a real rcssserver 19.0.0 showed in the captures has a place, and the places
  // are rcssserver's: the corners, the goal posts, the outer flags 5 m beyond the lines.
  int names = 0;
  for (const char* path :
       {"tests/data/rcss19/see/run1.capture", "tests/data/rcss19/see/run2.capture"}) {
    std::ifstream in(path);
    ASSERT_TRUE(in) << path;
    std::string line;
    rcss::SexpDocument scratch;
    rcss::See see;
    while (std::getline(in, line)) {
      const size_t at = line.find("(see ");
      if (at == std::string::npos || line[0] != 'R') continue;
      const std::string text = line.substr(at);
      ASSERT_OK(rcss::ParseSee(text, &scratch, &see));
      for (const rcss::SeenObject& o : see.objects) {
        const bool landmark = !o.player && (o.name.starts_with("(f ") || o.name.starts_with("(g "));
        EXPECT_EQ(LandmarkPosition(o.name).has_value(), landmark) << o.name;
        names += landmark;
      }
    }
  }
  EXPECT_GT(names, 1000);
  EXPECT_EQ(LandmarkPosition("(f r t)"), Vec2(52.5, -34.0));
  EXPECT_EQ(LandmarkPosition("(f g l b)"), Vec2(-52.5, 7.01));
  EXPECT_EQ(LandmarkPosition("(f p r c)"), Vec2(36.0, 0.0));
  EXPECT_EQ(LandmarkPosition("(f t l 30)"), Vec2(-30.0, -39.0));
  EXPECT_EQ(LandmarkPosition("(f b 0)"), Vec2(0.0, 39.0));
  EXPECT_EQ(LandmarkPosition("(f r b 20)"), Vec2(57.5, 20.0));
  EXPECT_EQ(LandmarkPosition("(f l 0)"), Vec2(-57.5, 0.0));
  EXPECT_EQ(LandmarkPosition("(g r)"), Vec2(52.5, 0.0));
  for (const char* bad : {"(f)", "(f x)", "(f t r 15)", "(f r t 40)", "(f t r 60)", "(l r)", "(F)",
                          "(b)", "(f g r c)", "(f p c)", "(g c)", "f c"}) {
    EXPECT_FALSE(LandmarkPosition(bad).has_value()) << bad;
  }
}

// The error bound of one see's localisation (the first, no history): rcssserver 19 rounds a
// flag's direction to a degree and its distance to 0.1 after a log-scale quantisation of 1%
// (halved by its average with the focus point), so a flag d metres away is off by up to
// 0.009 d across and 0.0025 d + 0.05 along, and a head direction off by half a degree moves
// the position by 0.009 of the flags' distance. Over the HFO half (x 0..50, y -30..30, every
// 30.1 degrees of body, three necks) one see in a 60 degree cone stays within these bounds.
constexpr double kFirstSeeMaxError = 0.6;    // metres (0.53 measured)
constexpr double kFirstSeeMeanError = 0.12;  // metres (0.096 measured)
constexpr double kBodyMaxErrorDeg = 1.0;     // degrees (0.58 measured)
constexpr double kTrackedMeanError = 0.10;   // metres, after some cycles of filtering

TEST(WorldModelTest, LocalisesFromFlagsOnScriptedPoses) {
  double max_err = 0, sum = 0, body_max = 0;
  int n = 0;
  for (double x = 0.0; x <= 50.0; x += 10.0) {
    for (double y = -30.0; y <= 30.0; y += 10.0) {
      for (double body = -177.3; body < 180.0; body += 30.1) {
        for (double neck : {-90.0, 0.0, 45.0}) {
          Scene scene;  // a fresh model: the first localisation
          scene.Place({x, y}, body, neck);
          const world::WorldState& s = scene.state();
          ASSERT_FALSE(s.self_invalidated) << x << "," << y << " body " << body << " neck " << neck;
          ASSERT_TRUE(s.self_pos_valid);
          const double err = (s.self.pos - scene.truth().pos).Length();
          max_err = std::max(max_err, err);
          sum += err;
          ++n;
          const double body_err =
              std::fabs(NormalizeDeg(s.self.body_deg - Rad2Deg(scene.truth().body_committed)));
          body_max = std::max(body_max, body_err);
          EXPECT_LT(err, kFirstSeeMaxError)
              << x << "," << y << " body " << body << " neck " << neck;
          EXPECT_DOUBLE_EQ(s.self.neck_deg, neck);
        }
      }
    }
  }
  std::printf("first-see localisation over %d poses: mean %.3f m, max %.3f m, body max %.2f deg\n",
              n, sum / n, max_err, body_max);
  EXPECT_LT(sum / n, kFirstSeeMeanError);
  EXPECT_LT(body_max, kBodyMaxErrorDeg);
}

TEST(WorldModelTest, NeverLocalisedUntilItSeesAndTracksWhileRunning) {
  Scene scene;
  scene.world().MovePlayer(soccer::Side::kLeft, 1, {-5.0, 5.0}, 3.7, Vec2{});
  scene.Step(false);  // sense_body only
  EXPECT_TRUE(scene.state().self_invalidated);
  EXPECT_FALSE(scene.state().self_pos_valid);
  EXPECT_FALSE(scene.state().self_vel_valid);
  // Running along +x with a see every cycle: the filter keeps it closer than one see does.
  double sum = 0;
  int n = 0;
  for (int t = 0; t < 40; ++t) {
    scene.world().Dash(scene.me(), 100.0, 0.0);
    scene.model().Commanded({ServerCommand::Kind::kDash, 100.0, 0.0, false});
    scene.Step(true);
    EXPECT_FALSE(scene.state().self_invalidated);
    if (t >= 10) {
      sum += (scene.state().self.pos - scene.truth().pos).Length();
      ++n;
      EXPECT_LT((scene.state().self.vel - scene.truth().vel).Length(), 0.03) << t;
    }
  }
  EXPECT_LT(sum / n, kTrackedMeanError);
  // Without sees it dead-reckons from sense_body's speed: still valid for 19 cycles, then not.
  for (int t = 1; t < WorldModel::kSelfPosValidCycles; ++t) {
    scene.Step(false);
    EXPECT_TRUE(scene.state().self_pos_valid) << t;
  }
  EXPECT_LT((scene.state().self.pos - scene.truth().pos).Length(), 0.3);
  scene.Step(false);
  EXPECT_FALSE(scene.state().self_pos_valid);
  EXPECT_FALSE(scene.state().self_invalidated);  // localised once: landmarks stay on
}

TEST(WorldModelTest, RightSideIsMirrored) {
  Scene scene(soccer::Side::kRight);
  // Globally at (45, -6) facing -x (toward the left goal): in its own frame (-45, 6) facing +x.
  scene.world().MoveBall({30.0, -3.0}, Vec2{});
  scene.world().MovePlayer(soccer::Side::kLeft, 1, {20.0, -4.0}, 90.0, Vec2{});
  scene.Place({45.0, -6.0}, 180.0, 0.0);
  const world::WorldState& s = scene.state();
  EXPECT_NEAR(s.self.pos.x, -45.0, 0.3);
  EXPECT_NEAR(s.self.pos.y, 6.0, 0.3);
  EXPECT_NEAR(NormalizeDeg(s.self.body_deg), 0.0, 1.0);
  ASSERT_TRUE(s.ball.pos_valid);
  EXPECT_NEAR(s.ball.pos.x, -30.0, 0.6);
  EXPECT_NEAR(s.ball.pos.y, 3.0, 0.6);
  // The left player is an opponent, mirrored, facing -y in the own frame.
  ASSERT_EQ(s.num_opponents, 1);
  EXPECT_EQ(s.num_teammates, 0);
  EXPECT_EQ(s.opponents[0].side, soccer::Side::kLeft);
  EXPECT_EQ(s.opponents[0].unum, 1);
  EXPECT_NEAR(s.opponents[0].pos.x, -20.0, 0.8);
  EXPECT_NEAR(s.opponents[0].pos.y, 4.0, 0.8);
  EXPECT_NEAR(NormalizeDeg(s.opponents[0].body_deg + 90.0), 0.0, 2.0);
}

TEST(WorldModelTest, BallAndPlayersFromTheSeeAgainstTheTruth) {
  Scene scene;
  sim::World& w = scene.world();
  const sim::PlayerId keeper = *w.AddPlayer(soccer::Side::kRight, true);
  w.MovePlayer(soccer::Side::kRight, 1, {48.0, 2.0}, 180.0, Vec2{});
  w.MoveBall({30.0, 1.0}, {1.2, 0.3});
  scene.Place({25.0, 0.0}, 10.0, 0.0);
  double ball_err = 0, vel_err = 0;
  int n = 0;
  for (int t = 0; t < 15; ++t) {
    // The keeper walks up; the agent's neck follows the ball.
    w.Dash(keeper, 40.0, 0.0);
    const double neck = scene.model().NeckMoment(ServerCommand{});
    w.TurnNeck(scene.me(), neck);
    scene.model().Commanded(ServerCommand{});
    scene.Step(true);
    const world::WorldState& s = scene.state();
    ASSERT_TRUE(s.ball.pos_valid) << t;
    EXPECT_TRUE(s.ball.seen_this_cycle) << t;
    const double d = (w.ball().pos - scene.truth().pos).Length();
    EXPECT_LT((s.ball.pos - w.ball().pos).Length(), 0.03 * d + 0.2) << t;
    ball_err += (s.ball.pos - w.ball().pos).Length();
    if (s.ball.vel_valid) vel_err += (s.ball.vel - w.ball().vel).Length();
    ++n;
    ASSERT_EQ(s.num_opponents, 1) << t;
    const world::PlayerState& k = s.opponents[0];
    EXPECT_EQ(k.unum, 1);
    EXPECT_TRUE(k.goalie);
    EXPECT_EQ(k.side, soccer::Side::kRight);
    EXPECT_LT((k.pos - w.player(keeper).pos).Length(), 0.05 * (k.pos - s.self.pos).Length() + 0.3)
        << t;
    EXPECT_NEAR(NormalizeDeg(k.body_deg - 180.0), 0.0, 2.0);
  }
  std::printf("ball: mean position error %.3f m, mean velocity error %.3f m/cycle\n", ball_err / n,
              vel_err / n);
  EXPECT_LT(vel_err / n, 0.05);
}

TEST(WorldModelTest, ForgetsWhatIsNotThere) {
  Scene scene;
  sim::World& w = scene.world();
  const sim::PlayerId other = *w.AddPlayer(soccer::Side::kRight, false);
  w.MovePlayer(soccer::Side::kRight, 1, {35.0, 0.0}, 0.0, Vec2{});
  w.MoveBall({30.0, 0.0}, Vec2{});
  scene.Place({20.0, 0.0}, 0.0, 0.0);
  ASSERT_EQ(scene.state().num_opponents, 1);
  ASSERT_TRUE(scene.state().ball.pos_valid);
  // Taken away where the agent looks: the ball is forgotten at the next see, the player at the
  // second (it should have been seen in both).
  w.RemovePlayer(other);
  w.MoveBall({30.0, 30.0}, Vec2{});  // out of the cone
  scene.Step(true);
  EXPECT_EQ(scene.state().num_opponents, 1);
  EXPECT_FALSE(scene.state().ball.pos_valid);
  EXPECT_FALSE(scene.state().ball.vel_valid);
  scene.Step(true);
  EXPECT_EQ(scene.state().num_opponents, 0);

  // Out of sight behind the agent: a player is kept (predicted) for kPlayerMemoryCycles.
  Scene back;
  back.world().AddPlayer(soccer::Side::kRight, false);
  back.world().MovePlayer(soccer::Side::kRight, 1, {30.0, 0.0}, 0.0, Vec2{});
  back.world().MoveBall({32.0, 0.0}, Vec2{});
  back.Place({20.0, 0.0}, 0.0, 0.0);
  ASSERT_EQ(back.state().num_opponents, 1);
  back.world().MovePlayer(soccer::Side::kLeft, 1, {20.0, 0.0}, 180.0, Vec2{});  // turn away
  for (int t = 1; t <= WorldModel::kPlayerMemoryCycles; ++t) {
    back.Step(true);
    ASSERT_EQ(back.state().num_opponents, 1) << t;
    EXPECT_EQ(back.state().ball.pos_valid, t < WorldModel::kBallPosValidCycles) << t;
    EXPECT_FALSE(back.state().ball.seen_this_cycle);
  }
  back.Step(true);
  EXPECT_EQ(back.state().num_opponents, 0);
}

TEST(WorldModelTest, FarPlayersWithoutNumbersAreMatchedOrKeptUnknown) {
  // Protocol 15: a player 40-60 m away keeps its team but loses its number (always beyond
  // unum_too_far_length 40): tracked, but with unum 0 (the features skip it).
  Scene scene;
  sim::World& w = scene.world();
  w.AddPlayer(soccer::Side::kRight, false);
  w.MovePlayer(soccer::Side::kRight, 1, {52.0, 0.0}, 0.0, Vec2{});
  scene.Place({5.0, 0.0}, 0.0, 0.0);
  ASSERT_EQ(scene.state().num_opponents, 1);
  EXPECT_EQ(scene.state().opponents[0].unum, 0);
  EXPECT_FALSE(scene.state().opponents[0].vel_valid);
  // Walking up to it: the number comes, on the same track (one opponent, never two).
  for (int t = 0; t < 40 && scene.state().opponents[0].unum == 0; ++t) {
    w.MovePlayer(soccer::Side::kLeft, 1, scene.truth().pos + Vec2{1.0, 0.0}, 0.0, Vec2{});
    scene.model().Commanded(ServerCommand{});
    scene.Step(true);
    ASSERT_EQ(scene.state().num_opponents, 1) << t;
  }
  EXPECT_EQ(scene.state().opponents[0].unum, 1);
}

TEST(WorldModelTest, AFailedKickMovesTheBallBeyondReach) {
  // sense_body counts only the kicks that happened: a kick the ball was out of reach for puts
  // the model's ball beyond the kickable area, whatever the quantised see suggested.
  Scene scene;
  sim::World& w = scene.world();
  const double reach = w.params().kickable_area();
  w.MoveBall({20.0 + reach + 0.03, 0.0}, Vec2{});
  scene.Place({20.0, 0.0}, 0.0, 0.0);
  const ServerCommand kick{ServerCommand::Kind::kKick, 50.0, 0.0, false};
  w.Kick(scene.me(), 50.0, 0.0);
  scene.model().Commanded(kick);
  scene.Step(false);
  EXPECT_GT((scene.state().ball.pos - scene.state().self.pos).Length(), reach);
  EXPECT_LT(w.ball().vel.Length(), 1e-9);  // the server did not kick
}

struct Measured {
  double self_sum = 0, self_max = 0, ball_sum = 0;
  int steps = 0, ball_steps = 0, ball_invalid = 0;
  Fnv1a hash;
};

// Trials of a teacher against the keeper without fullstate, the offense agent's WorldState
// against the simulator.
Measured PlayWithoutFullstate(int trials, uint64_t seed) {
  Measured m;
  for (int k = 0; k < trials; ++k) {
    std::unique_ptr<world::Policy> keeper = policies::MakeKeeper(seed + k);
    EmbeddedOptions o;
    o.task = Task::kKeeper;
    o.trial.seed = seed + k;
    o.sim_seed = seed + k;
    o.fullstate = false;
    EmbeddedEnvironment env(o, keeper.get());
    auto teacher = policies::MakeTeacher("stochastic", seed + k);
    EXPECT_OK(teacher);
    EXPECT_OK(env.Reset());
    world::TrialStatus status = world::TrialStatus::kInGame;
    while (status == world::TrialStatus::kInGame) {
      const world::WorldState& s = env.State();
      const sim::Player& me = env.world().player(0);
      const double e = (s.self.pos - me.pos).Length();
      m.self_sum += e;
      m.self_max = std::max(m.self_max, e);
      ++m.steps;
      if (s.ball.pos_valid) {
        m.ball_sum += (s.ball.pos - env.world().ball().pos).Length();
        ++m.ball_steps;
      } else {
        ++m.ball_invalid;
      }
      for (double v : {s.self.pos.x, s.self.pos.y, s.self.body_deg, s.ball.pos.x, s.ball.pos.y,
                       me.pos.x, me.pos.y}) {
        m.hash.Add(v);
      }
      env.Act((*teacher)->Act(s));
      status = env.Step();
    }
    m.hash.Add(static_cast<int64_t>(status));
  }
  return m;
}

TEST(WorldModelTest, EmbeddedTrialsWithoutFullstate) {
  const Measured m = PlayWithoutFullstate(40, 1);
  std::printf(
      "embedded keeper task without fullstate, %d steps: self mean %.3f m max %.3f m; ball mean "
      "%.3f m "
      "(%d steps valid, %d not)\n",
      m.steps, m.self_sum / m.steps, m.self_max, m.ball_sum / m.ball_steps, m.ball_steps,
      m.ball_invalid);
  EXPECT_GT(m.steps, 40 * 20);
  EXPECT_LT(m.self_sum / m.steps, 0.2);
  EXPECT_LT(m.ball_sum / m.ball_steps, 0.3);
  EXPECT_LT(m.ball_invalid, m.steps / 5);
  // Seeded: the same trials give the same trajectory, bit for bit; other seeds another.
  EXPECT_EQ(PlayWithoutFullstate(40, 1).hash.value(), m.hash.value());
  EXPECT_NE(PlayWithoutFullstate(40, 2).hash.value(), m.hash.value());
}

}  // namespace
}  // namespace mimic::env
