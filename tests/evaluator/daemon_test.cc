// The evaluator daemon: only the newest snapshot waiting is played, garbage on the SUB socket is
// counted and skipped, every evaluation gives a valid JSONL record, an EvalReport and well-formed
// SVGs, it scores a snapshot as --once does, and it exits after a final snapshot when told to.
#include "evaluator/daemon.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "common/env/task_environment.h"
#include "common/policies/mimic_policy.h"
#include "evaluator/evaluation.h"
#include "evaluator/report.h"
#include "evaluator/svg.h"
#include "proto/codec.h"
#include "sim/server/udp_server.h"
#include "tests/testing/snapshots.h"
#include "tests/testing/status.h"

namespace mimic::evaluator {
namespace {

using std::chrono::milliseconds;

// A tiny snapshot with the last epoch's losses (from version 2 on, falling with the version).
proto::WeightSnapshot TinySnapshot(uint64_t version, bool final = false) {
  proto::WeightSnapshot s = test::TinySnapshot(version, 0, final);
  if (version > 1) {
    s.mutable_train()->set_softmax_loss(1.0 / static_cast<double>(version));
    s.mutable_train()->set_euclidean_loss(50.0 / static_cast<double>(version));
    s.mutable_heldout()->set_softmax_loss(1.2 / static_cast<double>(version));
    s.mutable_heldout()->set_euclidean_loss(60.0 / static_cast<double>(version));
  }
  return s;
}

std::string Encoded(const proto::WeightSnapshot& s) {
  std::string bytes;
  EXPECT_OK(proto::Encode(s, &bytes));
  return bytes;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Basic XML structure: one root <svg>, every tag closed in order, no stray '<'.
testing::AssertionResult WellFormedSvg(const std::string& text) {
  if (text.rfind("<?xml", 0) != 0) return testing::AssertionFailure() << "no XML declaration";
  std::vector<std::string> open;
  int roots = 0;
  size_t i = text.find("?>") + 2;
  while ((i = text.find('<', i)) != std::string::npos) {
    const size_t end = text.find('>', i);
    if (end == std::string::npos) return testing::AssertionFailure() << "unclosed tag at " << i;
    const std::string tag = text.substr(i + 1, end - i - 1);
    if (tag.find('<') != std::string::npos) return testing::AssertionFailure() << "'<' in a tag";
    if (tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1)) {
        return testing::AssertionFailure() << "</" << tag.substr(1) << "> closes nothing open";
      }
      open.pop_back();
    } else {
      const std::string name = tag.substr(0, tag.find_first_of(" \n/"));
      std::set<std::string> attributes;
      static const std::regex kAttribute(R"(\s([a-z:-]+)=")");
      for (std::sregex_iterator a(tag.begin(), tag.end(), kAttribute), e; a != e; ++a) {
        if (!attributes.insert((*a)[1].str()).second) {
          return testing::AssertionFailure() << "<" << name << "> repeats " << (*a)[1].str();
        }
      }
      if (open.empty()) ++roots;
      if (open.empty() && name != "svg") return testing::AssertionFailure() << "root " << name;
      if (tag.back() != '/') open.push_back(name);
    }
    i = end + 1;
  }
  if (!open.empty()) return testing::AssertionFailure() << "<" << open.back() << "> not closed";
  if (roots != 1) return testing::AssertionFailure() << roots << " roots";
  return testing::AssertionSuccess();
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t i = text.find(what); i != std::string::npos; i = text.find(what, i + 1)) ++n;
  return n;
}

class DaemonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    out_ = (std::filesystem::temp_directory_path() /
            ("mimic_evaluator_test_" + std::to_string(getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    std::filesystem::remove_all(out_);
    auto pub = transport::Socket::Create(context_, transport::SocketType::kPub);
    ASSERT_OK(pub);
    ASSERT_OK(pub->Bind("tcp://127.0.0.1:*"));
    publish_endpoint_ = *pub->LastEndpoint();
    pub_.emplace(std::move(*pub));
  }
  // MIMIC_KEEP_TEST_OUTPUT=1 keeps the files, to look at the pictures.
  void TearDown() override {
    if (!std::getenv("MIMIC_KEEP_TEST_OUTPUT")) std::filesystem::remove_all(out_);
  }

  DaemonOptions Options() const {
    DaemonOptions o;
    o.snapshots = publish_endpoint_;
    o.reports = "";
    o.trials = 6;
    o.drawn_trials = 3;
    o.out_dir = out_;
    return o;
  }
  std::unique_ptr<Daemon> Make(const DaemonOptions& o) {
    auto d = Daemon::Create(context_, o);
    EXPECT_OK(d);
    return std::move(*d);
  }
  void Publish(const std::string& payload) {
    ASSERT_OK(pub_->Send({transport::kSnapshotTopic, payload}));
  }
  // PUB/SUB drops what is sent before the subscription arrives: publish a probe until one gets
  // through, so what follows is seen.
  void Subscribed(Daemon& d) {
    for (int i = 0; i < 200; ++i) {
      Publish(Encoded(TinySnapshot(999)));
      auto got = d.NextSnapshot(milliseconds(10));
      ASSERT_OK(got);
      if (got->has_value()) return;
    }
    FAIL() << "the subscription never came through";
  }
  // Runs d (with exit_on_final) on a thread while publishing `snapshots` over and over (the
  // first ones may beat the subscription), until Run returns after the final one.
  Status RunUntilFinal(Daemon& d, const std::vector<proto::WeightSnapshot>& snapshots) {
    std::atomic<bool> done{false};
    Status result;
    std::thread runner([&] {
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
      result = d.Run([&] { return std::chrono::steady_clock::now() > give_up; });
      done = true;
    });
    for (int i = 0; i < 400 && !done; ++i) {
      for (const proto::WeightSnapshot& s : snapshots) Publish(Encoded(s));
      std::this_thread::sleep_for(milliseconds(20));
    }
    runner.join();
    return result;
  }
  // Everything published so far has arrived (tcp over loopback).
  static void Settle() { std::this_thread::sleep_for(milliseconds(100)); }

  transport::Context context_;
  std::optional<transport::Socket> pub_;
  std::string publish_endpoint_;
  std::string out_;
};

TEST_F(DaemonTest, KeepsOnlyTheNewestSnapshotWaiting) {
  auto d = Make(Options());
  Subscribed(*d);
  const uint64_t before = d->counters().received;
  for (uint64_t v = 1; v <= 3; ++v) Publish(Encoded(TinySnapshot(v)));
  Settle();
  auto got = d->NextSnapshot(milliseconds(0));
  ASSERT_OK(got);
  ASSERT_TRUE(got->has_value());
  EXPECT_EQ((*got)->version(), 3u);
  EXPECT_EQ(d->counters().received - before, 3u);
  EXPECT_GE(d->counters().superseded, 2u);
  auto none = d->NextSnapshot(milliseconds(0));
  ASSERT_OK(none);
  EXPECT_FALSE(none->has_value());
}

// DAgger's one snapshot per round is never dropped for the next round's, even when three
// rounds' snapshots wait together; within a round (and outside DAgger) the newest wins.
TEST_F(DaemonTest, EveryDaggerRoundsSnapshotIsPlayedInOrder) {
  auto d = Make(Options());
  Subscribed(*d);
  const auto round = [](uint64_t version, uint32_t r) {
    proto::WeightSnapshot s = TinySnapshot(version);
    s.set_dagger_round(r);
    s.set_round_collect_until(1000 * (r + 1));
    return s;
  };
  for (const auto& [v, r] :
       std::vector<std::pair<uint64_t, uint32_t>>{{10, 1}, {11, 2}, {12, 2}, {13, 3}}) {
    Publish(Encoded(round(v, r)));
  }
  Settle();
  std::vector<uint64_t> played;
  for (int i = 0; i < 6; ++i) {
    auto got = d->NextSnapshot(milliseconds(0));
    ASSERT_OK(got);
    if (got->has_value()) played.push_back((*got)->version());
  }
  EXPECT_EQ(played, (std::vector<uint64_t>{10, 12, 13}));  // 11 gave way to 12 of its round
}

TEST_F(DaemonTest, SurvivesGarbageOnItsSocket) {
  auto d = Make(Options());
  Subscribed(*d);
  const uint64_t garbage = d->counters().garbage;
  ASSERT_OK(pub_->Send({transport::kSnapshotTopic}));                  // one frame
  ASSERT_OK(pub_->Send({"snapshot-other", "x"}));                      // other topic
  ASSERT_OK(pub_->Send({transport::kSnapshotTopic, "\x08\xff\xff"}));  // not a protobuf
  proto::WeightSnapshot unversioned = TinySnapshot(4);
  unversioned.set_schema_version(0);
  ASSERT_OK(pub_->Send({transport::kSnapshotTopic, unversioned.SerializeAsString()}));
  ASSERT_OK(pub_->Send({transport::kSnapshotTopic, "a", "b"}));  // three frames
  Settle();
  auto got = d->NextSnapshot(milliseconds(0));
  ASSERT_OK(got);
  EXPECT_FALSE(got->has_value());
  EXPECT_EQ(d->counters().garbage - garbage, 5u);

  // A snapshot whose tensors do not fit its architecture: refused by the policy, counted.
  proto::WeightSnapshot broken = TinySnapshot(5);
  broken.mutable_tensors(0)->mutable_data()->RemoveLast();
  Publish(Encoded(broken));
  Settle();
  got = d->NextSnapshot(milliseconds(0));
  ASSERT_TRUE(got.ok() && got->has_value());
  EXPECT_FALSE(d->Evaluate(**got, {}).ok());
  EXPECT_EQ(d->counters().bad_snapshots, 1u);

  // A keeper snapshot (one opponent, 66 features) sent to this empty-goal evaluator: refused by
  // the task's field, not played blind.
  Publish(Encoded(test::TinySnapshot(5, /*opponents=*/1)));
  Settle();
  got = d->NextSnapshot(milliseconds(0));
  ASSERT_TRUE(got.ok() && got->has_value());
  const Result<EvalRecord> other_task = d->Evaluate(**got, {});
  ASSERT_FALSE(other_task.ok());
  EXPECT_NE(other_task.status().message().find("trained for 0 teammates and 1 opponent"),
            std::string::npos)
      << other_task.status().message();
  EXPECT_EQ(d->counters().bad_snapshots, 2u);

  // And a good one after all that is played as usual.
  Publish(Encoded(TinySnapshot(6)));
  Settle();
  got = d->NextSnapshot(milliseconds(0));
  ASSERT_TRUE(got.ok() && got->has_value());
  auto record = d->Evaluate(**got, {});
  ASSERT_OK(record);
  EXPECT_EQ(record->version, 6u);
}

TEST_F(DaemonTest, WritesJsonlAndWellFormedSvgs) {
  auto d = Make(Options());
  for (uint64_t v = 1; v <= 3; ++v) ASSERT_OK(d->Evaluate(TinySnapshot(v), {}));

  std::ifstream in(d->jsonl_path());
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    ++lines;
    const nlohmann::json j = nlohmann::json::parse(line);  // throws (fails) when invalid
    EXPECT_EQ(j.at("version").get<uint64_t>(), static_cast<uint64_t>(lines));
    EXPECT_EQ(j.at("samples_seen").get<uint64_t>(), 1000u * lines);
    EXPECT_EQ(j.at("trials").get<int>(), 6);
    EXPECT_GE(j.at("goal_pct").get<double>(), 0.0);
    EXPECT_EQ(j.at("captured").get<int>() + j.at("out_of_bounds").get<int>() +
                  j.at("out_of_time").get<int>() + j.at("goals").get<int>(),
              6);
    if (lines == 1) {
      EXPECT_TRUE(j.at("heldout").is_null());  // no epoch finished before the first snapshot
    } else {
      EXPECT_NEAR(j.at("heldout").at("softmax_loss").get<double>(), 1.2 / lines, 1e-12);
      EXPECT_NEAR(j.at("train").at("euclidean_loss").get<double>(), 50.0 / lines, 1e-12);
    }
  }
  EXPECT_EQ(lines, 3);

  const std::string curve = Slurp(d->learning_curve_path());
  EXPECT_TRUE(WellFormedSvg(curve));
  EXPECT_EQ(Count(curve, "class=\"panel\""), 3u);
  EXPECT_EQ(Count(curve, "<polyline"), 5u);  // goal %, and train + held-out of both losses

  const std::string trials = Slurp(d->trials_path());
  EXPECT_TRUE(WellFormedSvg(trials));
  EXPECT_EQ(Count(trials, "class=\"trial\""), 3u);  // drawn_trials of the latest snapshot
  EXPECT_EQ(Count(trials, "<polyline"), 6u);        // agent and ball each (no keeper)
  ASSERT_EQ(d->drawn().size(), 3u);
  for (const TrialPath& t : d->drawn()) {
    EXPECT_EQ(t.agent.size(), static_cast<size_t>(t.steps) + 1);  // every step and the end
    EXPECT_NE(t.status, world::TrialStatus::kInGame);
    EXPECT_NE(Count(trials, "data-outcome=\""), 0u);
  }
}

