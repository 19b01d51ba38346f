// The real mimic-learner binary: killed with SIGKILL while batches are in flight and restarted,
// every acknowledged tuple is in the dataset log exactly once and nothing resent is stored twice;
// SIGTERM exits 0 with everything acknowledged on disk and a checkpoint that covers it.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "common/storage/atomic_file.h"
#include "common/storage/record_file.h"
#include "proto/codec.h"
#include "tests/learner/learner_test_util.h"
#include "tests/testing/ports.h"
#include "tests/testing/status.h"

extern char** environ;

namespace mimic::learner {
namespace {

using test::TempDir;
using testing::FakeActor;
using testing::MakeBatch;

constexpr int kBatchSize = 100;
constexpr uint64_t kActor = 9;

class LearnerProcess {
 public:
  LearnerProcess(const std::string& dir, int ingest_port, int publish_port,
                 const std::vector<std::string>& extra = {}) {
    args_ = {MIMIC_LEARNER_BINARY,
             "--dir", dir,
             "--ingest", "tcp://127.0.0.1:" + std::to_string(ingest_port),
             "--publish", "tcp://127.0.0.1:" + std::to_string(publish_port),
             "--reports", "",
             "--hidden", "16",
             "--threads", "1",
             "--epochs", "0",
             "--min-samples", "1500",
             "--snapshot-every", "40",
             "--checkpoint-every", "0.1",
             "--stats-every", "0.5",
             "--log-file", dir + "/learner.log"};
    args_.insert(args_.end(), extra.begin(), extra.end());
  }
  ~LearnerProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  void Start() {
    std::vector<char*> argv;
    for (std::string& a : args_) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    // The daemon's stderr goes to /dev/null: its lines are in --log-file.
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    ASSERT_EQ(posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
  }
  pid_t pid() const { return pid_; }
  // Sends sig and returns the exit status (-signal when killed by one).
  int Signal(int sig) {
    kill(pid_, sig);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  }

 private:
  std::vector<std::string> args_;
  pid_t pid_ = -1;
};

// An actor as mimic-actor delivers: sequences 1, 2, 3, ..., a window of unacknowledged batches,
// every unacknowledged batch resent after a reconnect.
class Delivery {
 public:
  // Connects and says Hello; returns the Hello ack's stored sequence.
  uint64_t Connect(transport::Context& context, const std::string& endpoint) {
    actor_ = std::make_unique<FakeActor>(context, endpoint, "actor-9");
    proto::Ack hello = actor_->SayHello(kActor);
    EXPECT_TRUE(hello.accepted());
    // Resend what is not acknowledged, oldest first; and the last acknowledged batch, as if its
    // Ack had been lost, which must come back as a duplicate.
    if (!acked_.empty()) {
      actor_->Send(testing::BatchMessage(Batch(*acked_.rbegin())));
      ++resent_acked_;
    }
    for (uint64_t s : unacked_) actor_->Send(testing::BatchMessage(Batch(s)));
    return hello.sequence();
  }
  // Sends new batches up to `last`, keeping `window` in flight, until `acks` more acks came
  // (or everything up to `last` is acknowledged).
  void Run(uint64_t last, size_t window, size_t acks) {
    size_t got = 0;
    while (got < acks && (next_ <= last || !unacked_.empty())) {
      while (next_ <= last && unacked_.size() < window) {
        unacked_.insert(next_);
        actor_->Send(testing::BatchMessage(Batch(next_)));
        ++next_;
      }
      auto ack = actor_->NextAck(std::chrono::seconds(10));
      ASSERT_TRUE(ack.has_value()) << "no ack; unacked " << unacked_.size();
      Take(*ack);
      ++got;
    }
  }
  // Sends n new batches without waiting for anything.
  void Burst(size_t n) {
    for (size_t i = 0; i < n; ++i) {
      unacked_.insert(next_);
      actor_->Send(testing::BatchMessage(Batch(next_)));
      ++next_;
    }
  }
  // Reads acks that are already there (sent before the learner died).
  void DrainAcks() {
    while (auto ack = actor_->NextAck(std::chrono::milliseconds(50))) Take(*ack);
  }
  const std::set<uint64_t>& acked() const { return acked_; }
  const std::set<uint64_t>& unacked() const { return unacked_; }
  int duplicates() const { return duplicates_; }
  int resent_acked() const { return resent_acked_; }

