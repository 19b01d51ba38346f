// The two environments: embedded and through a server (mimic-server over UDP) give the same
// trajectories with noise off for the same seeds; trials end with HFO's statuses.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "common/env/embedded_environment.h"
#include "common/env/rcss_environment.h"
#include "common/env/rcss_player_environment.h"
#include "common/policies/factory.h"
#include "evaluator/evaluation.h"
#include "hfo/trainer.h"
#include "sim/server/udp_server.h"
#include "tests/testing/ports.h"
#include "tests/testing/status.h"

namespace mimic::env {
namespace {

struct Step {
  Vec2 self, ball;
  double body;
  bool operator==(const Step&) const = default;
};

struct PlayedTrial {
  std::vector<Step> steps;
  std::vector<world::TrialStatus> statuses;
};

PlayedTrial Play(Environment& env, world::Policy& policy, int trials) {
  PlayedTrial r;
  for (int t = 0; t < trials; ++t) {
    EXPECT_OK(env.Reset()) << env.last_error().ToString();
    policy.BeginTrial();
    world::TrialStatus s = world::TrialStatus::kInGame;
    while (s == world::TrialStatus::kInGame) {
      const world::WorldState& st = env.State();
      r.steps.push_back({st.self.pos, st.ball.pos, st.self.body_deg});
      env.Act(policy.Act(st));
      s = env.Step();
    }
    r.statuses.push_back(s);
    if (s == world::TrialStatus::kServerDown) break;
  }
  return r;
}

class ServerFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    server::UdpServerOptions o;
    o.params.port = o.params.coach_port = o.params.olcoach_port = 0;
    o.params.synch_mode = true;
    o.params.coach = true;
    o.params.fullstate_l = o.params.fullstate_r = Fullstate();
    o.params.DisableNoise();
    o.stats_interval_s = 0;
    auto s = server::UdpServer::Create(o);
    ASSERT_OK(s);
    server_ = std::move(*s);
    thread_ = std::thread([this] { server_->Run(); });
  }
  void TearDown() override {
    server_->Stop();
    thread_.join();
  }
  virtual bool Fullstate() const { return true; }
  RcssOptions Remote(Task task, uint64_t seed) const {
    RcssOptions o;
    o.task = task;
    o.port = server_->player_port();
    o.coach_port = server_->coach_port();
    o.trial.seed = seed;
    return o;
  }
  static EmbeddedOptions Embedded(Task task, uint64_t seed) {
    EmbeddedOptions o;
    o.task = task;
    o.params.DisableNoise();
    o.trial.seed = seed;
    o.precision = ObservationPrecision::kFullstate;  // what a client reading fullstate sees
    return o;
  }
  std::unique_ptr<server::UdpServer> server_;
  std::thread thread_;
};

TEST_F(ServerFixture, EmbeddedAndServerGiveTheSameTrajectoryEmptyGoal) {
  auto remote = RcssEnvironment::Create(Remote(Task::kEmptyGoal, 5), nullptr);
  ASSERT_OK(remote);
  EmbeddedEnvironment local(Embedded(Task::kEmptyGoal, 5), nullptr);
  auto p1 = policies::MakeTeacher("deterministic", 1);
  auto p2 = policies::MakeTeacher("deterministic", 1);
  const PlayedTrial a = Play(**remote, **p1, 8);
  const PlayedTrial b = Play(local, **p2, 8);
  ASSERT_EQ(a.statuses, b.statuses);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (size_t i = 0; i < a.steps.size(); ++i) ASSERT_EQ(a.steps[i], b.steps[i]) << "step " << i;
  EXPECT_GT(a.steps.size(), 8u * 30u);
}

TEST_F(ServerFixture, EmbeddedAndServerGiveTheSameTrajectoryAgainstTheKeeper) {
  auto k1 = policies::MakeKeeper(3);
  auto k2 = policies::MakeKeeper(3);
  ASSERT_TRUE(k1 && k2) << "the keeper is not implemented";
  auto remote = RcssEnvironment::Create(Remote(Task::kKeeper, 9), k1.get());
  ASSERT_OK(remote);
  EmbeddedEnvironment local(Embedded(Task::kKeeper, 9), k2.get());
  auto p1 = policies::MakeTeacher("stochastic", 4);
  auto p2 = policies::MakeTeacher("stochastic", 4);
  ASSERT_OK(p1);
  ASSERT_OK(p2);
  const PlayedTrial a = Play(**remote, **p1, 6);
  const PlayedTrial b = Play(local, **p2, 6);
  ASSERT_EQ(a.statuses, b.statuses);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (size_t i = 0; i < a.steps.size(); ++i) ASSERT_EQ(a.steps[i], b.steps[i]) << "step " << i;
  EXPECT_GT(a.steps.size(), 6u * 10u);  // equal because both played, not because neither did
}

