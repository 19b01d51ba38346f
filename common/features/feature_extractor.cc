#include "common/features/feature_extractor.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

#include "common/soccer/field.h"

namespace mimic::features {
namespace {

// Field geometry (SPEC.md section 2) under the names of HFO's feature formulas.
constexpr double kHalfLength = soccer::kPitchHalfLength;                 // L
constexpr double kHalfWidth = soccer::kPitchHalfWidth;                   // W
constexpr double kPitchWidth = 2.0 * soccer::kPitchHalfWidth;            // PW
constexpr double kGoalHalfWidth = soccer::kGoalHalfWidth;                // G
constexpr double kPenaltyAreaLength = soccer::kPenaltyAreaLength;        // PAL
constexpr double kPenaltyAreaHalfWidth = soccer::kPenaltyAreaHalfWidth;  // PAW / 2

// In feature order, starting at index kFirstLandmark.
constexpr std::array<Vec2, kNumLandmarks> kLandmarkPos = {{
    {kHalfLength, 0.0},
    {kHalfLength, -kGoalHalfWidth},
    {kHalfLength, kGoalHalfWidth},
    {kHalfLength - kPenaltyAreaLength, 0.0},
    {kHalfLength - kPenaltyAreaLength, -kPenaltyAreaHalfWidth},
    {kHalfLength - kPenaltyAreaLength, kPenaltyAreaHalfWidth},
    {0.0, 0.0},
    {0.0, -kHalfWidth},
    {kHalfLength, -kHalfWidth},
    {kHalfLength, kHalfWidth},
    {0.0, kHalfWidth},
}};

constexpr std::array<std::string_view, kNumCoreFeatures> kCoreNames = {
    "self_pos_valid",
    "self_vel_valid",
    "self_vel_ang_sin",
    "self_vel_ang_cos",
    "self_vel_mag",
    "self_ang_sin",
    "self_ang_cos",
    "stamina",
    "frozen",
    "colliding_with_ball",
    "colliding_with_player",
    "colliding_with_post",
    "kickable",
    "goal_center_sin",
    "goal_center_cos",
    "goal_center_proximity",
    "goal_post_top_sin",
    "goal_post_top_cos",
    "goal_post_top_proximity",
    "goal_post_bot_sin",
    "goal_post_bot_cos",
    "goal_post_bot_proximity",
    "penalty_box_center_sin",
    "penalty_box_center_cos",
    "penalty_box_center_proximity",
    "penalty_box_top_sin",
    "penalty_box_top_cos",
    "penalty_box_top_proximity",
    "penalty_box_bot_sin",
    "penalty_box_bot_cos",
    "penalty_box_bot_proximity",
    "center_field_sin",
    "center_field_cos",
    "center_field_proximity",
    "corner_top_left_sin",
    "corner_top_left_cos",
    "corner_top_left_proximity",
    "corner_top_right_sin",
    "corner_top_right_cos",
    "corner_top_right_proximity",
    "corner_bot_right_sin",
    "corner_bot_right_cos",
    "corner_bot_right_proximity",
    "corner_bot_left_sin",
    "corner_bot_left_cos",
    "corner_bot_left_proximity",
    "oob_left",
    "oob_right",
    "oob_top",
    "oob_bot",
    "ball_pos_valid",
    "ball_sin",
    "ball_cos",
    "ball_proximity",
    "ball_vel_valid",
    "ball_vel_mag",
    "ball_vel_ang_sin",
    "ball_vel_ang_cos",
};

constexpr std::array<std::string_view, kFeaturesPerPlayer> kPlayerNames = {
    "angle_sin", "angle_cos", "proximity",   "body_sin",
    "body_cos",  "vel_mag",   "vel_ang_sin", "vel_ang_cos",
};

float Flag(bool b) {
  return b ? 1.0f : -1.0f;
}

// normalize(v, 0, max) of SPEC.md 11.2, with v / max given: clamp to [0, 1], map to [-1, 1].
float Normalize01(double ratio) {
  return static_cast<float>(2.0 * std::clamp(ratio, 0.0, 1.0) - 1.0);
}

// 1 - 2 clamp(d / Dmax, 0, 1), with d / Dmax given.
float Proximity(double ratio) {
  return static_cast<float>(1.0 - 2.0 * std::clamp(ratio, 0.0, 1.0));
}

// cos and sin of a vector's direction; the zero vector points along +x, as atan2(0, 0) = 0 does.
struct Direction {
  double cos;
  double sin;
};
Direction DirectionOf(Vec2 v, double length) {
  if (!(length > 0.0)) return {1.0, 0.0};
  const double inv = 1.0 / length;  // one division instead of two
  return {v.x * inv, v.y * inv};
}

// Landmark (SPEC.md 11.2) for the offset d = P - S: the angle a - B via the difference formulas,
// which avoids an atan2 and a sin/cos per landmark.
void WriteLandmark(Vec2 d, double sin_b, double cos_b, double inv_max_distance, float* f) {
  const double r = d.Length();
  const Direction u = DirectionOf(d, r);
  f[kLandmarkSin] = static_cast<float>(u.sin * cos_b - u.cos * sin_b);
  f[kLandmarkCos] = static_cast<float>(u.cos * cos_b + u.sin * sin_b);
  f[kLandmarkProximity] = Proximity(r * inv_max_distance);
}

void WriteZeros(float* f, int n) {
  std::fill(f, f + n, 0.0f);
}

// unum / 100: 0.01 .. 0.11 for real uniform numbers; capped so a bogus unum stays in range.
float UnumFeature(int unum) {
  return static_cast<float>(std::min(unum, 100) / 100.0);
}

}  // namespace

std::string_view FeatureProfileName(FeatureProfile profile) {
  switch (profile) {
    case FeatureProfile::kPaper:
      return "paper";
    case FeatureProfile::kCurrent:
      return "current";
  }
  return "unknown";
}

Result<FeatureProfile> ParseFeatureProfile(std::string_view name) {
  if (name == "paper") return FeatureProfile::kPaper;
  if (name == "current") return FeatureProfile::kCurrent;
  return Status::InvalidArgument("unknown feature profile '" + std::string(name) +
                                 "' (expected paper or current)");
}

ProfileConstants ConstantsOf(FeatureProfile profile) {
  switch (profile) {
    case FeatureProfile::kPaper:
      return {std::sqrt(kHalfLength * kHalfLength + kHalfWidth * kHalfWidth), kHalfLength,
              kPitchWidth, false, false};
    case FeatureProfile::kCurrent:
      return {std::sqrt(kHalfLength * kHalfLength + kPitchWidth * kPitchWidth), 1.1 * kHalfLength,
              1.05 * kPitchWidth, true, true};
  }
  assert(false && "unknown profile");
  return {};
}

int FeatureSpec::Size() const {
  const ProfileConstants c = ConstantsOf(profile);
  const int players = num_teammates + num_opponents;
  return kNumCoreFeatures + kFeaturesPerPlayer * players + (c.unum_tail ? players : 0) +
         (c.last_action_bit ? 1 : 0);
}

Status FeatureSpec::Validate() const {
  if (profile != FeatureProfile::kPaper && profile != FeatureProfile::kCurrent) {
    return Status::InvalidArgument("feature spec: unknown profile");
  }
  if (num_teammates < 0 || num_teammates > soccer::kMaxPlayersPerSide - 1) {
    return Status::InvalidArgument("feature spec: num_teammates " + std::to_string(num_teammates) +
                                   " outside [0, 10]");
  }
  if (num_opponents < 0 || num_opponents > soccer::kMaxPlayersPerSide) {
    return Status::InvalidArgument("feature spec: num_opponents " + std::to_string(num_opponents) +
                                   " outside [0, 11]");
  }
  if (!std::isfinite(kickable_area) || kickable_area <= kKickableBufferUnseen) {
    return Status::InvalidArgument("feature spec: kickable_area " + std::to_string(kickable_area) +
                                   " must be finite and above the kickable buffer");
  }
  return Status::Ok();
}

std::string FeatureName(const FeatureSpec& spec, int index) {
  assert(index >= 0 && index < spec.Size());
  if (index < kNumCoreFeatures) return std::string(kCoreNames[index]);
  const int players = spec.num_teammates + spec.num_opponents;
  const int block_end = kNumCoreFeatures + kFeaturesPerPlayer * players;
  if (index < block_end) {
    const int slot = (index - kNumCoreFeatures) / kFeaturesPerPlayer;
    const int offset = (index - kNumCoreFeatures) % kFeaturesPerPlayer;
    const bool teammate = slot < spec.num_teammates;
    return std::string(teammate ? "teammate" : "opponent") +
           std::to_string(teammate ? slot : slot - spec.num_teammates) + "_" +
           std::string(kPlayerNames[offset]);
  }
  if (index == spec.LastActionSuccess()) return "last_action_success";
  const int slot = index - block_end;
  const bool teammate = slot < spec.num_teammates;
  return std::string(teammate ? "teammate" : "opponent") +
         std::to_string(teammate ? slot : slot - spec.num_teammates) + "_unum";
}

bool AllInRange(std::span<const float> features) {
  // Written so that NaN fails too.
  return std::all_of(features.begin(), features.end(),
                     [](float v) { return v >= -1.0f && v <= 1.0f; });
}

FeatureExtractor::FeatureExtractor(const FeatureSpec& spec)
    : spec_(spec),
      constants_(ConstantsOf(spec.profile)),
      size_(spec.Size()),
      inv_max_distance_(1.0 / constants_.max_distance),
      inv_oob_x_(1.0 / constants_.oob_x_normalizer),
      inv_oob_y_(1.0 / constants_.oob_y_normalizer),
      kickable_dist_seen_(spec.kickable_area - kKickableBufferSeen),
      kickable_dist_unseen_(spec.kickable_area - kKickableBufferUnseen) {
  assert(spec.Validate().ok());
}

Result<FeatureExtractor> FeatureExtractor::Create(const FeatureSpec& spec) {
  MIMIC_RETURN_IF_ERROR(spec.Validate());
  return FeatureExtractor(spec);
}

int FeatureExtractor::SelectPlayers(const world::PlayerState* players, int count, Vec2 self_pos,
                                    int max_players, int* order) {
  // Insertion sort of the eligible players by distance; strict comparison keeps list order on ties.
  std::array<double, soccer::kMaxPlayersPerSide> dist2;
  int n = 0;
  for (int i = 0; i < count; ++i) {
    const world::PlayerState& p = players[i];
    if (!(p.pos.x > 0.0) || p.unum <= 0) continue;  // Q23
    const double d2 = (p.pos - self_pos).SquaredLength();
    int j = n;
    while (j > 0 && dist2[j - 1] > d2) {
      dist2[j] = dist2[j - 1];
      order[j] = order[j - 1];
      --j;
    }
    dist2[j] = d2;
    order[j] = i;
    ++n;
  }
  return std::min(n, max_players);
}

void FeatureExtractor::WritePlayer(const world::PlayerState& p, bool landmarks_known, Vec2 self_pos,
                                   double sin_b, double cos_b, float* f) const {
  if (landmarks_known) {
    WriteLandmark(p.pos - self_pos, sin_b, cos_b, inv_max_distance_, f);
  } else {
    WriteZeros(f, kFeaturesPerLandmark);
  }
  const double body = Deg2Rad(p.body_deg);
  f[kPlayerBodySin] = static_cast<float>(std::sin(body));
  f[kPlayerBodyCos] = static_cast<float>(std::cos(body));
  if (p.vel_valid) {
    const double speed = p.vel.Length();
    const Direction v = DirectionOf(p.vel, speed);
    f[kPlayerVelMag] = Normalize01(speed * (1.0 / kObservedPlayerSpeedMax));
    f[kPlayerVelAngSin] = static_cast<float>(v.sin);
    f[kPlayerVelAngCos] = static_cast<float>(v.cos);
  } else {
    WriteZeros(f + kPlayerVelMag, 3);
  }
}

void FeatureExtractor::Extract(const world::WorldState& ws, std::span<float> out) const {
  assert(static_cast<int>(out.size()) == size_);
  float* const f = out.data();
  const world::PlayerState& self = ws.self;
  const Vec2 s = self.pos;
  const double body = Deg2Rad(self.body_deg);
  const double sin_b = std::sin(body);
  const double cos_b = std::cos(body);

  // Self.
  f[kSelfPosValid] = Flag(ws.self_pos_valid);
  f[kSelfVelValid] = Flag(ws.self_vel_valid);
  if (ws.self_vel_valid) {
    const double speed = self.vel.Length();
    const Direction v = DirectionOf(self.vel, speed);
    // sin and cos of (B - velDir): the landmark formula with the roles swapped (Q21).
    f[kSelfVelAngSin] = static_cast<float>(sin_b * v.cos - cos_b * v.sin);
    f[kSelfVelAngCos] = static_cast<float>(cos_b * v.cos + sin_b * v.sin);
    f[kSelfVelMag] = Normalize01(speed * (1.0 / kObservedSelfSpeedMax));
  } else {
    WriteZeros(f + kSelfVelAngSin, 3);
  }
  f[kSelfAngSin] = static_cast<float>(sin_b);
  f[kSelfAngCos] = static_cast<float>(cos_b);
  f[kStamina] = Normalize01(self.stamina * (1.0 / kObservedStaminaMax));
  f[kFrozen] = Flag(ws.Frozen());
  f[kCollidingWithBall] = Flag(ws.collision_ball);
  f[kCollidingWithPlayer] = Flag(ws.collision_player);
  f[kCollidingWithPost] = Flag(ws.collision_post);
  // librcsc decides kickability only for a known ball position.
  const double ball_dist = (ws.ball.pos - s).Length();
  const double kickable_dist =
      ws.ball.seen_this_cycle ? kickable_dist_seen_ : kickable_dist_unseen_;
  f[kKickable] = Flag(ws.ball.pos_valid && ball_dist <= kickable_dist);

  // Landmarks test the invalidated sentinel, OOB the valid flag (Q24).
  const bool landmarks_known = !ws.self_invalidated;
  if (landmarks_known) {
    for (int i = 0; i < kNumLandmarks; ++i) {
      WriteLandmark(kLandmarkPos[i] - s, sin_b, cos_b, inv_max_distance_,
                    f + kFirstLandmark + kFeaturesPerLandmark * i);
    }
  } else {
    WriteZeros(f + kFirstLandmark, kFeaturesPerLandmark * kNumLandmarks);
  }
  if (ws.self_pos_valid) {
    f[kOobLeft] = Proximity(s.x * inv_oob_x_);
    f[kOobRight] = Proximity((kHalfLength - s.x) * inv_oob_x_);
    f[kOobTop] = Proximity((kHalfWidth + s.y) * inv_oob_y_);
    f[kOobBot] = Proximity((kHalfWidth - s.y) * inv_oob_y_);
  } else {
    WriteZeros(f + kOobLeft, 4);
  }

  // Ball.
  f[kBallPosValid] = Flag(ws.ball.pos_valid);
  if (ws.ball.pos_valid && landmarks_known) {
    WriteLandmark(ws.ball.pos - s, sin_b, cos_b, inv_max_distance_, f + kBall);
  } else {
    WriteZeros(f + kBall, kFeaturesPerLandmark);
  }
  f[kBallVelValid] = Flag(ws.ball.vel_valid);
  if (ws.ball.vel_valid) {
    const double speed = ws.ball.vel.Length();
    const Direction v = DirectionOf(ws.ball.vel, speed);
    f[kBallVelMag] = Normalize01(speed * (1.0 / kObservedBallSpeedMax));
    f[kBallVelAngSin] = static_cast<float>(v.sin);
    f[kBallVelAngCos] = static_cast<float>(v.cos);
  } else {
    WriteZeros(f + kBallVelMag, 3);
  }

  // Players, closest first, zero-padded (SPEC.md 11.4).
  std::array<int, soccer::kMaxPlayersPerSide> mates;
  std::array<int, soccer::kMaxPlayersPerSide> opps;
  const int num_mates = SelectPlayers(ws.teammates.data(),
                                      std::clamp(ws.num_teammates, 0, soccer::kMaxPlayersPerSide),
                                      s, spec_.num_teammates, mates.data());
  const int num_opps = SelectPlayers(ws.opponents.data(),
                                     std::clamp(ws.num_opponents, 0, soccer::kMaxPlayersPerSide), s,
                                     spec_.num_opponents, opps.data());
  float* block = f + kNumCoreFeatures;
  for (int i = 0; i < num_mates; ++i, block += kFeaturesPerPlayer) {
    WritePlayer(ws.teammates[mates[i]], landmarks_known, s, sin_b, cos_b, block);
  }
  WriteZeros(block, kFeaturesPerPlayer * (spec_.num_teammates - num_mates));
  block += kFeaturesPerPlayer * (spec_.num_teammates - num_mates);
  for (int j = 0; j < num_opps; ++j, block += kFeaturesPerPlayer) {
    WritePlayer(ws.opponents[opps[j]], landmarks_known, s, sin_b, cos_b, block);
  }
  WriteZeros(block, kFeaturesPerPlayer * (spec_.num_opponents - num_opps));
  block += kFeaturesPerPlayer * (spec_.num_opponents - num_opps);

  // Current-profile tail (SPEC.md 11.5): unum / 100 per slot, -1 for an empty slot.
  if (constants_.unum_tail) {
    for (int i = 0; i < spec_.num_teammates; ++i) {
      *block++ = i < num_mates ? UnumFeature(ws.teammates[mates[i]].unum) : -1.0f;
    }
    for (int j = 0; j < spec_.num_opponents; ++j) {
      *block++ = j < num_opps ? UnumFeature(ws.opponents[opps[j]].unum) : -1.0f;
    }
  }
  if (constants_.last_action_bit) *block++ = Flag(ws.last_action_success);
  assert(block == f + size_);
  assert(AllInRange(out) && "feature out of [-1, 1]");
}

}  // namespace mimic::features
