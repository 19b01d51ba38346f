// The visual sensor: what rcssserver 19 shows each player in its `see` messages, and when.
//
// What: every landmark (55 flags and goals in rcssserver's order), the ball, the other players
// on the field (left 1-11, then right 1-11) and the touch/goal lines a player's line of sight
// crosses, each within the view cone (the view width's angle around the head direction) and
// rcssserver's observation lengths, or within visible_distance behind as (F), (G), (B), (P).
// Distances are quantised on a log scale (quantize_step for the ball and players,
// quantize_step_l for landmarks and lines) and then to 0.1; a client that sent (gaussian_see)
// gets rcssserver's Gaussian distance noise instead (dist_noise_rate and friends). Velocity
// (distance and direction change) is told for objects nearer than the far lengths, a player's
// number within unum_far_length, its team within team_far_length, each with rcssserver's
// probability in between; body and head directions come with the number; t and k flag a
// tackling or kicking player. Low view quality gives names and directions only.
//
// When: rcssserver's timers, cycle by cycle. A client in synch_see mode (every protocol 18+
// client from its init on, or after (synch_see)) is visited once per cycle right after the step
// and sees every 1, 2 or 3 visits for narrow, normal or wide (60, 120, 180 degrees); any other
// client is visited at every tick of rcssserver's send_step / 4 timer (eight per 300 ms with the
// defaults) and sees every 2, 4 or 8 ticks (45, 90, 180 degrees), half that in low quality. In
// synch mode some ticks fall after the (think), once the commands are in: those sees are sent
// when the next step starts (Moment::kBeforeStep), the others right after the step.
//
// Random draws (the far-length probabilities, the Gaussian noise, a pointing arm's direction)
// come from a generator of the visual sensor's own, seeded from the match seed: drawing from the
// World's generator would shift the physics' noise and change every seeded trajectory.
//
// Distances are quantised about the observer's focus point from protocol 18 on (change_focus,
// kept in sim::Player), about the observer itself before, as rcssserver's senders do.
// Every player type has type 0's observation lengths and noise rates: rcssserver 19.0.0 gives
// every heterogeneous type the same ones.
//
// Thread safety: none.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/core/rng.h"
#include "common/rcss/server_messages.h"
#include "sim/world.h"

namespace mimic::protocol {

// rcssserver's visual timer over one period of its timers (lcm_step): for each cycle phase
// (World::steps() modulo the period's cycles), the send_step / 4 ticks after the step and
// before the think, and those after the think.
struct VisualTimeline {
  struct Phase {
    int ticks_before_think = 0;
    int ticks_after_think = 0;
  };
  std::vector<Phase> phases;
  bool synch_see_before_think = true;  // synch_see_offset < synch_offset
};
VisualTimeline MakeVisualTimeline(const soccer::ServerParams& params);

class VisualSensor {
 public:
  VisualSensor(const soccer::ServerParams& params, uint64_t seed);

  // A player client's init after step `steps`: a fresh view state (protocol 18+ starts in
  // synch_see mode).
  void Connect(sim::PlayerId id, double version, uint64_t steps);
  // A client that left or was let go stops seeing; Reconnect keeps its view state.
  void Disconnect(sim::PlayerId id) { clients_[id].active = false; }
  void Reconnect(sim::PlayerId id) { clients_[id].active = true; }
  bool synch_see(sim::PlayerId id) const { return clients_[id].synch_see; }
  // The view cone's full angle, radians (by width and synch_see).
  double visible_angle(sim::PlayerId id) const { return clients_[id].visible_angle; }

  // (change_view WIDTH [QUALITY]), width 0 narrow, 1 normal, 2 wide. Returns the view quality
  // to record (and count), or nullopt when rcssserver ignores the command (low quality asked in
  // synch_see mode).
  std::optional<bool> ChangeView(sim::PlayerId id, int width, std::optional<bool> high_quality);
  // (synch_see): synch_see mode for the current width, high quality.
  void SynchSee(sim::PlayerId id, int width);
  // (gaussian_see): Gaussian distance noise from now on.
  void GaussianSee(sim::PlayerId id) { clients_[id].gaussian_see = true; }

  enum class Moment : uint8_t { kAfterStep, kBeforeStep };
  // The players whose see is due at `moment` of the cycle after step `steps` (World::steps()),
  // in order (a player may be due twice when two ticks fall together); advances their counters.
  void Due(Moment moment, uint64_t steps, std::vector<sim::PlayerId>* due);

  // The see of player `id` now. Team names as Match knows them.
  void Build(const sim::World& world, sim::PlayerId id, const std::string& left_team,
             const std::string& right_team, rcss::See* out);

  // Off: nobody is due, ever (mimic-server --no-see, a mimic extension for back ends whose
  // clients play on fullstate; rcssserver has no such switch).
  void set_enabled(bool on) { enabled_ = on; }
  bool enabled() const { return enabled_; }

  // The visual generator (tests draw from it to check the noise models).
  Rng& rng() { return rng_; }

 private:
  struct Client {
    bool active = false;
    double version = 15.0;
    bool synch_see = false;
    bool gaussian_see = false;
    int send_interval = 4;
    int send_count = 0;
    double visible_angle = 0.0;  // radians
    uint64_t connect_steps = 0;
  };
  double CommittedBody(sim::PlayerId id, const sim::Player& p, uint64_t steps) const;
  void SetWidth(Client& c, int width) const;
  bool Decide(double probability);
  double Normal(double mean, double stddev);
  double NoisyDistance(const Client& c, double actual, double focus, bool landmark);
  void Change(const Client& c, const sim::Player& me, Vec2 obj_vel, Vec2 obj_pos, double actual,
              double noisy, double* dist_chg, double* dir_chg) const;
  void AddLines(const sim::Player& me, double my_body, bool high, rcss::See* out) const;

  soccer::ServerParams params_;
  VisualTimeline timeline_;
  Rng rng_;
  std::array<Client, sim::kMaxPlayers> clients_{};
  bool enabled_ = true;
};

}  // namespace mimic::protocol
