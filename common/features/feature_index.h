// Indices of the HFO low-level features (SPEC.md 11.3-11.5), so policies and tests read features
// by name. The 58 core features are the same in both profiles; the blocks after them depend on the
// FeatureSpec (feature_extractor.h has the index helpers for those).
#pragma once

namespace mimic::features {

// Core features, indices 0-57.
inline constexpr int kSelfPosValid = 0;
inline constexpr int kSelfVelValid = 1;
inline constexpr int kSelfVelAngSin = 2;  // sin(body - velocity direction): reversed sign (Q21)
inline constexpr int kSelfVelAngCos = 3;
inline constexpr int kSelfVelMag = 4;
inline constexpr int kSelfAngSin = 5;  // global body angle
inline constexpr int kSelfAngCos = 6;
inline constexpr int kStamina = 7;
inline constexpr int kFrozen = 8;
inline constexpr int kCollidingWithBall = 9;
inline constexpr int kCollidingWithPlayer = 10;
inline constexpr int kCollidingWithPost = 11;
inline constexpr int kKickable = 12;

// A landmark is 3 floats: sin and cos of the body-relative angle, then proximity.
inline constexpr int kLandmarkSin = 0;
inline constexpr int kLandmarkCos = 1;
inline constexpr int kLandmarkProximity = 2;
inline constexpr int kFeaturesPerLandmark = 3;

inline constexpr int kGoalCenter = 13;  // (52.5, 0)
inline constexpr int kGoalCenterSin = 13;
inline constexpr int kGoalCenterCos = 14;
inline constexpr int kGoalCenterProximity = 15;
inline constexpr int kGoalPostTop = 16;       // (52.5, -7.01)
inline constexpr int kGoalPostBot = 19;       // (52.5, +7.01)
inline constexpr int kPenaltyBoxCenter = 22;  // (36, 0)
inline constexpr int kPenaltyBoxTop = 25;     // (36, -20.16)
inline constexpr int kPenaltyBoxBot = 28;     // (36, +20.16)
inline constexpr int kCenterField = 31;       // (0, 0), the full pitch's centre (Q22)
inline constexpr int kCornerTopLeft = 34;     // (0, -34)
inline constexpr int kCornerTopRight = 37;    // (52.5, -34)
inline constexpr int kCornerBotRight = 40;    // (52.5, +34)
inline constexpr int kCornerBotLeft = 43;     // (0, +34)
inline constexpr int kFirstLandmark = kGoalCenter;
inline constexpr int kNumLandmarks = 11;

inline constexpr int kOobLeft = 46;
inline constexpr int kOobRight = 47;
inline constexpr int kOobTop = 48;
inline constexpr int kOobBot = 49;

inline constexpr int kBallPosValid = 50;
inline constexpr int kBall = 51;
inline constexpr int kBallSin = 51;
inline constexpr int kBallCos = 52;
inline constexpr int kBallProximity = 53;
inline constexpr int kBallVelValid = 54;
inline constexpr int kBallVelMag = 55;
inline constexpr int kBallVelAngSin = 56;  // global direction of the ball's velocity
inline constexpr int kBallVelAngCos = 57;

inline constexpr int kNumCoreFeatures = 58;

// Offsets inside one player block (SPEC.md 11.4).
inline constexpr int kPlayerAngleSin = 0;  // body-relative angle to the player
inline constexpr int kPlayerAngleCos = 1;
inline constexpr int kPlayerProximity = 2;
inline constexpr int kPlayerBodySin = 3;  // the player's global body angle
inline constexpr int kPlayerBodyCos = 4;
inline constexpr int kPlayerVelMag = 5;
inline constexpr int kPlayerVelAngSin = 6;  // global direction of the player's velocity
inline constexpr int kPlayerVelAngCos = 7;
inline constexpr int kFeaturesPerPlayer = 8;

}  // namespace mimic::features
