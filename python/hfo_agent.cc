#include "python/hfo_agent.h"

#include <cmath>
#include <utility>

#include "common/env/task.h"

namespace mimic::hfo {
namespace {

constexpr std::array<int, kNumHfoActions> kNumParams = {
    2, 1, 1, 2,  // DASH TURN TACKLE KICK
    3, 2, 2, 0,  // KICK_TO MOVE_TO DRIBBLE_TO INTERCEPT
    0, 0, 1, 0,  // MOVE SHOOT PASS DRIBBLE
    0, 0, 0, 0,  // CATCH NOOP QUIT REDUCE_ANGLE_TO_GOAL
    1, 0, 0, 0,  // MARK_PLAYER DEFEND_GOAL GO_TO_BALL REORIENT
};
constexpr std::array<const char*, kNumHfoActions> kActionNames = {
    "Dash",        "Turn",        "Tackle",     "Kick",
    "KickTo",      "MoveTo",      "DribbleTo",  "Intercept",
    "Move",        "Shoot",       "Pass",       "Dribble",
    "Catch",       "No-op",       "Quit",       "Reduce_Angle_To_Goal",
    "Mark_Player", "Defend_Goal", "Go_To_Ball", "Reorient"};

}  // namespace

int NumParams(int action) {
  return action >= 0 && action < kNumHfoActions ? kNumParams[static_cast<size_t>(action)] : -1;
}

std::string ActionToString(int action) {
  return action >= 0 && action < kNumHfoActions ? kActionNames[static_cast<size_t>(action)]
                                                : "Unknown";
}

std::string StatusToString(int status) {
  switch (status) {
    case kInGame:
      return "InGame";
    case kGoal:
      return "Goal";
    case kCapturedByDefense:
      return "CapturedByDefense";
    case kOutOfBounds:
      return "OutOfBounds";
    case kOutOfTime:
      return "OutOfTime";
    case kServerDown:
      return "ServerDown";
    default:
      return "Unknown";
  }
}

HfoStatus ToHfoStatus(world::TrialStatus status) {
  // mimic's TrialStatus mirrors HFO's status_t value for value (common/world/action.h).
  return static_cast<HfoStatus>(static_cast<int>(status));
}

Agent::Agent(const ConnectOptions& options, features::FeatureExtractor extractor)
    : options_(options),
      extractor_(std::move(extractor)),
      features_(static_cast<size_t>(extractor_.size()), 0.0f) {}

Result<std::unique_ptr<Agent>> Agent::Connect(const ConnectOptions& options,
                                              uint64_t first_trial_id, uint64_t trial_stride) {
  if (options.feature_set == kHighLevelFeatureSet) {
    return Status::Unimplemented(
        "HIGH_LEVEL_FEATURE_SET is not implemented: mimic has HFO's low-level features (the "
        "paper's), LOW_LEVEL_FEATURE_SET");
  }
  if (options.feature_set != kLowLevelFeatureSet) {
    return Status::InvalidArgument("feature_set " + std::to_string(options.feature_set) +
                                   " is neither LOW_LEVEL_FEATURE_SET (0) nor HIGH_LEVEL (1)");
  }
  if (options.play_goalie) {
    return Status::Unimplemented(
        "play_goalie is not supported: mimic's agents play offense (the keeper task's goalie "
        "is mimic's keeper)");
  }
  if (options.team_name != "base_left") {
    return Status::InvalidArgument("team_name '" + options.team_name +
                                   "': mimic's trainer plays the offense as base_left");
  }
  if (trial_stride < 1) return Status::InvalidArgument("trial stride must be at least 1");
  env::TaskOptions task;
  task.task = options.task;
  task.seed = options.seed;
  task.stream = env::kEvaluationStream;
  task.no_noise = options.no_noise;
  if (options.server_addr != "embedded") {
    if (options.server_port < 1 || options.server_port > 65534) {
      return Status::InvalidArgument("server_port " + std::to_string(options.server_port) +
                                     " is not a port (the trainer takes the next one)");
    }
    if (options.no_noise) {
      return Status::InvalidArgument(
          "noise=False is for the embedded back end: a server's noise is the server's "
          "(server::player_rand=0 ..., or mimic-hfo --deterministic)");
    }
    const std::string host = options.server_addr == "localhost" ? "127.0.0.1" : options.server_addr;
    task.server = host + ":" + std::to_string(options.server_port);
  }
  auto env = env::TaskEnvironment::Create(task, first_trial_id);
  if (!env.ok()) return env.status();
  // With a launcher, its trainer decides the task (as HFO's agents learn theirs from HFO_SETUP).
  ConnectOptions effective = options;
  effective.task = (*env)->options().task;
  auto extractor = features::FeatureExtractor::Create(
      env::FeatureSpecOf(effective.task, features::FeatureProfile::kPaper));
  if (!extractor.ok()) return extractor.status();
  std::unique_ptr<Agent> agent(new Agent(effective, std::move(*extractor)));
  agent->env_ = std::move(*env);
  agent->next_trial_id_ = first_trial_id;
  agent->trial_stride_ = trial_stride;
  MIMIC_RETURN_IF_ERROR(agent->StartTrial());
  return agent;
}

int Agent::num_opponents() const {
  return options_.task == env::Task::kKeeper ? 1 : 0;
}

Status Agent::StartTrial() {
  env_->set_next_trial_id(next_trial_id_);
  next_trial_id_ += trial_stride_;
  Status st = env_->Reset();
  if (!st.ok()) return st;
  on_ball_ = OnBall{};
  action_ = world::Action::Noop();
  Observe();
  return Status::Ok();
}

void Agent::Observe() {
  const world::WorldState& ws = env_->State();
  extractor_.Extract(ws, features_.data());
  // HFO's playerOnBall: the last player to kick the ball (the fullstate's kick flags).
  if (ws.self.kicked) on_ball_ = {kLeft, ws.self.unum > 0 ? ws.self.unum : 1};
  for (int i = 0; i < ws.num_opponents; ++i) {
    if (ws.opponents[static_cast<size_t>(i)].kicked) {
      on_ball_ = {kRight, ws.opponents[static_cast<size_t>(i)].unum};
    }
  }
}

Status Agent::Act(int action, std::span<const double> params) {
  const int wanted = NumParams(action);
  if (wanted < 0)
    return Status::InvalidArgument("action " + std::to_string(action) + " is no HFO action");
  if (static_cast<int>(params.size()) != wanted) {
    return Status::InvalidArgument(
        "Incorrect number of params to act: Required " + std::to_string(wanted) + ", provided " +
        std::to_string(params.size()) + " (" + ActionToString(action) + ")");
  }
  for (double p : params) {
    if (!std::isfinite(p)) {
      return Status::InvalidArgument(ActionToString(action) + ": a parameter is not a number");
    }
  }
  switch (action) {
    case kDash:
      action_ = world::Action::Dash(params[0], params[1]);
      break;
    case kTurn:
      action_ = world::Action::Turn(params[0]);
      break;
    case kTackle:
      action_ = world::Action::Tackle(params[0]);
      break;
    case kKick:
      action_ = world::Action::Kick(params[0], params[1]);
      break;
    case kNoop:
      action_ = world::Action::Noop();
      break;
    case kQuit:
      // As HFO's agent leaving: the connection goes (saying (bye) to a server), and every later
      // step says SERVER_DOWN.
      env_.reset();
      down_ = true;
      break;
    default:
      return Status::Unimplemented(
          ActionToString(action) +
          " is not implemented: mimic has HFO's low-level actions (DASH, TURN, TACKLE, KICK), "
          "NOOP and QUIT; the mid- and high-level ones are HFO's agent2d behaviours");
  }
  return Status::Ok();
}

HfoStatus Agent::Step() {
  if (down_ || !env_) return kServerDown;
  env_->Act(action_);
  const world::TrialStatus status = env_->Step();
  if (status == world::TrialStatus::kServerDown) {
    error_ = env_->last_error();
    down_ = true;
    return kServerDown;
  }
  Observe();
  if (status == world::TrialStatus::kInGame) return kInGame;
  ++trials_done_;
  if (Status st = StartTrial(); !st.ok()) {
    error_ = st;
    down_ = true;
  }
  return ToHfoStatus(status);
}

}  // namespace mimic::hfo
