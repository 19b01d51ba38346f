#include "common/env/rcss_environment.h"

#include <spdlog/spdlog.h>

#include <charconv>

namespace mimic::env {
Status ParseServerAddress(std::string_view text, RcssOptions* options) {
  const size_t colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 >= text.size()) {
    return Status::InvalidArgument("--server: '" + std::string(text) + "' is not HOST:PORT");
  }
  int port = 0;
  const std::string_view p = text.substr(colon + 1);
  auto [end, ec] = std::from_chars(p.data(), p.data() + p.size(), port);
  if (ec != std::errc() || end != p.data() + p.size() || port <= 0 || port >= 65535) {
    return Status::InvalidArgument("--server: '" + std::string(p) + "' is not a port number");
  }
  options->host = std::string(text.substr(0, colon));
  options->port = port;
  options->coach_port = port + 1;
  return Status::Ok();
}

RcssEnvironment::RcssEnvironment(const RcssOptions& options, world::Policy* keeper)
    : options_(options), keeper_(options.task == Task::kKeeper ? keeper : nullptr), referee_(options.trial) {}

RcssEnvironment::~RcssEnvironment() {
  // Best effort: a server that is gone already needs no goodbye.
  if (offense_) (void)offense_->Bye();
  if (goalie_) (void)goalie_->Bye();
  if (trainer_) (void)trainer_->Bye();
}

Result<std::unique_ptr<RcssEnvironment>> RcssEnvironment::Create(const RcssOptions& options,
                                                                 world::Policy* keeper,
                                                                 bool* trainer_taken) {
  if (options.task == Task::kKeeper && !keeper) {
    return Status::InvalidArgument("the keeper task needs a keeper policy");
  }
  std::unique_ptr<RcssEnvironment> env(new RcssEnvironment(options, keeper));
  MIMIC_RETURN_IF_ERROR(env->Connect(trainer_taken));
  return env;
}

Status RcssEnvironment::Connect(bool* trainer_taken) {
  // The trainer first: when an HFO launcher's trainer holds the port, the caller plays as a
  // player only (RcssPlayerEnvironment) and must not have taken a player's place here.
  auto trainer = RcssTrainer::Connect(
      {options_.host, options_.coach_port, 15.0, options_.timeout_ms}, trainer_taken);
  if (!trainer.ok()) return trainer.status();
  trainer_.emplace(std::move(*trainer));
  ConnectOptions player{options_.host, options_.port, 15.0, options_.timeout_ms,
                        !options_.fullstate};
  auto offense = RcssPlayer::Connect(player, options_.offense_team, false);
  if (!offense.ok()) return offense.status();
  offense_.emplace(std::move(*offense));
  if (offense_->side() != soccer::Side::kLeft) {
    return Status::FailedPrecondition("the server gave the offense the right side: another team is connected");
  }
  params_ = offense_->server_params();
  auto require = [](bool ok, const char* flag) {
    return ok ? Status::Ok()
              : Status::FailedPrecondition(std::string("the server must run with ") + flag +
                                           " for HFO trials through its trainer");
  };
  MIMIC_RETURN_IF_ERROR(require(params_.synch_mode, "server::synch_mode=true"));
  MIMIC_RETURN_IF_ERROR(require(params_.coach && !params_.coach_w_referee,
                                "server::coach=true server::coach_w_referee=false (no referees)"));
  if (options_.fullstate)
    MIMIC_RETURN_IF_ERROR(require(params_.fullstate_l, "server::fullstate_l=true"));
  if (keeper_) {
    if (options_.fullstate)
      MIMIC_RETURN_IF_ERROR(require(params_.fullstate_r, "server::fullstate_r=true"));
    auto goalie = RcssPlayer::Connect(player, options_.defense_team, true);
    if (!goalie.ok()) return goalie.status();
    goalie_.emplace(std::move(*goalie));
  }
  if (!options_.fullstate) {
    offense_model_.emplace(params_, WorldModelOptions{offense_->side(), offense_->unum(), false,
                                                      options_.offense_team, true});
    if (goalie_) {
      keeper_model_.emplace(params_, WorldModelOptions{goalie_->side(), goalie_->unum(), true,
                                                       options_.defense_team, true});
    }
  }

  // Catch up with the server. While the clients connected one by one, the server (synch mode)
  // waited for (done)s that could not come and moved on after its 1.25 s timeout, so a newer
  // cycle may still be in flight: taking only what is queued then left a client answering each
  // (think) one cycle late for the whole run. So read until the line has been quiet for
  // kConnectQuietMs (far below the timeout, and nothing else makes the server move on); one
  // common cycle then puts every client in step.
  constexpr int kConnectQuietMs = 60;
  MIMIC_RETURN_IF_ERROR(offense_->AwaitThink(options_.timeout_ms, kConnectQuietMs));
  if (goalie_) MIMIC_RETURN_IF_ERROR(goalie_->AwaitThink(options_.timeout_ms, kConnectQuietMs));
  MIMIC_RETURN_IF_ERROR(trainer_->AwaitThink(options_.timeout_ms, kConnectQuietMs));
  MIMIC_RETURN_IF_ERROR(Cycle("", ""));
  spdlog::info("event=rcss_connected host={} port={} task={} offense_unum={}{}", options_.host, options_.port,
               TaskName(options_.task), offense_->unum(),
               goalie_ ? " keeper_unum=" + std::to_string(goalie_->unum()) : std::string());
  return Status::Ok();
}

