// The real mimic-learner binary: killed with SIGKILL while batches are in flight and restarted,
// every acknowledged tuple is in the dataset log exactly once and nothing resent is stored twice;
// SIGTERM exits 0 with everything acknowledged on disk and a checkpoint that covers it; a dataset
// log damaged between two lives loses only the damaged record (or refuses, with --paranoid).
//
// MIMIC_LEARNER_BINARY in the environment runs another build of the daemon (e.g. an older one,
// to see which of these tests it fails).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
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
                 std::vector<std::string> extra = {}) {
    const char* binary = std::getenv("MIMIC_LEARNER_BINARY");
    args_ = {binary != nullptr ? binary : MIMIC_LEARNER_BINARY,
             "--dir",
             dir,
             "--ingest",
             "tcp://127.0.0.1:" + std::to_string(ingest_port),
             "--publish",
             "tcp://127.0.0.1:" + std::to_string(publish_port),
             "--reports",
             "",
             "--hidden",
             "16",
             "--threads",
             "1",
             "--epochs",
             "0",
             "--min-samples",
             "1500",
             "--snapshot-every",
             "40",
             "--checkpoint-every",
             "0.1",
             "--stats-every",
             "0.5",
             "--log-file",
             dir + "/learner.log"};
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
    const int spawned = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (spawned != 0) pid_ = -1;
    ASSERT_EQ(spawned, 0) << "cannot run " << args_[0];
  }
  pid_t pid() const { return pid_; }
  // Sends sig and returns the exit status (-signal when killed by one).
  int Signal(int sig) {
    if (pid_ <= 0) return -1000;  // never kill(-1, ...): that signals every process of the user
    kill(pid_, sig);
    return Wait();
  }
  // Waits for the process to exit by itself and returns its exit status.
  int Wait() {
    if (pid_ <= 0) return -1000;  // not started (see Start's failure)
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

// Issue 10, case 1: a dataset log damaged between two lives of the learner.

constexpr uint64_t kStoredBatches = 30;

// A first life that stores batches 1..kStoredBatches and exits on SIGTERM with a checkpoint that
// covers them all.
void StoreBatches(const std::string& dir, int ingest_port, int publish_port) {
  LearnerProcess learner(dir, ingest_port, publish_port);
  learner.Start();
  transport::Context context;
  FakeActor actor(context, "tcp://127.0.0.1:" + std::to_string(ingest_port));
  ASSERT_TRUE(actor.SayHello(kActor).accepted());
  for (uint64_t s = 1; s <= kStoredBatches; ++s) {
    ASSERT_TRUE(actor.Deliver(MakeBatch(kActor, s, kBatchSize, s * 2)).accepted());
  }
  ASSERT_EQ(learner.Signal(SIGTERM), 0);
  ASSERT_EQ(test::ReadAll(dir + "/learner.log").find("level=error"), std::string::npos);
}

// (batch sequence, step) of a stored tuple.
using Tuple = std::pair<uint64_t, uint32_t>;

std::vector<Tuple> TuplesOf(const std::string& log_path) {
  std::vector<Tuple> out;
  for (const proto::DatasetRecord& r : testing::ReadLog(log_path)) {
    out.push_back({r.batch_sequence(), r.transition().step()});
  }
  return out;
}

// The record frame around the middle of the log: [start, end) and its tuple.
struct HitRecord {
  uint64_t start = 0, end = 0;
  Tuple tuple;
};

HitRecord RecordInTheMiddle(const std::string& log_path) {
  HitRecord hit;
  auto reader = storage::RecordReader::Open(log_path, {});
  EXPECT_OK(reader);
  if (!reader.ok()) return hit;
  const uint64_t middle = test::SizeOf(log_path) / 2;
  std::string_view payload;
  while (true) {
    auto got = (*reader)->Next(&payload);
    EXPECT_OK(got);
    if (!got.ok() || !*got) break;
    auto record = proto::Decode<proto::DatasetRecord>(payload);
    EXPECT_OK(record);
    // The first record frame that ends past the middle (a marker there is skipped).
    if ((*reader)->valid_bytes() > middle && record.ok() && record->has_transition()) {
      hit.start = (*reader)->frame_offset();
      hit.end = (*reader)->valid_bytes();
      hit.tuple = {record->batch_sequence(), record->transition().step()};
      break;
    }
  }
  EXPECT_GT(hit.end, 0u) << "no record past the middle of " << log_path;
  return hit;
}

std::vector<std::string> FilesStartingWith(const std::string& dir, const std::string& prefix) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0) out.push_back(e.path().string());
  }
  return out;
}

