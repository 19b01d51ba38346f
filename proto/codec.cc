#include "proto/codec.h"

#include <climits>

namespace mimic::proto {
namespace {

// "ActorToLearner" for mimic.proto.ActorToLearner; only built for error messages.
std::string ShortName(const google::protobuf::MessageLite& m) {
  std::string name = m.GetTypeName();
  size_t dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(dot + 1);
}

Status BadVersion(uint32_t version, const std::string& where) {
  std::string m = where + ".schema_version is " + std::to_string(version);
  if (version == 0) m += " (not set)";
  m += "; this build speaks " + std::to_string(kSchemaVersion);
  return Status::InvalidArgument(std::move(m));
}

// where() names the message for the error; it runs only when the version is wrong.
template <typename Where>
Status CheckVersion(uint32_t version, Where where) {
  if (version == kSchemaVersion) return Status::Ok();
  return BadVersion(version, where());
}

std::string Indexed(const std::string& prefix, const char* field, int i) {
  return prefix + "." + field + "[" + std::to_string(i) + "]";
}

Status ValidateBatch(const TransitionBatch& b, const std::string& where) {
  MIMIC_RETURN_IF_ERROR(CheckVersion(b.schema_version(), [&] { return where; }));
  for (int i = 0; i < b.transitions_size(); ++i) {
    MIMIC_RETURN_IF_ERROR(CheckVersion(b.transitions(i).schema_version(),
                                       [&] { return Indexed(where, "transitions", i); }));
  }
  for (int i = 0; i < b.trial_ends_size(); ++i) {
    MIMIC_RETURN_IF_ERROR(CheckVersion(b.trial_ends(i).schema_version(),
                                       [&] { return Indexed(where, "trial_ends", i); }));
  }
  return Status::Ok();
}

}  // namespace

Status Validate(const ActorToLearner& m) {
  switch (m.body_case()) {
    case ActorToLearner::kHello:
      return CheckVersion(m.hello().schema_version(), [] { return "ActorToLearner.hello"; });
    case ActorToLearner::kBatch:
      return ValidateBatch(m.batch(), "ActorToLearner.batch");
    case ActorToLearner::kHeartbeat:
      return CheckVersion(m.heartbeat().schema_version(),
                          [] { return "ActorToLearner.heartbeat"; });
    case ActorToLearner::kBye:
      return CheckVersion(m.bye().schema_version(), [] { return "ActorToLearner.bye"; });
    case ActorToLearner::BODY_NOT_SET:
      break;
  }
  return Status::InvalidArgument("ActorToLearner: no body set");
}

Status Validate(const LearnerToActor& m) {
  switch (m.body_case()) {
    case LearnerToActor::kAck:
      return CheckVersion(m.ack().schema_version(), [] { return "LearnerToActor.ack"; });
    case LearnerToActor::BODY_NOT_SET:
      break;
  }
  return Status::InvalidArgument("LearnerToActor: no body set");
}

Status Validate(const WeightSnapshot& m) {
  return CheckVersion(m.schema_version(), [] { return "WeightSnapshot"; });
}

Status Validate(const EvalReport& m) {
  return CheckVersion(m.schema_version(), [] { return "EvalReport"; });
}

Status Validate(const TransitionBatch& m) {
  return ValidateBatch(m, "TransitionBatch");
}

Status Validate(const DatasetRecord& m) {
  MIMIC_RETURN_IF_ERROR(CheckVersion(m.schema_version(), [] { return "DatasetRecord"; }));
  if (m.has_transition()) {
    MIMIC_RETURN_IF_ERROR(
        CheckVersion(m.transition().schema_version(), [] { return "DatasetRecord.transition"; }));
  }
  return Status::Ok();
}

Status Validate(const Checkpoint& m) {
  MIMIC_RETURN_IF_ERROR(CheckVersion(m.schema_version(), [] { return "Checkpoint"; }));
  if (m.has_weights()) {
    MIMIC_RETURN_IF_ERROR(
        CheckVersion(m.weights().schema_version(), [] { return "Checkpoint.weights"; }));
  }
  return Status::Ok();
}

Status Validate(const ActorIdState& m) {
  return CheckVersion(m.schema_version(), [] { return "ActorIdState"; });
}

template <typename Message>
Status Encode(const Message& message, std::string* out, size_t max_bytes) {
  MIMIC_RETURN_IF_ERROR(Validate(message));
  const size_t n = message.ByteSizeLong();
  if (n > max_bytes) {
    return Status::InvalidArgument(ShortName(message) + ": " + std::to_string(n) +
                                   " bytes exceeds the limit of " + std::to_string(max_bytes));
  }
  out->resize(n);
  message.SerializeWithCachedSizesToArray(reinterpret_cast<uint8_t*>(out->data()));
  return Status::Ok();
}

template <typename Message>
Status DecodeInto(std::string_view bytes, Message* out, size_t max_bytes) {
  assert(max_bytes <= static_cast<size_t>(INT_MAX));
  if (bytes.size() > max_bytes) {
    return Status::InvalidArgument(ShortName(*out) + ": " + std::to_string(bytes.size()) +
                                   " bytes exceeds the limit of " + std::to_string(max_bytes));
  }
  if (!out->ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return Status::InvalidArgument(ShortName(*out) + ": not a valid protobuf (" +
                                   std::to_string(bytes.size()) + " bytes)");
  }
  return Validate(*out);
}

#define MIMIC_CODEC_INSTANTIATE(T)                                           \
  template Status Encode<T>(const T& message, std::string* out, size_t max); \
  template Status DecodeInto<T>(std::string_view bytes, T * out, size_t max);
MIMIC_CODEC_INSTANTIATE(ActorToLearner)
MIMIC_CODEC_INSTANTIATE(LearnerToActor)
MIMIC_CODEC_INSTANTIATE(WeightSnapshot)
MIMIC_CODEC_INSTANTIATE(EvalReport)
MIMIC_CODEC_INSTANTIATE(TransitionBatch)
MIMIC_CODEC_INSTANTIATE(DatasetRecord)
MIMIC_CODEC_INSTANTIATE(Checkpoint)
MIMIC_CODEC_INSTANTIATE(ActorIdState)
#undef MIMIC_CODEC_INSTANTIATE

const char* BodyName(const ActorToLearner& m) {
  switch (m.body_case()) {
    case ActorToLearner::kHello:
      return "hello";
    case ActorToLearner::kBatch:
      return "batch";
    case ActorToLearner::kHeartbeat:
      return "heartbeat";
    case ActorToLearner::kBye:
      return "bye";
    case ActorToLearner::BODY_NOT_SET:
      break;
  }
  return "none";
}

const char* BodyName(const LearnerToActor& m) {
  return m.body_case() == LearnerToActor::kAck ? "ack" : "none";
}

}  // namespace mimic::proto
