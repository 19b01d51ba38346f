// Builds an agent's WorldState (its own frame) from the simulator's full state, as fullstate
// reports it. Used by the embedded environment; the UDP environment builds the same view from
// the fullstate and sense_body messages.
#pragma once

#include "common/world/world_state.h"
#include "sim/world.h"

namespace mimic::env {

enum class ObservationPrecision : uint8_t {
  kExact,      // full double precision (fastest)
  kFullstate,  // rounded to fullstate's 6 significant digits, so an embedded agent decides
               // exactly as one reading fullstate from a server does
};

// Rounds as fullstate's printing and a client's parsing do (%g with 6 significant digits).
double RoundLikeFullstate(double v);

void ObserveWorld(const sim::World& world, sim::PlayerId self, ObservationPrecision precision,
                  world::WorldState* out);

world::GameMode ToGameMode(sim::PlayMode mode);

}  // namespace mimic::env
