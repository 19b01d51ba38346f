// The mimic policy: a hand-set network gives the expected actions and clamped parameters on known
// states; snapshots that are missing, corrupt, truncated or do not fit their feature profile are
// refused; MakePolicy("mimic:PATH") loads a file; a small network trained on the deterministic
// teacher scores.
#include "common/policies/mimic_policy.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/core/geometry.h"
#include "common/features/feature_index.h"
#include "common/net/int8_inference.h"
#include "common/net/snapshot.h"
#include "common/net/trainer.h"
#include "common/policies/deterministic_teacher.h"
#include "common/policies/factory.h"
#include "common/policies/kick_oracle.h"
#include "common/policies/stochastic_teacher.h"
#include "proto/mimic.pb.h"
#include "tests/policies/trials.h"
#include "tests/testing/status.h"

namespace mimic::policies {
namespace {

using world::ActionType;

// Sets element (row, col) of the tensor `name` (col ignored for a bias).
void Set(net::Network& net, const std::string& name, int row, int col, float v) {
  for (const net::TensorLayout& t : net.layout().tensors()) {
    if (t.name == name) {
      net.parameters()[net.layout().Offset(t, row, col)] = v;
      return;
    }
  }
  FAIL() << "no tensor " << name;
}

// Linear heads on the paper's 58 features:
//   logits: dash 1, turn 0, tackle -1, kick 4 * kickable (kickable is +1 or -1)
//   dash power 60, dash direction 300 * goal_center_sin (wraps), kick power 150 (clamps),
//   kick direction 90 * goal_center_sin, turn and tackle direction 10.
proto::WeightSnapshot HandSetSnapshot() {
  net::NetworkSpec spec = net::NetworkSpec::Unified(58, {});
  spec.feature_profile = proto::FEATURE_PROFILE_PAPER;
  Result<net::Network> net = net::Network::Create(spec);
  EXPECT_OK(net);
  Set(*net, "action.bias", 0, 0, 1.0f);
  Set(*net, "action.bias", 2, 0, -1.0f);
  Set(*net, "action.weight", 3, features::kKickable, 4.0f);
  Set(*net, "param.bias", world::kDashPower, 0, 60.0f);
  Set(*net, "param.weight", world::kDashDirection, features::kGoalCenterSin, 300.0f);
  Set(*net, "param.bias", world::kTurnDirection, 0, 10.0f);
  Set(*net, "param.bias", world::kTackleDirection, 0, 10.0f);
  Set(*net, "param.bias", world::kKickPower, 0, 150.0f);
  Set(*net, "param.weight", world::kKickDirection, features::kGoalCenterSin, 90.0f);
  proto::WeightSnapshot s;
  net::WriteSnapshot(*net, net::SnapshotInfo{7, 1234, 3, 0}, &s);
  return s;
}

world::WorldState State(Vec2 self, double body_deg, Vec2 ball) {
  return testing::PlayOnState(self, body_deg, ball);
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("mimic_policy_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::string WriteFile(const std::string& name, const std::string& bytes) {
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

TEST(MimicPolicyTest, HandSetNetworkKicksWhenKickableAndDashesOtherwise) {
  auto policy = MakeMimicPolicy(HandSetSnapshot());
  ASSERT_OK(policy);
  EXPECT_EQ((*policy)->name(), "mimic");
  EXPECT_EQ((*policy)->info().version, 7u);
  EXPECT_EQ((*policy)->info().samples_seen, 1234u);
  EXPECT_EQ((*policy)->feature_spec().profile, features::FeatureProfile::kPaper);
  // From (42.5, 10) facing 0 the goal centre (52.5, 0) is 45 degrees to the left: sin = -0.707.
  const double goal_sin = std::sin(Deg2Rad(-45.0));

  // Ball 0.8 m ahead: kickable.
  const world::Action kick = (*policy)->Act(State({42.5, 10.0}, 0.0, {43.3, 10.0}));
  EXPECT_NEAR((*policy)->last_features()[features::kGoalCenterSin], goal_sin, 1e-5);
  ASSERT_EQ(kick.type, ActionType::kKick);
  EXPECT_EQ(kick.params[world::kKickPower], 100.0);  // 150 clamped
  EXPECT_NEAR(kick.params[world::kKickDirection], 90.0 * goal_sin, 1e-3);
  // Slots of other actions are not carried.
  EXPECT_EQ(kick.params[world::kDashPower], 0.0);
  EXPECT_EQ(kick.params[world::kTurnDirection], 0.0);

  // Ball 12.5 m behind: not kickable, so dash; 300 * -0.707 = -212.1 degrees is the direction
  // 147.9 (wrapped, not clamped to -180).
  const world::Action dash = (*policy)->Act(State({42.5, 10.0}, 0.0, {30.0, 10.0}));
  ASSERT_EQ(dash.type, ActionType::kDash);
  EXPECT_NEAR(dash.params[world::kDashPower], 60.0, 1e-4);
  EXPECT_NEAR(dash.params[world::kDashDirection], 300.0 * goal_sin + 360.0, 1e-3);
  EXPECT_EQ(dash.params[world::kKickPower], 0.0);

  // Facing away from the goal (180): the goal is straight behind, sin ~ 0, and the ball kickable.
  const world::Action back = (*policy)->Act(State({42.5, 0.0}, 180.0, {42.0, 0.0}));
  ASSERT_EQ(back.type, ActionType::kKick);
  EXPECT_NEAR(back.params[world::kKickDirection], 0.0, 1e-3);
}

TEST(MimicPolicyTest, ActMatchesExtractorThenInference) {
  // A random net with hidden layers on the current profile with one opponent (58 + 9 + 1 = 68).
  net::NetworkSpec spec = net::NetworkSpec::Unified(68, {16, 8});
  spec.feature_profile = proto::FEATURE_PROFILE_CURRENT;
  spec.num_opponents = 1;
  Result<net::Network> net = net::Network::Create(spec);
  ASSERT_OK(net);
  Rng rng(5);
  net->InitGaussian(1.0f, rng);
  proto::WeightSnapshot s;
  net::WriteSnapshot(*net, {}, &s);
  auto policy = MakeMimicPolicy(s);
  ASSERT_OK(policy);
  EXPECT_EQ((*policy)->feature_spec().profile, features::FeatureProfile::kCurrent);
  EXPECT_EQ((*policy)->feature_spec().num_opponents, 1);

  features::FeatureExtractor extractor((*policy)->feature_spec());
  ASSERT_EQ(extractor.size(), 68);
  Result<net::InferenceNet> reference = net::InferenceNet::FromSnapshot(s, 68);
  ASSERT_OK(reference);
  std::vector<float> f(68);
  int kinds[4] = {0, 0, 0, 0};
  for (int i = 0; i < 200; ++i) {
    world::WorldState ws = State({rng.Uniform(0, 50), rng.Uniform(-30, 30)}, rng.Uniform(-180, 180),
                                 {rng.Uniform(0, 50), rng.Uniform(-30, 30)});
    ws.num_opponents = 1;
    ws.opponents[0].side = soccer::Side::kRight;
    ws.opponents[0].unum = 1;
    ws.opponents[0].goalie = true;
    ws.opponents[0].pos = {rng.Uniform(40, 52), rng.Uniform(-10, 10)};
    const world::Action a = (*policy)->Act(ws);
    extractor.Extract(ws, f.data());
    const net::Decision d = reference->Act(f.data());
    ASSERT_EQ(a.type, d.action) << "state " << i;
    ++kinds[static_cast<int>(a.type)];
    for (int slot = 0; slot < world::kNumParams; ++slot) {
      const double want = world::ParamBelongsTo(d.action, slot) ? d.params[slot] : 0.0;
      EXPECT_EQ(a.params[slot], want) << "state " << i << " slot " << slot;
      EXPECT_GE(a.params[slot], world::kParamRanges[slot].lo);
      EXPECT_LE(a.params[slot], world::kParamRanges[slot].hi);
    }
  }
  EXPECT_GE((kinds[0] > 0) + (kinds[1] > 0) + (kinds[2] > 0) + (kinds[3] > 0), 2)
      << "the states should reach more than one action";
}

TEST(MimicPolicyTest, RefusesAnArchitectureThatDoesNotFitItsProfile) {
  // 58 inputs, but one opponent in the paper profile makes 66 features.
  proto::WeightSnapshot s = HandSetSnapshot();
  s.mutable_architecture()->set_num_opponents(1);
  auto policy = MakeMimicPolicy(s);
  ASSERT_FALSE(policy.ok());
  EXPECT_EQ(policy.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(policy.status().message().find("66 features"), std::string::npos)
      << policy.status().message();

  // 58 inputs in the current profile (which has the last-action bit: 59).
  s = HandSetSnapshot();
  s.mutable_architecture()->set_profile(proto::FEATURE_PROFILE_CURRENT);
  EXPECT_EQ(MakeMimicPolicy(s).status().code(), Status::Code::kInvalidArgument);

  s = HandSetSnapshot();
  s.mutable_architecture()->set_profile(static_cast<proto::FeatureProfile>(9));
  policy = MakeMimicPolicy(s);
  ASSERT_FALSE(policy.ok());
  EXPECT_NE(policy.status().message().find("profile"), std::string::npos);

  s = HandSetSnapshot();
  s.mutable_architecture()->set_num_teammates(40);
  EXPECT_EQ(MakeMimicPolicy(s).status().code(), Status::Code::kInvalidArgument);

  s = HandSetSnapshot();
  s.clear_architecture();
  EXPECT_FALSE(MakeMimicPolicy(s).ok());

  // An unspecified profile is the paper's: the hand-set snapshot still loads.
  s = HandSetSnapshot();
  s.mutable_architecture()->set_profile(proto::FEATURE_PROFILE_UNSPECIFIED);
  EXPECT_OK(MakeMimicPolicy(s));
}

// A caller that knows its task's field refuses a snapshot trained for another, by its players;
// without a field, or with the right one, the snapshot plays.
TEST(MimicPolicyTest, RefusesASnapshotOfAnotherField) {
  const proto::WeightSnapshot s = HandSetSnapshot();  // the empty goal: no opponent
  EXPECT_OK(MakeMimicPolicy(s));
  EXPECT_OK(MakeMimicPolicy(s, MimicPrecision::kExact, Field{0, 0}));
  auto keeper = MakeMimicPolicy(s, MimicPrecision::kInt8, Field{0, 1});
  ASSERT_FALSE(keeper.ok());
  EXPECT_EQ(keeper.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(keeper.status().message().find(
                "trained for 0 teammates and 0 opponents (58 features); this task has 0 "
                "teammates and 1 opponent"),
            std::string::npos)
      << keeper.status().message();
  // Through a file and the factory, as `mimic-evaluator --task keeper --policy mimic:PATH`.
  std::string bytes;
  ASSERT_TRUE(s.SerializeToString(&bytes));
  const std::string path = WriteFile("empty-goal.pb", bytes);
  auto made = MakePolicy("kick-oracle:" + path, 1, Field{0, 1});
  ASSERT_FALSE(made.ok());
  EXPECT_NE(made.status().message().find(path), std::string::npos) << made.status().message();
  EXPECT_OK(MakePolicy("mimic:" + path, 1, Field{0, 0}));
}

TEST(MimicPolicyTest, RefusesCorruptSnapshots) {
  proto::WeightSnapshot s = HandSetSnapshot();
  s.mutable_tensors(1)->set_data(0, 2.0f);  // action.bias changed, checksum not
  auto policy = MakeMimicPolicy(s);
  ASSERT_FALSE(policy.ok());
  EXPECT_EQ(policy.status().code(), Status::Code::kCorruption);

  s = HandSetSnapshot();
  s.mutable_tensors(0)->mutable_data()->RemoveLast();
  EXPECT_FALSE(MakeMimicPolicy(s).ok());

  s = HandSetSnapshot();
  s.set_schema_version(99);
  EXPECT_FALSE(MakeMimicPolicy(s).ok());
}

TEST(MimicPolicyTest, LoadsFilesAndRefusesMissingTruncatedOrGarbageOnes) {
  const std::string bytes = HandSetSnapshot().SerializeAsString();
  const std::string good = WriteFile("good.pb", bytes);
  auto loaded = LoadMimicPolicy(good);
  ASSERT_OK(loaded);
  EXPECT_EQ((*loaded)->Act(State({42.5, 10.0}, 0.0, {43.3, 10.0})).type, ActionType::kKick);

  // Through the factory, as `--policy mimic:PATH`.
  auto made = MakePolicy("mimic:" + good, 1);
  ASSERT_OK(made);
  EXPECT_EQ((*made)->name(), "mimic");
  EXPECT_EQ((*made)->Act(State({42.5, 10.0}, 0.0, {30.0, 10.0})).type, ActionType::kDash);

  const std::string missing = TempPath("missing.pb");
  auto none = LoadMimicPolicy(missing);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), Status::Code::kNotFound);
  EXPECT_NE(none.status().message().find(missing), std::string::npos);

  // Every truncation point (a cut at a field boundary still parses, then lacks tensors or values).
  int refused = 0, cuts = 0;
  for (size_t n = 0; n < bytes.size(); n += 97) {
    const std::string path = WriteFile("cut.pb", bytes.substr(0, n));
    auto cut = LoadMimicPolicy(path);
    ++cuts;
    refused += !cut.ok();
    if (!cut.ok()) {
      EXPECT_NE(cut.status().message().find(path), std::string::npos);
    }
    std::remove(path.c_str());
  }
  EXPECT_EQ(refused, cuts);

  const std::string garbage = WriteFile("garbage.pb", "\xff\xff\xff\xff not a snapshot");
  auto bad = LoadMimicPolicy(garbage);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), Status::Code::kCorruption);

  // Each precision's prefix plays the same file with its own inference path.
  for (const char* prefix : {"mimic:", "mimic-bf16:", "mimic-int8:"}) {
    auto played = MakePolicy(prefix + good, 1);
    ASSERT_OK(played);
    auto* mimic = dynamic_cast<MimicPolicy*>(played->get());
    ASSERT_NE(mimic, nullptr);
    EXPECT_EQ("mimic-" + std::string(MimicPrecisionName(mimic->precision())) + ":",
              std::string(prefix) == "mimic:" ? "mimic-exact:" : std::string(prefix));
    EXPECT_EQ((*played)->Act(State({42.5, 10.0}, 0.0, {43.3, 10.0})).type, ActionType::kKick);
    EXPECT_FALSE(MakePolicy(prefix, 1).ok()) << prefix << " needs a path";
  }
  for (const char* name : {"exact", "bf16", "int8"}) {
    ASSERT_TRUE(MimicPrecisionFromName(name).has_value());
    EXPECT_EQ(MimicPrecisionName(*MimicPrecisionFromName(name)), name);
  }
  EXPECT_EQ(MimicPrecisionFromName("auto"), FastestMimicPrecision());
  EXPECT_EQ(FastestMimicPrecision(), std::string_view(net::Int8InferenceNet::Kernel()) == "scalar"
                                         ? MimicPrecision::kBf16
                                         : MimicPrecision::kInt8);
  EXPECT_FALSE(MimicPrecisionFromName("int4").has_value());
  EXPECT_FALSE(MakePolicy("mimic-int4:" + good, 1).ok());
  EXPECT_FALSE(MakePolicy("keeper", 1).ok());
  EXPECT_OK(MakePolicy("deterministic", 1));
  EXPECT_OK(MakePolicy("stochastic", 1));
  std::remove(good.c_str());
  std::remove(garbage.c_str());
}

TEST(KickOracleTest, PlaysTheTeachersKickParametersOnlyWhenBothKick) {
  auto mimic = MakeMimicPolicy(HandSetSnapshot());
  ASSERT_OK(mimic);
  auto reference_mimic = MakeMimicPolicy(HandSetSnapshot());
  ASSERT_OK(reference_mimic);
  KickOracle oracle(std::move(*mimic), std::make_unique<StochasticTeacher>(9));
  StochasticTeacher teacher(9);  // the same seed: the oracle's teacher draws the same sequence
  oracle.BeginTrial();
  teacher.BeginTrial();
  Rng rng(3);
  int corrected = 0, kept = 0;
  for (int i = 0; i < 200; ++i) {
    // Half the states with the ball kickable (the hand-set mimic kicks), half with it far.
    const Vec2 self{rng.Uniform(20, 45), rng.Uniform(-15, 15)};
    const bool near = i % 2 == 0;
    const Vec2 ball = near ? self + Vec2{0.7, 0.0} : self + Vec2{-12.0, 0.0};
    const world::WorldState s = State(self, rng.Uniform(-30, 30), ball);
    const world::Action want_teacher = teacher.Act(s);
    const world::Action want_mimic = (*reference_mimic)->Act(s);
    const world::Action got = oracle.Act(s);
    ASSERT_EQ(got.type, want_mimic.type) << "the mimic chooses the action, state " << i;
    if (want_mimic.type == ActionType::kKick && want_teacher.type == ActionType::kKick) {
      ++corrected;
      EXPECT_EQ(got.params[world::kKickPower], want_teacher.params[world::kKickPower]) << i;
      EXPECT_EQ(got.params[world::kKickDirection], want_teacher.params[world::kKickDirection]);
    } else {
      ++kept;
      for (int slot = 0; slot < world::kNumParams; ++slot) {
        EXPECT_EQ(got.params[slot], want_mimic.params[slot]) << "state " << i << " slot " << slot;
      }
    }
  }
  EXPECT_GT(corrected, 50);
  EXPECT_GT(kept, 50);
  EXPECT_EQ(oracle.corrected_kicks(), static_cast<uint64_t>(corrected));

  // Through the factory, as `--policy kick-oracle:PATH`.
  const std::string path = WriteFile("oracle.pb", HandSetSnapshot().SerializeAsString());
  auto made = MakePolicy("kick-oracle:" + path, 9);
  ASSERT_OK(made);
  EXPECT_EQ((*made)->name(), "kick-oracle");
  EXPECT_FALSE(MakePolicy("kick-oracle:", 9).ok());
  EXPECT_FALSE(MakePolicy("kick-oracle:" + TempPath("none.pb"), 9).ok());
  for (const char* scoped : {"kick-oracle-shots:", "kick-oracle-touches:",
                             "kick-oracle-shot-power:", "kick-oracle-shot-direction:"}) {
    auto p = MakePolicy(scoped + path, 9);
    ASSERT_OK(p);
    EXPECT_EQ(std::string((*p)->name()) + ":", scoped);
    EXPECT_FALSE(MakePolicy(scoped, 9).ok());
  }
  std::remove(path.c_str());
}

// The shots scope corrects exactly the kicks the teacher plays at full power (99 and more), the
// touches scope exactly the others: together the corrections of the whole oracle, each of them
// non-empty. The shot-power and shot-direction oracles take one of the teacher's two parameters on
// those same kicks and keep the mimic's other.
TEST(KickOracleTest, ShotsAndTouchesSplitTheCorrections) {
  auto make = [](KickOracleScope scope, KickOracleParams params = KickOracleParams::kBoth) {
    auto mimic = MakeMimicPolicy(HandSetSnapshot());
    EXPECT_OK(mimic);
    return KickOracle(std::move(*mimic), std::make_unique<StochasticTeacher>(4), scope, params);
  };
  KickOracle all = make(KickOracleScope::kAll), shots = make(KickOracleScope::kShots),
             touches = make(KickOracleScope::kTouches),
             shot_power = make(KickOracleScope::kShots, KickOracleParams::kPower),
             shot_direction = make(KickOracleScope::kShots, KickOracleParams::kDirection);
  auto reference_mimic = MakeMimicPolicy(HandSetSnapshot());
  ASSERT_OK(reference_mimic);
  StochasticTeacher teacher(4);
  Rng rng(8);
  int full_power = 0;
  for (int i = 0; i < 400; ++i) {
    // Kickable everywhere from 2 to 40 m before the goal: shots near it, touches farther out.
    const Vec2 self{rng.Uniform(12.5, 50.5), rng.Uniform(-10, 10)};
    const world::WorldState s = State(self, rng.Uniform(-30, 30), self + Vec2{0.7, 0.0});
    const world::Action t = teacher.Act(s);
    const world::Action m = (*reference_mimic)->Act(s);
    const world::Action a = all.Act(s), sh = shots.Act(s), to = touches.Act(s);
    ASSERT_EQ(m.type, ActionType::kKick);
    ASSERT_EQ(t.type, ActionType::kKick);
    const bool shot = t.params[world::kKickPower] >= 99.0;
    full_power += shot;
    EXPECT_EQ(a.params[world::kKickDirection], t.params[world::kKickDirection]);
    EXPECT_EQ(sh.params[world::kKickDirection], (shot ? t : m).params[world::kKickDirection]) << i;
    EXPECT_EQ(to.params[world::kKickPower], (shot ? m : t).params[world::kKickPower]) << i;
    const world::Action sp = shot_power.Act(s), sd = shot_direction.Act(s);
    EXPECT_EQ(sp.params[world::kKickPower], (shot ? t : m).params[world::kKickPower]) << i;
    EXPECT_EQ(sp.params[world::kKickDirection], m.params[world::kKickDirection]) << i;
    EXPECT_EQ(sd.params[world::kKickPower], m.params[world::kKickPower]) << i;
    EXPECT_EQ(sd.params[world::kKickDirection], (shot ? t : m).params[world::kKickDirection]) << i;
  }
  EXPECT_GT(full_power, 20);
  EXPECT_LT(full_power, 380);
  EXPECT_EQ(shots.corrected_kicks(), static_cast<uint64_t>(full_power));
  EXPECT_EQ(shots.corrected_kicks() + touches.corrected_kicks(), all.corrected_kicks());
  EXPECT_EQ(shot_power.corrected_kicks(), shots.corrected_kicks());
  EXPECT_EQ(shot_direction.corrected_kicks(), shots.corrected_kicks());
}

// Imitation end to end: a small network trained on the deterministic teacher's empty-goal trials
// (300 trials, about 20,000 samples, 60 epochs: about 1.5 s) then plays other trials and scores.
TEST(MimicPolicyTest, SmallNetworkTrainedOnTheTeacherScores) {
  const features::FeatureSpec fspec;  // paper, 58
  const features::FeatureExtractor extractor(fspec);
  DeterministicTeacher teacher;
  testing::TrialCounts demo =
      testing::Play(env::Task::kEmptyGoal, 11, teacher, nullptr, 300, true);
  ASSERT_GT(demo.goals, 290);
  net::Dataset data(extractor.size(), demo.steps.size());
  std::vector<float> f(static_cast<size_t>(extractor.size()));
  for (const testing::Step& step : demo.steps) {
    if (step.action.type == ActionType::kNoop) continue;
    extractor.Extract(step.state, f.data());
    float p[world::kNumParams];
    for (int s = 0; s < world::kNumParams; ++s) p[s] = static_cast<float>(step.action.params[s]);
    ASSERT_OK(data.Add(f.data(), static_cast<int>(step.action.type), p));
  }
  net::TrainerOptions options;
  options.network = net::NetworkSpec::Unified(extractor.size(), {128, 32});
  options.network.feature_profile = proto::FEATURE_PROFILE_PAPER;
  options.seed = 3;
  options.epochs = 60;
  auto trainer = net::Trainer::Create(options, &data);
  ASSERT_OK(trainer);
  net::EpochReport last;
  for (int e = 0; e < options.epochs; ++e) {
    auto r = (*trainer)->TrainEpoch();
    ASSERT_OK(r);
    last = *r;
  }
  EXPECT_GT(last.heldout.accuracy, 0.95);
  proto::WeightSnapshot s;
  (*trainer)->ExportSnapshot(1, 0, &s);
  // Every precision plays it, on other placements than the demonstrations'.
  for (MimicPrecision precision :
       {MimicPrecision::kExact, MimicPrecision::kBf16, MimicPrecision::kInt8}) {
    auto policy = MakeMimicPolicy(s, precision);
    ASSERT_OK(policy);
    EXPECT_EQ((*policy)->precision(), precision);
    const testing::TrialCounts played =
        testing::Play(env::Task::kEmptyGoal, 12, **policy, nullptr, 30);
    RecordProperty("goals_of_30_" + std::string(MimicPrecisionName(precision)), played.goals);
    // 28 of 30 on the development machine; an untrained or miswired policy scores none.
    EXPECT_GE(played.goals, 20) << MimicPrecisionName(precision) << ", heldout accuracy "
                                << last.heldout.accuracy;
  }
}

}  // namespace
}  // namespace mimic::policies