TEST_F(ServerFixture, RefusesAServerWithReferees) {
  // This fixture's server has coach=true; a player on a second, refereed server is refused.
  server::UdpServerOptions o;
  o.params.port = o.params.coach_port = o.params.olcoach_port = 0;
  o.params.synch_mode = true;
  o.params.coach_w_referee = true;
  o.params.fullstate_l = true;
  o.stats_interval_s = 0;
  auto s = server::UdpServer::Create(o);
  ASSERT_OK(s);
  std::thread t([&] { (*s)->Run(); });
  RcssOptions r;
  r.port = (*s)->player_port();
  r.coach_port = (*s)->coach_port();
  auto env = RcssEnvironment::Create(r, nullptr);
  (*s)->Stop();
  t.join();
  ASSERT_FALSE(env.ok());
  EXPECT_NE(env.status().message().find("server::coach=true"), std::string::npos) << env.status().ToString();
}

// A server that sends no fullstate (fullstate_l and fullstate_r off): the players build their
// WorldState from the server's see messages (world_model.h), the trial rules judge from the
// trainer's see_global.
class NoFullstateServer : public ServerFixture {
 protected:
  bool Fullstate() const override { return false; }
};

TEST_F(NoFullstateServer, FullstateClientsAreRefused) {
  auto env = RcssEnvironment::Create(Remote(Task::kEmptyGoal, 5), nullptr);
  ASSERT_FALSE(env.ok());
  EXPECT_NE(env.status().message().find("server::fullstate_l=true"), std::string::npos);
}

TEST_F(NoFullstateServer, TeacherScoresFromSeesAlone) {
  RcssOptions o = Remote(Task::kEmptyGoal, 5);
  o.fullstate = false;
  auto remote = RcssEnvironment::Create(o, nullptr);
  ASSERT_OK(remote);
  auto teacher = policies::MakeTeacher("stochastic", 1);
  ASSERT_OK(teacher);
  int goals = 0, localised = 0, steps = 0;
  for (int t = 0; t < 10; ++t) {
    ASSERT_OK((*remote)->Reset());
    world::TrialStatus s = world::TrialStatus::kInGame;
    while (s == world::TrialStatus::kInGame) {
      const world::WorldState& st = (*remote)->State();
      localised += !st.self_invalidated && st.self_pos_valid;
      ++steps;
      ASSERT_LT(std::fabs(st.self.pos.x), 60.0);
      ASSERT_LT(std::fabs(st.self.pos.y), 45.0);
      (*remote)->Act((*teacher)->Act(st));
      s = (*remote)->Step();
    }
    ASSERT_NE(s, world::TrialStatus::kServerDown) << (*remote)->last_error().ToString();
    goals += s == world::TrialStatus::kGoal;
  }
  EXPECT_GE(goals, 8);
  EXPECT_EQ(localised, steps);  // a see in the dead cycle already localises
}

TEST_F(NoFullstateServer, KeeperTaskWithBothPlayersOnSees) {
  auto keeper = policies::MakeKeeper(3);
  RcssOptions o = Remote(Task::kKeeper, 9);
  o.fullstate = false;
  auto remote = RcssEnvironment::Create(o, keeper.get());
  ASSERT_OK(remote);
  auto teacher = policies::MakeTeacher("stochastic", 4);
  ASSERT_OK(teacher);
  int keeper_sees_ball = 0, keeper_sees_striker = 0, keeper_knows_number = 0, steps = 0;
  const PlayedTrial r = Play(**remote, **teacher, 6);
  ASSERT_EQ(r.statuses.size(), 6u);
  for (world::TrialStatus s : r.statuses) EXPECT_NE(s, world::TrialStatus::kServerDown);
  // Once more, looking at the keeper's view: the striker (an opponent, its own frame) and the ball.
  ASSERT_OK((*remote)->Reset());
  for (world::TrialStatus s = world::TrialStatus::kInGame; s == world::TrialStatus::kInGame;
       ++steps) {
    const world::WorldState* k = (*remote)->KeeperState();
    ASSERT_NE(k, nullptr);
    keeper_sees_ball += k->ball.pos_valid;
    // Tracked; its number only within 20 to 40 m (protocol 15's unum_far_length and
    // unum_too_far_length), so not from the first cycles of a trial.
    keeper_sees_striker += k->num_opponents >= 1;
    keeper_knows_number += k->num_opponents >= 1 && k->opponents[0].unum == 1;
    EXPECT_LT(k->self.pos.x, -30.0);  // the keeper's own goal is at x = -52.5 in its frame
    (*remote)->Act((*teacher)->Act((*remote)->State()));
    s = (*remote)->Step();
  }
  EXPECT_GT(keeper_sees_ball, steps / 2);
  EXPECT_GT(keeper_sees_striker, steps * 9 / 10);
  EXPECT_GT(keeper_knows_number, steps / 4);
}

