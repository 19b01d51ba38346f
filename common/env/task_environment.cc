#include "common/env/task_environment.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "common/env/embedded_environment.h"
#include "common/env/rcss_player_environment.h"
#include "common/policies/factory.h"
#include "common/policies/keeper.h"
#include "common/soccer/player_types.h"
#include "common/storage/atomic_file.h"

namespace mimic::env {
namespace {

// A trial status in a file name: "goal", "captured", "out_of_bounds", "out_of_time".
const char* StatusFileName(world::TrialStatus status) {
  switch (status) {
    case world::TrialStatus::kGoal:
      return "goal";
    case world::TrialStatus::kCapturedByDefense:
      return "captured";
    case world::TrialStatus::kOutOfBounds:
      return "out_of_bounds";
    case world::TrialStatus::kOutOfTime:
      return "out_of_time";
    default:
      return "server_down";
  }
}

// The connection options of --server (its address parsed), or the error of options that do not
// fit. REQUIRES !options.server.empty().
Result<RcssOptions> ServerOptionsOf(const TaskOptions& options) {
  RcssOptions rcss;
  rcss.task = options.task;
  rcss.fullstate = !options.no_fullstate;
  MIMIC_RETURN_IF_ERROR(ParseServerAddress(options.server, &rcss));
  if (options.no_noise) {
    return Status::InvalidArgument(
        "--no-noise is a server setting with --server (server::player_rand=0 ...)");
  }
  if (!options.record_games.empty()) {
    return Status::InvalidArgument(
        "--record-games records the embedded simulator; with --server, ask the server for its "
        "game log (mimic-server or rcssserver: server::game_logging=true "
        "server::game_log_dir=DIR)");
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
  bool trainer_taken = false;
  auto remote = RcssEnvironment::Create(*rcss, t->keeper_.get(), &trainer_taken);
  if (remote.ok()) {
    t->env_ = std::move(*remote);
    return t;
  }
  if (!trainer_taken) return remote.status();
  // An HFO launcher's trainer holds the port: play as its offense player.
  t->keeper_.reset();
  RcssPlayerOptions player;
  player.host = rcss->host;
  player.port = rcss->port;
  player.fullstate = rcss->fullstate;
  auto joined = RcssPlayerEnvironment::Create(player);
  if (!joined.ok()) return joined.status();
  const HfoSetup& setup = (*joined)->setup();
  if (setup.num_offense != 1 || setup.num_defense < 0 || setup.num_defense > 1) {
    return Status::Unimplemented("the launcher's game has " + std::to_string(setup.num_offense) +
                                 " offense and " + std::to_string(setup.num_defense) +
                                 " defense players; mimic's tasks are 1v0 and 1v1 (the keeper)");
  }
  const Task task = setup.num_defense == 1 ? Task::kKeeper : Task::kEmptyGoal;
  if (task != options.task) {
    spdlog::info("event=task_from_launcher asked={} launcher={}", TaskName(options.task),
                 TaskName(task));
  }
  t->options_.task = task;
  t->player_ = joined->get();
  t->env_ = std::move(*joined);
  return t;
}

Status TaskEnvironment::Reset() {
  trial_id_ = next_trial_id_++;
  seeds_ = SeedsFor(options_.seed, options_.stream, trial_id_);
  if (options_.server.empty()) Build(seeds_);  // a fresh simulator and keeper: k depends on k
  MIMIC_RETURN_IF_ERROR(env_->Reset());
  if (!options_.record_games.empty() && recording_error_.ok()) {
    const sim::World& world = static_cast<const EmbeddedEnvironment&>(*env_).world();
    recording_ = std::make_unique<protocol::GameLog>(6, false);
    // The embedded world plays the default type; the header lists the 18 types a server of
    // this seed would draw, as rcssserver's logs always do.
    const uint64_t player_seed = seeds_.simulator & 0x7fffffff;
    recording_->Begin(world.params(), player_seed,
                      soccer::DrawPlayerTypes(world.params(), world.params().player,
                                              static_cast<uint32_t>(player_seed)));
    recording_->AfterStep(world, Teams());
  }
  if (player_) {  // the launcher's trainer numbers the trials
    trial_id_ = player_->trial_id();
    seeds_ = SeedsFor(options_.seed, options_.stream, trial_id_);
  }
  return Status::Ok();
}

world::TrialStatus TaskEnvironment::Step() {
  const world::TrialStatus status = env_->Step();
  if (recording_) RecordStep(status);
  return status;
}

protocol::TeamNames TaskEnvironment::Teams() const {
  // HFO's team names; the keeper task has a right team.
  return {"base_left", options_.task == Task::kKeeper ? "base_right" : ""};
}

void TaskEnvironment::RecordStep(world::TrialStatus status) {
  const sim::World& world = static_cast<const EmbeddedEnvironment&>(*env_).world();
  recording_->AfterStep(world, Teams());
  if (status == world::TrialStatus::kInGame) return;
  recording_->End(world, Teams(), std::nullopt);
  const std::string dir = options_.record_games + "/" + options_.record_prefix;
  const std::string path =
      fmt::format("{}trial-{:06d}-{}.rcg", dir, trial_id_, StatusFileName(status));
  std::string text = recording_->TakeGame();
  recording_.reset();
  storage::FileSystem* fs = storage::FileSystem::Default();
  Status st = fs->CreateDirs(path.substr(0, path.rfind('/')));
  // Not acknowledged data: no fsync; the atomic rename still never leaves half a log.
  if (st.ok()) st = storage::ReplaceFileAtomically(path, text, {.sync = false}, fs);
  if (!st.ok()) {
    recording_error_ = Status::IoError("--record-games: " + st.message());
    last_recording_.clear();
    return;
  }
  last_recording_ = path;
}

std::unique_ptr<TaskEnvironment> TaskEnvironment::Fork() const {
  const EmbeddedEnvironment* here = embedded();
  if (here == nullptr) return nullptr;
  std::unique_ptr<TaskEnvironment> fork(new TaskEnvironment(options_, next_trial_id_));
  fork->options_.record_games.clear();
  fork->trial_id_ = trial_id_;
  fork->seeds_ = seeds_;
  if (keeper_) {
    // The only keeper the embedded task builds (Build); its state is a plain value.
    fork->keeper_ =
        std::make_unique<policies::Keeper>(static_cast<const policies::Keeper&>(*keeper_));
  }
  fork->env_ = std::make_unique<EmbeddedEnvironment>(*here, fork->keeper_.get());
  return fork;
}

void TaskEnvironment::ReseedNoise(uint64_t seed) {
  if (options_.server.empty()) static_cast<EmbeddedEnvironment&>(*env_).ReseedNoise(seed);
}

const EmbeddedEnvironment* TaskEnvironment::embedded() const {
  return options_.server.empty() ? static_cast<const EmbeddedEnvironment*>(env_.get()) : nullptr;
}

void TaskEnvironment::Build(const TrialSeeds& seeds) {
  env_.reset();  // before the keeper it points to
  keeper_ = options_.task == Task::kKeeper ? policies::MakeKeeper(seeds.keeper) : nullptr;
  EmbeddedOptions embedded;
  embedded.task = options_.task;
  embedded.trial.seed = seeds.placement;
  embedded.sim_seed = seeds.simulator;
  if (options_.no_noise) embedded.params.DisableNoise();
  embedded.fullstate = !options_.no_fullstate;
  env_ = std::make_unique<EmbeddedEnvironment>(embedded, keeper_.get());
}

}  // namespace mimic::env
