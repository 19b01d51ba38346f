// What a mimic network is: its kind (unified or separated), input size, hidden sizes and leaky
// slope, and the parameter layout that follows from it (which tensors exist, where they live in
// the network's one flat parameter buffer, and their names in a WeightSnapshot).
//
// Every network has the paper's 10 outputs: 4 action logits (Dash, Turn, Tackle, Kick) then 6
// parameters in the paper's order (dash power, dash direction, turn direction, tackle direction,
// kick power, kick direction), in raw units (power, degrees). A network may also bin its kick
// direction and its kick power (OutputLayout): then B bin logits and B residuals follow for the
// direction, then P logits and P residuals for the power, and they, not outputs 9 and 8, give
// the kick's direction and power.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/status.h"
#include "common/world/action.h"

namespace mimic::proto {
class Architecture;
}

namespace mimic::net {

inline constexpr int kNumActions = world::kNumLearnedActions;  // 4
inline constexpr int kNumParams = world::kNumParams;           // 6
inline constexpr int kNumOutputs = kNumActions + kNumParams;   // logits, then parameters

// At most this many kick-direction bins (one a degree).
inline constexpr int kMaxKickDirectionBins = 360;
// 0 (the kick direction regressed, the paper) or 2 to kMaxKickDirectionBins.
constexpr bool ValidKickDirectionBins(int bins) {
  return bins == 0 || (bins >= 2 && bins <= kMaxKickDirectionBins);
}

// At most this many kick-power bins (one a unit of power).
inline constexpr int kMaxKickPowerBins = 100;
// 0 (the kick power regressed, the paper) or 2 to kMaxKickPowerBins.
constexpr bool ValidKickPowerBins(int bins) {
  return bins == 0 || (bins >= 2 && bins <= kMaxKickPowerBins);
}
// The kick power's range, which the power bins divide (world::kParamRange's kick power).
inline constexpr double kKickPowerRange = 100.0;

// The frame a network learns and outputs the kick direction in (beyond the paper); numbered as
// proto::KickDirectionFrame. kBody: degrees from the body's heading, the paper's and the kick
// command's. kGoal: degrees from the goal centre's direction, which the features give as the
// sine and cosine of its body-relative angle (features::kGoalCenterSin/Cos): the trainer turns a
// kick's label into that frame, and Decide turns the output back. Why: the teacher shoots near a
// post, about 23 degrees either side of the goal centre, so in the goal's frame its shots sit at
// two narrow modes, where in the body's frame they follow the body's heading too; an MLP fitted
// to the same kicks erred by a median 1.3 degrees in the goal's frame and 1.9 in the body's
// (docs/RESULTS.md).
enum class KickDirectionFrame : uint8_t { kBody = 0, kGoal = 1 };
inline constexpr KickDirectionFrame kKickDirectionFrames[] = {KickDirectionFrame::kBody,
                                                              KickDirectionFrame::kGoal};
// "body", "goal"; and back (InvalidArgument naming the two).
const char* KickDirectionFrameName(KickDirectionFrame frame);
Result<KickDirectionFrame> ParseKickDirectionFrame(std::string_view name);

// Where a sample's outputs sit. With kick_direction_bins = B > 0 the kick direction is a choice
// among B bins of 360/B degrees, bin b covering [-180 + b W, -180 + (b + 1) W), plus a residual in
// bin widths: direction = -180 + (b + 0.5 + r_b) W, r_b clamped to [-0.5, 0.5]. Why: against the
// keeper the teacher shoots at the one point of the goal the keeper can least reach, a choice that
// jumps from post to post as the keeper moves; a regression learns the average of the two, which
// is the keeper. A classification picks one (docs/RESULTS.md measures both).
//
// With kick_power_bins = P > 0 the kick power is binned the same way over [0, 100]: bin b covers
// [b V, (b + 1) V) with V = 100/P (100 itself in the last bin), power = (b + 0.5 + r_b) V. Why:
// the teacher shoots at full power and touches the ball ahead softly; a regression on a trunk
// that cannot tell the two apart shoots at the mean, 23 short (docs/RESULTS.md).
struct OutputLayout {
  int kick_direction_bins = 0;  // 0: the paper's network
  int kick_power_bins = 0;      // 0: the paper's network
  KickDirectionFrame kick_direction_frame = KickDirectionFrame::kBody;  // kBody: the paper's

