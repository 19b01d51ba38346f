#include "common/env/task_environment.h"

#include "common/env/embedded_environment.h"
#include "common/policies/factory.h"

namespace mimic::env {
namespace {

// The connection options of --server (its address parsed), or the error of options that do not
// fit. REQUIRES !options.server.empty().
Result<RcssOptions> ServerOptionsOf(const TaskOptions& options) {
  RcssOptions rcss;
  rcss.task = options.task;
  MIMIC_RETURN_IF_ERROR(ParseServerAddress(options.server, &rcss));
  if (options.no_noise) {
    return Status::InvalidArgument(
        "--no-noise is a server setting with --server (server::player_rand=0 ...)");
  }
  return rcss;
}

}  // namespace

Status CheckTaskOptions(const TaskOptions& options) {
  return options.server.empty() ? Status::Ok() : ServerOptionsOf(options).status();
}

TaskEnvironment::TaskEnvironment(const TaskOptions& options, uint64_t first_trial_id)
    : options_(options), next_trial_id_(first_trial_id) {}

TaskEnvironment::~TaskEnvironment() = default;

Result<std::unique_ptr<TaskEnvironment>> TaskEnvironment::Create(const TaskOptions& options,
                                                                 uint64_t first_trial_id) {
  std::unique_ptr<TaskEnvironment> t(new TaskEnvironment(options, first_trial_id));
  const TrialSeeds first = SeedsFor(options.seed, options.stream, first_trial_id);
  if (options.server.empty()) {
    t->Build(first);  // so State() is defined before the first Reset()
    return t;
  }
  // One connection for every trial: placements and the keeper are seeded once.
  auto rcss = ServerOptionsOf(options);
  if (!rcss.ok()) return rcss.status();
  rcss->trial.seed = first.placement;
  if (options.task == Task::kKeeper) t->keeper_ = policies::MakeKeeper(first.keeper);
  auto remote = RcssEnvironment::Create(*rcss, t->keeper_.get());
  if (!remote.ok()) return remote.status();
  t->env_ = std::move(*remote);
  return t;
}

Status TaskEnvironment::Reset() {
  trial_id_ = next_trial_id_++;
  seeds_ = SeedsFor(options_.seed, options_.stream, trial_id_);
  if (options_.server.empty()) Build(seeds_);  // a fresh simulator and keeper: k depends on k
  return env_->Reset();
}

void TaskEnvironment::Build(const TrialSeeds& seeds) {
  env_.reset();  // before the keeper it points to
  keeper_ = options_.task == Task::kKeeper ? policies::MakeKeeper(seeds.keeper) : nullptr;
  EmbeddedOptions embedded;
  embedded.task = options_.task;
  embedded.trial.seed = seeds.placement;
  embedded.sim_seed = seeds.simulator;
  if (options_.no_noise) embedded.params.DisableNoise();
  env_ = std::make_unique<EmbeddedEnvironment>(embedded, keeper_.get());
}

}  // namespace mimic::env
