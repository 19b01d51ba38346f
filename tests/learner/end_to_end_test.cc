// End to end without a simulator: a recorded stream of TransitionBatches (written here in the
// recorded-stream format, as mimic-actor --record writes it) is replayed into an in-process
// learner, which trains a tiny network for two epochs and publishes its snapshots; a subscriber
// receives them and the final one is also on disk. A restart resumes from the checkpoint.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "common/net/snapshot.h"
#include "common/net/trainer.h"
#include "common/storage/atomic_file.h"
#include "common/storage/record_file.h"
#include "learner/learner.h"
#include "learner/state_folder.h"
#include "proto/codec.h"
#include "tests/learner/learner_test_util.h"
#include "tests/testing/log_capture.h"
#include "tests/testing/status.h"

namespace mimic::learner {
namespace {

using test::TempDir;
using testing::FakeActor;

constexpr int kBatches = 12;
constexpr int kBatchSize = 500;

// Writes the stream: kBatches batches of two actors, alternating.
void RecordStream(const std::string& path) {
  storage::RecordFileOptions o;
  o.content = storage::kTransitionStreamContent;
  auto writer = storage::RecordWriter::Create(path, o);
  ASSERT_OK(writer);
  for (int i = 0; i < kBatches; ++i) {
    const uint64_t actor = 1 + i % 2;
    const uint64_t sequence = 1 + i / 2;
    auto batch = testing::MakeBatch(actor, sequence, kBatchSize, sequence * 10);
    ASSERT_OK((*writer)->AddMessage(batch));
  }
  ASSERT_OK((*writer)->Sync());
}

std::vector<proto::TransitionBatch> ReadStream(const std::string& path) {
  storage::RecordFileOptions o;
  o.content = storage::kTransitionStreamContent;
  auto reader = storage::RecordReader::Open(path, o);
  EXPECT_OK(reader);
  std::vector<proto::TransitionBatch> batches;
  std::string_view payload;
  while (true) {
    auto got = (*reader)->Next(&payload);
    EXPECT_OK(got);
    if (!got.ok() || !*got) break;
    auto batch = proto::Decode<proto::TransitionBatch>(payload);
    EXPECT_OK(batch);
    batches.push_back(*batch);
  }
  EXPECT_OK((*reader)->stop_status());
  return batches;
}

// The WeightSnapshots a SUB receives until one is final (or the timeout).
std::vector<proto::WeightSnapshot> ReceiveUntilFinal(transport::Socket& sub,
                                                     std::chrono::seconds timeout) {
  std::vector<proto::WeightSnapshot> got;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto in = sub.Recv(std::chrono::milliseconds(100));
    if (!in.ok() || !in->has_value()) continue;
    EXPECT_EQ((**in).size(), 2u);
    EXPECT_EQ((**in).frame(0), transport::kSnapshotTopic);
    auto snapshot = proto::Decode<proto::WeightSnapshot>((**in).frame(1));
    EXPECT_OK(snapshot);
    if (!snapshot.ok()) break;
    got.push_back(*snapshot);
    if (snapshot->final()) break;
  }
  return got;
}

proto::WeightSnapshot ReadSnapshotFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto parsed = net::ParseSnapshot(bytes);
  EXPECT_OK(parsed) << path << ": " << parsed.status().ToString();
  return parsed.ok() ? *parsed : proto::WeightSnapshot();
}

