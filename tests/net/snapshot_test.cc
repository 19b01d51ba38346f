// Snapshots: bit-exact round trip, the tensor naming and order, and refusal of corrupt, truncated
// and mismatched snapshots with a clear Status.
#include "common/net/snapshot.h"

#include <google/protobuf/stubs/logging.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "common/net/inference.h"
#include "proto/mimic.pb.h"
#include "tests/net/fast_inference_testing.h"
#include "tests/testing/status.h"

namespace mimic::net {
namespace {

Network RandomNetwork(const NetworkSpec& spec, uint64_t seed) {
  Result<Network> net = Network::Create(spec);
  EXPECT_OK(net);
  Rng rng(seed);
  net->InitGaussian(0.5f, rng);
  for (const TensorLayout& t : net->layout().tensors()) {
    if (!t.is_bias) continue;
    for (int r = 0; r < t.rows; ++r) {
      net->parameters()[net->layout().Offset(t, r, 0)] = static_cast<float>(rng.Uniform(-1, 1));
    }
  }
  return std::move(*net);
}

proto::WeightSnapshot SnapshotOf(const Network& net) {
  SnapshotInfo info;
  info.version = 7;
  info.samples_seen = 123456;
  info.epoch = 3;
  info.created_unix_ms = 1700000000000;
  proto::WeightSnapshot s;
  WriteSnapshot(net, info, &s);
  return s;
}

bool SameBits(const Network& a, const Network& b) {
  return a.layout().total_floats() == b.layout().total_floats() &&
         std::memcmp(a.parameters(), b.parameters(), a.layout().total_floats() * sizeof(float)) ==
             0;
}

using test_nets::Binned;
using test_nets::GoalFrame;
using test_nets::KickTower;
using test_nets::PowerBinned;

TEST(SnapshotTest, RoundTripIsBitExact) {
  for (const NetworkSpec& spec :
       {NetworkSpec::Unified(11, {20, 9}), NetworkSpec::Separated(11, {8, 5}),
        NetworkSpec::Unified(4, {}), Binned(NetworkSpec::Unified(11, {20, 9}), 36),
        Binned(NetworkSpec::Separated(11, {8, 5}), 8),
        KickTower(Binned(NetworkSpec::Unified(11, {9, 4}), 12)),
        KickTower(PowerBinned(Binned(NetworkSpec::Unified(11, {9, 4}), 12), 5)),
        GoalFrame(KickTower(Binned(NetworkSpec::Unified(16, {9, 4}), 12)))}) {
    const Network net = RandomNetwork(spec, 5);
    const proto::WeightSnapshot s = SnapshotOf(net);
    std::string bytes;
    ASSERT_TRUE(s.SerializeToString(&bytes));
    Result<proto::WeightSnapshot> parsed = ParseSnapshot(bytes);
    ASSERT_OK(parsed);
    Result<Network> back = ReadSnapshot(*parsed);
    ASSERT_OK(back);
    EXPECT_TRUE(SameBits(net, *back));
    EXPECT_EQ(back->spec().hidden_sizes, spec.hidden_sizes);
    EXPECT_EQ(back->spec().kind, spec.kind);
    EXPECT_EQ(back->spec().kick_direction_bins, spec.kick_direction_bins);
    EXPECT_EQ(back->spec().kick_power_bins, spec.kick_power_bins);
    EXPECT_EQ(back->spec().kick_direction_frame, spec.kick_direction_frame);
    const SnapshotInfo info = InfoOf(*parsed);
    EXPECT_EQ(info.version, 7u);
    EXPECT_EQ(info.samples_seen, 123456u);
    EXPECT_EQ(info.epoch, 3u);
    // Writing it again gives the same bytes.
    std::string again;
    ASSERT_TRUE(SnapshotOf(*back).SerializeToString(&again));
    EXPECT_EQ(bytes, again);
  }
}

TEST(SnapshotTest, TensorsAreNamedRowMajorInLayoutOrder) {
  const Network net = RandomNetwork(NetworkSpec::Unified(3, {4}), 9);
  const proto::WeightSnapshot s = SnapshotOf(net);
  ASSERT_EQ(s.tensors_size(), 6);
  const char* names[] = {"trunk.0.weight", "trunk.0.bias", "action.weight",
                         "action.bias",    "param.weight", "param.bias"};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(s.tensors(i).name(), names[i]);
  ASSERT_EQ(s.tensors(0).shape_size(), 2);
  EXPECT_EQ(s.tensors(0).shape(0), 4u);  // [out, in]
  EXPECT_EQ(s.tensors(0).shape(1), 3u);
  EXPECT_EQ(s.tensors(4).shape(0), 6u);
  // Element (r, c) of the weight is the weight from input c to unit r.
  const LayerLayout& l0 = net.layout().towers()[0].layers[0];
  EXPECT_EQ(s.tensors(0).data(1 * 3 + 2), net.parameters()[l0.weight_offset + 2 * 4 + 1]);
  // param.weight row 0 is the head layer's row 4.
  const LayerLayout& head = net.layout().towers()[0].layers[1];
  EXPECT_EQ(s.tensors(4).data(0 * 4 + 3), net.parameters()[head.weight_offset + 3 * 10 + 4]);

  const Network sep = RandomNetwork(NetworkSpec::Separated(3, {4}), 9);
  const proto::WeightSnapshot ss = SnapshotOf(sep);
  ASSERT_EQ(ss.tensors_size(), 7 * 4);
  EXPECT_EQ(ss.tensors(0).name(), "tower.0.0.weight");
  EXPECT_EQ(ss.tensors(2).name(), "tower.0.1.weight");
  EXPECT_EQ(ss.tensors(2).shape(0), 4u);  // 4 logits
  EXPECT_EQ(ss.tensors(4 * 3 + 2).name(), "tower.3.1.weight");
  EXPECT_EQ(ss.tensors(4 * 3 + 2).shape(0), 1u);  // one parameter: turn direction
}

TEST(SnapshotTest, CorruptValueFailsTheChecksum) {
  const proto::WeightSnapshot good = SnapshotOf(RandomNetwork(NetworkSpec::Unified(5, {6}), 1));
  proto::WeightSnapshot bad = good;
  const float v = bad.tensors(2).data(3);
  bad.mutable_tensors(2)->set_data(3, std::nextafter(v, 10.0f));  // one bit or so
  Result<Network> r = ReadSnapshot(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kCorruption);
  EXPECT_NE(r.status().message().find("checksum"), std::string::npos) << r.status().message();

  proto::WeightSnapshot bad_sum = good;
  bad_sum.set_checksum(good.checksum() ^ 1u);
  EXPECT_EQ(ReadSnapshot(bad_sum).status().code(), Status::Code::kCorruption);
}

TEST(SnapshotTest, TruncatedBytesAreRefused) {
  const proto::WeightSnapshot s = SnapshotOf(RandomNetwork(NetworkSpec::Unified(5, {6}), 2));
  std::string bytes;
  ASSERT_TRUE(s.SerializeToString(&bytes));
  int refused = 0;
  for (size_t len = 0; len < bytes.size(); len += 7) {
    Result<proto::WeightSnapshot> parsed = ParseSnapshot(std::string_view(bytes).substr(0, len));
    if (!parsed.ok()) {
      EXPECT_EQ(parsed.status().code(), Status::Code::kCorruption);
      ++refused;
      continue;
    }
    // Cut on a field boundary: parses, but the contents do not add up.
    EXPECT_FALSE(ReadSnapshot(*parsed).ok()) << "truncated to " << len << " of " << bytes.size();
    ++refused;
  }
  EXPECT_GT(refused, 10);
}

TEST(SnapshotTest, FlippedBytesNeverCrash) {
  const proto::WeightSnapshot s = SnapshotOf(RandomNetwork(NetworkSpec::Unified(5, {6}), 3));
  std::string bytes;
  ASSERT_TRUE(s.SerializeToString(&bytes));
  Rng rng(4);
  int refused = 0;
  google::protobuf::LogSilencer quiet;  // damaged names are invalid UTF-8; protobuf says so
  for (int trial = 0; trial < 300; ++trial) {
    std::string damaged = bytes;
    damaged[rng.UniformInt(damaged.size())] ^= static_cast<char>(1 + rng.UniformInt(255));
    Result<proto::WeightSnapshot> parsed = ParseSnapshot(damaged);
    if (!parsed.ok() || !ReadSnapshot(*parsed).ok()) ++refused;
  }
  // Almost all bytes are tensor data, guarded by the checksum.
  EXPECT_GT(refused, 250);
}

TEST(SnapshotTest, MismatchedSnapshotsAreRefusedWithAReason) {
  const proto::WeightSnapshot good = SnapshotOf(RandomNetwork(NetworkSpec::Unified(5, {6}), 6));
  auto expect_refused = [](const proto::WeightSnapshot& s, Status::Code code, const char* words) {
    Result<Network> r = ReadSnapshot(s);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), code) << r.status().ToString();
    EXPECT_NE(r.status().message().find(words), std::string::npos) << r.status().message();
  };
  proto::WeightSnapshot s = good;
  s.set_schema_version(2);
  expect_refused(s, Status::Code::kInvalidArgument, "schema version");

