// The agent-side command layer: how HFO turns a low-level Action into the one server command it
// sends (SPEC.md section 12.2): turn-inertia compensation, dash-direction quantization, power
// clamping and conservation, no kick when the ball is not kickable or the agent is frozen.
// Shared by the embedded and the UDP environments so both send exactly the same commands.
#pragma once

#include <string>

#include "common/soccer/server_params.h"
#include "common/world/action.h"
#include "common/world/world_state.h"

namespace mimic::env {

struct ServerCommand {
  enum class Kind : uint8_t { kNone, kDash, kTurn, kTackle, kKick, kCatch };
  Kind kind = Kind::kNone;
  double power = 0.0;      // dash, kick
  double direction = 0.0;  // dash, kick, tackle, catch (degrees); turn: the moment
  bool foul = false;       // tackle
};

// `params` are the values the server announced in server_param (C4: never hard-coded ones).
// The last-action success (SPEC.md 11.5) is returned in `success` when not null.
ServerCommand ToServerCommand(const world::Action& action, const world::WorldState& self,
                              const soccer::ServerParams& params, bool* success = nullptr);

// The rcssserver protocol text of a command, e.g. "(dash 100 -45)"; "" for kNone.
std::string FormatCommand(const ServerCommand& command);

// Whether the agent believes it can kick: distance <= kickable_area minus the feature buffer.
bool AgentKickable(const world::WorldState& self, const soccer::ServerParams& params);

}  // namespace mimic::env