 private:
  static proto::TransitionBatch Batch(uint64_t s) { return MakeBatch(kActor, s, kBatchSize, s * 2); }
  void Take(const proto::Ack& ack) {
    EXPECT_TRUE(ack.accepted()) << ack.error();
    EXPECT_EQ(ack.actor_id(), kActor);
    duplicates_ += ack.duplicate();
    unacked_.erase(ack.sequence());
    acked_.insert(ack.sequence());
  }

  std::unique_ptr<FakeActor> actor_;
  uint64_t next_ = 1;
  std::set<uint64_t> acked_, unacked_;
  int duplicates_ = 0;
  int resent_acked_ = 0;
};

// Records per batch sequence, and whether any (trial, step) tuple appears twice.
struct LogContents {
  std::map<uint64_t, int> per_sequence;
  size_t records = 0;
  bool repeated_tuple = false;
};

LogContents ReadContents(const std::string& path) {
  LogContents c;
  std::set<std::pair<uint64_t, uint32_t>> tuples;
  for (const proto::DatasetRecord& r : testing::ReadLog(path)) {
    ++c.per_sequence[r.batch_sequence()];
    ++c.records;
    if (!tuples.insert({r.transition().trial_id(), r.transition().step()}).second) {
      c.repeated_tuple = true;
    }
  }
  return c;
}

TEST(LearnerProcess, KillNineAndRestartLosesNothingAcknowledgedAndStoresNothingTwice) {
  TempDir dir;
  const int ingest_port = test::FreeTcpPort(), publish_port = test::FreeTcpPort();
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(ingest_port);
  transport::Context context;
  Delivery delivery;
  constexpr uint64_t kLast = 90;
  // Three lives of the learner, the first two ended by SIGKILL with batches in flight.
  for (int life = 0; life < 3; ++life) {
    LearnerProcess learner(dir.path(), ingest_port, publish_port);
    learner.Start();
    const uint64_t stored = delivery.Connect(context, endpoint);
    // Everything acknowledged before is stored; the Hello says so.
    const uint64_t highest_acked = delivery.acked().empty() ? 0 : *delivery.acked().rbegin();
    EXPECT_GE(stored, highest_acked) << "life " << life;
    if (life == 0) {
      // Killed while it works: whatever it was doing (receiving, writing, fsyncing, acking).
      delivery.Run(kLast, /*window=*/8, /*acks=*/25);
      delivery.Burst(8);
      EXPECT_EQ(learner.Signal(SIGKILL), -SIGKILL);
      delivery.DrainAcks();
    } else if (life == 1) {
      // Killed with batches certainly in flight: stopped first, so it cannot take them in.
      delivery.Run(kLast, 8, 25);
      kill(learner.pid(), SIGSTOP);
      delivery.Burst(8);
      EXPECT_EQ(learner.Signal(SIGKILL), -SIGKILL);
      delivery.DrainAcks();
      EXPECT_GE(delivery.unacked().size(), 8u);
    } else {
      delivery.Run(kLast, 8, SIZE_MAX);
      EXPECT_EQ(learner.Signal(SIGTERM), 0);
    }
  }
  EXPECT_TRUE(delivery.unacked().empty());
  EXPECT_EQ(delivery.acked().size(), kLast);
  // At least the deliberately resent acknowledged batches came back as duplicates.
  EXPECT_GE(delivery.duplicates(), delivery.resent_acked());
  EXPECT_EQ(delivery.resent_acked(), 2);

  const LogContents log = ReadContents(dir.path() + "/dataset.log");
  EXPECT_FALSE(log.repeated_tuple);
  EXPECT_EQ(log.records, kLast * kBatchSize);
  // Training ran and the restarts resumed it from checkpoints written while it was killed.
  const std::string lines = test::ReadAll(dir.path() + "/learner.log");
  EXPECT_NE(lines.find("event=training_start"), std::string::npos);
  EXPECT_NE(lines.find("event=checkpoint_restored"), std::string::npos);
  EXPECT_EQ(lines.find("level=error"), std::string::npos);
  for (uint64_t s = 1; s <= kLast; ++s) {
    EXPECT_EQ(log.per_sequence.contains(s) ? log.per_sequence.at(s) : 0, kBatchSize) << "batch " << s;
  }
}

TEST(LearnerProcess, SigtermExitsZeroWithAcknowledgedDataOnDiskAndACheckpoint) {
  TempDir dir;
  const int ingest_port = test::FreeTcpPort(), publish_port = test::FreeTcpPort();
  LearnerProcess learner(dir.path(), ingest_port, publish_port);
  learner.Start();
  transport::Context context;
  FakeActor actor(context, "tcp://127.0.0.1:" + std::to_string(ingest_port));
  ASSERT_TRUE(actor.SayHello(kActor).accepted());
  std::set<uint64_t> acked;
  for (uint64_t s = 1; s <= 20; ++s) {
    proto::Ack ack = actor.Deliver(MakeBatch(kActor, s, kBatchSize, s * 2));
    ASSERT_TRUE(ack.accepted());
    acked.insert(ack.sequence());
  }
  // More in flight when the signal comes.
  for (uint64_t s = 21; s <= 30; ++s) {
    actor.Send(testing::BatchMessage(MakeBatch(kActor, s, kBatchSize, s * 2)));
  }
  EXPECT_EQ(learner.Signal(SIGTERM), 0);
  while (auto ack = actor.NextAck(std::chrono::milliseconds(100))) acked.insert(ack->sequence());

  const LogContents log = ReadContents(dir.path() + "/dataset.log");
  EXPECT_FALSE(log.repeated_tuple);
  for (uint64_t s : acked) EXPECT_EQ(log.per_sequence.at(s), kBatchSize) << "batch " << s;
  // Whatever was stored is acknowledged or at least whole.
  for (const auto& [s, n] : log.per_sequence) EXPECT_EQ(n, kBatchSize);

  // The checkpoint written at shutdown covers the whole log.
  auto bytes = storage::ReadFramedFile(dir.path() + "/checkpoint.pb", storage::kCheckpointContent);
  ASSERT_OK(bytes);
  auto checkpoint = proto::Decode<proto::Checkpoint>(*bytes);
  ASSERT_OK(checkpoint);
  EXPECT_EQ(checkpoint->dataset_records(), log.records);
  ASSERT_EQ(checkpoint->actors_size(), 1);
  EXPECT_EQ(checkpoint->actors(0).actor_id(), kActor);
  EXPECT_EQ(checkpoint->actors(0).last_sequence(), log.per_sequence.rbegin()->first);
}

// The value of key in the first line of text that holds `event`, or "" when there is none.
std::string LogField(const std::string& text, const std::string& event, const std::string& key) {
  const size_t line = text.find(event);
  if (line == std::string::npos) return "";
  const size_t end = text.find('\n', line);
  const std::string l = text.substr(line, end == std::string::npos ? end : end - line);
  const size_t at = l.find(" " + key + "=");
  if (at == std::string::npos) return "";
  const size_t from = at + key.size() + 2;
  return l.substr(from, l.find(' ', from) - from);
}

TEST(LearnerProcess, AMemoryBudgetSetsTheCapacityAndAFullDatasetRefusesClearly) {
  TempDir dir;
  const int ingest_port = test::FreeTcpPort(), publish_port = test::FreeTcpPort();
  constexpr uint64_t kBudget = 1 << 20;
  LearnerProcess learner(dir.path(), ingest_port, publish_port,
                         {"--memory-budget", std::to_string(kBudget)});
  learner.Start();
  transport::Context context;
  FakeActor actor(context, "tcp://127.0.0.1:" + std::to_string(ingest_port));
  ASSERT_TRUE(actor.SayHello(kActor).accepted());
  uint64_t stored = 0;
  proto::Ack refused;
  for (uint64_t s = 1; s <= 1000; ++s) {
    proto::Ack ack = actor.Deliver(MakeBatch(kActor, s, kBatchSize, s * 2));
    if (!ack.accepted()) {
      refused = ack;
      break;
    }
    stored += kBatchSize;
  }
  EXPECT_EQ(refused.error().rfind("dataset_full:", 0), 0u) << refused.error();
  // It says what to change.
  EXPECT_NE(refused.error().find("--memory-budget"), std::string::npos) << refused.error();
  // Full stays full: the next batch is refused the same way.
  EXPECT_EQ(actor.Deliver(MakeBatch(kActor, 1001, kBatchSize)).error().rfind("dataset_full:", 0),
            0u);
  EXPECT_EQ(learner.Signal(SIGTERM), 0);

  // The capacity is what the budget holds at the bytes a tuple takes, and the learner says so.
  const std::string log = test::ReadAll(dir.path() + "/learner.log");
  const std::string capacity = LogField(log, "event=start", "capacity");
  const std::string bytes_per_tuple = LogField(log, "event=start", "bytes_per_tuple");
  ASSERT_FALSE(capacity.empty()) << log;
  ASSERT_FALSE(bytes_per_tuple.empty()) << log;
  EXPECT_GE(std::stoull(bytes_per_tuple), 4u * (58 + 6));  // at least the features and params
  EXPECT_EQ(std::stoull(capacity), kBudget / std::stoull(bytes_per_tuple));
  EXPECT_EQ(stored, std::stoull(capacity) / kBatchSize * kBatchSize);
  EXPECT_EQ(ReadContents(dir.path() + "/dataset.log").records, stored);
}

TEST(LearnerProcess, ASequenceOf2To64Minus1IsRefusedAndLaterBatchesAreStoredAlsoAfterARestart) {
  TempDir dir;
  const int ingest_port = test::FreeTcpPort(), publish_port = test::FreeTcpPort();
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(ingest_port);
  transport::Context context;
  {
    LearnerProcess learner(dir.path(), ingest_port, publish_port);
    learner.Start();
    FakeActor actor(context, endpoint);
    ASSERT_TRUE(actor.SayHello(kActor).accepted());
    ASSERT_TRUE(actor.Deliver(MakeBatch(kActor, 1, kBatchSize, 0)).accepted());
    const proto::Ack far =
        actor.Deliver(MakeBatch(kActor, std::numeric_limits<uint64_t>::max(), kBatchSize, 1));
    EXPECT_FALSE(far.accepted());
    EXPECT_EQ(far.error().rfind("sequence_out_of_window:", 0), 0u) << far.error();
    const proto::Ack next = actor.Deliver(MakeBatch(kActor, 2, kBatchSize, 2));
    EXPECT_TRUE(next.accepted()) << next.error();
    EXPECT_FALSE(next.duplicate()) << "shadowed by the far-out sequence";
    EXPECT_EQ(learner.Signal(SIGTERM), 0);
  }
  {
    LearnerProcess learner(dir.path(), ingest_port, publish_port);
    learner.Start();
    FakeActor actor(context, endpoint);
    const proto::Ack hello = actor.SayHello(kActor);
    ASSERT_TRUE(hello.accepted()) << hello.error();
    EXPECT_EQ(hello.sequence(), 2u);  // the real cursor, not 2^64 - 1
    const proto::Ack third = actor.Deliver(MakeBatch(kActor, 3, kBatchSize, 3));
    EXPECT_TRUE(third.accepted()) << third.error();
    EXPECT_FALSE(third.duplicate());
    EXPECT_EQ(learner.Signal(SIGTERM), 0);
  }
  const LogContents log = ReadContents(dir.path() + "/dataset.log");
  EXPECT_EQ(log.per_sequence,
            (std::map<uint64_t, int>{{1, kBatchSize}, {2, kBatchSize}, {3, kBatchSize}}));
}

TEST(LearnerProcess, ForgedHellosForALiveActorLeaveItsStreamWholeAndForgeNoLogLine) {
  TempDir dir;
  const int ingest_port = test::FreeTcpPort(), publish_port = test::FreeTcpPort();
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(ingest_port);
  LearnerProcess learner(dir.path(), ingest_port, publish_port);
  learner.Start();
  transport::Context context;
  FakeActor actor(context, endpoint);
  ASSERT_TRUE(actor.SayHello(kActor, 58, {"real", 100, 1}).accepted());
  // A fake line that would claim the learner exited, and key=value fragments.
  const std::string forged_line =
      "2026-12-12T08:00:00.000 level=critical daemon=learner event=exit";
  constexpr uint64_t kBatches = 40;
  int refused_hellos = 0;
  for (uint64_t s = 1; s <= kBatches; ++s) {
    const proto::Ack ack = actor.Deliver(MakeBatch(kActor, s, kBatchSize, s));
    ASSERT_TRUE(ack.accepted()) << s << ": " << ack.error();
    ASSERT_FALSE(ack.duplicate()) << s;
    if (s % 4 == 0) {
      // Another connection, unauthenticated, claims the live actor's id.
      FakeActor forger(context, endpoint);
      proto::ActorToLearner hello =
          testing::HelloMessage(kActor, 58, {"evil\n" + forged_line, 666, 2});
      hello.mutable_hello()->set_role("actor\n" + forged_line + " role=x");
      forger.Send(hello);
      const auto reply = forger.NextAck();
      ASSERT_TRUE(reply.has_value());
      EXPECT_FALSE(reply->accepted());
      EXPECT_EQ(reply->error().rfind("session_conflict:", 0), 0u) << reply->error();
      ++refused_hellos;
      // And one that asks for an id, so its role and host reach the event=hello line.
      FakeActor asker(context, endpoint);
      proto::ActorToLearner ask = testing::HelloMessage(0, 58, {"evil\n" + forged_line, 667, s});
      ask.mutable_hello()->set_role("actor\n" + forged_line + " role=x");
      asker.Send(ask);
      ASSERT_TRUE(asker.NextAck().has_value());
    }
  }
  EXPECT_EQ(learner.Signal(SIGTERM), 0);
  const LogContents log = ReadContents(dir.path() + "/dataset.log");
  EXPECT_EQ(log.records, kBatches * kBatchSize);
  for (uint64_t s = 1; s <= kBatches; ++s) EXPECT_EQ(log.per_sequence.at(s), kBatchSize) << s;
  // Every line of learner.log is one the learner wrote: none starts with the forged timestamp.
  const std::string text = test::ReadAll(dir.path() + "/learner.log");
  EXPECT_NE(text.find("reason=session_conflict"), std::string::npos) << text;
  EXPECT_NE(text.find("assigned=true"), std::string::npos) << text;
  size_t lines = 0;
  for (size_t at = 0; at < text.size();) {
    const size_t end = text.find('\n', at);
    const std::string line = text.substr(at, end == std::string::npos ? end : end - at);
    EXPECT_NE(line.rfind("2026-12-12T08:00:00.000", 0), 0u) << line;
    // "TIMESTAMP level=.. daemon=learner ...": the line's own level is never the forged one.
    EXPECT_NE(line.find(" level=critical"), line.find(' ')) << line;
    ++lines;
    at = end == std::string::npos ? text.size() : end + 1;
  }
  EXPECT_GT(lines, static_cast<size_t>(refused_hellos));
}

}  // namespace
}  // namespace mimic::learner