Status RcssEnvironment::Cycle(const std::string& offense_cmd, const std::string& keeper_cmd) {
  // In synch mode nothing but replies arrives before our (done), unless the server gave up
  // waiting (1.25 s, e.g. on a machine too busy to run us) and started the next cycle. Answering
  // the old (think) then would leave us a cycle behind for good, so take the newer cycle now
  // and answer that one (this cycle's commands were chosen a cycle early, once).
  for (auto* client : {&offense_, &goalie_}) {
    if (!*client) continue;
    Result<bool> moved_on = (*client)->TakeQueued();
    if (!moved_on.ok()) return moved_on.status();
    if (*moved_on) {
      ++resyncs_;
      spdlog::warn("event=rcss_resync client={} time={} resyncs={}", client == &offense_ ? "offense" : "keeper",
                   (*client)->fullstate().time, resyncs_);
    }
  }
  if (Result<bool> moved_on = trainer_->TakeQueued(); !moved_on.ok()) return moved_on.status();
  MIMIC_RETURN_IF_ERROR(offense_->SendAndDone(offense_cmd));
  if (goalie_) MIMIC_RETURN_IF_ERROR(goalie_->SendAndDone(keeper_cmd));
  MIMIC_RETURN_IF_ERROR(trainer_->Done());
  MIMIC_RETURN_IF_ERROR(offense_->AwaitThink(options_.timeout_ms));
  if (goalie_) MIMIC_RETURN_IF_ERROR(goalie_->AwaitThink(options_.timeout_ms));
  MIMIC_RETURN_IF_ERROR(trainer_->AwaitThink(options_.timeout_ms));
  for (const std::string& e : trainer_->TakeErrors()) spdlog::warn("event=trainer_error reply={}", e);
  for (const std::string& e : offense_->TakeErrors()) spdlog::debug("event=offense_error reply={}", e);
  return Status::Ok();
}

Status RcssEnvironment::Observe() {
  if (offense_model_) {
    offense_model_->Update(offense_->sense_body(), offense_->TakeSee(),
                           ToGameMode(offense_->play_mode()), &state_);
    if (keeper_model_) {
      keeper_model_->Update(goalie_->sense_body(), goalie_->TakeSee(),
                            ToGameMode(goalie_->play_mode()), &keeper_state_);
    }
    return Status::Ok();
  }
  if (!offense_->has_fullstate() ||
      !ToWorldState(offense_->fullstate(), offense_->sense_body(), offense_->side(), offense_->unum(), &state_)) {
    return Status::FailedPrecondition("no fullstate of the offense player: is server::fullstate_l on?");
  }
  if (goalie_ && (!goalie_->has_fullstate() ||
                  !ToWorldState(goalie_->fullstate(), goalie_->sense_body(), goalie_->side(), goalie_->unum(),
                                &keeper_state_))) {
    return Status::FailedPrecondition("no fullstate of the keeper: is server::fullstate_r on?");
  }
  return Status::Ok();
}

world::TrialStatus RcssEnvironment::Fail(Status st) {
  error_ = std::move(st);
  in_trial_ = false;
  return world::TrialStatus::kServerDown;
}