TEST(LearnerProcess, AFlippedBitMidLogCostsOneRecordAndTheRestartKeepsEveryOther) {
  TempDir dir;
  const int ingest_port = test::FreeTcpPort(), publish_port = test::FreeTcpPort();
  StoreBatches(dir.path(), ingest_port, publish_port);
  const std::string log_path = dir.path() + "/dataset.log";
  std::vector<Tuple> expected = TuplesOf(log_path);
  ASSERT_EQ(expected.size(), kStoredBatches * kBatchSize);
  const HitRecord hit = RecordInTheMiddle(log_path);
  std::string damaged = test::ReadAll(log_path);
  const uint64_t flip = (hit.start + hit.end) / 2;
  damaged[flip] = static_cast<char>(damaged[flip] ^ 0x04);
  test::WriteAll(log_path, damaged);
  expected.erase(std::find(expected.begin(), expected.end(), hit.tuple));

  // The second life: it starts, every intact acknowledged tuple is there, and it takes more.
  {
    LearnerProcess learner(dir.path(), ingest_port, publish_port);
    learner.Start();
    transport::Context context;
    FakeActor actor(context, "tcp://127.0.0.1:" + std::to_string(ingest_port));
    proto::Ack hello = actor.SayHello(kActor);
    ASSERT_TRUE(hello.accepted()) << test::ReadAll(dir.path() + "/learner.log");
    EXPECT_EQ(hello.sequence(), kStoredBatches);
    for (uint64_t s = kStoredBatches + 1; s <= kStoredBatches + 5; ++s) {
      ASSERT_TRUE(actor.Deliver(MakeBatch(kActor, s, kBatchSize, s * 2)).accepted());
    }
    EXPECT_EQ(learner.Signal(SIGTERM), 0);
  }
  const std::vector<Tuple> got = TuplesOf(log_path);
  // The old tuples exactly, in order; then the new batches whole.
  const size_t old_count = expected.size();
  ASSERT_EQ(got.size(), old_count + 5 * kBatchSize);
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), got.begin()));
  for (size_t i = old_count; i < got.size(); ++i) EXPECT_GT(got[i].first, kStoredBatches);

  // The damaged file is kept whole beside the log, and the log line says what was lost.
  const std::vector<std::string> kept = FilesStartingWith(dir.path(), "dataset.log.damaged-");
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(test::ReadAll(kept[0]), damaged);
  const std::string lines = test::ReadAll(dir.path() + "/learner.log");
  const size_t at = lines.find("event=dataset_recovered");
  ASSERT_NE(at, std::string::npos) << lines;
  const std::string line = lines.substr(at, lines.find('\n', at) - at);
  EXPECT_NE(line.find("lost_ranges=" + std::to_string(hit.start) + "-" + std::to_string(hit.end)),
            std::string::npos)
      << line;
  EXPECT_NE(line.find("lost_records=1 "), std::string::npos) << line;
  EXPECT_NE(line.find("kept_original=" + kept[0]), std::string::npos) << line;
  EXPECT_NE(lines.find("event=checkpoint_restored"), std::string::npos);
}

