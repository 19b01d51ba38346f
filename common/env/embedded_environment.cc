#include "common/env/embedded_environment.h"

#include <algorithm>

#include "sim/protocol/observation.h"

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
  if (!options.fullstate) {
    // As mimic's UDP client asks without fullstate: protocol 15, (synch_see), narrow view.
    sensor_.emplace(world_.params(), options.sim_seed);
    auto sighted = [&](sim::PlayerId id, bool goalie, const std::string& team) {
      sensor_->Connect(id, 15.0, world_.steps());
      sensor_->SynchSee(id, 0);
      world_.ChangeView(id, 0, true, sensor_->visible_angle(id));
      WorldModelOptions o;
      o.side = world_.player(id).side;
      o.unum = world_.player(id).unum;
      o.goalie = goalie;
      o.team = team;
      return WorldModel(world_.params(), o);
    };
    offense_model_.emplace(sighted(offense_, false, offense_team_));
    if (keeper_) keeper_model_.emplace(sighted(goalie_, true, defense_team_));
  }
}

EmbeddedEnvironment::EmbeddedEnvironment(const EmbeddedEnvironment& other, world::Policy* keeper)
    : EmbeddedEnvironment(other) {
  keeper_ = other.keeper_ ? keeper : nullptr;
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
  if (offense_model_) offense_model_->Commanded(ServerCommand{});
  if (keeper_model_) keeper_model_->Commanded(ServerCommand{});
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
  Command(offense_, offense_cmd, offense_model_ ? &*offense_model_ : nullptr);
  if (keeper_) Command(goalie_, keeper_cmd, keeper_model_ ? &*keeper_model_ : nullptr);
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

void EmbeddedEnvironment::Command(sim::PlayerId id, const ServerCommand& c, WorldModel* model) {
  Apply(id, c);
  if (!model) return;
  const double neck = model->NeckMoment(c);
  if (neck != 0.0) world_.TurnNeck(id, neck);
  model->Commanded(c);
}

void EmbeddedEnvironment::See(sim::PlayerId id, WorldModel* model, world::WorldState* out) {
  protocol::MakeSenseBody(world_, id, 15.0, &sense_body_);
  const bool seen = std::find(due_.begin(), due_.end(), id) != due_.end();
  if (seen) sensor_->Build(world_, id, offense_team_, defense_team_, &see_);
  model->Update(sense_body_, seen ? &see_ : nullptr, ToGameMode(world_.play_mode()), out);
}

void EmbeddedEnvironment::Observe() {
  const bool last = state_.last_action_success;
  if (sensor_) {
    // The sees of synch_see clients come right after the step (visual.h).
    sensor_->Due(protocol::VisualSensor::Moment::kAfterStep, world_.steps(), &due_);
    See(offense_, &*offense_model_, &state_);
    if (keeper_) See(goalie_, &*keeper_model_, &keeper_state_);
  } else {
    ObserveWorld(world_, offense_, options_.precision, &state_);
    if (keeper_) ObserveWorld(world_, goalie_, options_.precision, &keeper_state_);
  }
  state_.last_action_success = last;
}

}  // namespace mimic::env
