// WorldModel: an agent's view of the game built from its senses alone, as HFO's agents (librcsc)
// build it when the server sends no fullstate: each cycle's sense_body and, when one arrived,
// the cycle's see, with the parameters the server announced (C4).
//
//   self       the body direction from a seen line (or, without one, from the flags and the
//              predicted position), the neck from sense_body; the position from the flags
//              (each flag's known global place, minus its observed offset; a weighted mean with
//              weights from rcssserver 19's quantisation: a flag d metres away is off by about
//              0.6% of d), fused with the position dead-reckoned from sense_body's speed (a
//              Kalman filter per axis pair); the velocity from sense_body
//   ball       from (b) or (B) (dist, dir), velocity from its change information, between sees
//              moved by its decay and by the agent's own kicks (common/soccer's formulas)
//   players    from (p "TEAM" UNUM ...) with body direction and velocity when told; a player seen
//              without its number ((p "TEAM"), (p), (P)) is matched to the nearest tracked player
//              it can be (same team when told, within a gate its speed allows), or kept with
//              unum 0, which the features skip (SPEC.md 11.4)
//
// Forgetting: a player that should be in the view cone (inside it by more than its uncertainty)
// and is not in two sees in a row (librcsc's "ghost" check) is forgotten, the ball at the first
// such see; a player not seen for kPlayerMemoryCycles (30 cycles, 3 s, in which
// a player at full speed goes some 30 m, so the estimate says nothing any more) is dropped. The
// ball is never dropped, only marked invalid: pos_valid while it was seen within the last 5
// cycles, vel_valid within 10 (HFO's thresholds, SPEC.md 11.2); the self position is valid within
// 20 cycles of the last localisation, self_invalidated until the first.
//
// Everything is kept in global coordinates and written mirrored for a right-side agent, as
// observe.cc does with fullstate. The seen objects' names are rcssserver's short names ("(f r t
// 10)", "(g l)", "(l b)", "(b)", players) as rcss::See holds them, from text or from the visual
// sensor in-process.
//
// Thread safety: none.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "common/core/geometry.h"
#include "common/env/command_layer.h"
#include "common/rcss/server_messages.h"
#include "common/soccer/server_params.h"
#include "common/world/world_state.h"

namespace mimic::env {

// The global position of a landmark from its see name, "(f c)", "(f t r 10)", "(g l)"...;
// nullopt for anything else (lines, (F), the ball, players).
std::optional<Vec2> LandmarkPosition(std::string_view name);

struct WorldModelOptions {
  soccer::Side side = soccer::Side::kLeft;
  int unum = 1;
  bool goalie = false;
  std::string team;       // the agent's team name, as sees print it
  bool synch_see = true;  // the view cone of synch_see mode (60/120/180 degrees) or not (45/90/180)
};

class WorldModel {
 public:
  static constexpr int kPlayerMemoryCycles = 30;
  static constexpr int kBallPosValidCycles = 5;
  static constexpr int kBallVelValidCycles = 10;
  static constexpr int kSelfPosValidCycles = 20;

  WorldModel(const soccer::ServerParams& params, const WorldModelOptions& options);

  // The cycle's senses: `see` is null when none came this cycle; a see of another cycle than
  // sense_body's is not used (counted in stale_sees()). Writes the agent's view into `*out`
  // (last_action_success is left as it is).
  void Update(const rcss::SenseBody& sense_body, const rcss::See* see, world::GameMode mode,
              world::WorldState* out);
  // The body command sent in answer to the last Update, for the next prediction (the neck is
  // read back from sense_body: NeckMoment's moments are integral, so its head_angle is exact).
  void Commanded(const ServerCommand& body);
  // The (integral) neck moment that turns the head to the ball's next place, given the body
  // command about to be sent; every other cycle while the ball is within visible_distance (seen
  // all around), to the nearest opponent instead; while the ball is unknown, a scan across the
  // neck's range (HFO's agents: Neck_TurnToBallOrScan).
  double NeckMoment(const ServerCommand& body);

  // Diagnostics.
  int64_t stale_sees() const { return stale_sees_; }
  int flags_used() const { return flags_used_; }  // in the last localisation

 private:
  struct Track {
    bool known = false;
    Vec2 pos;
    std::array<double, 3> pos_cov{};  // xx, xy, yy
    Vec2 vel;
    std::array<double, 3> vel_cov{};
    int pos_age = 1000;  // cycles since seen
    int vel_age = 1000;  // cycles since its velocity was told
    // players only
    soccer::Side side = soccer::Side::kLeft;
    bool side_known = false;
    int unum = 0;
    bool goalie = false;
    double body = 0.0;  // global, radians
    bool body_known = false;
    bool seen_this_cycle = false;
    int missed = 0;  // sees in a row it should have been in and was not
  };
  struct Observation {
    Vec2 pos;
    std::array<double, 3> cov{};
    std::optional<Vec2> vel;
    std::array<double, 3> vel_cov{};
  };

  void PredictSelf(const rcss::SenseBody& sb);
  void Localise(const rcss::See& see);
  std::optional<double> HeadFromLines(const rcss::See& see) const;
  Observation Observe(const rcss::SeenObject& o) const;
  void Predict(Track* t, double decay, double pos_noise, double vel_noise) const;
  static void Fuse(Track* t, const Observation& z);
  void SeeBall(const rcss::See& see);
  void SeePlayers(const rcss::See& see);
  // Whether a see now shows an object believed at `pos` (covariance `cov`) for certain.
  bool ShouldSee(Vec2 pos, const std::array<double, 3>& cov) const;
  void Write(world::GameMode mode, const rcss::SenseBody& sb, world::WorldState* out) const;

  soccer::ServerParams params_;
  WorldModelOptions options_;
  int64_t cycle_ = -1;
  // self, global
  Vec2 pos_;
  std::array<double, 3> pos_cov_{100.0, 0.0, 100.0};
  Vec2 vel_;
  double body_ = 0.0;  // radians
  double neck_ = 0.0;  // radians, relative to the body
  double speed_ = 0.0;
  int pos_age_ = 1000;
  bool localised_ = false;
  bool have_sense_ = false;
  int kick_count_ = 0;  // sense_body's, the last cycle
  int view_width_ = 1;
  // the last commands
  ServerCommand last_body_;
  Vec2 kick_pos_;  // own position when the kick was sent
  double kick_body_ = 0.0;
  Track ball_;
  std::array<Track, 2 * soccer::kMaxPlayersPerSide + 8> players_{};
  int64_t stale_sees_ = 0;
  int flags_used_ = 0;
  int scan_direction_ = 1;
};

// The text of `body` followed by the model's neck turn, e.g. "(dash 100 0)(turn_neck 12)", and
// tells the model the body command was sent (the UDP clients without fullstate).
std::string CommandWithNeck(const ServerCommand& body, WorldModel* model);

}  // namespace mimic::env
