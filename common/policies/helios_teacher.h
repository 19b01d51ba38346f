// The helios teacher: a teacher with the structure of agent2d/Helios (the paper's expert), kept
// beside the simple stochastic teacher. Unlike that one it keeps a plan across cycles within a
// trial, which is what makes Helios hard to imitate from the current state alone:
//   * moving: go-to-point as agent2d's body actions do: turn the body (inertia compensated) when
//     the target is off by more than a distance-dependent threshold, else dash straight ahead;
//     a short step back for a target close behind;
//   * dribbling: kick the ball a few metres ahead and chase it; with the body far off the
//     dribble heading and the ball safe, turn with the ball first;
//   * shooting: a plan of up to three kicks that first places the ball where the kick is most
//     effective, then accelerates it to the open side of the goal;
//   * against the keeper: approach, then hold and shield the ball on the far side of the body,
//     feint toward one side, double back across and shoot at the edge of the goal the keeper
//     left (the paper's Figure 5e). An open shot at any time is taken at once.
// Per-trial choices (shooting distance, engage distance, feint side and lengths) and per-cycle
// noise draw from one seeded mimic::Rng: the same seed gives the same trajectory bit for bit.
#pragma once

#include <cstdint>

#include "common/core/rng.h"
#include "common/policies/motion.h"
#include "common/soccer/server_params.h"
#include "common/world/policy.h"

namespace mimic::policies {

class HeliosTeacher final : public world::Policy {
 public:
  struct Options {
    soccer::ServerParams params;               // the values the server announced
    double kickable_distance = 1.085 - 0.055;  // what the kickable feature shows (SPEC 11.3)
    double control_radius = 0.7;               // intercept: have the ball this close
    // Go-to-point: turn when off by more than max(turn_threshold, asin(dist_tolerance / d)).
    double turn_threshold_deg = 12.0;
    double dist_tolerance = 1.0;
    double back_dash_distance = 1.5;  // targets this close and behind: dash backwards
    double full_dash_power_min = 97.0;
    double turn_jitter_deg = 1.5;
    // Dribble: the ball's speed after a dribble kick, and how far off the heading the body may
    // be before it turns with the ball instead.
    double dribble_speed_min = 0.8;
    double dribble_speed_max = 1.3;
    double dribble_jitter_deg = 5.0;
    double dribble_turn_deg = 35.0;
    // Shots: a single kick is taken when it reaches this speed, else the plan places the ball
    // first (at most max_shot_kicks kicks).
    double shot_speed_wanted = 2.7;
    int max_shot_kicks = 3;
    // Empty goal: a per-trial shooting distance drawn in [min, max]; the shot point is drawn
    // over the mouth, up to post_margin inside the posts.
    double shoot_distance_min = 16.0;
    double shoot_distance_max = 27.0;
    double post_margin = 1.1;
    // Keeper: its reach as the stochastic teacher models it.
    double keeper_radius = 1.3;
    int keeper_reaction = 1;
    double open_margin_min = -0.3;   // a shot is open when the keeper misses it by
    double open_margin_max = 0.7;    //   U(min, max) metres
    double margin_per_metre = 0.15;  // and by this much more per metre beyond 12 m
    double max_shot_distance = 26.0;
    // The feint: engage when the keeper is nearer the ball than a per-trial distance in
    // [engage_min, engage_max]; hold, feint and double back for drawn numbers of cycles.
    double engage_min = 6.0;
    double engage_max = 9.0;
    int hold_cycles_max = 3;
    int feint_kicks_max = 3;
    double patient_share = 0.5;           // trials that approach to feint rather than shoot early
    double patience_margin = 3.0;         // how much more open a shot must be to take it early then
    double keeper_danger_distance = 3.0;  // shoot at the best point when the keeper is this close
  };

  explicit HeliosTeacher(uint64_t seed);
  HeliosTeacher(uint64_t seed, const Options& options);

  void BeginTrial() override;
  world::Action Act(const world::WorldState& state) override;
  std::string_view name() const override { return "helios"; }

 private:
  enum class Phase { kApproach, kHold, kFeint, kDoubleBack };

  world::Action Chase(const world::WorldState& s);
  // agent2d's go-to-point: turn or dash straight; `arrive` cuts the dash so as not to overrun.
  world::Action GoTo(const world::WorldState& s, Vec2 target, bool arrive);
  world::Action TurnTo(const world::WorldState& s, double rel_deg);
  world::Action OnBall(const world::WorldState& s, const world::PlayerState* keeper);
  world::Action AgainstKeeper(const world::WorldState& s, const world::PlayerState& keeper);
  // Starts (or continues) the multi-kick shot at (52.5, target_y).
  world::Action Shoot(const world::WorldState& s, double target_y);
  world::Action Dribble(const world::WorldState& s, double heading_rad, double speed,
                        bool may_turn);
  // Shields the ball: keeps it kickable on the side of the body away from `threat`.
  world::Action Hold(const world::WorldState& s, Vec2 threat);
  // The kick that gives the ball velocity `ball_vel` (or as near as the kick allows).
  world::Action KickTo(const world::WorldState& s, Vec2 ball_vel) const;
  // The best shot point against the keeper and by how much the keeper misses it there.
  void BestShot(const world::WorldState& s, const world::PlayerState& keeper, double* y,
                double* margin) const;
  double FullDashPower();

  Options options_;
  Motion motion_;
  Rng rng_;
  // Per-trial plan.
  Phase phase_ = Phase::kApproach;
  double shoot_distance_ = 20.0;
  double engage_distance_ = 7.0;
  double approach_y_ = 0.0;
  bool patient_ = false;
  bool doubled_back_ = false;  // the point of the goal line the dribble heads for
  int hold_left_ = 0;
  int feint_left_ = 0;
  double feint_side_ = 1.0;
  // The shot in progress: kicks taken, its target and the cycle of the last kick.
  int shot_kicks_ = 0;
  double shot_y_ = 0.0;
  int64_t last_kick_cycle_ = -10;
};

}  // namespace mimic::policies
