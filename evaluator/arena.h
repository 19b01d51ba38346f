// Where an evaluation plays: the environment (embedded, or a server with --server) and, for the
// keeper task, the keeper, seeded from one seed exactly as `mimic-evaluator --once` has always
// done (placements from seed, simulator noise from DeriveSeed(seed, 1), the keeper from
// DeriveSeed(seed, 3)), so a snapshot scores the same in the daemon and with --once.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "common/core/status.h"
#include "common/env/environment.h"
#include "common/world/policy.h"

namespace mimic::evaluator {

struct ArenaOptions {
  env::Task task = env::Task::kEmptyGoal;
  uint64_t seed = 1;
  std::string server;     // "host:port"; empty: the embedded simulator
  bool no_noise = false;  // embedded only: all simulator noise off
};

struct Arena {
  std::unique_ptr<world::Policy> keeper;  // declared first: it outlives the environment
  std::unique_ptr<env::Environment> environment;
};

// kInvalidArgument for options that do not fit: a bad server address, --no-noise with a server.
Status CheckArenaOptions(const ArenaOptions& options);

// CheckArenaOptions' error, or the server's when it cannot be reached or is misconfigured.
Result<Arena> MakeArena(const ArenaOptions& options);

// The seed of stochastic policies played in an arena of this seed (--once's DeriveSeed(seed, 2)).
uint64_t PolicySeed(uint64_t seed);

}  // namespace mimic::evaluator
