// The proto envelopes at the process boundary, on the wire and on disk alike (so both
// common/transport and common/storage use it): encoding with a check that the sender filled in
// what receivers require, and decoding with validation, so a receiver never looks inside a
// message that is too large, unparsable, without a body, or of a schema version it does not
// know. Every failure is kInvalidArgument with a message naming the message type and what is wrong,
// e.g.
//   "ActorToLearner: 70000000 bytes exceeds the limit of 67108864"
//   "ActorToLearner: not a valid protobuf (12 bytes)"
//   "ActorToLearner: no body set"
//   "ActorToLearner.batch.transitions[3].schema_version is 0 (not set); this build speaks 1"
// Garbage bytes never crash a decoder. Semantic checks (feature counts, sequences) belong to the
// receiver; this layer only guarantees the envelope.
//
// Supported message types: ActorToLearner, LearnerToActor, WeightSnapshot, EvalReport,
// TransitionBatch (recorded streams), DatasetRecord, Checkpoint and ActorIdState (files).
// Encode/Decode of any other type does not link.
//
// Thread safety: all functions are reentrant.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "common/core/status.h"
#include "proto/mimic.pb.h"

namespace mimic::proto {

// The schema_version every top-level message (and every nested message that has the field)
// carries. Receivers refuse any other value, including 0 (not set).
inline constexpr uint32_t kSchemaVersion = 1;
// Default size limit of one encoded message (a WeightSnapshot of the paper's network is ~3 MB).
inline constexpr size_t kMaxMessageBytes = 64u << 20;
// A checkpoint is read only from the learner's own folder, behind a CRC, and holds four copies
// of the weights (common/net/spec.h kMaxParameters), so its limit is larger than a message's.
inline constexpr size_t kMaxCheckpointBytes = 256u << 20;

// Checks the body is set (for the oneof envelopes) and every schema_version is kSchemaVersion.
// A DatasetRecord may lack a transition (DatasetLog writes such records as commit markers).
Status Validate(const ActorToLearner& message);
Status Validate(const LearnerToActor& message);
Status Validate(const WeightSnapshot& message);
Status Validate(const EvalReport& message);
Status Validate(const TransitionBatch& message);
Status Validate(const DatasetRecord& message);
Status Validate(const Checkpoint& message);
Status Validate(const ActorIdState& message);

// Validates message and serializes it into *out (replacing its contents); kInvalidArgument when it
// is invalid or its encoding exceeds max_bytes.
template <typename Message>
Status Encode(const Message& message, std::string* out, size_t max_bytes = kMaxMessageBytes);

// Parses bytes into *out (reusing its memory) and validates it. On error *out is unspecified.
// REQUIRES max_bytes <= INT32_MAX.
template <typename Message>
Status DecodeInto(std::string_view bytes, Message* out, size_t max_bytes = kMaxMessageBytes);

// DecodeInto a new message.
template <typename Message>
Result<Message> Decode(std::string_view bytes, size_t max_bytes = kMaxMessageBytes) {
  Message m;
  Status s = DecodeInto(bytes, &m, max_bytes);
  if (!s.ok()) return s;
  return m;
}

// "hello", "batch", "heartbeat", "bye", or "none": for log lines.
const char* BodyName(const ActorToLearner& message);
// "ack" or "none".
const char* BodyName(const LearnerToActor& message);

}  // namespace mimic::proto