TEST(LearnerProcess, ParanoidRefusesADamagedLogAndLeavesEveryFileAsItWas) {
  TempDir dir;
  const int ingest_port = test::FreeTcpPort(), publish_port = test::FreeTcpPort();
  StoreBatches(dir.path(), ingest_port, publish_port);
  const std::string log_path = dir.path() + "/dataset.log";
  const std::string checkpoint = test::ReadAll(dir.path() + "/checkpoint.pb");
  std::string damaged = test::ReadAll(log_path);
  const HitRecord hit = RecordInTheMiddle(log_path);
  damaged[hit.start + 20] = static_cast<char>(damaged[hit.start + 20] ^ 0x80);
  // Both the flipped bit and a cut into the last commit (which the checkpoint covers).
  for (const std::string& bytes : {damaged, damaged.substr(0, damaged.size() - 7),
                                   test::ReadAll(log_path).substr(0, damaged.size() - 7)}) {
    test::WriteAll(log_path, bytes);
    LearnerProcess learner(dir.path(), ingest_port, publish_port, {"--paranoid"});
    learner.Start();
    EXPECT_EQ(learner.Wait(), 1);
    EXPECT_EQ(test::ReadAll(log_path), bytes) << "the log was written";
    EXPECT_EQ(test::ReadAll(dir.path() + "/checkpoint.pb"), checkpoint);
    EXPECT_TRUE(FilesStartingWith(dir.path(), "dataset.log.").empty());
    const std::string lines = test::ReadAll(dir.path() + "/learner.log");
    const size_t at = lines.rfind("event=open_failed");
    ASSERT_NE(at, std::string::npos) << lines;
    EXPECT_NE(lines.find("--paranoid refuses to start", at), std::string::npos) << lines;
  }
}

TEST(LearnerProcess, ATornTailIsCutAndAnAcknowledgedTailIsKept) {
  TempDir dir;
  const int ingest_port = test::FreeTcpPort(), publish_port = test::FreeTcpPort();
  StoreBatches(dir.path(), ingest_port, publish_port);
  const std::string log_path = dir.path() + "/dataset.log";
  const std::string intact = test::ReadAll(log_path);
  const std::vector<Tuple> stored = TuplesOf(log_path);

  // An unacknowledged commit torn by a crash: two records of batch 31, the second cut short.
  std::string torn = intact;
  for (uint32_t step = 0; step < 2; ++step) {
    proto::DatasetRecord r;
    r.set_schema_version(proto::kSchemaVersion);
    r.set_index(stored.size() + step);
    r.set_batch_sequence(kStoredBatches + 1);
    *r.mutable_transition() = testing::MakeTransition(kActor, 99, step);
    std::string frame;
    storage::AppendFrame(r.SerializeAsString(), &frame);
    torn += step == 0 ? frame : frame.substr(0, frame.size() / 2);
  }
  test::WriteAll(log_path, torn);
  {
    LearnerProcess learner(dir.path(), ingest_port, publish_port);
    learner.Start();
    transport::Context context;
    FakeActor actor(context, "tcp://127.0.0.1:" + std::to_string(ingest_port));
    EXPECT_EQ(actor.SayHello(kActor).sequence(), kStoredBatches);
    EXPECT_EQ(learner.Signal(SIGTERM), 0);
  }
  EXPECT_EQ(test::ReadAll(log_path), intact) << "the torn commit is cut, as after any crash";
  EXPECT_TRUE(FilesStartingWith(dir.path(), "dataset.log.").empty());
  EXPECT_EQ(test::ReadAll(dir.path() + "/learner.log").find("event=dataset_recovered"),
            std::string::npos);

  // The last bytes cut off: the checkpoint says the last commit was acknowledged, so its records
  // stay (all of them are whole) and the cut file is kept.
  const std::string cut = intact.substr(0, intact.size() - 7);
  test::WriteAll(log_path, cut);
  {
    LearnerProcess learner(dir.path(), ingest_port, publish_port);
    learner.Start();
    transport::Context context;
    FakeActor actor(context, "tcp://127.0.0.1:" + std::to_string(ingest_port));
    EXPECT_EQ(actor.SayHello(kActor).sequence(), kStoredBatches);
    EXPECT_EQ(learner.Signal(SIGTERM), 0);
  }
  EXPECT_EQ(TuplesOf(log_path), stored);
  const std::vector<std::string> kept = FilesStartingWith(dir.path(), "dataset.log.damaged-");
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(test::ReadAll(kept[0]), cut);
  const std::string lines = test::ReadAll(dir.path() + "/learner.log");
  EXPECT_NE(lines.find("event=dataset_recovered"), std::string::npos) << lines;
  EXPECT_NE(lines.find("kept_as_acknowledged=" + std::to_string(kBatchSize)), std::string::npos)
      << lines;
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