TEST(EndToEnd, ReplayedStreamIsTrainedOnAndSnapshotsArePublished) {
  TempDir dir;
  const std::string stream = dir.path() + "/stream.tbat";
  RecordStream(stream);
  const std::vector<proto::TransitionBatch> batches = ReadStream(stream);
  ASSERT_EQ(batches.size(), static_cast<size_t>(kBatches));

  LearnerOptions o = testing::FastOptions(dir.path() + "/learner", kBatches * kBatchSize);
  o.epochs = 2;
  o.snapshot_every = 60;  // a few snapshots within each epoch too
  o.checkpoint_every_s = 0;
  auto learner = Learner::Open(o);
  ASSERT_OK(learner);
  (*learner)->Start();

  transport::Context context;
  auto sub = transport::Socket::Create(context, transport::SocketType::kSub);
  ASSERT_OK(sub);
  ASSERT_OK(sub->Connect((*learner)->publish_endpoint()));
  ASSERT_OK(sub->Subscribe(transport::kSnapshotTopic));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the SUB joins before training

  // Replay as mimic-replay would: one connection per actor, Hello, then every batch.
  FakeActor a1(context, (*learner)->ingest_endpoint());
  FakeActor a2(context, (*learner)->ingest_endpoint());
  ASSERT_TRUE(a1.SayHello(1).accepted());
  ASSERT_TRUE(a2.SayHello(2).accepted());
  for (const auto& b : batches) {
    proto::Ack ack = (b.actor_id() == 1 ? a1 : a2).Deliver(b);
    ASSERT_TRUE(ack.accepted()) << ack.error();
  }

  std::vector<proto::WeightSnapshot> snapshots = ReceiveUntilFinal(*sub, std::chrono::seconds(20));
  ASSERT_FALSE(snapshots.empty());
  const proto::WeightSnapshot& last = snapshots.back();
  ASSERT_TRUE(last.final());
  EXPECT_EQ(last.epoch(), 2u);
  for (size_t i = 1; i < snapshots.size(); ++i) {
    // Versions go up; the one repeat allowed is the latest snapshot sent again, byte for byte,
    // when a subscriber joins (the XPUB's greeting may reach a subscriber that had it already).
    if (snapshots[i].version() == snapshots[i - 1].version()) {
      EXPECT_EQ(snapshots[i].checksum(), snapshots[i - 1].checksum());
    } else {
      EXPECT_GT(snapshots[i].version(), snapshots[i - 1].version());
    }
    EXPECT_GE(snapshots[i].samples_seen(), snapshots[i - 1].samples_seen());
  }
  EXPECT_GT(snapshots.size(), 2u);  // mid-epoch snapshots as well as the epochs' ends
  // The final snapshot carries the last epoch's metrics and is a loadable network.
  EXPECT_GT(last.train().samples(), 0u);
  EXPECT_GT(last.heldout().samples(), 0u);
  EXPECT_EQ(last.train().samples() + last.heldout().samples(),
            static_cast<uint64_t>(kBatches * kBatchSize));
  EXPECT_OK(net::ReadSnapshot(last));

  // The files agree with what was published.
  const proto::WeightSnapshot final_file = ReadSnapshotFile(o.dir + "/snapshots/final.pb");
  EXPECT_EQ(final_file.version(), last.version());
  EXPECT_TRUE(final_file.final());
  EXPECT_EQ(ReadSnapshotFile(o.dir + "/snapshots/latest.pb").version(), last.version());

  // train.jsonl: one line per epoch, and the second epoch learned something.
  std::ifstream train(o.dir + "/train.jsonl");
  std::vector<std::string> lines;
  for (std::string line; std::getline(train, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines[0].find("\"epoch\":1"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("\"epoch\":2"), std::string::npos) << lines[1];
  // With the diagnostics of issue 11: the rate, the held-out loss per parameter and a line per
  // snapshot tensor.
  const nlohmann::json second = nlohmann::json::parse(lines[1]);
  EXPECT_EQ(second.value("learning_rate", 0.0), 1.0);  // the first step comes after epoch 5
  ASSERT_EQ(second["heldout"]["param_euclidean"].size(), 6u);
  double euclidean = 0.0;
  for (double v : second["heldout"]["param_euclidean"]) euclidean += v;
  EXPECT_NEAR(euclidean, second["heldout"]["euclidean_loss"].get<double>(), 1e-9 * (1 + euclidean));
  ASSERT_FALSE(second["tensors"].empty());
  EXPECT_EQ(second["tensors"][0]["name"], "trunk.0.weight");
  EXPECT_GT(second["tensors"][0]["update_norm"].get<double>(), 0.0);
  EXPECT_LT(last.heldout().softmax_loss(), 1.3);  // below log(4): better than a uniform guess

  ASSERT_OK((*learner)->Stop());
  learner->reset();

  // Restart: the checkpoint says the run is finished; the final snapshot is published again
  // under the next version, with the same weights and the last epoch's metrics from train.jsonl.
  auto again = Learner::Open(o);
  ASSERT_OK(again);
  EXPECT_EQ((*again)->dataset_size(), static_cast<size_t>(kBatches * kBatchSize));
  (*again)->Start();
  for (int i = 0; i < 200 && (*again)->snapshot_version() <= last.version(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_OK((*again)->Stop());
  const proto::WeightSnapshot republished = ReadSnapshotFile(o.dir + "/snapshots/latest.pb");
  EXPECT_EQ(republished.version(), last.version() + 1);
  EXPECT_TRUE(republished.final());
  EXPECT_EQ(republished.checksum(), last.checksum());
  EXPECT_EQ(republished.samples_seen(), last.samples_seen());
  EXPECT_DOUBLE_EQ(republished.heldout().softmax_loss(), last.heldout().softmax_loss());
}

// Runs an --exit-when-done learner on `samples` tuples of one actor until it exits by itself.
// Returns whether training was done.
bool RunUntilDone(const LearnerOptions& o, int samples) {
  auto learner = Learner::Open(o);
  EXPECT_OK(learner);
  if (!learner.ok()) return false;
  Status run;
  std::thread runner([&] { run = (*learner)->Run(); });
  transport::Context context;
  FakeActor actor(context, (*learner)->ingest_endpoint());
  const bool delivered =
      actor.SayHello(1).accepted() && actor.Deliver(testing::MakeBatch(1, 1, samples)).accepted();
  EXPECT_TRUE(delivered);
  if (!delivered) (*learner)->RequestStop();
  runner.join();  // returns on its own once the final snapshot is out
  EXPECT_OK(run);
  return (*learner)->training_done();
}

TEST(EndToEnd, ExitsWhenDoneAfterTheFinalSnapshot) {
  TempDir dir;
  LearnerOptions o = testing::FastOptions(dir.path(), 1000);
  o.epochs = 1;
  o.exit_when_done = true;
  o.checkpoint_every_s = 0;  // only at the epoch's end (and at shutdown if anything changed)
  test::LogCapture log("learner");
  EXPECT_TRUE(RunUntilDone(o, 1000));
  EXPECT_TRUE(ReadSnapshotFile(dir.path() + "/snapshots/final.pb").final());
  // The epoch's end wrote the checkpoint; the shutdown right after found nothing new to write.
  int checkpoints = 0;
  for (const std::string& line : log.Lines())
    checkpoints += line.find("event=checkpoint ") != std::string::npos;
  EXPECT_EQ(checkpoints, 1) << log.Text();
}

// Delivers `samples` tuples as actor 1 and waits (up to 10 s) for `path` to appear, e.g. the
// final snapshot of a one-epoch run.
bool DeliverAndAwaitFile(transport::Context& context, Learner& learner, int samples,
                         const std::string& path) {
  FakeActor actor(context, learner.ingest_endpoint());
  if (!actor.SayHello(1).accepted()) return false;
  if (!actor.Deliver(testing::MakeBatch(1, 1, samples)).accepted()) return false;
  for (int i = 0; i < 500 && !std::filesystem::exists(path); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return std::filesystem::exists(path);
}

// A subscriber that joins after the final snapshot was published (an evaluator started late, or
// a learner that trained faster than the evaluator connected) still gets it, at once, and an
// --exit-when-done learner waits for that before it exits.
TEST(EndToEnd, ALateSubscriberGetsTheFinalSnapshotAndExitWhenDoneWaitsForIt) {
  TempDir dir;
  LearnerOptions o = testing::FastOptions(dir.path(), 1000);
  o.epochs = 1;
  o.exit_when_done = true;
  o.final_wait_s = 60;
  auto learner = Learner::Open(o);
  ASSERT_OK(learner);
  Status run;
  std::thread runner([&] { run = (*learner)->Run(); });
  transport::Context context;
  const std::string final_path = dir.path() + "/snapshots/final.pb";
  ASSERT_TRUE(DeliverAndAwaitFile(context, **learner, 1000, final_path));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_FALSE((*learner)->training_done()) << "exited before anyone had the final snapshot";

  auto sub = transport::Socket::Create(context, transport::SocketType::kSub);
  ASSERT_OK(sub);
  ASSERT_OK(sub->Connect((*learner)->publish_endpoint()));
  ASSERT_OK(sub->Subscribe(transport::kSnapshotTopic));
  std::vector<proto::WeightSnapshot> got = ReceiveUntilFinal(*sub, std::chrono::seconds(20));
  runner.join();  // the greeting done, Run returns well before final_wait_s
  EXPECT_OK(run);
  EXPECT_TRUE((*learner)->training_done());
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(got[0].final());
  EXPECT_EQ(got[0].checksum(), ReadSnapshotFile(final_path).checksum());
}

// Ten subscribers within 400 ms get the latest snapshot from at most two greetings (one at once,
// one for those that came within its 500 ms), not ten: subscribing must not multiply the sends.
TEST(EndToEnd, TenSubscribersWithinHalfASecondAreGreetedByAtMostTwoSends) {
  TempDir dir;
  LearnerOptions o = testing::FastOptions(dir.path(), 1000);
  o.epochs = 1;
  test::LogCapture log("learner");
  auto learner = Learner::Open(o);
  ASSERT_OK(learner);
  (*learner)->Start();
  transport::Context context;
  const std::string final_path = dir.path() + "/snapshots/final.pb";
  ASSERT_TRUE(DeliverAndAwaitFile(context, **learner, 1000, final_path));
  std::vector<transport::Socket> subs;
  for (int i = 0; i < 10; ++i) {
    auto sub = transport::Socket::Create(context, transport::SocketType::kSub);
    ASSERT_OK(sub);
    ASSERT_OK(sub->Connect((*learner)->publish_endpoint()));
    ASSERT_OK(sub->Subscribe(transport::kSnapshotTopic));
    subs.push_back(std::move(*sub));
    // One a poll of the training thread (every 50 ms once finished), all within 500 ms.
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
  }
  for (transport::Socket& sub : subs) {
    std::vector<proto::WeightSnapshot> got = ReceiveUntilFinal(sub, std::chrono::seconds(10));
    ASSERT_FALSE(got.empty()) << "a subscriber was never greeted";
    EXPECT_TRUE(got.back().final());
  }
  EXPECT_OK((*learner)->Stop());
  int greetings = 0;
  for (const std::string& line : log.Lines()) {
    greetings += line.find("event=subscriber_greeted") != std::string::npos;
  }
  EXPECT_GE(greetings, 1);
  EXPECT_LE(greetings, 2) << log.Text();
}

// Trains one epoch with the given --average-decay (and loss flags) and returns (final snapshot,
// checkpoint).
std::pair<proto::WeightSnapshot, proto::Checkpoint> TrainOneEpoch(
    const std::string& dir, double average_decay,
    std::array<float, net::kNumParams> weights = {1, 1, 1, 1, 1, 1}) {
  LearnerOptions o = testing::FastOptions(dir, 3000);
  o.epochs = 1;
  o.average_decay = average_decay;
  o.param_loss_weights = weights;
  o.average_every = 10;
  auto learner = Learner::Open(o);
  EXPECT_OK(learner);
  if (!learner.ok()) return {};
  (*learner)->Start();
  transport::Context context;
  FakeActor actor(context, (*learner)->ingest_endpoint());
  EXPECT_TRUE(actor.SayHello(1).accepted());
  EXPECT_TRUE(actor.Deliver(testing::MakeBatch(1, 1, 3000)).accepted());
  for (int i = 0; i < 250 && !(*learner)->training_done() && (*learner)->snapshot_version() == 0;
       ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_OK((*learner)->Stop());
  auto bytes = storage::ReadFramedFile(dir + "/checkpoint.pb", storage::kCheckpointContent);
  EXPECT_OK(bytes);
  auto checkpoint = proto::Decode<proto::Checkpoint>(bytes.ok() ? *bytes : "");
  EXPECT_OK(checkpoint);
  return {ReadSnapshotFile(dir + "/snapshots/final.pb"),
          checkpoint.ok() ? *checkpoint : proto::Checkpoint()};
}

TEST(EndToEnd, SnapshotsPublishTheWeightAverageAndCheckpointsKeepBoth) {
  TempDir raw_dir, averaged_dir;
  // --average-decay 0: the snapshot holds exactly the weights training goes on from.
  auto [raw, raw_checkpoint] = TrainOneEpoch(raw_dir.path(), 0.0);
  ASSERT_GT(raw.tensors_size(), 0);
  EXPECT_EQ(raw.checksum(), net::SnapshotChecksum(raw_checkpoint.weights()));
  // With averaging the same run (same seed, same data) publishes other weights, which the
  // checkpoint keeps beside the raw ones; the raw ones are the same as without averaging.
  auto [averaged, checkpoint] = TrainOneEpoch(averaged_dir.path(), 0.99);
  ASSERT_GT(averaged.tensors_size(), 0);
  EXPECT_OK(net::ReadSnapshot(averaged));
  EXPECT_NE(averaged.checksum(), raw.checksum());
  EXPECT_EQ(net::SnapshotChecksum(checkpoint.weights()), raw.checksum());
  ASSERT_TRUE(checkpoint.has_average());
  EXPECT_EQ(checkpoint.average().tensors_size(), averaged.tensors_size());
}

// --param-loss-weights reaches the training: the same data and seed train the same weights
// again, and other weights train others.
TEST(EndToEnd, ParamLossWeightsChangeWhatIsLearnedAndRepeatBitForBit) {
  TempDir a_dir, b_dir, c_dir;
  auto [a, a_checkpoint] = TrainOneEpoch(a_dir.path(), 0.0);
  auto [b, b_checkpoint] = TrainOneEpoch(b_dir.path(), 0.0);
  auto [c, c_checkpoint] = TrainOneEpoch(c_dir.path(), 0.0, {1, 1, 1, 1, 10, 10});
  ASSERT_GT(a.tensors_size(), 0);
  EXPECT_EQ(a.checksum(), b.checksum());
  EXPECT_NE(a.checksum(), c.checksum());
}

// The paper's separated network (seven 1000-512-200-64 towers, 4.9 million parameters) through
// the real learner: its checkpoint (weights, two accumulators, the average: about 78 MB) is
// written, read back and resumed from. It once died at its first checkpoint, over the 64 MiB
// limit of a message.
TEST(EndToEnd, TheSeparatedNetworkTrainsCheckpointsAndResumes) {
  TempDir dir;
  LearnerOptions o = testing::FastOptions(dir.path(), 320);
  o.network = net::NetworkKind::kSeparated;
  o.hidden = {1000, 512, 200, 64};
  o.epochs = 1;
  o.average_decay = 0.99;
  o.exit_when_done = true;
  ASSERT_TRUE(RunUntilDone(o, 320));
  auto folder = StateFolder::Create(dir.path(), false, nullptr);
  ASSERT_OK(folder);
  auto checkpoint = folder->ReadCheckpoint();
  ASSERT_OK(checkpoint);
  ASSERT_TRUE(checkpoint->has_value());
  EXPECT_GT((**checkpoint).ByteSizeLong(), proto::kMaxMessageBytes);
  EXPECT_TRUE((**checkpoint).has_average());
  const proto::WeightSnapshot final_file = ReadSnapshotFile(dir.path() + "/snapshots/final.pb");
  EXPECT_OK(net::ReadSnapshot(final_file));
  EXPECT_EQ(final_file.architecture().kind(), proto::NETWORK_SEPARATED);

  // A restart resumes from that checkpoint: the run is finished, so the same weights are
  // published again under the next version.
  o.exit_when_done = false;
  auto again = Learner::Open(o);
  ASSERT_OK(again);
  EXPECT_EQ((*again)->dataset_size(), 320u);
  (*again)->Start();
  for (int i = 0; i < 500 && (*again)->snapshot_version() <= final_file.version(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_OK((*again)->Stop());
  const proto::WeightSnapshot republished = ReadSnapshotFile(dir.path() + "/snapshots/latest.pb");
  EXPECT_EQ(republished.version(), final_file.version() + 1);
  EXPECT_EQ(republished.checksum(), final_file.checksum());
}

// The largest network net::ValidateSpec accepts: its snapshot fits a message and its checkpoint
// (four copies of the weights) round-trips through the state folder.
TEST(EndToEnd, TheLargestAllowedNetworkFitsItsSnapshotAndCheckpoint) {
  net::TrainerOptions t;
  t.network = net::NetworkSpec::Unified(58, {2800, 2800});
  ASSERT_OK(net::ValidateSpec(t.network));
  ASSERT_FALSE(
      net::ValidateSpec(net::NetworkSpec::Unified(58, {2900, 2900})).ok());  // near the limit
  net::Dataset data(58, 1);
  auto trainer = net::Trainer::Create(t, &data);
  ASSERT_OK(trainer);

  proto::WeightSnapshot snapshot;
  (*trainer)->ExportSnapshot(1, 0, &snapshot);
  std::string bytes;
  EXPECT_OK(proto::Encode(snapshot, &bytes));

  net::TrainerState state;
  (*trainer)->SaveState(&state);
  proto::WeightSnapshot average = snapshot;
  proto::Checkpoint checkpoint = MakeCheckpoint(std::move(state), CommitPoint{}, 1, &average);
  TempDir dir;
  auto folder = StateFolder::Create(dir.path(), false, nullptr);
  ASSERT_OK(folder);
  ASSERT_OK(folder->WriteCheckpoint(checkpoint));
  auto back = folder->ReadCheckpoint();
  ASSERT_OK(back);
  ASSERT_TRUE(back->has_value());
  EXPECT_EQ((**back).weights().tensors_size(), snapshot.tensors_size());
  EXPECT_EQ(net::SnapshotChecksum((**back).average()), net::SnapshotChecksum(snapshot));
}

}  // namespace
}  // namespace mimic::learner
