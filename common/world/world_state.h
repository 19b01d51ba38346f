// WorldState: what one agent knows of the game at a cycle, in the agent's OWN frame.
// For a left-side agent (the HFO offense) that is the global frame; for a right-side agent (the
// keeper) both axes are mirrored, as librcsc's world model does, so every agent sees itself
// attacking +x and its own goal at x = -52.5 (SPEC.md section 1, "HFO").
// Body-relative angles (commands, relative directions) are the same in both frames.
#pragma once

#include <array>
#include <cstdint>

#include "common/core/geometry.h"
#include "common/soccer/field.h"
#include "common/soccer/types.h"

namespace mimic::world {

struct PlayerState {
  soccer::Side side = soccer::Side::kLeft;
  int unum = 0;          // 0 = unknown
  bool goalie = false;
  Vec2 pos;
  Vec2 vel;              // post-decay velocity, as the server reports it
  bool vel_valid = true;
  double body_deg = 0.0;  // body angle in the own frame, degrees in (-180, 180]
  double neck_deg = 0.0;  // relative to the body
  double stamina = 8000.0;
  double effort = 1.0;
  double recovery = 1.0;
  double capacity = 130600.0;
  bool tackling = false;  // fullstate flag 't'
  bool kicked = false;    // fullstate flag 'k'
  bool foul_charged = false;
};

struct BallState {
  Vec2 pos;
  Vec2 vel;
  bool pos_valid = true;
  bool vel_valid = true;
  bool seen_this_cycle = true;  // decides the kickable feature's buffer (SPEC.md 11.3, idx 12)
};

// Play modes an agent needs to tell apart; everything else is kOther.
enum class GameMode : uint8_t {
  kBeforeKickOff,
  kPlayOn,
  kKickOff,
  kGoal,
  kOther,
};

struct WorldState {
  int64_t cycle = 0;
  GameMode mode = GameMode::kBeforeKickOff;
  BallState ball;
  PlayerState self;
  bool self_pos_valid = true;
  bool self_vel_valid = true;
  // Never localised: landmark features are 0 (SPEC.md 11.2). With fullstate this stays false.
  bool self_invalidated = false;
  // This cycle's sense_body.
  bool collision_ball = false;
  bool collision_player = false;
  bool collision_post = false;
  int tackle_expires = 0;        // cycles left of the tackle lock
  int foul_charged_expires = 0;  // cycles left of a foul charge
  // Teammates exclude self. Order: as the server lists them (the feature extractor sorts).
  std::array<PlayerState, soccer::kMaxPlayersPerSide> teammates{};
  int num_teammates = 0;
  std::array<PlayerState, soccer::kMaxPlayersPerSide> opponents{};
  int num_opponents = 0;
  // Last_Action_Success_Possible (the current feature profile's last bit).
  bool last_action_success = false;

  bool Frozen() const { return tackle_expires > 0 || foul_charged_expires > 0; }
};

}  // namespace mimic::world
