#include "common/net/spec.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <string>

#include "common/features/feature_index.h"
#include "proto/mimic.pb.h"

namespace mimic::net {
namespace {

constexpr size_t kAlignFloats = 16;  // 64 bytes

size_t AlignUp(size_t n) {
  return (n + kAlignFloats - 1) / kAlignFloats * kAlignFloats;
}

// Parameter count of one tower, in size_t so a hostile spec cannot overflow it.
size_t TowerParameters(int input_size, const std::vector<int>& hidden, int outputs) {
  size_t total = 0;
  size_t in = static_cast<size_t>(input_size);
  for (int h : hidden) {
    total += in * static_cast<size_t>(h) + static_cast<size_t>(h);
    in = static_cast<size_t>(h);
  }
  return total + in * static_cast<size_t>(outputs) + static_cast<size_t>(outputs);
}

}  // namespace

NetworkSpec NetworkSpec::Unified(int input_size, std::vector<int> hidden_sizes) {
  NetworkSpec s;
  s.kind = NetworkKind::kUnified;
  s.input_size = input_size;
  s.hidden_sizes = std::move(hidden_sizes);
  return s;
}

NetworkSpec NetworkSpec::Separated(int input_size, std::vector<int> hidden_sizes) {
  NetworkSpec s = Unified(input_size, std::move(hidden_sizes));
  s.kind = NetworkKind::kSeparated;
  return s;
}

const char* NetworkKindName(NetworkKind kind) {
  switch (kind) {
    case NetworkKind::kUnified:
      return "unified";
    case NetworkKind::kSeparated:
      return "separated";
    case NetworkKind::kKickTower:
      return "kick-tower";
  }
  return "unknown";
}

Result<NetworkKind> ParseNetworkKind(std::string_view name) {
  for (NetworkKind k : kNetworkKinds) {
    if (name == NetworkKindName(k)) return k;
  }
  return Status::InvalidArgument("network '" + std::string(name) +
                                 "' is not unified, separated or kick-tower");
}

const char* KickDirectionFrameName(KickDirectionFrame frame) {
  switch (frame) {
    case KickDirectionFrame::kBody:
      return "body";
    case KickDirectionFrame::kGoal:
      return "goal";
  }
  return "unknown";
}

Result<KickDirectionFrame> ParseKickDirectionFrame(std::string_view name) {
  for (KickDirectionFrame f : kKickDirectionFrames) {
    if (name == KickDirectionFrameName(f)) return f;
  }
  return Status::InvalidArgument("kick direction frame '" + std::string(name) +
                                 "' is not body or goal");
}

Status ValidateSpec(const NetworkSpec& spec) {
  if (std::find(std::begin(kNetworkKinds), std::end(kNetworkKinds), spec.kind) ==
      std::end(kNetworkKinds)) {
    return Status::InvalidArgument("network kind must be unified, separated or kick-tower");
  }
  if (spec.input_size < 1 || spec.input_size > kMaxInputSize) {
    return Status::InvalidArgument("input size " + std::to_string(spec.input_size) +
                                   " outside [1, " + std::to_string(kMaxInputSize) + "]");
  }
  if (spec.hidden_sizes.size() > static_cast<size_t>(kMaxHiddenLayers)) {
    return Status::InvalidArgument(std::to_string(spec.hidden_sizes.size()) +
                                   " hidden layers, at most " + std::to_string(kMaxHiddenLayers));
  }
  for (int h : spec.hidden_sizes) {
    if (h < 1 || h > kMaxLayerWidth) {
      return Status::InvalidArgument("hidden layer width " + std::to_string(h) + " outside [1, " +
                                     std::to_string(kMaxLayerWidth) + "]");
    }
  }
  if (!ValidKickDirectionBins(spec.kick_direction_bins)) {
    return Status::InvalidArgument(
        "kick direction bins " + std::to_string(spec.kick_direction_bins) +
        " must be 0 (regressed) or in [2, " + std::to_string(kMaxKickDirectionBins) + "]");
  }
  if (!ValidKickPowerBins(spec.kick_power_bins)) {
    return Status::InvalidArgument("kick power bins " + std::to_string(spec.kick_power_bins) +
                                   " must be 0 (regressed) or in [2, " +
                                   std::to_string(kMaxKickPowerBins) + "]");
  }
  // The separated network's kick power tower lands at output 8, so bins after output 9 would not
  // be its stacked heads' neighbours.
  if (spec.kick_power_bins > 0 && spec.kind == NetworkKind::kSeparated) {
    return Status::InvalidArgument(
        "kick power bins need the unified or kick-tower network, not separated");
  }
  if (std::find(std::begin(kKickDirectionFrames), std::end(kKickDirectionFrames),
                spec.kick_direction_frame) == std::end(kKickDirectionFrames)) {
    return Status::InvalidArgument("kick direction frame must be body or goal");
  }
  // The goal frame reads the goal centre's sine and cosine from the input.
  if (spec.kick_direction_frame == KickDirectionFrame::kGoal &&
      spec.input_size <= features::kGoalCenterCos) {
    return Status::InvalidArgument("the goal frame reads feature " +
                                   std::to_string(features::kGoalCenterCos) + ", past input size " +
                                   std::to_string(spec.input_size));
  }
  if (!std::isfinite(spec.leaky_slope) || spec.leaky_slope < 0.0f || spec.leaky_slope > 1.0f) {
    return Status::InvalidArgument("leaky slope must be in [0, 1]");
  }
  size_t total = 0;
  for (const MlpSpec& tower : TowersOf(spec)) {
    int outputs = 0;
    for (int h : tower.head_sizes) outputs += h;
    total += TowerParameters(tower.input_size, tower.hidden_sizes, outputs);
  }
  if (total > kMaxParameters) {
    return Status::InvalidArgument("network has " + std::to_string(total) +
                                   " parameters, at most " + std::to_string(kMaxParameters));
  }
  return Status::Ok();
}

Result<NetworkSpec> SpecFromArchitecture(const proto::Architecture& arch) {
  NetworkSpec spec;
  switch (arch.kind()) {
    case proto::NETWORK_UNIFIED:
      spec.kind = NetworkKind::kUnified;
      break;
    case proto::NETWORK_SEPARATED:
      spec.kind = NetworkKind::kSeparated;
      break;
    case proto::NETWORK_KICK_TOWER:
      spec.kind = NetworkKind::kKickTower;
      break;
    default:
      return Status::InvalidArgument("architecture: unknown network kind " +
                                     std::to_string(static_cast<int>(arch.kind())));
  }
  if (arch.input_size() > static_cast<uint32_t>(kMaxInputSize)) {
    return Status::InvalidArgument("architecture: input size " + std::to_string(arch.input_size()) +
                                   " too large");
  }
  spec.input_size = static_cast<int>(arch.input_size());
  if (arch.hidden_sizes_size() > kMaxHiddenLayers) {
    return Status::InvalidArgument("architecture: too many hidden layers");
  }
  spec.hidden_sizes.clear();
  for (uint32_t h : arch.hidden_sizes()) {
    if (h > static_cast<uint32_t>(kMaxLayerWidth)) {
      return Status::InvalidArgument("architecture: hidden width " + std::to_string(h) +
                                     " too large");
    }
    spec.hidden_sizes.push_back(static_cast<int>(h));
  }
  spec.leaky_slope = arch.leaky_slope();
  spec.feature_profile = static_cast<int>(arch.profile());
  spec.num_teammates = static_cast<int>(arch.num_teammates());
  spec.num_opponents = static_cast<int>(arch.num_opponents());
  if (arch.kick_direction_bins() > static_cast<uint32_t>(kMaxKickDirectionBins)) {
    return Status::InvalidArgument("architecture: " + std::to_string(arch.kick_direction_bins()) +
                                   " kick direction bins, at most " +
                                   std::to_string(kMaxKickDirectionBins));
  }
  spec.kick_direction_bins = static_cast<int>(arch.kick_direction_bins());
  if (arch.kick_power_bins() > static_cast<uint32_t>(kMaxKickPowerBins)) {
    return Status::InvalidArgument("architecture: " + std::to_string(arch.kick_power_bins()) +
                                   " kick power bins, at most " +
                                   std::to_string(kMaxKickPowerBins));
  }
  spec.kick_power_bins = static_cast<int>(arch.kick_power_bins());
  switch (arch.kick_direction_frame()) {
    case proto::KICK_FRAME_BODY:
      spec.kick_direction_frame = KickDirectionFrame::kBody;
      break;
    case proto::KICK_FRAME_GOAL:
      spec.kick_direction_frame = KickDirectionFrame::kGoal;
      break;
    default:
      return Status::InvalidArgument("architecture: unknown kick direction frame " +
                                     std::to_string(static_cast<int>(arch.kick_direction_frame())));
  }
  Status st = ValidateSpec(spec);
  if (!st.ok()) return Status::InvalidArgument("architecture: " + st.message());
  return spec;
}

void SpecToArchitecture(const NetworkSpec& spec, proto::Architecture* arch) {
  arch->Clear();
  arch->set_kind(static_cast<proto::NetworkKind>(spec.kind));  // numbered alike
  arch->set_input_size(static_cast<uint32_t>(spec.input_size));
  for (int h : spec.hidden_sizes) arch->add_hidden_sizes(static_cast<uint32_t>(h));
  arch->set_leaky_slope(spec.leaky_slope);
  arch->set_profile(static_cast<proto::FeatureProfile>(spec.feature_profile));
  arch->set_num_teammates(static_cast<uint32_t>(spec.num_teammates));
  arch->set_num_opponents(static_cast<uint32_t>(spec.num_opponents));
  arch->set_kick_direction_bins(static_cast<uint32_t>(spec.kick_direction_bins));
  arch->set_kick_power_bins(static_cast<uint32_t>(spec.kick_power_bins));
  arch->set_kick_direction_frame(
      static_cast<proto::KickDirectionFrame>(spec.kick_direction_frame));  // numbered alike
}

namespace {

// A tower over the network input with the spec's hidden sizes and slope; the heads are the
// caller's.
MlpSpec TowerOf(const NetworkSpec& spec, std::string name, int output_offset) {
  MlpSpec t;
  t.name = std::move(name);
  t.input_size = spec.input_size;
  t.hidden_sizes = spec.hidden_sizes;
  t.output_offset = output_offset;
  t.leaky_slope = spec.leaky_slope;
  return t;
}

// A head of `bins` logits and `bins` residuals after the tower's others, when bins > 0. The kick
// direction's tower (or trunk) carries the direction bins, landing right after output 9, and then
// the power bins (OutputLayout).
void AddBins(int bins, std::string head_name, MlpSpec* t) {
  if (bins == 0) return;
  t->head_sizes.push_back(2 * bins);
  t->head_names.push_back(std::move(head_name));
}

}  // namespace

std::vector<MlpSpec> TowersOf(const NetworkSpec& spec) {
  std::vector<MlpSpec> towers;
  const std::string depth = std::to_string(spec.hidden_sizes.size());
  switch (spec.kind) {
    case NetworkKind::kUnified: {
      MlpSpec trunk = TowerOf(spec, "trunk", 0);
      trunk.head_sizes = {kNumActions, kNumParams};
      trunk.head_names = {"action", "param"};
      AddBins(spec.kick_direction_bins, "kick_bins", &trunk);
      AddBins(spec.kick_power_bins, "kick_power_bins", &trunk);
      towers.push_back(std::move(trunk));
      break;
    }
    case NetworkKind::kKickTower: {
      MlpSpec trunk = TowerOf(spec, "trunk", 0);
      trunk.head_sizes = {kNumActions, kNumParams - 1};  // all but the kick direction
      trunk.head_names = {"action", "param"};
      towers.push_back(std::move(trunk));
      MlpSpec kick = TowerOf(spec, "kick_tower", kNumActions + world::kKickDirection);
      kick.head_sizes = {1};
      kick.head_names = {"kick_tower." + depth};
      AddBins(spec.kick_direction_bins, "kick_tower.bins", &kick);
      AddBins(spec.kick_power_bins, "kick_tower.power_bins", &kick);
      towers.push_back(std::move(kick));
      break;
    }
    case NetworkKind::kSeparated:
      for (int i = 0; i <= kNumParams; ++i) {
        MlpSpec t = TowerOf(spec, "tower." + std::to_string(i), i == 0 ? 0 : kNumActions + i - 1);
        t.head_sizes = {i == 0 ? kNumActions : 1};
        t.head_names = {t.name + "." + depth};
        if (i == kNumParams) AddBins(spec.kick_direction_bins, t.name + ".bins", &t);
        towers.push_back(std::move(t));
      }
      break;
  }
  return towers;
}

ParamLayout::ParamLayout(const NetworkSpec& spec) {
  size_t offset = 0;
  max_width_ = spec.input_size;
  for (MlpSpec& mlp : TowersOf(spec)) {
    TowerLayout tower;
    const int tower_index = static_cast<int>(towers_.size());
    int in = mlp.input_size;
    std::vector<int> outs = mlp.hidden_sizes;
    int head_total = 0;
    for (int h : mlp.head_sizes) head_total += h;
    outs.push_back(head_total);
    for (size_t l = 0; l < outs.size(); ++l) {
      LayerLayout layer;
      layer.in = in;
      layer.out = outs[l];
      layer.hidden = l + 1 < outs.size();
      layer.weight_offset = offset;
      offset = AlignUp(offset + static_cast<size_t>(layer.in) * layer.out);
      layer.bias_offset = offset;
      offset = AlignUp(offset + static_cast<size_t>(layer.out));
      num_parameters_ += static_cast<size_t>(layer.in) * layer.out + layer.out;
      if (layer.out > max_width_) max_width_ = layer.out;
      const int layer_index = static_cast<int>(l);
      if (layer.hidden) {
        const std::string prefix = mlp.name + "." + std::to_string(l);
        tensors_.push_back({prefix + ".weight", tower_index, layer_index, false, 0, layer.out, in});
        tensors_.push_back({prefix + ".bias", tower_index, layer_index, true, 0, layer.out, in});
      } else {
        int row = 0;
        for (size_t h = 0; h < mlp.head_sizes.size(); ++h) {
          const int rows = mlp.head_sizes[h];
          tensors_.push_back(
              {mlp.head_names[h] + ".weight", tower_index, layer_index, false, row, rows, in});
          tensors_.push_back(
              {mlp.head_names[h] + ".bias", tower_index, layer_index, true, row, rows, in});
          row += rows;
        }
      }
      tower.layers.push_back(layer);
      in = layer.out;
    }
    tower.spec = std::move(mlp);
    towers_.push_back(std::move(tower));
  }
  total_floats_ = offset;
}

size_t ParamLayout::Offset(const TensorLayout& t, int row, int col) const {
  const LayerLayout& layer = towers_[t.tower].layers[t.layer];
  const size_t r = static_cast<size_t>(t.row_begin + row);
  if (t.is_bias) return layer.bias_offset + r;
  return layer.weight_offset + static_cast<size_t>(col) * layer.out + r;
}

double ForwardMacsPerSample(const NetworkSpec& spec) {
  const ParamLayout layout(spec);
  double macs = 0.0;
  for (const TowerLayout& tower : layout.towers()) {
    for (const LayerLayout& layer : tower.layers) macs += static_cast<double>(layer.in) * layer.out;
  }
  return macs;
}

double TrainFlopsPerSample(const NetworkSpec& spec) {
  const ParamLayout layout(spec);
  double macs = 0.0;
  for (const TowerLayout& tower : layout.towers()) {
    for (size_t l = 0; l < tower.layers.size(); ++l) {
      const double m = static_cast<double>(tower.layers[l].in) * tower.layers[l].out;
      macs += m;             // forward
      macs += m;             // weight gradient
      if (l > 0) macs += m;  // gradient to the layer's input
    }
  }
  return 2.0 * macs;
}

}  // namespace mimic::net
