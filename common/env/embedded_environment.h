// EmbeddedEnvironment: the simulator core in-process, no sockets. Trials are run exactly as
// RcssEnvironment runs them through a server's trainer port (placements by trainer-style moves,
// then one dead cycle), so with noise off and ObservationPrecision::kFullstate both give the
// same trajectory for the same seeds.
//
// Without fullstate (EmbeddedOptions::fullstate false) the agents observe as HFO's agents do
// against a server without fullstate: the visual sensor of sim/protocol (the code mimic-server
// writes its see messages with) builds each cycle's see in-process, no text, and a WorldModel
// per agent turns sense_body and see into its WorldState. The agents then ask for what HFO's
// agents do (librcsc's View_Synch in synch_see mode: a narrow view, seen every cycle) and turn
// their neck to the ball (Neck_TurnToBallOrScan), beside the policy's command. The trial rules
// still see the simulator's truth, as HFO's in-server referee does.
#pragma once

#include <memory>
#include <optional>

#include "common/env/command_layer.h"
#include "common/env/environment.h"
#include "common/env/observe.h"
#include "common/env/task.h"
#include "common/env/trial_referee.h"
#include "common/env/world_model.h"
#include "common/world/policy.h"
#include "sim/protocol/visual.h"
#include "sim/world.h"

namespace mimic::env {

struct EmbeddedOptions {
  Task task = Task::kEmptyGoal;
  soccer::ServerParams params;  // coach mode (referees off) is forced, as HFO's trainer needs
  TrialConfig trial;
  uint64_t sim_seed = 1;
  ObservationPrecision precision = ObservationPrecision::kExact;
  // false: see and sense_body through a WorldModel (above); the precision is then unused.
  bool fullstate = true;
};

class EmbeddedEnvironment final : public Environment {
 public:
  // `keeper` is required for Task::kKeeper and ignored otherwise; not owned, must outlive this.
  EmbeddedEnvironment(const EmbeddedOptions& options, world::Policy* keeper);
  // A copy of `other` mid-trial (simulator, trial rules, world models, generators) whose keeper
  // is `keeper` (a copy of other's, for the keeper task): stepping one leaves the other as it was.
  EmbeddedEnvironment(const EmbeddedEnvironment& other, world::Policy* keeper);

  Status Reset() override;
  const world::WorldState& State() const override { return state_; }
  void Act(const world::Action& action) override { action_ = action; }
  world::TrialStatus Step() override;
  int trial_steps() const override { return trial_steps_; }
  const Status& last_error() const override { return error_; }
  const world::WorldState* KeeperState() const override {
    return keeper_ ? &keeper_state_ : nullptr;
  }

  const sim::World& world() const { return world_; }
  // Draws the simulator's noise from here on from `seed` (another sample of the same future).
  void ReseedNoise(uint64_t seed) { world_.rng().Seed(seed); }
  // The trial rules' view, e.g. who holds the ball (HFO's playerOnBall), for rewards.
  const TrialReferee& referee() const { return referee_; }
  // Without fullstate: the offense agent's world model.
  const WorldModel* offense_model() const { return offense_model_ ? &*offense_model_ : nullptr; }

 private:
  void Apply(sim::PlayerId id, const ServerCommand& c);
  // Sends `c` and, without fullstate, the neck turn to the ball.
  void Command(sim::PlayerId id, const ServerCommand& c, WorldModel* model);
  void Observe();
  void See(sim::PlayerId id, WorldModel* model, world::WorldState* out);

  EmbeddedOptions options_;
  sim::World world_;
  TrialReferee referee_;
  world::Policy* keeper_;
  sim::PlayerId offense_ = -1;
  sim::PlayerId goalie_ = -1;
  world::WorldState state_;
  world::WorldState keeper_state_;
  world::Action action_;
  std::array<RefereePlayer, 2> referee_players_{};
  int trial_steps_ = 0;
  bool in_trial_ = false;
  Status error_;
  std::optional<protocol::VisualSensor> sensor_;  // without fullstate
  std::optional<WorldModel> offense_model_;
  std::optional<WorldModel> keeper_model_;
  std::vector<sim::PlayerId> due_;  // the sees due this cycle
  rcss::SenseBody sense_body_;
  rcss::See see_;
  // HFO's team names, as the sees print them (the see's team views point here).
  const std::string offense_team_ = "base_left";
  const std::string defense_team_ = "base_right";
};

}  // namespace mimic::env
