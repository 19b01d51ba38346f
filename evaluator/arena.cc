#include "evaluator/arena.h"

#include "common/core/rng.h"
#include "common/env/embedded_environment.h"
#include "common/env/rcss_environment.h"
#include "common/policies/factory.h"

namespace mimic::evaluator {

uint64_t PolicySeed(uint64_t seed) { return Rng::DeriveSeed(seed, 2); }

Status CheckArenaOptions(const ArenaOptions& options) {
  if (options.server.empty()) return Status::Ok();
  env::RcssOptions rcss;
  MIMIC_RETURN_IF_ERROR(env::ParseServerAddress(options.server, &rcss));
  if (options.no_noise) {
    return Status::InvalidArgument(
        "--no-noise is a server setting with --server (server::player_rand=0 ...)");
  }
  return Status::Ok();
}

Result<Arena> MakeArena(const ArenaOptions& options) {
  MIMIC_RETURN_IF_ERROR(CheckArenaOptions(options));
  Arena arena;
  env::TrialConfig trial;
  trial.seed = options.seed;
  if (options.task == env::Task::kKeeper) {
    arena.keeper = policies::MakeKeeper(Rng::DeriveSeed(options.seed, 3));
  }
  if (options.server.empty()) {
    env::EmbeddedOptions embedded;
    embedded.task = options.task;
    embedded.trial = trial;
    embedded.sim_seed = Rng::DeriveSeed(options.seed, 1);
    if (options.no_noise) embedded.params.DisableNoise();
    arena.environment = std::make_unique<env::EmbeddedEnvironment>(embedded, arena.keeper.get());
    return arena;
  }
  env::RcssOptions rcss;
  rcss.task = options.task;
  rcss.trial = trial;
  MIMIC_RETURN_IF_ERROR(env::ParseServerAddress(options.server, &rcss));
  auto remote = env::RcssEnvironment::Create(rcss, arena.keeper.get());
  if (!remote.ok()) return remote.status();
  arena.environment = std::move(*remote);
  return arena;
}

}  // namespace mimic::evaluator