  int size() const {  // floats per sample
    return kNumOutputs + 2 * kick_direction_bins + 2 * kick_power_bins;
  }
  int bin_logits() const { return kNumOutputs; }  // offset of the B direction logits
  int bin_residuals() const { return kNumOutputs + kick_direction_bins; }
  double bin_width() const { return 360.0 / kick_direction_bins; }
  int power_bin_logits() const { return kNumOutputs + 2 * kick_direction_bins; }
  int power_bin_residuals() const { return power_bin_logits() + kick_power_bins; }
  double power_bin_width() const { return kKickPowerRange / kick_power_bins; }
  bool binned() const { return kick_direction_bins > 0 || kick_power_bins > 0; }
};
inline constexpr int kMaxOutputs = kNumOutputs + 2 * kMaxKickDirectionBins + 2 * kMaxKickPowerBins;

// Limits a spec (and so a snapshot from the outside) must respect before anything is allocated.
inline constexpr int kMaxInputSize = 4096;
inline constexpr int kMaxHiddenLayers = 16;
inline constexpr int kMaxLayerWidth = 16384;
// 32 MiB of float32: a snapshot (one copy) then fits a 64 MiB message (proto::kMaxMessageBytes)
// and a checkpoint (weights, two AdaDelta accumulators and the average: four copies) fits
// proto::kMaxCheckpointBytes. The largest network of the paper, SEP with seven 1000-512-200-64
// towers, has 4.9 million parameters.
inline constexpr size_t kMaxParameters = size_t{1} << 23;

// Numbered as proto::NetworkKind.
enum class NetworkKind : uint8_t {
  kUnified = 1,    // one trunk, a 4-way action head and a 6-way parameter head
  kSeparated = 2,  // one tower for the actions and one per parameter: 7 towers
  // The unified trunk for the actions and the first five parameters, and a tower of its own
  // for the kick direction (beyond the paper). Why: on the shared trunk the Euclidean loss of
  // the powers shapes the features, and the kick direction, one sample in thirteen, gets few of
  // them; the separated network gives it a tower but pays for seven (docs/RESULTS.md).
  kKickTower = 3,
};

inline constexpr NetworkKind kNetworkKinds[] = {NetworkKind::kUnified, NetworkKind::kSeparated,
                                                NetworkKind::kKickTower};

// "unified", "separated", "kick-tower"; and back (InvalidArgument naming the three).
const char* NetworkKindName(NetworkKind kind);
Result<NetworkKind> ParseNetworkKind(std::string_view name);

struct NetworkSpec {
  NetworkKind kind = NetworkKind::kUnified;
  int input_size = 58;
  // The trunk of the unified network, or each tower of the separated one. Empty: linear heads.
  std::vector<int> hidden_sizes = {1000, 512, 200, 64};
  float leaky_slope = 0.01f;  // after every hidden layer; in [0, 1]
  // Carried to and from the snapshot so a policy knows which features to compute; the network
  // itself never reads them. feature_profile holds a proto::FeatureProfile value.
  int feature_profile = 0;
  int num_teammates = 0;
  int num_opponents = 0;
  // 0 (the paper) or in [2, kMaxKickDirectionBins]: see OutputLayout.
  int kick_direction_bins = 0;
  // 0 (the paper) or in [2, kMaxKickPowerBins]: see OutputLayout. Unified or kick-tower only.
  int kick_power_bins = 0;
  KickDirectionFrame kick_direction_frame = KickDirectionFrame::kBody;

  OutputLayout outputs() const {
    return OutputLayout{kick_direction_bins, kick_power_bins, kick_direction_frame};
  }

