// HFO low-level feature extraction (SPEC.md section 11): a WorldState, in the agent's own frame,
// becomes a fixed-size vector of floats in [-1, 1]. Two profiles: "paper" (the 2016 papers' layout,
// the default, C3) and "current" (HFO HEAD, with the unum tail and the last-action bit).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "common/core/status.h"
#include "common/features/feature_index.h"
#include "common/world/world_state.h"

namespace mimic::features {

enum class FeatureProfile : uint8_t {
  kPaper,    // 58 + 8T + 8O; Dmax = sqrt(L^2 + W^2), OOB normalizers L / PW
  kCurrent,  // 58 + 9T + 9O + 1; Dmax = sqrt(L^2 + PW^2), OOB normalizers 1.1 L / 1.05 PW
};

// "paper" or "current".
std::string_view FeatureProfileName(FeatureProfile profile);
// Accepts exactly the names FeatureProfileName returns; anything else is kInvalidArgument.
Result<FeatureProfile> ParseFeatureProfile(std::string_view name);

// The normalizers and optional parts that distinguish the profiles (SPEC.md 11.1).
struct ProfileConstants {
  double max_distance;      // Dmax of every landmark and player proximity
  double oob_x_normalizer;  // Dmax of OOB Left / Right (features 46, 47)
  double oob_y_normalizer;  // Dmax of OOB Top / Bot (features 48, 49)
  bool unum_tail;           // one unum/100 per player slot after the player blocks
  bool last_action_bit;     // Last_Action_Success_Possible as the very last feature
};
ProfileConstants ConstantsOf(FeatureProfile profile);

// Observed maxima HFO normalizes by (SPEC.md 11.2); speeds are post-decay.
inline constexpr double kObservedSelfSpeedMax = 0.46;
inline constexpr double kObservedPlayerSpeedMax = 0.75;
inline constexpr double kObservedStaminaMax = 8000.0;
inline constexpr double kObservedBallSpeedMax = 5.0;  // deliberately above ball_speed_max
// Kickable feature (index 12): the ball must be within kickable_area minus this buffer (Q25).
inline constexpr double kKickableBufferSeen = 0.055;    // ball seen this cycle
inline constexpr double kKickableBufferUnseen = 0.155;  // ball only remembered / predicted

// What to extract. T and O fix the vector's size whatever the WorldState holds: missing players
// are zero-padded, extra ones (the farthest) are left out.
struct FeatureSpec {
  FeatureProfile profile = FeatureProfile::kPaper;
  int num_teammates = 0;  // T, 0..10 (teammates exclude self)
  int num_opponents = 0;  // O, 0..11
  // player_size + ball_size + kickable_margin of the agent's player type (1.085 for type 0).
  double kickable_area = 1.085;

  // Total number of features.
  int Size() const;
  // First index of teammate i's / opponent j's 8-float block.
  int TeammateBlock(int i) const { return kNumCoreFeatures + kFeaturesPerPlayer * i; }
  int OpponentBlock(int j) const {
    return kNumCoreFeatures + kFeaturesPerPlayer * (num_teammates + j);
  }
  // Current profile only: index of teammate i's / opponent j's unum, and of the last-action bit.
  int TeammateUnum(int i) const { return TailStart() + i; }
  int OpponentUnum(int j) const { return TailStart() + num_teammates + j; }
  int LastActionSuccess() const { return TailStart() + num_teammates + num_opponents; }

  // T or O out of range, or a kickable_area that leaves no kickable distance.
  Status Validate() const;

  bool operator==(const FeatureSpec&) const = default;

 private:
  int TailStart() const {
    return kNumCoreFeatures + kFeaturesPerPlayer * (num_teammates + num_opponents);
  }
};

// "kickable", "goal_center_sin", "teammate0_proximity", "opponent1_unum", "last_action_success",
// ...; for logs, docs and debugging (allocates). REQUIRES 0 <= index < spec.Size().
std::string FeatureName(const FeatureSpec& spec, int index);

// True when every value is a number in [-1, 1] (HFO's guard, SPEC.md 11.6).
bool AllInRange(std::span<const float> features);

// Stateless after construction; Extract never allocates. Thread-safe for concurrent Extract calls.
class FeatureExtractor {
 public:
  // REQUIRES spec.Validate().ok() (asserted); use Create for a spec from outside.
  explicit FeatureExtractor(const FeatureSpec& spec);
  static Result<FeatureExtractor> Create(const FeatureSpec& spec);

  int size() const { return size_; }
  const FeatureSpec& spec() const { return spec_; }

  // Writes size() features. Players come from ws.teammates / ws.opponents (any order): those with
  // x > 0 and a known unum, closest first, ties in list order (Q23). REQUIRES out.size() == size().
  void Extract(const world::WorldState& ws, std::span<float> out) const;
  // REQUIRES out points at size() floats.
  void Extract(const world::WorldState& ws, float* out) const {
    Extract(ws, std::span<float>(out, static_cast<size_t>(size_)));
  }

 private:
  // The closest eligible players, up to `max_players`; returns how many were written to `order`.
  static int SelectPlayers(const world::PlayerState* players, int count, Vec2 self_pos,
                           int max_players, int* order);
  void WritePlayer(const world::PlayerState& p, bool landmarks_known, Vec2 self_pos, double sin_b,
                   double cos_b, float* f) const;

  FeatureSpec spec_;
  ProfileConstants constants_;
  int size_;
  double inv_max_distance_;
  double inv_oob_x_;
  double inv_oob_y_;
  double kickable_dist_seen_;
  double kickable_dist_unseen_;
};

}  // namespace mimic::features
