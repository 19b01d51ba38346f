// The tasks' one home: names, features, the seeding scheme, the environments built for them and
// their protobuf form.
#include "common/env/task.h"

#include <gtest/gtest.h>

#include <vector>

#include "common/core/rng.h"
#include "common/env/proto_enums.h"
#include "common/env/task_environment.h"
#include "common/features/profile_proto.h"
#include "common/policies/factory.h"
#include "tests/testing/status.h"

namespace mimic::env {
namespace {

TEST(Task, NamesRoundTrip) {
  for (Task t : {Task::kEmptyGoal, Task::kKeeper}) {
    auto back = ParseTask(TaskName(t));
    ASSERT_OK(back);
    EXPECT_EQ(*back, t);
  }
  EXPECT_EQ(*ParseTask("1v1"), Task::kKeeper);
  EXPECT_EQ(*ParseTask("1v0"), Task::kEmptyGoal);
  const auto bad = ParseTask("keepaway");
  EXPECT_EQ(bad.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("empty-goal or keeper"), std::string::npos);
}

TEST(Task, FeaturesAreThePapers58And66) {
  EXPECT_EQ(FeatureSpecOf(Task::kEmptyGoal, features::FeatureProfile::kPaper).Size(), 58);
  EXPECT_EQ(FeatureSpecOf(Task::kKeeper, features::FeatureProfile::kPaper).Size(), 66);
  EXPECT_EQ(FeatureSpecOf(Task::kKeeper, features::FeatureProfile::kPaper).num_opponents, 1);
  EXPECT_EQ(FeatureSpecOf(Task::kEmptyGoal, features::FeatureProfile::kCurrent).num_teammates, 0);
  // The field a snapshot must have been trained for: the keeper as the one opponent.
  EXPECT_EQ(FieldOf(Task::kKeeper).opponents, 1);
  EXPECT_EQ(FieldOf(Task::kKeeper).teammates, 0);
  EXPECT_EQ(FieldOf(Task::kEmptyGoal).opponents, 0);
}

TEST(Task, SeedsFollowTheDocumentedScheme) {
  const uint64_t seed = 42, stream = 3, k = 17;
  const uint64_t trial = Rng::DeriveSeed(Rng::DeriveSeed(seed, stream), k);
  const TrialSeeds s = SeedsFor(seed, stream, k);
  EXPECT_EQ(s.placement, Rng::DeriveSeed(trial, 1));
  EXPECT_EQ(s.simulator, Rng::DeriveSeed(trial, 2));
  EXPECT_EQ(s.policy, Rng::DeriveSeed(trial, 3));
  EXPECT_EQ(s.keeper, Rng::DeriveSeed(trial, 4));
  // Streams and trials are apart.
  EXPECT_NE(SeedsFor(seed, stream, k + 1).placement, s.placement);
  EXPECT_NE(SeedsFor(seed, stream + 1, k).placement, s.placement);
  EXPECT_NE(SeedsFor(seed, kEvaluationStream, k).placement, SeedsFor(seed, 1, k).placement);
}

// Plays trial `trial_id` of a fresh environment (after playing `before` trials from trial 0 when
// before > 0) with the deterministic teacher, recording the agent's and the ball's positions.
std::vector<double> Trajectory(const TaskOptions& options, uint64_t trial_id, int before) {
  auto env = TaskEnvironment::Create(options, before > 0 ? 0 : trial_id);
  EXPECT_OK(env);
  auto teacher = policies::MakeTeacher("deterministic", 0);
  EXPECT_OK(teacher);
  for (int t = 0; t < before; ++t) {
    EXPECT_OK((*env)->Reset());
    while ((*env)->Step() == world::TrialStatus::kInGame) {
      (*env)->Act((*teacher)->Act((*env)->State()));
    }
  }
  if (before > 0) (*env)->set_next_trial_id(trial_id);
  EXPECT_OK((*env)->Reset());
  EXPECT_EQ((*env)->trial_id(), trial_id);
  EXPECT_EQ((*env)->next_trial_id(), trial_id + 1);
  std::vector<double> out;
  world::TrialStatus status = world::TrialStatus::kInGame;
  for (int step = 0; step < 400 && status == world::TrialStatus::kInGame; ++step) {
    const world::WorldState& s = (*env)->State();
    out.insert(out.end(), {s.self.pos.x, s.self.pos.y, s.ball.pos.x, s.ball.pos.y});
    if (const world::WorldState* k = (*env)->KeeperState()) out.push_back(k->self.pos.x);
    (*env)->Act((*teacher)->Act(s));
    status = (*env)->Step();
  }
  out.push_back(static_cast<double>(status));
  return out;
}

TEST(TaskEnvironment, TrialKPlaysTheSameWhateverCameBefore) {
  TaskOptions o;
  o.task = Task::kKeeper;
  o.seed = 9;
  o.stream = 2;
  const std::vector<double> alone = Trajectory(o, 3, 0);
  const std::vector<double> after_others = Trajectory(o, 3, 2);
  ASSERT_GT(alone.size(), 20u);
  EXPECT_EQ(alone, after_others);
  EXPECT_NE(Trajectory(o, 4, 0), alone);  // another trial is another trial
  TaskOptions other_stream = o;
  other_stream.stream = kEvaluationStream;
  EXPECT_NE(Trajectory(other_stream, 3, 0), alone);
}

// Plays `env` to its trial's end with the deterministic teacher, recording as Trajectory does.
std::vector<double> PlayOut(TaskEnvironment* env) {
  auto teacher = policies::MakeTeacher("deterministic", 0);
  EXPECT_OK(teacher);
  std::vector<double> out;
  world::TrialStatus status = world::TrialStatus::kInGame;
  for (int step = 0; step < 400 && status == world::TrialStatus::kInGame; ++step) {
    const world::WorldState& s = env->State();
    out.insert(out.end(), {s.self.pos.x, s.self.pos.y, s.ball.pos.x, s.ball.pos.y});
    if (const world::WorldState* k = env->KeeperState()) out.push_back(k->self.pos.x);
    env->Act((*teacher)->Act(s));
    status = env->Step();
  }
  out.push_back(static_cast<double>(status));
  out.push_back(env->trial_steps());
  return out;
}

// A fork mid-trial plays on exactly as the original does, and playing it leaves the original as
// it was: the original then plays on as an environment that was never forked. Keeper task
// (the keeper and its generator are copied), with and without fullstate (the world models).
TEST(TaskEnvironment, AForkPlaysOnAsTheOriginalAndLeavesItUntouched) {
  for (bool no_fullstate : {false, true}) {
    SCOPED_TRACE(no_fullstate ? "world models" : "fullstate");
    TaskOptions o;
    o.task = Task::kKeeper;
    o.seed = 4;
    o.no_fullstate = no_fullstate;
    auto teacher = policies::MakeTeacher("deterministic", 0);
    ASSERT_OK(teacher);
    auto played = TaskEnvironment::Create(o, 2);
    auto never_forked = TaskEnvironment::Create(o, 2);
    ASSERT_OK(played);
    ASSERT_OK(never_forked);
    for (TaskEnvironment* env : {played->get(), never_forked->get()}) {
      ASSERT_OK(env->Reset());
      for (int step = 0; step < 15; ++step) {
        env->Act((*teacher)->Act(env->State()));
        ASSERT_EQ(env->Step(), world::TrialStatus::kInGame);
      }
    }
    std::unique_ptr<TaskEnvironment> fork = (*played)->Fork();
    ASSERT_NE(fork, nullptr);
    EXPECT_EQ(fork->trial_id(), (*played)->trial_id());
    EXPECT_EQ(fork->trial_steps(), 15);
    const std::vector<double> forked = PlayOut(fork.get());
    ASSERT_GT(forked.size(), 20u);
    EXPECT_EQ(PlayOut(played->get()), forked);
    EXPECT_EQ(PlayOut(never_forked->get()), forked);
  }
}

// A fork reseeded (ReseedNoise) is another sample of the future: the same seed the same sample.
TEST(TaskEnvironment, AReseededForkDrawsThatSeedsNoise) {
  TaskOptions o;
  o.seed = 6;
  auto env = TaskEnvironment::Create(o);
  ASSERT_OK(env);
  ASSERT_OK((*env)->Reset());
  auto reseeded = [&](uint64_t seed) {
    std::unique_ptr<TaskEnvironment> fork = (*env)->Fork();
    fork->ReseedNoise(seed);
    return PlayOut(fork.get());
  };
  const std::vector<double> same = PlayOut((*env)->Fork().get());
  const std::vector<double> a = reseeded(11);
  EXPECT_EQ(reseeded(11), a);
  EXPECT_NE(a, same);
  EXPECT_NE(reseeded(12), a);
  EXPECT_EQ(PlayOut(env->get()), same);
}

TEST(TaskEnvironment, SeedsAreThoseOfTheTrialInProgress) {
  TaskOptions o;
  o.seed = 5;
  o.stream = 7;
  auto env = TaskEnvironment::Create(o, 10);
  ASSERT_OK(env);
  ASSERT_OK((*env)->Reset());
  EXPECT_EQ((*env)->trial_id(), 10u);
  EXPECT_EQ((*env)->seeds().policy, SeedsFor(5, 7, 10).policy);
  EXPECT_EQ((*env)->KeeperState(), nullptr);  // the empty goal has no keeper
}

TEST(TaskEnvironment, RefusesOptionsThatDoNotFit) {
  TaskOptions bad_server;
  bad_server.server = "localhost";
  EXPECT_EQ(CheckTaskOptions(bad_server).code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(TaskEnvironment::Create(bad_server).status().code(), Status::Code::kInvalidArgument);
  TaskOptions noise_with_server;
  noise_with_server.server = "127.0.0.1:6000";
  noise_with_server.no_noise = true;
  const Status st = CheckTaskOptions(noise_with_server);
  EXPECT_EQ(st.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(st.message().find("--no-noise"), std::string::npos);
}

TEST(ProtoEnums, RoundTrip) {
  for (Task t : {Task::kEmptyGoal, Task::kKeeper}) EXPECT_EQ(*TaskFromProto(ToProto(t)), t);
  EXPECT_FALSE(TaskFromProto(proto::TASK_UNSPECIFIED).ok());
  EXPECT_FALSE(TaskFromProto(static_cast<proto::Task>(99)).ok());
  for (auto p : {features::FeatureProfile::kPaper, features::FeatureProfile::kCurrent}) {
    EXPECT_EQ(*features::ProfileFromProto(features::ToProto(p)), p);
  }
  EXPECT_EQ(*features::ProfileFromProto(proto::FEATURE_PROFILE_UNSPECIFIED),
            features::FeatureProfile::kPaper);
  EXPECT_FALSE(features::ProfileFromProto(7).ok());
  for (std::string_view name : {"deterministic", "stochastic", "helios"}) {
    EXPECT_EQ(TeacherName(TeacherFromName(name)), name);
  }
  EXPECT_EQ(TeacherFromName("agent2d"), proto::TEACHER_UNSPECIFIED);
  EXPECT_EQ(ToProto(world::TrialStatus::kCapturedByDefense), proto::TRIAL_CAPTURED_BY_DEFENSE);
  EXPECT_EQ(ToProto(world::TrialStatus::kOutOfTime), proto::TRIAL_OUT_OF_TIME);
}

}  // namespace
}  // namespace mimic::env