Status RcssEnvironment::Reset() {
  if (!playing_) {
    MIMIC_RETURN_IF_ERROR(trainer_->Command("(start)"));
    MIMIC_RETURN_IF_ERROR(trainer_->Command("(change_mode play_on)"));
    MIMIC_RETURN_IF_ERROR(Cycle("", ""));
    playing_ = true;
  }
  std::vector<std::pair<int, bool>> defense;
  if (goalie_) defense.push_back({goalie_->unum(), true});
  const Placement placement = referee_.NextPlacement({offense_->unum()}, defense);
  for (const Placement::Player& p : placement.players) {
    const bool left = p.side == soccer::Side::kLeft;
    const RcssPlayer& client = left ? *offense_ : *goalie_;
    // Keep the body angle, as HFO's referee does: the fullstate's global body in degrees (the
    // trainer's see_global without fullstate).
    double body = 0.0;
    if (options_.fullstate) {
      for (const rcss::FullstatePlayer& f : client.fullstate().active_players()) {
        if (f.side == client.side() && f.unum == client.unum()) body = f.body;
      }
    } else {
      const std::string& team = left ? options_.offense_team : options_.defense_team;
      for (const rcss::VisualPlayer& v : trainer_->see_global().active_players()) {
        if (v.team == team && v.unum == client.unum()) body = v.body;
      }
    }
    rcss::trainer::MovePlayer move{left ? options_.offense_team : options_.defense_team, p.unum, p.pos, body,
                                   Vec2{}};
    MIMIC_RETURN_IF_ERROR(trainer_->Command(rcss::ToText(rcss::trainer::Command(move))));
  }
  const rcss::trainer::MoveBall ball{placement.ball, 0.0, Vec2{}};
  MIMIC_RETURN_IF_ERROR(trainer_->Command(rcss::ToText(rcss::trainer::Command(ball))));
  MIMIC_RETURN_IF_ERROR(trainer_->Command("(recover)"));
  if (offense_model_) offense_model_->Commanded(ServerCommand{});
  if (keeper_model_) keeper_model_->Commanded(ServerCommand{});
  MIMIC_RETURN_IF_ERROR(Cycle("", ""));  // the dead cycle
  MIMIC_RETURN_IF_ERROR(Observe());
  referee_.BeginTrial(state_.cycle, Truth().ball);
  if (keeper_) keeper_->BeginTrial();
  trial_steps_ = 0;
  in_trial_ = true;
  state_.last_action_success = false;
  action_ = world::Action::Noop();
  error_ = Status::Ok();
  return Status::Ok();
}

world::TrialStatus RcssEnvironment::Step() {
  if (!in_trial_) return Fail(Status::FailedPrecondition("Step() outside a trial: call Reset() first"));
  bool success = false;
  const ServerCommand offense = ToServerCommand(action_, state_, params_, &success);
  const std::string offense_cmd =
      offense_model_ ? CommandWithNeck(offense, &*offense_model_) : FormatCommand(offense);
  std::string keeper_cmd;
  if (keeper_) {
    const ServerCommand keeper =
        ToServerCommand(keeper_->Act(keeper_state_), keeper_state_, params_);
    keeper_cmd = keeper_model_ ? CommandWithNeck(keeper, &*keeper_model_) : FormatCommand(keeper);
  }
  if (Status st = Cycle(offense_cmd, keeper_cmd); !st.ok()) return Fail(st);
  if (Status st = Observe(); !st.ok()) return Fail(st);
  ++trial_steps_;
  state_.last_action_success = success;
  spdlog::trace("event=rcss_step time={} command={} self_x={} self_y={} body={} ball_x={} ball_y={}", state_.cycle,
                offense_cmd, state_.self.pos.x, state_.self.pos.y, state_.self.body_deg, state_.ball.pos.x,
                state_.ball.pos.y);
  action_ = world::Action::Noop();

  const world::TrialStatus status = referee_.Analyse(Truth());
  if (status != world::TrialStatus::kInGame) in_trial_ = false;
  return status;
}

RefereeView RcssEnvironment::Truth() {
  referee_players_.clear();
  if (options_.fullstate) {
    const rcss::Fullstate& fs = offense_->fullstate();
    for (const rcss::FullstatePlayer& p : fs.active_players()) {
      referee_players_.push_back({p.side, p.unum, p.goalie, p.pos});
    }
    return {fs.time, fs.mode == soccer::PlayMode::kPlayOn, fs.ball_pos, referee_players_.data(),
            static_cast<int>(referee_players_.size())};
  }
  const rcss::CoachVisual& v = trainer_->see_global();
  for (const rcss::VisualPlayer& p : v.active_players()) {
    const soccer::Side side =
        p.team == options_.offense_team ? soccer::Side::kLeft : soccer::Side::kRight;
    referee_players_.push_back({side, p.unum, p.goalie, p.pos});
  }
  SortForReferee(&referee_players_);  // as fullstate lists them
  return {v.time, offense_->play_mode() == soccer::PlayMode::kPlayOn, v.ball_pos,
          referee_players_.data(), static_cast<int>(referee_players_.size())};
}

}  // namespace mimic::env
