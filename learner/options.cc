#include "learner/options.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "common/features/profile_proto.h"
#include "common/transport/curve.h"
#include "learner/capacity.h"

namespace mimic::learner {

features::FeatureSpec LearnerOptions::Features() const {
  return env::FeatureSpecOf(task, profile);
}

proto::FeatureProfile LearnerOptions::ProtoProfile() const {
  return features::ToProto(profile);
}

net::NetworkSpec LearnerOptions::Network() const {
  const features::FeatureSpec f = Features();
  net::NetworkSpec spec = net::NetworkSpec::Unified(f.Size(), hidden);
  spec.kind = network;
  spec.feature_profile = ProtoProfile();
  spec.num_teammates = f.num_teammates;
  spec.num_opponents = f.num_opponents;
  spec.kick_direction_bins = kick_direction_bins;
  spec.kick_power_bins = kick_power_bins;
  spec.kick_direction_frame = kick_direction_frame;
  return spec;
}

DaggerSchedule LearnerOptions::Dagger() const {
  DaggerSchedule d;
  d.rounds = dagger_rounds;
  d.first_tuples = min_samples;
  d.round_tuples = round_tuples;
  d.bc_epochs = epochs;
  d.round_epochs = round_epochs;
  return d;
}

Status LearnerOptions::ApplyStopConditions(bool epochs_given, bool min_samples_given) {
  if (stop_after_epochs < 0) return Status::InvalidArgument("--stop-after-epochs must be >= 0");
  if ((stop_after_epochs > 0 || stop_after_tuples > 0) && dagger_rounds > 0) {
    return Status::InvalidArgument(
        "--stop-after-epochs and --stop-after-tuples do not combine with --dagger-rounds (a "
        "DAgger run collects and stops by its rounds: --round-tuples, --exit-when-done)");
  }
  if (stop_after_epochs > 0) {
    if (epochs_given && epochs != stop_after_epochs) {
      return Status::InvalidArgument("--stop-after-epochs " + std::to_string(stop_after_epochs) +
                                     " and --epochs " + std::to_string(epochs) +
                                     " disagree; give one of them");
    }
    epochs = stop_after_epochs;
    exit_when_done = true;
  }
  if (stop_after_tuples > 0) {
    if (!min_samples_given) min_samples = stop_after_tuples;
    if (min_samples > stop_after_tuples) {
      return Status::InvalidArgument(
          "--min-samples " + std::to_string(min_samples) + " is above --stop-after-tuples " +
          std::to_string(stop_after_tuples) + ": training would never start");
    }
    // Without a last epoch there is nothing to exit after: the learner trains on until stopped.
    if (epochs > 0) exit_when_done = true;
  }
  return Status::Ok();
}

Status LearnerOptions::Validate() const {
  if (dir.empty()) return Status::InvalidArgument("--dir is required");
  if (ingest_endpoint.empty()) return Status::InvalidArgument("--ingest must not be empty");
  if (publish_endpoint.empty()) return Status::InvalidArgument("--publish must not be empty");
  if (curve_secret_key.empty() && !(curve_actor_keys.empty() && curve_evaluator_keys.empty())) {
    return Status::InvalidArgument("--curve-actors and --curve-evaluators need --curve-key");
  }
  if (!curve_secret_key.empty()) {
    MIMIC_RETURN_IF_ERROR(
        transport::ValidateCurveKey(curve_secret_key, "--curve-key's secret key"));
    for (const auto* keys : {&curve_actor_keys, &curve_evaluator_keys}) {
      for (const std::string& key : *keys) {
        MIMIC_RETURN_IF_ERROR(transport::ValidateCurveKey(key, "an allowed client key"));
      }
    }
  }
  if (epochs < 0) return Status::InvalidArgument("--epochs must be >= 0");
  if (lr_step_epochs < 0) return Status::InvalidArgument("--lr-step-epochs must be >= 0");
  if (!(lr_gamma > 0 && lr_gamma <= 1))
    return Status::InvalidArgument("--lr-gamma must be in (0, 1]");
  if (batch < 1) return Status::InvalidArgument("--batch must be >= 1");
  if (threads < 1) return Status::InvalidArgument("--threads must be >= 1");
  if (!(holdout >= 0 && holdout < 1)) return Status::InvalidArgument("--holdout must be in [0, 1)");
  if (snapshot_every < 1) return Status::InvalidArgument("--snapshot-every must be >= 1");
  if (!(average_decay >= 0 && average_decay < 1)) {
    return Status::InvalidArgument("--average-decay must be in [0, 1)");
  }
  if (average_every < 1) return Status::InvalidArgument("--average-every must be >= 1");
  if (dagger_rounds < 0 || dagger_rounds > 1000) {
    return Status::InvalidArgument("--dagger-rounds must be in [0, 1000]");
  }
  if (dagger_rounds > 0) {
    if (epochs < 1) return Status::InvalidArgument("--dagger-rounds needs --epochs >= 1");
    if (round_epochs < 1) return Status::InvalidArgument("--round-epochs must be >= 1");
    if (round_tuples < 1) return Status::InvalidArgument("--round-tuples must be >= 1");
    if (min_samples < 1) return Status::InvalidArgument("--dagger-rounds needs --min-samples >= 1");
  }
  if (improve.on) {
    const ImproveOptions& im = improve;
    if (im.from.empty() == !im.from_scratch) {
      return Status::InvalidArgument(
          "--improve needs one of --improve-from (the mimic to start from) and "
          "--improve-from-scratch");
    }
    if (dagger_rounds > 0 || stop_after_tuples > 0 || stop_after_epochs > 0) {
      return Status::InvalidArgument(
          "--improve runs alone: not with --dagger-rounds, --stop-after-tuples or "
          "--stop-after-epochs (its stop is --improve-updates)");
    }
    if (im.replay_capacity < 1) return Status::InvalidArgument("--replay must be >= 1");
    if (!(im.samples_per_insert > 0)) {
      return Status::InvalidArgument("--samples-per-insert must be > 0");
    }
    if (im.pretrain_updates < 0 || im.updates < 0 || im.lockstep_updates < 0) {
      return Status::InvalidArgument(
          "--pretrain-updates, --improve-updates and --improve-lockstep must be >= 0");
    }
    if (im.publish_every < 1) return Status::InvalidArgument("--publish-every must be >= 1");
    if (!(im.beta1 >= 0 && im.beta1 < 1) || !(im.clip_norm >= 0) || !(im.target_noise >= 0) ||
        !(im.target_noise_clip >= 0) || im.actor_every < 1) {
      return Status::InvalidArgument(
          "--beta1 must be in [0, 1), --clip-norm, --target-noise and --target-noise-clip >= 0, "
          "--actor-every >= 1");
    }
    if (!(im.gamma >= 0 && im.gamma <= 1) || !(im.tau > 0 && im.tau <= 1) ||
        !(im.mc_mix >= 0 && im.mc_mix <= 1)) {
      return Status::InvalidArgument(
          "--gamma must be in [0, 1], --tau in (0, 1], --mc-mix in [0, 1]");
    }
    if (!(im.actor_lr >= 0) || !(im.critic_lr > 0) || !(im.bc_weight >= 0) || !(im.q_weight >= 0)) {
      return Status::InvalidArgument(
          "--actor-lr and --bc-weight and --q-weight must be >= 0, --critic-lr > 0");
    }
    if (!(im.sil_weight >= 0) || !(im.sil_clip > 0)) {
      return Status::InvalidArgument("--sil-weight must be >= 0 and --sil-clip > 0");
    }
    if (!(im.bin_q_weight >= 0) || !(im.bin_q_margin >= 0) || im.bin_q_top_k < 0) {
      return Status::InvalidArgument(
          "--bin-q-weight, --bin-q-margin and --bin-q-top-k must be >= 0");
    }
    for (int h : im.critic_hidden) {
      if (h < 1 || h > 4096) return Status::InvalidArgument("--critic-hidden sizes in [1, 4096]");
    }
  }
  if (!(final_wait_s >= 0 && final_wait_s <= 86400)) {
    return Status::InvalidArgument("--final-wait must be in [0, 86400] seconds");
  }
  if (!(checkpoint_every_s >= 0)) return Status::InvalidArgument("--checkpoint-every must be >= 0");
  if (capacity > std::numeric_limits<uint32_t>::max()) {
    return Status::InvalidArgument(
        "--capacity must be at most 4294967295 (the trainer indexes "
        "samples with 32 bits)");
  }
  if (!(session_timeout_s > 0 && session_timeout_s <= 86400)) {
    return Status::InvalidArgument("--session-timeout must be in (0, 86400] seconds");
  }
  if (max_sessions < 1) return Status::InvalidArgument("--max-sessions must be >= 1");
  if (sequence_window < 1) return Status::InvalidArgument("--sequence-window must be >= 1");
  if (max_group_batches < 1) return Status::InvalidArgument("max_group_batches must be >= 1");
  if (!net::ValidKickDirectionBins(kick_direction_bins)) {
    return Status::InvalidArgument("--kick-direction-bins must be 0 (regressed) or in [2, " +
                                   std::to_string(net::kMaxKickDirectionBins) + "]");
  }
  if (!net::ValidKickPowerBins(kick_power_bins)) {
    return Status::InvalidArgument("--kick-power-bins must be 0 (regressed) or in [2, " +
                                   std::to_string(net::kMaxKickPowerBins) + "]");
  }
  if (kick_power_bins > 0 && network == net::NetworkKind::kSeparated) {
    return Status::InvalidArgument(
        "--kick-power-bins needs --network unified or kick-tower, not separated");
  }
  if (Status st = Features().Validate(); !st.ok()) return st;
  if (Status st = net::ValidateSpec(Network()); !st.ok()) {
    return Status::InvalidArgument("network: " + st.message());
  }
  return Status::Ok();
}

Result<size_t> LearnerOptions::DatasetCapacity(std::string* source) const {
  std::string from = "--capacity";
  uint64_t tuples = capacity;
  if (tuples == 0) {
    uint64_t budget = memory_budget;
    from = "--memory-budget";
    if (budget == 0) {
      std::string which;
      auto memory = UsableMemoryBytes(&which);
      if (!memory.ok()) {
        return Status::FailedPrecondition("cannot size the dataset from the machine's memory (" +
                                          memory.status().message() +
                                          "): give --capacity or --memory-budget");
      }
      budget =
          static_cast<uint64_t>(std::floor(static_cast<double>(*memory) * kDefaultMemoryShare));
      from = which + "/2";
    }
    tuples = CapacityFor(budget, Features().Size());
  }
  if (source != nullptr) *source = from;
  return static_cast<size_t>(tuples);
}

const char* EpochOrderName(net::EpochOrder order) {
  return order == net::EpochOrder::kFile ? "file" : "shuffled";
}

const char* HoldoutSplitName(net::HoldoutSplit split) {
  return split == net::HoldoutSplit::kTail ? "tail" : "blocks";
}

Result<net::EpochOrder> ParseEpochOrder(std::string_view name) {
  for (net::EpochOrder order : {net::EpochOrder::kShuffled, net::EpochOrder::kFile}) {
    if (name == EpochOrderName(order)) return order;
  }
  return Status::InvalidArgument("epoch order '" + std::string(name) + "' is not shuffled or file");
}

Result<net::HoldoutSplit> ParseHoldoutSplit(std::string_view name) {
  for (net::HoldoutSplit split : {net::HoldoutSplit::kBlocks, net::HoldoutSplit::kTail}) {
    if (name == HoldoutSplitName(split)) return split;
  }
  return Status::InvalidArgument("held-out split '" + std::string(name) +
                                 "' is not blocks or tail");
}

Result<std::vector<int>> ParseHiddenSizes(std::string_view text) {
  std::vector<int> sizes;
  while (!text.empty()) {
    const size_t comma = text.find(',');
    const std::string_view item = text.substr(0, comma);
    int value = 0;
    auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
    if (ec != std::errc() || end != item.data() + item.size() || value < 1) {
      return Status::InvalidArgument("hidden sizes: '" + std::string(item) +
                                     "' is not a positive integer");
    }
    sizes.push_back(value);
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return sizes;
}

Result<std::array<float, net::kNumParams>> ParseParamLossWeights(std::string_view text) {
  std::array<float, net::kNumParams> weights{};
  const std::string all(text);
  for (int slot = 0; slot < net::kNumParams; ++slot) {
    const size_t comma = text.find(',');
    if ((comma == std::string_view::npos) != (slot == net::kNumParams - 1)) {
      return Status::InvalidArgument("--param-loss-weights: '" + all + "' is not 6 weights");
    }
    const std::string_view item = text.substr(0, comma);
    float value = 0.0f;
    auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
    if (ec != std::errc() || end != item.data() + item.size() || !(value >= 0.0f) ||
        value > net::kMaxParamLossWeight) {
      return Status::InvalidArgument("--param-loss-weights: '" + std::string(item) +
                                     "' is not a weight in [0, 1e6]");
    }
    weights[slot] = value;
    if (comma != std::string_view::npos) text.remove_prefix(comma + 1);
  }
  return weights;
}

namespace {
constexpr const char* kParamSlotNames[net::kNumParams] = {"dash_power",     "dash_direction",
                                                          "turn_direction", "tackle_direction",
                                                          "kick_power",     "kick_direction"};
}  // namespace

Result<std::array<bool, net::kNumParams>> ParseQParams(std::string_view text) {
  std::array<bool, net::kNumParams> slots{};
  if (text == "all") {
    slots.fill(true);
    return slots;
  }
  const std::string all(text);
  for (;;) {
    const size_t comma = text.find(',');
    const std::string_view item = text.substr(0, comma);
    const auto* found = std::find(std::begin(kParamSlotNames), std::end(kParamSlotNames), item);
    if (found == std::end(kParamSlotNames)) {
      return Status::InvalidArgument("--q-params: '" + std::string(item) + "' in '" + all +
                                     "' is not a parameter slot (dash_power, dash_direction, "
                                     "turn_direction, tackle_direction, kick_power, "
                                     "kick_direction) or all");
    }
    slots[static_cast<size_t>(found - std::begin(kParamSlotNames))] = true;
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return slots;
}

std::string QParamsName(const std::array<bool, net::kNumParams>& slots) {
  if (std::all_of(slots.begin(), slots.end(), [](bool b) { return b; })) return "all";
  std::string names;
  for (int k = 0; k < net::kNumParams; ++k) {
    if (!slots[k]) continue;
    if (!names.empty()) names += ",";
    names += kParamSlotNames[k];
  }
  return names.empty() ? "none" : names;
}

const char* DirectionsName(bool circular) {
  return circular ? "circular" : "raw";
}

Result<bool> ParseDirections(std::string_view name) {
  for (bool circular : {true, false}) {
    if (name == DirectionsName(circular)) return circular;
  }
  return Status::InvalidArgument("--directions '" + std::string(name) + "' is not circular or raw");
}

}  // namespace mimic::learner