TEST_F(DaemonTest, KeeperTrialsDrawTheKeeper) {
  DaemonOptions o = Options();
  o.environment.task = env::Task::kKeeper;
  auto d = Make(o);
  const proto::WeightSnapshot s = test::TinySnapshot(1, /*opponents=*/1);
  ASSERT_OK(d->Evaluate(s, {}));
  const std::string trials = Slurp(d->trials_path());
  EXPECT_TRUE(WellFormedSvg(trials));
  EXPECT_EQ(Count(trials, "<polyline"), 9u);  // agent, ball and keeper of 3 trials
  for (const TrialPath& t : d->drawn()) EXPECT_EQ(t.keeper.size(), t.agent.size());
}

TEST_F(DaemonTest, ScoresASnapshotAsOnceDoes) {
  DaemonOptions o = Options();
  o.trials = 10;
  o.environment.seed = 7;
  auto d = Make(o);
  const proto::WeightSnapshot s = TinySnapshot(2);
  auto record = d->Evaluate(s, {});
  ASSERT_OK(record);
  // The same trials again: an environment of the same seed, the policy of the same snapshot.
  auto environment = env::TaskEnvironment::Create(o.environment);
  ASSERT_OK(environment);
  auto policy = policies::MakeMimicPolicy(s);
  ASSERT_OK(policy);
  auto once = RunTrials(**environment, **policy, 10);
  ASSERT_OK(once);
  EXPECT_EQ(record->summary.ToLine(), once->ToLine());
  // And a second evaluation of the snapshot plays the same trials again.
  auto again = d->Evaluate(s, {});
  ASSERT_OK(again);
  EXPECT_EQ(again->summary.ToLine(), record->summary.ToLine());
}