TEST(NoFullstatePlayer, PlayerUnderAnHfoTrainerTakesItsWord) {
  // An HFO launcher's trainer runs the trials (hfo/trainer.h); the player, on sees alone, has no
  // true state to judge by: each trial ends when it hears the trainer's status, one cycle late.
  // The trainer takes the port after the players', as an HFO launcher's server has it.
  std::unique_ptr<server::UdpServer> server;
  for (int attempt = 0; attempt < 5 && !server; ++attempt) {
    server::UdpServerOptions o;
    o.params.port = test::FreeTcpPort();
    o.params.coach_port = o.params.port + 1;
    o.params.olcoach_port = o.params.port + 2;
    o.params.synch_mode = true;
    o.params.coach = true;
    // mimic-hfo's trainer asks the server for fullstate (its keeper NPC and Python agents play
    // on it); this player does not read it.
    o.params.fullstate_l = o.params.fullstate_r = true;
    o.params.DisableNoise();
    o.stats_interval_s = 0;
    if (auto s = server::UdpServer::Create(o); s.ok()) server = std::move(*s);
  }
  ASSERT_TRUE(server);
  std::thread serve([&] { server->Run(); });
  struct Stop {
    server::UdpServer* server;
    std::thread* thread;
    ~Stop() {
      server->Stop();
      thread->join();
    }
  } stop{server.get(), &serve};
  launch::TrainerOptions t;
  t.port = server->player_port();
  t.trials = 6;
  t.seed = 3;
  t.wait_timeout_s = 10;
  auto trainer = launch::Trainer::Connect(t);
  ASSERT_OK(trainer);
  std::thread run([&] { EXPECT_OK((*trainer)->Run([] { return false; }, nullptr)); });
  RcssPlayerOptions p;
  p.port = server->player_port();
  p.fullstate = false;
  auto player = RcssPlayerEnvironment::Create(p);
  ASSERT_OK(player);
  auto teacher = policies::MakeTeacher("stochastic", 2);
  ASSERT_OK(teacher);
  int goals = 0, trials = 0;
  while ((*player)->Reset().ok()) {
    world::TrialStatus s = world::TrialStatus::kInGame;
    while (s == world::TrialStatus::kInGame) {
      (*player)->Act((*teacher)->Act((*player)->State()));
      s = (*player)->Step();
    }
    EXPECT_NE(s, world::TrialStatus::kServerDown) << (*player)->last_error().ToString();
    if (s == world::TrialStatus::kServerDown) break;
    goals += s == world::TrialStatus::kGoal;
    ++trials;
  }
  run.join();
  EXPECT_TRUE((*player)->finished());
  EXPECT_EQ(trials, 6);
  EXPECT_EQ(goals, (*trainer)->counts().goals);  // the trainer's word, trial for trial
  EXPECT_GE(goals, 4);
  EXPECT_EQ((*player)->late_statuses(), 6);
  EXPECT_EQ((*player)->disagreements(), 0);
}

TEST(EmbeddedEnvironment, DeterministicTeacherScoresOnTheEmptyGoal) {
  EmbeddedOptions o;  // noise on
  o.trial.seed = 11;
  EmbeddedEnvironment env(o, nullptr);
  auto teacher = policies::MakeTeacher("deterministic", 1);
  auto s = evaluator::RunTrials(env, **teacher, 200);
  ASSERT_OK(s);
  EXPECT_GE(s->goal_pct(), 97.0);
  EXPECT_GT(s->mean_goal_steps, 55.0);
  EXPECT_LT(s->mean_goal_steps, 85.0);
}

TEST(EmbeddedEnvironment, SameSeedSameTrialsNoiseOn) {
  EmbeddedOptions o;
  o.trial.seed = 3;
  o.sim_seed = 4;
  EmbeddedEnvironment a(o, nullptr), b(o, nullptr);
  auto p1 = policies::MakeTeacher("deterministic", 1);
  auto p2 = policies::MakeTeacher("deterministic", 1);
  const PlayedTrial ra = Play(a, **p1, 20), rb = Play(b, **p2, 20);
  EXPECT_EQ(ra.statuses, rb.statuses);
  EXPECT_TRUE(ra.steps == rb.steps);
}

TEST(EmbeddedEnvironment, StepReturnsTheTerminalObservationAndResetPlaysOneDeadCycle) {
  EmbeddedOptions o;
  o.params.DisableNoise();
  EmbeddedEnvironment env(o, nullptr);
  auto teacher = policies::MakeTeacher("deterministic", 1);
  ASSERT_OK(env.Reset());
  const int64_t start = env.State().cycle;
  world::TrialStatus s = world::TrialStatus::kInGame;
  while (s == world::TrialStatus::kInGame) {
    env.Act((*teacher)->Act(env.State()));
    s = env.Step();
  }
  EXPECT_EQ(s, world::TrialStatus::kGoal);
  EXPECT_GT(env.State().ball.pos.x, 52.5) << "the observation is the terminal one";
  const int64_t end = env.State().cycle;
  EXPECT_EQ(end - start, env.trial_steps());
  ASSERT_OK(env.Reset());
  EXPECT_EQ(env.State().cycle, end + 1) << "exactly one dead cycle";
  EXPECT_LT(env.State().ball.pos.x, 10.6);
}

}  // namespace
}  // namespace mimic::env
