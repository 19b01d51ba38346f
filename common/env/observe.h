// Builds an agent's WorldState (its own frame) from what the server sends each cycle: fullstate
// (global positions, velocities, angles, stamina, flags) and sense_body (collisions, tackle and
// foul locks). Both environments go through here: the UDP one with parsed messages, the embedded
// one with the same structs built in-process (sim/protocol/observation.h), so they observe
// identically.
#pragma once

#include "common/rcss/server_messages.h"
#include "common/world/world_state.h"
#include "sim/world.h"

namespace mimic::env {

enum class ObservationPrecision : uint8_t {
  kExact,      // full double precision (embedded only; fastest)
  kFullstate,  // rounded to fullstate's 6 significant digits, as a client reading the text sees
};

// Rounds as fullstate's printing and a client's parsing do (%g with 6 significant digits).
double RoundLikeFullstate(double v);
void RoundLikeFullstate(rcss::Fullstate* fullstate);

// REQUIRES: the fullstate lists the player (side, unum). A right-side agent's view is mirrored.
// Returns false when the player is not in the fullstate.
bool ToWorldState(const rcss::Fullstate& fullstate, const rcss::SenseBody& sense_body,
                  soccer::Side side, int unum, world::WorldState* out);

world::GameMode ToGameMode(soccer::PlayMode mode);

// The view of player `id` straight from the simulator, through the same fullstate and sense_body
// structs a server would send.
void ObserveWorld(const sim::World& world, sim::PlayerId id, ObservationPrecision precision,
                  world::WorldState* out);

}  // namespace mimic::env
