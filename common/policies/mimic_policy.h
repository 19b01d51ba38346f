// The mimic policy: a trained network (a WeightSnapshot) playing greedily. Each Act extracts the
// HFO low-level features its snapshot's Architecture names (profile, teammates, opponents), runs
// one forward pass and plays the action with the largest logit, its parameters clamped to their
// legal ranges (net::InferenceNet). Act allocates nothing.
//
// Entry points:
//   MakeMimicPolicy(snapshot)  an in-memory proto::WeightSnapshot, e.g. one received over ZeroMQ
//                              by the evaluator daemon or a DAgger actor
//   LoadMimicPolicy(path)      a file holding one serialized WeightSnapshot, e.g. the learner's
//                              snapshots/latest.pb (what `--policy mimic:PATH` loads, and
//                              `mimic-bf16:PATH` with MimicPrecision::kBf16, `mimic-int8:PATH`
//                              with kInt8)
// Both validate everything first: a missing, truncated or corrupt snapshot, or one whose network
// does not take the number of features its architecture's profile gives, comes back as a Status.
//
// Precision: kExact plays InferenceNet (the trained float32 network, bit for bit what Forward
// computes); kBf16 plays net::Bf16InferenceNet (weights rounded to bfloat16: half the bytes per
// call, 2-2.5 times faster for the paper's unified network and 7-11 times for the separated one
// on a core with 1 MB of L2, docs/BENCHMARKS.md; for actors that act every cycle); kInt8 plays
// net::Int8InferenceNet (hidden layers with 8-bit weights, the output layer bfloat16: a quarter
// of the bytes; the fastest with AVX-512 VNNI). Both fast paths are a net::SingleStateNet.
//
// Thread safety: one instance per thread (Act uses the instance's scratch).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/status.h"
#include "common/features/feature_extractor.h"
#include "common/net/inference.h"
#include "common/net/single_state.h"
#include "common/storage/file_system.h"
#include "common/world/policy.h"

namespace mimic::proto {
class WeightSnapshot;
}

namespace mimic::policies {

// The features a network's spec says it was trained on. An unspecified profile is the paper's
// (the proto's documented default). InvalidArgument for an unknown profile, teammate or opponent
// counts out of range, or an input size that differs from the profile's feature count.
Result<features::FeatureSpec> FeatureSpecOf(const net::NetworkSpec& spec);

enum class MimicPrecision { kExact, kBf16, kInt8 };

// The fastest precision on this CPU: kInt8 where its kernel is vectorised (AVX-512 VNNI), kBf16
// elsewhere (the portable int8 kernel is slower than the exact path).
MimicPrecision FastestMimicPrecision();

// "exact", "bf16", "int8" or "auto" (FastestMimicPrecision); nullopt for anything else.
std::optional<MimicPrecision> MimicPrecisionFromName(std::string_view name);
std::string_view MimicPrecisionName(MimicPrecision precision);

class MimicPolicy final : public world::Policy {
 public:
  // REQUIRES: net.input_size() == features::FeatureExtractor(spec).size() (MakeMimicPolicy
  // checks it for a snapshot from outside).
  MimicPolicy(const features::FeatureSpec& spec, net::InferenceNet net,
              MimicPrecision precision = MimicPrecision::kExact);

  world::Action Act(const world::WorldState& state) override;
  std::string_view name() const override { return "mimic"; }

  const features::FeatureSpec& feature_spec() const { return extractor_.spec(); }
  // Version, samples seen and epoch of the snapshot being played.
  const net::SnapshotInfo& info() const { return net_.info(); }
  // The last Act's decision, every parameter slot (the other actions' parameters too).
  const net::Decision& last_decision() const { return decision_; }
  // The features of the last Act (for logs and tests).
  const std::vector<float>& last_features() const { return features_; }
  MimicPrecision precision() const { return precision_; }

 private:
  features::FeatureExtractor extractor_;
  net::InferenceNet net_;
  MimicPrecision precision_;
  net::Decision decision_;
  std::optional<net::SingleStateNet> fast_;  // with kBf16 or kInt8
  std::vector<float> features_;
};

// The players a task puts on the field beside the agent, which decide its features: a snapshot
// trained on one field plays another blind (the empty goal's mimic against the keeper sees no
// keeper), so a caller that knows its task asks for its field.
struct Field {
  int teammates = 0;
  int opponents = 0;
};
inline Field FieldOf(const features::FeatureSpec& spec) {
  return Field{spec.num_teammates, spec.num_opponents};
}

// The mimic policy of an in-memory snapshot. Errors: InvalidArgument / Corruption from
// net::ReadSnapshot, InvalidArgument when the architecture's feature profile does not fit, or
// when `field` is given and the snapshot was trained for another one (naming both).
Result<std::unique_ptr<MimicPolicy>> MakeMimicPolicy(
    const proto::WeightSnapshot& snapshot, MimicPrecision precision = MimicPrecision::kExact,
    std::optional<Field> field = std::nullopt);

// The mimic policy of a snapshot file. Errors name the path: NotFound / IoError when it cannot be
// read, Corruption when the bytes are not a WeightSnapshot, then as MakeMimicPolicy.
Result<std::unique_ptr<world::Policy>> LoadMimicPolicy(
    const std::string& path, storage::FileSystem* fs = storage::FileSystem::Default(),
    MimicPrecision precision = MimicPrecision::kExact, std::optional<Field> field = std::nullopt);

}  // namespace mimic::policies
