#include "common/env/embedded_environment.h"


namespace mimic::env {
namespace {

soccer::ServerParams TrainerParams(soccer::ServerParams p) {
  p.coach = true;  // HFO over a stock server: referees off, the trainer runs the trial (10.9)
  p.coach_w_referee = false;
  return p;
}

}  // namespace

EmbeddedEnvironment::EmbeddedEnvironment(const EmbeddedOptions& options, world::Policy* keeper)
    : options_(options),
      world_(TrainerParams(options.params), options.sim_seed),
      referee_(options.trial),
      keeper_(options.task == Task::kKeeper ? keeper : nullptr) {
  offense_ = *world_.AddPlayer(soccer::Side::kLeft, false);
  if (keeper_) goalie_ = *world_.AddPlayer(soccer::Side::kRight, true);
  world_.ChangePlayMode(soccer::PlayMode::kPlayOn);
}

Status EmbeddedEnvironment::Reset() {
  std::vector<std::pair<int, bool>> defense;
  if (keeper_) defense.push_back({1, true});
  const Placement placement = referee_.NextPlacement({1}, defense);
  // As the trainer does it: move with the current body angle and zero velocity, place the ball
  // at rest, recover everyone, then one dead cycle in which nobody acts.
  for (const Placement::Player& p : placement.players) {
    const sim::Player& cur = world_.player(sim::PlayerIndex(p.side, p.unum));
    // A trainer only knows the body angle as fullstate printed it.
    double body = Rad2Deg(cur.body_committed);
    if (options_.precision == ObservationPrecision::kFullstate) body = RoundLikeFullstate(body);
    world_.MovePlayer(p.side, p.unum, p.pos, body, Vec2{});
  }
  world_.MoveBall(placement.ball, {});
  world_.RecoverAll();
  world_.TakeRefereeMessages();
  world_.Step();
  referee_.BeginTrial(world_.time(), world_.ball().pos);
  if (keeper_) keeper_->BeginTrial();
  trial_steps_ = 0;
  in_trial_ = true;
  action_ = world::Action::Noop();
  state_.last_action_success = false;
  Observe();
  return Status::Ok();
}

void EmbeddedEnvironment::Apply(sim::PlayerId id, const ServerCommand& c) {
  switch (c.kind) {
    case ServerCommand::Kind::kNone: break;
    case ServerCommand::Kind::kDash: world_.Dash(id, c.power, c.direction); break;
    case ServerCommand::Kind::kTurn: world_.Turn(id, c.direction); break;
    case ServerCommand::Kind::kTackle: world_.Tackle(id, c.direction, c.foul); break;
    case ServerCommand::Kind::kKick: world_.Kick(id, c.power, c.direction); break;
    case ServerCommand::Kind::kCatch: world_.Catch(id, c.direction); break;
  }
}

world::TrialStatus EmbeddedEnvironment::Step() {
  if (!in_trial_) {
    error_ = Status::FailedPrecondition("Step() outside a trial: call Reset() first");
    return world::TrialStatus::kServerDown;
  }
  bool success = false;
  const ServerCommand offense_cmd = ToServerCommand(action_, state_, world_.params(), &success);
  ServerCommand keeper_cmd;
  if (keeper_) keeper_cmd = ToServerCommand(keeper_->Act(keeper_state_), keeper_state_, world_.params());
  Apply(offense_, offense_cmd);
  if (keeper_) Apply(goalie_, keeper_cmd);
  world_.Step();
  world_.TakeRefereeMessages();
  ++trial_steps_;
  state_.last_action_success = success;
  Observe();

  int n = 0;
  const sim::Player& o = world_.player(offense_);
  referee_players_[n++] = {soccer::Side::kLeft, o.unum, false, o.pos};
  if (keeper_) {
    const sim::Player& g = world_.player(goalie_);
    referee_players_[n++] = {soccer::Side::kRight, g.unum, true, g.pos};
  }
  const RefereeView view{world_.time(), world_.play_mode() == soccer::PlayMode::kPlayOn,
                         world_.ball().pos, referee_players_.data(), n};
  const world::TrialStatus status = referee_.Analyse(view);
  if (status != world::TrialStatus::kInGame) in_trial_ = false;
  action_ = world::Action::Noop();
  return status;
}

void EmbeddedEnvironment::Observe() {
  const bool last = state_.last_action_success;
  ObserveWorld(world_, offense_, options_.precision, &state_);
  state_.last_action_success = last;
  if (keeper_) ObserveWorld(world_, goalie_, options_.precision, &keeper_state_);
}

}  // namespace mimic::env