  s = good;
  s.clear_architecture();
  expect_refused(s, Status::Code::kInvalidArgument, "architecture");

  s = good;
  s.mutable_architecture()->set_kind(proto::NETWORK_KIND_UNSPECIFIED);
  expect_refused(s, Status::Code::kInvalidArgument, "kind");

  s = good;
  s.mutable_architecture()->set_input_size(1u << 30);  // refused before anything is allocated
  expect_refused(s, Status::Code::kInvalidArgument, "input size");

  s = good;
  s.mutable_architecture()->set_hidden_sizes(0, 7);
  expect_refused(s, Status::Code::kInvalidArgument, "shape");

  s = good;
  s.mutable_architecture()->set_kind(proto::NETWORK_SEPARATED);
  expect_refused(s, Status::Code::kInvalidArgument, "tensors");

  s = good;
  s.mutable_tensors(1)->set_name("trunk.0.biases");
  expect_refused(s, Status::Code::kInvalidArgument, "trunk.0.bias");

  s = good;
  s.mutable_tensors(0)->mutable_data()->RemoveLast();
  expect_refused(s, Status::Code::kCorruption, "values");

  s = good;
  s.mutable_tensors(3)->set_data(0, NAN);
  s.set_checksum(SnapshotChecksum(s));  // a consistent checksum does not make NaN acceptable
  expect_refused(s, Status::Code::kCorruption, "finite");

  s = good;
  s.mutable_architecture()->set_leaky_slope(-1.0f);
  expect_refused(s, Status::Code::kInvalidArgument, "slope");
}

TEST(SnapshotTest, InferenceRefusesAnotherFeatureSize) {
  const proto::WeightSnapshot s = SnapshotOf(RandomNetwork(NetworkSpec::Unified(5, {6}), 8));
  EXPECT_OK(InferenceNet::FromSnapshot(s, 5));
  Result<InferenceNet> r = InferenceNet::FromSnapshot(s, 66);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(r.status().message().find("66"), std::string::npos);
}

TEST(SnapshotTest, GarbageBytesAreRefused) {
  EXPECT_EQ(ParseSnapshot("\xff\xff\xff\xff not a snapshot").status().code(),
            Status::Code::kCorruption);
  // The empty message parses, and is then refused as having no schema version.
  Result<proto::WeightSnapshot> empty = ParseSnapshot("");
  ASSERT_OK(empty);
  EXPECT_FALSE(ReadSnapshot(*empty).ok());
}

}  // namespace
}  // namespace mimic::net