  static NetworkSpec Unified(int input_size, std::vector<int> hidden_sizes);
  static NetworkSpec Separated(int input_size, std::vector<int> hidden_sizes);
};

// Ok when the spec is inside the limits above (sizes, depth, total parameters, slope).
Status ValidateSpec(const NetworkSpec& spec);
// The spec an Architecture message describes; refused (InvalidArgument) when outside the limits.
Result<NetworkSpec> SpecFromArchitecture(const proto::Architecture& arch);
void SpecToArchitecture(const NetworkSpec& spec, proto::Architecture* arch);

// One tower: an MLP from the network input through hidden layers (each followed by leaky ReLU)
// to linear heads whose outputs are stacked and land in the network outputs from output_offset.
struct MlpSpec {
  std::string name;  // tensor name prefix of its hidden layers: "trunk", "tower.3"
  int input_size = 0;
  std::vector<int> hidden_sizes;
  std::vector<int> head_sizes;          // e.g. {4, 6} for the unified trunk
  std::vector<std::string> head_names;  // tensor name prefix of each head: "action", "tower.3.4"
  int output_offset = 0;
  float leaky_slope = 0.01f;
};

// The towers a spec is made of: unified = {trunk with heads action(4), param(6)}; separated =
// {tower.0 -> 4 logits, tower.1 .. tower.6 -> one parameter each, in slot order}; kick tower =
// {trunk with heads action(4), param(5), kick_tower -> the kick direction}. With binned kick
// directions the kick direction's head is followed by a head of 2B outputs (unified:
// "kick_bins"; separated: tower.6's "tower.6.bins"; kick tower: "kick_tower.bins"), and with
// binned kick powers by a head of 2P ("kick_power_bins"; kick tower: "kick_tower.power_bins",
// so the tower that tells a shot from a touch chooses the power too).
std::vector<MlpSpec> TowersOf(const NetworkSpec& spec);

// One fully connected layer of a tower. Its weights are stored column-major (out x in), its bias
// right after; both start on a 64-byte boundary of the flat buffer.
struct LayerLayout {
  int in = 0;
  int out = 0;
  bool hidden = true;  // false for the tower's stacked heads (linear)
  size_t weight_offset = 0;
  size_t bias_offset = 0;
};

struct TowerLayout {
  MlpSpec spec;
  std::vector<LayerLayout> layers;  // hidden layers, then the stacked heads
};

// One tensor as a snapshot names it: rows [row_begin, row_begin + rows) of a layer's weights (shape
// {rows, cols}, row-major in the snapshot) or of its bias (shape {rows}).
struct TensorLayout {
  std::string name;
  int tower = 0;
  int layer = 0;
  bool is_bias = false;
  int row_begin = 0;
  int rows = 0;
  int cols = 0;  // the layer's input size (weights only)
  size_t size() const { return static_cast<size_t>(rows) * (is_bias ? 1 : cols); }
};

class ParamLayout {
 public:
  // REQUIRES: ValidateSpec(spec).ok().
  explicit ParamLayout(const NetworkSpec& spec);

  const std::vector<TowerLayout>& towers() const { return towers_; }
  // In snapshot order: per tower, per layer, weight then bias (the unified head splits into
  // action.weight, action.bias, param.weight, param.bias).
  const std::vector<TensorLayout>& tensors() const { return tensors_; }
  // Floats in the flat buffer, alignment padding included (padding is always zero).
  size_t total_floats() const { return total_floats_; }
  // Trainable values (no padding).
  size_t num_parameters() const { return num_parameters_; }
  int max_width() const { return max_width_; }  // widest layer output or input

  // Offset in the flat buffer of element (row, col) of a tensor (col ignored for a bias).
  size_t Offset(const TensorLayout& t, int row, int col) const;

 private:
  std::vector<TowerLayout> towers_;
  std::vector<TensorLayout> tensors_;
  size_t total_floats_ = 0;
  size_t num_parameters_ = 0;
  int max_width_ = 0;
};

// Multiply-adds of one forward pass per sample (all layers, all towers).
double ForwardMacsPerSample(const NetworkSpec& spec);
// Floating-point operations of one training sample: forward, backward to the weights and to every
// hidden activation (the input gradient is not computed), 2 FLOPs per multiply-add.
double TrainFlopsPerSample(const NetworkSpec& spec);

}  // namespace mimic::net