// The best snapshot so far is kept on disk (the later one on a tie), and a restarted evaluator
// does not replace it with a worse one.
TEST_F(DaemonTest, KeepsTheBestSnapshotSoFar) {
  const auto stored_version = [&] {
    std::ifstream in(out_ + "/best-snapshot.pb", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto s = proto::Decode<proto::WeightSnapshot>(bytes);
    return s.ok() ? s->version() : 0u;
  };
  {
    auto d = Make(Options());
    EXPECT_FALSE(std::filesystem::exists(d->best_snapshot_path()));
    auto first = d->Evaluate(TinySnapshot(2), {});
    ASSERT_OK(first);
    EXPECT_EQ(stored_version(), 2u);
    auto second = d->Evaluate(TinySnapshot(3), {});
    ASSERT_OK(second);
    // Same network, same trials: a tie, so the later snapshot is kept.
    ASSERT_EQ(second->summary.goal_pct(), first->summary.goal_pct());
    EXPECT_EQ(stored_version(), 3u);
  }
  // Restarted: its history says 3 scored as well as anything, so a tie still replaces it, and
  // the file is a valid snapshot throughout.
  auto d = Make(Options());
  ASSERT_OK(d->Evaluate(TinySnapshot(4), {}));
  EXPECT_EQ(stored_version(), 4u);
}

TEST_F(DaemonTest, SkipsTheSnapshotItJustEvaluated) {
  auto d = Make(Options());
  Subscribed(*d);
  Publish(Encoded(TinySnapshot(2)));
  Settle();
  auto got = d->NextSnapshot(milliseconds(0));
  ASSERT_TRUE(got.ok() && got->has_value());
  ASSERT_OK(d->Evaluate(**got, {}));
  Publish(Encoded(TinySnapshot(2)));  // republished
  Settle();
  got = d->NextSnapshot(milliseconds(0));
  ASSERT_OK(got);
  EXPECT_FALSE(got->has_value());
  EXPECT_EQ(d->counters().repeats, 1u);
}

TEST_F(DaemonTest, PushesAnEvalReportPerSnapshot) {
  auto pull = transport::Socket::Create(context_, transport::SocketType::kPull);
  ASSERT_OK(pull);
  ASSERT_OK(pull->Bind("tcp://127.0.0.1:*"));
  DaemonOptions o = Options();
  o.reports = *pull->LastEndpoint();
  o.evaluator_id = "eval-test";
  auto d = Make(o);
  auto record = d->Evaluate(TinySnapshot(4), {});
  ASSERT_OK(record);
  auto m = pull->Recv(milliseconds(2000));
  ASSERT_TRUE(m.ok() && m->has_value());
  ASSERT_EQ((*m)->size(), 1u);
  auto report = proto::Decode<proto::EvalReport>((*m)->frame(0));
  ASSERT_OK(report);
  EXPECT_EQ(report->snapshot_version(), 4u);
  EXPECT_EQ(report->samples_seen(), 4000u);
  EXPECT_EQ(report->trials(), 6u);
  EXPECT_EQ(report->goals(), static_cast<uint32_t>(record->summary.goals));
  EXPECT_EQ(report->evaluator_id(), "eval-test");
  EXPECT_EQ(report->task(), proto::TASK_EMPTY_GOAL);
  EXPECT_EQ(d->counters().reports_sent, 1u);
}

TEST_F(DaemonTest, RestartedDaemonKeepsItsCurveAndSkipsATornLine) {
  EvalRecord second;
  {
    auto d = Make(Options());
    ASSERT_OK(d->Evaluate(TinySnapshot(1), {}));
    auto r = d->Evaluate(TinySnapshot(2), {});
    ASSERT_OK(r);
    second = *r;
  }
  {
    std::ofstream torn(out_ + "/evaluations.jsonl", std::ios::app);
    torn << "{\"version\": 3, \"samples";  // a crash in the middle of a line
  }
  auto d = Make(Options());
  ASSERT_EQ(d->history().size(), 2u);
  EXPECT_EQ(d->history()[1].version, 2u);
  // What each snapshot played came back with it: one action per step of its trials.
  const EvalSummary& played = d->history()[1].summary;
  int64_t actions = 0;
  for (int64_t n : played.actions) actions += n;
  EXPECT_EQ(static_cast<double>(actions), std::round(played.mean_steps * played.trials));
  EXPECT_GT(actions, 0);
  EXPECT_EQ(played.actions, second.summary.actions);
  EXPECT_EQ(played.param_sums, second.summary.param_sums);
}

// With no learner publishing, Run says it is waiting, every waiting_log_every, and stops saying
// it once a snapshot came.
TEST_F(DaemonTest, RunSaysItIsWaitingUntilTheFirstSnapshot) {
  DaemonOptions o = Options();
  o.waiting_log_every = milliseconds(300);
  auto d = Make(o);
  auto until = [](milliseconds t) {
    const auto end = std::chrono::steady_clock::now() + t;
    return [end] { return std::chrono::steady_clock::now() > end; };
  };
  ASSERT_OK(d->Run(until(milliseconds(1000))));
  EXPECT_GE(d->counters().waiting_logs, 2u);
  EXPECT_LE(d->counters().waiting_logs, 4u);
  const uint64_t before = d->counters().waiting_logs;
  // A snapshot arrives (published until the subscription takes it); no more waiting lines.
  for (int i = 0; i < 200 && d->counters().received == 0; ++i) {
    Publish(Encoded(TinySnapshot(1)));
    ASSERT_OK(d->Run(until(milliseconds(20))));
  }
  ASSERT_GT(d->counters().received, 0u);
  ASSERT_OK(d->Run(until(milliseconds(1000))));
  EXPECT_EQ(d->counters().waiting_logs, before);
}

TEST_F(DaemonTest, RunExitsAfterTheFinalSnapshot) {
  DaemonOptions o = Options();
  o.exit_on_final = true;
  auto d = Make(o);
  EXPECT_OK(RunUntilFinal(*d, {TinySnapshot(1), TinySnapshot(2, /*final=*/true)}));
  ASSERT_FALSE(d->history().empty());
  EXPECT_TRUE(d->history().back().final);
  EXPECT_EQ(d->history().back().version, 2u);
}

// A learner publishes faster than one evaluation (the improvement mode: a snapshot every few
// milliseconds). The snapshots that come during an evaluation must not fill the queues on both
// sides (16 snapshots each, as the learner's XPUB) and make ZeroMQ drop the final one, which an
// --exit-on-final evaluator would then wait for forever.
TEST_F(DaemonTest, TheFinalSnapshotSurvivesABurstDuringAnEvaluation) {
  transport::SocketOptions learner_like;
  learner_like.send_hwm = 16;
  auto pub = transport::Socket::Create(context_, transport::SocketType::kPub, learner_like);
  ASSERT_OK(pub);
  ASSERT_OK(pub->Bind("tcp://127.0.0.1:*"));
  publish_endpoint_ = *pub->LastEndpoint();
  pub_.emplace(std::move(*pub));
  DaemonOptions o = Options();
  o.exit_on_final = true;
  o.trials = 1000;  // a big snapshot's evaluation (2 s or more) outlasts the burst
  auto d = Make(o);
  Subscribed(*d);
  // About 1.3 MB each, so 60 of them are far more than the queues and the socket buffers hold.
  net::NetworkSpec spec = net::NetworkSpec::Unified(58, {1024, 256});
  spec.feature_profile = proto::FEATURE_PROFILE_PAPER;
  auto big = net::Network::Create(spec);
  ASSERT_OK(big);
  Rng rng(7);
  big->InitGaussian(0.1f, rng);
  std::vector<std::string> burst;
  for (uint64_t v = 2; v <= 61; ++v) {
    proto::WeightSnapshot s;
    net::WriteSnapshot(*big, {v, 1000 * v, 1, 0}, &s);
    burst.push_back(Encoded(s));
  }
  const uint64_t final_version = 62;
  burst.push_back(Encoded(TinySnapshot(final_version, /*final=*/true)));

  Status result;
  std::thread runner([&] {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    result = d->Run([&] { return std::chrono::steady_clock::now() > give_up; });
  });
  // The first big snapshot is played while the rest come (0.6 s), paced as a fast
  // learner publishes them (a burst sent in one go would overflow the PUB's own queue at once,
  // whatever the subscriber does).
  for (const std::string& bytes : burst) {
    Publish(bytes);
    std::this_thread::sleep_for(milliseconds(10));
  }
  runner.join();
  EXPECT_OK(result);
  ASSERT_FALSE(d->history().empty());
  EXPECT_TRUE(d->history().back().final) << "Run gave up without the final snapshot";
  EXPECT_EQ(d->history().back().version, final_version);
  EXPECT_LE(d->history().size(), 3u);  // the burst's middle was superseded, not played
}

// With --teacher, Run plays the teacher on the same trials before the first snapshot (the
// figure --once gives for that seed) and the learning curve draws it; the best snapshot's
// trials are kept in best-trials.svg.
TEST_F(DaemonTest, RunPlaysTheTeacherOnceAndTheCurveDrawsIt) {
  DaemonOptions o = Options();
  o.exit_on_final = true;
  o.teacher = "stochastic";
  o.paper_goal_pct = 92.4;
  auto d = Make(o);
  EXPECT_OK(RunUntilFinal(*d, {TinySnapshot(2, /*final=*/true)}));
  ASSERT_TRUE(d->teacher_summary().has_value());
  EXPECT_EQ(d->teacher_summary()->trials, o.trials);
  // The same trials as --once: the stochastic teacher seeded as --once seeds it.
  auto env = env::TaskEnvironment::Create(o.environment);
  ASSERT_OK(env);
  auto teacher = EvaluationPolicy("stochastic", o.environment);
  ASSERT_OK(teacher);
  auto once = RunTrials(**env, **teacher, o.trials);
  ASSERT_OK(once);
  EXPECT_EQ(once->goals, d->teacher_summary()->goals);
  const std::string curve = Slurp(d->learning_curve_path());
  EXPECT_TRUE(WellFormedSvg(curve));
  EXPECT_EQ(Count(curve, "class=\"reference\""), 2u);
  EXPECT_NE(curve.find(fmt::format("stochastic {:.1f}%", d->teacher_summary()->goal_pct())),
            std::string::npos);
  EXPECT_NE(curve.find("paper 92.4%"), std::string::npos);
  EXPECT_EQ(Count(curve, "class=\"interval\""), 1u);  // one evaluation: its error bar
  EXPECT_TRUE(WellFormedSvg(Slurp(d->best_trials_path())));
}

TEST_F(DaemonTest, PlaysThroughAServerWithOneConnection) {
  server::UdpServerOptions so;
  so.params.synch_mode = true;
  so.params.coach = true;
  so.params.fullstate_l = so.params.fullstate_r = true;
  so.stats_interval_s = 0;
  so.idle_before_kick_off = false;
  // ParseServerAddress takes the trainer on port + 1: a free pair, starting from one of this
  // process's own.
  const int first = 20000 + 2 * static_cast<int>(getpid() % 10000);
  int port = first;
  Result<std::unique_ptr<server::UdpServer>> srv = Status::Unavailable("no port tried");
  for (int attempt = 0; attempt < 20; ++attempt) {
    port = first + 2 * attempt;
    so.params.port = port;
    so.params.coach_port = port + 1;
    so.params.olcoach_port = 0;
    srv = server::UdpServer::Create(so);
    if (srv.ok()) break;
  }
  ASSERT_OK(srv);
  std::thread serving([&] { (*srv)->Run(); });
  {
    DaemonOptions o = Options();
    o.trials = 3;
    o.environment.server = "127.0.0.1:" + std::to_string(port);
    auto d = Make(o);
    for (uint64_t v = 1; v <= 2; ++v) {
      auto record = d->Evaluate(TinySnapshot(v), {});
      ASSERT_OK(record);
      EXPECT_EQ(record->summary.trials, 3);
    }
    EXPECT_EQ(d->drawn().size(), 3u);
  }
  (*srv)->Stop();
  serving.join();
}

TEST(Report, JsonLineRoundTripsAndGarbageIsRefused) {
  EvalRecord r;
  r.version = 9;
  r.samples_seen = 123456;
  r.epoch = 3;
  r.final = true;
  r.summary.Add({world::TrialStatus::kGoal, 40});
  r.summary.Add({world::TrialStatus::kOutOfTime, 1000});
  r.eval_s = 1.25;
  r.unix_ms = 42;
  r.heldout = EpochLosses{0.5, 12.0, 0.9};
  auto back = ParseJsonLine(JsonLine(r));
  ASSERT_OK(back);
  EXPECT_EQ(JsonLine(*back), JsonLine(r));
  EXPECT_FALSE(back->train.has_value());
  EXPECT_EQ(back->heldout, r.heldout);
  for (const char* bad : {"", "[]", "{", "{\"version\": \"x\"}", "nonsense", "{\"version\": 1}"}) {
    EXPECT_FALSE(ParseJsonLine(bad).ok()) << bad;
  }
  EXPECT_NE(LogLine(r).find("event=eval version=9 samples_seen=123456 epoch=3 goal_pct=50.00"),
            std::string::npos);
}

// What the policy played: the action counts and the parameter means, in the log line and in the
// record (which reads back exactly; one of an older version, without them, still loads).
TEST(Report, ThePlayedActionsAndParametersAreCountedAndKept) {
  EvalSummary s;
  s.Observe(world::Action::Dash(80.0, -30.0));
  s.Observe(world::Action::Dash(40.0, 10.0));
  s.Observe(world::Action::Turn(-90.0));
  s.Observe(world::Action::Kick(100.0, -20.0));
  s.Observe(world::Action::Kick(50.0, 40.0));
  s.Add({world::TrialStatus::kGoal, 5});
  EXPECT_DOUBLE_EQ(s.ParamMean(world::kDashPower), 60.0);
  EXPECT_DOUBLE_EQ(s.ParamMean(world::kDashDirection), 20.0);  // |-30| and |10|
  EXPECT_DOUBLE_EQ(s.ParamMean(world::kTurnDirection), 90.0);
  EXPECT_DOUBLE_EQ(s.ParamMean(world::kTackleDirection), 0.0);  // none played
  EXPECT_DOUBLE_EQ(s.ParamMean(world::kKickPower), 75.0);
  EXPECT_DOUBLE_EQ(s.ParamMean(world::kKickDirection), 30.0);
  EXPECT_DOUBLE_EQ(s.KicksPerTrial(), 2.0);
  EXPECT_EQ(s.PlayLine(),
            "dash_power=60.00 dash_abs_dir=20.00 turn_abs_dir=90.00 tackle_abs_dir=0.00 "
            "kick_power=75.00 kick_abs_dir=30.00 kicks_per_trial=2.00");

  EvalRecord r;
  r.version = 4;
  r.summary = s;
  EXPECT_NE(LogLine(r).find("actions=5 dash=40.00% turn=20.00% tackle=0.00% kick=40.00% "
                            "dash_power=60.00"),
            std::string::npos)
      << LogLine(r);
  auto back = ParseJsonLine(JsonLine(r));
  ASSERT_OK(back);
  EXPECT_EQ(back->summary.actions, s.actions);
  EXPECT_EQ(back->summary.param_sums, s.param_sums);

  nlohmann::json old = nlohmann::json::parse(JsonLine(r));
  old.erase("play");
  auto older = ParseJsonLine(old.dump());
  ASSERT_OK(older);
  EXPECT_EQ(older->summary.goals, 1);
  EXPECT_EQ(older->summary.actions[0], 0);
  for (const char* bad : {"\"x\"", "{\"dash\": 1}", "[1, 2]"}) {
    nlohmann::json broken = nlohmann::json::parse(JsonLine(r));
    broken["play"] = nlohmann::json::parse(bad);
    EXPECT_FALSE(ParseJsonLine(broken.dump()).ok()) << bad;
  }
}

// The drawn sample shows every outcome that happened, not just the first trials (usually all
// goals): the first of each outcome, then the earliest of the rest, in the order played.
TEST(Svg, TheTrialSampleShowsEveryOutcomeThatHappened) {
  using S = world::TrialStatus;
  PathRecorder r(5);
  const std::vector<S> outcomes = {S::kGoal,      S::kGoal, S::kGoal,
                                   S::kGoal,      S::kGoal, S::kGoal,
                                   S::kOutOfTime, S::kGoal, S::kCapturedByDefense};
  world::WorldState ws;
  for (size_t i = 0; i < outcomes.size(); ++i) {
    r.OnStep(ws);
    r.OnEnd(ws, outcomes[i], 1 + static_cast<int>(i));
  }
  std::vector<int> drawn;
  for (const TrialPath& t : r.paths()) drawn.push_back(t.trial);
  EXPECT_EQ(drawn, (std::vector<int>{0, 1, 2, 6, 8}));
  const std::string svg = TrialsSvg(r.paths(), "sample");
  EXPECT_TRUE(WellFormedSvg(svg));
  EXPECT_EQ(Count(svg, "data-outcome=\"goal\""), 3u);
  EXPECT_EQ(Count(svg, "data-outcome=\"out of time\""), 1u);
  EXPECT_EQ(Count(svg, "data-outcome=\"captured\""), 1u);
  EXPECT_EQ(Count(svg, "class=\"outcome\""), 4u);  // the legend names every outcome
  EXPECT_NE(svg.find("trial 9: captured (9 steps)"), std::string::npos);
}

// Tick labels a person reads: 500k and 1M, not 5e+05 and 1e+06.
TEST(Svg, TickLabelsAreReadable) {
  std::vector<EvalRecord> records(2);
  records[0].samples_seen = 0;
  records[1].samples_seen = 1'200'000;
  for (EvalRecord& r : records) {
    r.summary.Add({world::TrialStatus::kGoal, 10});
    r.summary.Add({world::TrialStatus::kOutOfTime, 100});
  }
  const std::string curve = LearningCurveSvg(records);
  EXPECT_TRUE(WellFormedSvg(curve));
  EXPECT_EQ(curve.find("e+0"), std::string::npos);
  EXPECT_NE(curve.find(">500k<"), std::string::npos);
  EXPECT_NE(curve.find(">1M<"), std::string::npos);
  EXPECT_EQ(Count(curve, "class=\"interval\""), 1u);  // the band, one polygon
  EXPECT_EQ(Count(curve, "class=\"reference\""), 0u);
}

TEST(Svg, EmptyInputsStillDrawWellFormedPictures) {
  EXPECT_TRUE(WellFormedSvg(LearningCurveSvg({})));
  EXPECT_TRUE(WellFormedSvg(TrialsSvg({}, "nothing <yet> & more")));
  EvalRecord one;
  one.samples_seen = 10;
  EXPECT_TRUE(WellFormedSvg(LearningCurveSvg({one})));
}

}  // namespace
}  // namespace mimic::evaluator
