#include "common/policies/mimic_policy.h"

#include "common/features/profile_proto.h"
#include "common/net/int8_inference.h"
#include "common/net/snapshot.h"
#include "common/net/spec.h"
#include "proto/mimic.pb.h"

namespace mimic::policies {
namespace {

Status WithPath(const std::string& path, const Status& st) {
  const std::string m = path + ": " + st.message();
  switch (st.code()) {
    case Status::Code::kCorruption: return Status::Corruption(m);
    case Status::Code::kNotFound: return Status::NotFound(m);
    case Status::Code::kIoError: return Status::IoError(m);
    default: return Status::InvalidArgument(m);
  }
}

// "0 teammates and 1 opponent".
std::string Players(int teammates, int opponents) {
  return std::to_string(teammates) + (teammates == 1 ? " teammate and " : " teammates and ") +
         std::to_string(opponents) + (opponents == 1 ? " opponent" : " opponents");
}

}  // namespace

Result<features::FeatureSpec> FeatureSpecOf(const net::NetworkSpec& spec) {
  features::FeatureSpec f;
  Result<features::FeatureProfile> profile = features::ProfileFromProto(spec.feature_profile);
  if (!profile.ok()) return Status::InvalidArgument("snapshot: " + profile.status().message());
  f.profile = *profile;
  f.num_teammates = spec.num_teammates;
  f.num_opponents = spec.num_opponents;
  if (Status st = f.Validate(); !st.ok()) {
    return Status::InvalidArgument("snapshot: features: " + st.message());
  }
  if (f.Size() != spec.input_size) {
    return Status::InvalidArgument(
        "snapshot: the network takes " + std::to_string(spec.input_size) + " inputs but the " +
        std::string(features::FeatureProfileName(f.profile)) + " profile with " +
        std::to_string(f.num_teammates) + " teammates and " + std::to_string(f.num_opponents) +
        " opponents gives " + std::to_string(f.Size()) + " features");
  }
  return f;
}

MimicPrecision FastestMimicPrecision() {
  return std::string_view(net::Int8InferenceNet::Kernel()) == "scalar" ? MimicPrecision::kBf16
                                                                       : MimicPrecision::kInt8;
}

std::optional<MimicPrecision> MimicPrecisionFromName(std::string_view name) {
  if (name == "auto") return FastestMimicPrecision();
  if (name == "exact") return MimicPrecision::kExact;
  if (name == "bf16") return MimicPrecision::kBf16;
  if (name == "int8") return MimicPrecision::kInt8;
  return std::nullopt;
}

std::string_view MimicPrecisionName(MimicPrecision precision) {
  switch (precision) {
    case MimicPrecision::kBf16:
      return "bf16";
    case MimicPrecision::kInt8:
      return "int8";
    default:
      return "exact";
  }
}

MimicPolicy::MimicPolicy(const features::FeatureSpec& spec, net::InferenceNet net,
                         MimicPrecision precision)
    : extractor_(spec),
      net_(std::move(net)),
      precision_(precision),
      features_(static_cast<size_t>(extractor_.size()), 0.0f) {
  if (precision != MimicPrecision::kExact) {
    fast_.emplace(net_.network(), /*int8_hidden=*/precision == MimicPrecision::kInt8);
  }
}

world::Action MimicPolicy::Act(const world::WorldState& state) {
  extractor_.Extract(state, features_.data());
  decision_ = fast_ ? fast_->Act(features_.data()) : net_.Act(features_.data());
  const net::Decision& d = decision_;
  world::Action a;
  a.type = d.action;
  // Only the chosen action's slots are carried (world::Action's convention: the others are 0).
  for (int s = 0; s < world::kNumParams; ++s) {
    a.params[s] = world::ParamBelongsTo(d.action, s) ? static_cast<double>(d.params[s]) : 0.0;
  }
  return a;
}

Result<std::unique_ptr<MimicPolicy>> MakeMimicPolicy(const proto::WeightSnapshot& snapshot,
                                                     MimicPrecision precision,
                                                     std::optional<Field> field) {
  if (!snapshot.has_architecture()) return Status::InvalidArgument("snapshot: no architecture");
  // The architecture alone decides the features, before any tensor is read.
  Result<net::NetworkSpec> spec = net::SpecFromArchitecture(snapshot.architecture());
  if (!spec.ok()) return Status::InvalidArgument("snapshot: " + spec.status().message());
  Result<features::FeatureSpec> fspec = FeatureSpecOf(*spec);
  if (!fspec.ok()) return fspec.status();
  if (field &&
      (fspec->num_teammates != field->teammates || fspec->num_opponents != field->opponents)) {
    return Status::InvalidArgument("snapshot: trained for " +
                                   Players(fspec->num_teammates, fspec->num_opponents) + " (" +
                                   std::to_string(fspec->Size()) + " features); this task has " +
                                   Players(field->teammates, field->opponents));
  }
  Result<net::InferenceNet> inference =
      net::InferenceNet::FromSnapshot(snapshot, fspec->Size(), /*max_batch=*/1);
  if (!inference.ok()) return inference.status();
  return std::make_unique<MimicPolicy>(*fspec, std::move(*inference), precision);
}

Result<std::unique_ptr<world::Policy>> LoadMimicPolicy(const std::string& path,
                                                       storage::FileSystem* fs,
                                                       MimicPrecision precision,
                                                       std::optional<Field> field) {
  Result<std::string> bytes = storage::ReadFileToString(fs, path);
  if (bytes.status().code() == Status::Code::kNotFound) {
    return Status::NotFound(path + ": no such snapshot file");
  }
  if (!bytes.ok()) return bytes.status();
  Result<proto::WeightSnapshot> snapshot = net::ParseSnapshot(*bytes);
  if (!snapshot.ok()) return WithPath(path, snapshot.status());
  Result<std::unique_ptr<MimicPolicy>> policy = MakeMimicPolicy(*snapshot, precision, field);
  if (!policy.ok()) return WithPath(path, policy.status());
  return std::unique_ptr<world::Policy>(std::move(*policy));
}

}  // namespace mimic::policies
