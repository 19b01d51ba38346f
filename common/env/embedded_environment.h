// EmbeddedEnvironment: the simulator core in-process, no sockets. Trials are run exactly as
// RcssEnvironment runs them through a server's trainer port (placements by trainer-style moves,
// then one dead cycle), so with noise off and ObservationPrecision::kFullstate both give the
// same trajectory for the same seeds.
#pragma once

#include <memory>

#include "common/env/command_layer.h"
#include "common/env/environment.h"
#include "common/env/observe.h"
#include "common/env/task.h"
#include "common/env/trial_referee.h"
#include "common/world/policy.h"
#include "sim/world.h"

namespace mimic::env {

struct EmbeddedOptions {
  Task task = Task::kEmptyGoal;
  soccer::ServerParams params;  // coach mode (referees off) is forced, as HFO's trainer needs
  TrialConfig trial;
  uint64_t sim_seed = 1;
  ObservationPrecision precision = ObservationPrecision::kExact;
};

class EmbeddedEnvironment final : public Environment {
 public:
  // `keeper` is required for Task::kKeeper and ignored otherwise; not owned, must outlive this.
  EmbeddedEnvironment(const EmbeddedOptions& options, world::Policy* keeper);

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
  // The trial rules' view, e.g. who holds the ball (HFO's playerOnBall), for rewards.
  const TrialReferee& referee() const { return referee_; }

 private:
  void Apply(sim::PlayerId id, const ServerCommand& c);
  void Observe();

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
};

}  // namespace mimic::env
