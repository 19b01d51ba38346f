#include "proto/codec.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/testing/files.h"
#include "tests/testing/status.h"

namespace mimic::proto {
namespace {

using test::MakeBatch;

proto::ActorToLearner Hello() {
  proto::ActorToLearner m;
  proto::Hello* h = m.mutable_hello();
  h->set_schema_version(kSchemaVersion);
  h->set_actor_id(3);
  h->set_role("actor");
  h->set_feature_size(66);
  return m;
}

proto::ActorToLearner Batch() {
  proto::ActorToLearner m;
  *m.mutable_batch() = MakeBatch(3, 1, 4);
  proto::TrialEnd* end = m.mutable_batch()->add_trial_ends();
  end->set_schema_version(kSchemaVersion);
  end->set_status(proto::TRIAL_GOAL);
  return m;
}

std::string Encoded(const proto::ActorToLearner& m) {
  std::string out;
  EXPECT_OK(Encode(m, &out));
  return out;
}

void ExpectInvalid(const Status& s, const std::string& fragment) {
  EXPECT_EQ(s.code(), Status::Code::kInvalidArgument) << s.ToString();
  EXPECT_NE(s.message().find(fragment), std::string::npos)
      << "'" << s.message() << "' does not mention '" << fragment << "'";
}

TEST(Codec, RoundTripsEveryEnvelope) {
  auto hello = Decode<proto::ActorToLearner>(Encoded(Hello()));
  ASSERT_OK(hello);
  EXPECT_EQ(hello->hello().actor_id(), 3u);
  EXPECT_STREQ(BodyName(*hello), "hello");

  auto batch = Decode<proto::ActorToLearner>(Encoded(Batch()));
  ASSERT_OK(batch);
  EXPECT_EQ(batch->batch().transitions_size(), 4);
  EXPECT_EQ(batch->batch().transitions(2).features_size(), 66);

  proto::ActorToLearner hb;
  hb.mutable_heartbeat()->set_schema_version(kSchemaVersion);
  EXPECT_OK(Decode<proto::ActorToLearner>(Encoded(hb)));

  proto::LearnerToActor ack;
  ack.mutable_ack()->set_schema_version(kSchemaVersion);
  ack.mutable_ack()->set_sequence(9);
  std::string bytes;
  ASSERT_OK(Encode(ack, &bytes));
  auto ack_back = Decode<proto::LearnerToActor>(bytes);
  ASSERT_OK(ack_back);
  EXPECT_EQ(ack_back->ack().sequence(), 9u);
  EXPECT_STREQ(BodyName(*ack_back), "ack");

  proto::WeightSnapshot snap;
  snap.set_schema_version(kSchemaVersion);
  snap.set_version(5);
  ASSERT_OK(Encode(snap, &bytes));
  EXPECT_EQ(Decode<proto::WeightSnapshot>(bytes)->version(), 5u);

  proto::EvalReport report;
  report.set_schema_version(kSchemaVersion);
  report.set_goals(17);
  ASSERT_OK(Encode(report, &bytes));
  EXPECT_EQ(Decode<proto::EvalReport>(bytes)->goals(), 17u);
}

TEST(Codec, RefusesUnknownSchemaVersion) {
  proto::ActorToLearner m = Hello();
  m.mutable_hello()->set_schema_version(2);
  std::string bytes = m.SerializeAsString();
  ExpectInvalid(Decode<proto::ActorToLearner>(bytes).status(),
                "ActorToLearner.hello.schema_version is 2; this build speaks 1");

  proto::WeightSnapshot snap;
  snap.set_schema_version(99);
  ExpectInvalid(Decode<proto::WeightSnapshot>(snap.SerializeAsString()).status(),
                "WeightSnapshot.schema_version is 99");
}

TEST(Codec, RefusesMissingSchemaVersionEvenWhenNested) {
  proto::ActorToLearner m = Batch();
  m.mutable_batch()->mutable_transitions(1)->clear_schema_version();
  ExpectInvalid(Decode<proto::ActorToLearner>(m.SerializeAsString()).status(),
                "ActorToLearner.batch.transitions[1].schema_version is 0 (not set)");

  m = Batch();
  m.mutable_batch()->mutable_trial_ends(0)->set_schema_version(3);
  ExpectInvalid(Decode<proto::ActorToLearner>(m.SerializeAsString()).status(),
                "batch.trial_ends[0].schema_version is 3");

  proto::EvalReport report;
  ExpectInvalid(Decode<proto::EvalReport>(report.SerializeAsString()).status(),
                "EvalReport.schema_version is 0 (not set)");
}

TEST(Codec, RefusesMissingBody) {
  ExpectInvalid(Decode<proto::ActorToLearner>("").status(), "ActorToLearner: no body set");
  ExpectInvalid(Decode<proto::LearnerToActor>("").status(), "LearnerToActor: no body set");
  std::string out;
  ExpectInvalid(Encode(proto::ActorToLearner(), &out), "no body set");
}

TEST(Codec, RefusesEveryTruncation) {
  const std::string bytes = Encoded(Batch());
  for (size_t n = 0; n < bytes.size(); ++n) {
    auto got = Decode<proto::ActorToLearner>(std::string_view(bytes).substr(0, n));
    ASSERT_FALSE(got.ok()) << "prefix of " << n << " bytes";
    EXPECT_EQ(got.status().code(), Status::Code::kInvalidArgument);
  }
  ExpectInvalid(
      Decode<proto::ActorToLearner>(std::string_view(bytes).substr(0, bytes.size() / 2)).status(),
      "ActorToLearner: not a valid protobuf");
}

TEST(Codec, RefusesOversizedMessages) {
  const std::string bytes = Encoded(Batch());
  ExpectInvalid(Decode<proto::ActorToLearner>(bytes, 100).status(),
                "bytes exceeds the limit of 100");
  std::string out;
  ExpectInvalid(Encode(Batch(), &out, 100), "exceeds the limit of 100");
}

TEST(Codec, ToleratesUnknownFieldsFromNewerSenders) {
  std::string bytes = Encoded(Hello());
  bytes += std::string("\xa8\x06\x01", 3);  // field 101, varint 1: not in this schema
  auto got = Decode<proto::ActorToLearner>(bytes);
  ASSERT_OK(got);
  EXPECT_EQ(got->hello().actor_id(), 3u);
}

TEST(Codec, GarbageNeverCrashesAndMostlyFails) {
  std::mt19937 rng(20240611);
  std::string garbage;
  int accepted = 0;
  proto::ActorToLearner scratch;
  for (int i = 0; i < 20000; ++i) {
    garbage.resize(rng() % 300);
    for (char& c : garbage) c = static_cast<char>(rng());
    Status s = DecodeInto(garbage, &scratch);
    if (s.ok()) {
      ++accepted;
      EXPECT_OK(Validate(scratch));
    } else {
      EXPECT_EQ(s.code(), Status::Code::kInvalidArgument);
    }
  }
  EXPECT_LT(accepted, 20);  // valid by chance needs a set body with schema_version exactly 1
}

TEST(Codec, BitFlipsInAValidMessageNeverCrash) {
  const std::string good = Encoded(Batch());
  proto::ActorToLearner scratch;
  for (size_t byte = 0; byte < good.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = good;
      bad[byte] = static_cast<char>(bad[byte] ^ (1 << bit));
      Status s = DecodeInto(bad, &scratch);
      if (!s.ok()) {
        EXPECT_EQ(s.code(), Status::Code::kInvalidArgument);
      }
    }
  }
}

TEST(Codec, DatasetRecordMayBeACommitMarker) {
  proto::DatasetRecord marker;
  marker.set_schema_version(kSchemaVersion);
  marker.set_index(10);
  EXPECT_OK(Validate(marker));
  proto::DatasetRecord record = marker;
  record.mutable_transition()->set_schema_version(0);
  ExpectInvalid(Validate(record), "DatasetRecord.transition.schema_version is 0");
}

}  // namespace
}  // namespace mimic::proto
