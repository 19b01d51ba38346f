#include "common/env/rcss_player_environment.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "common/env/command_layer.h"
#include "common/env/observe.h"

namespace mimic::env {
namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

RcssPlayerEnvironment::RcssPlayerEnvironment(const RcssPlayerOptions& options) : options_(options) {
  if (options_.team.empty()) options_.team = options_.goalie ? "base_right" : "base_left";
}

RcssPlayerEnvironment::~RcssPlayerEnvironment() {
  if (player_) (void)player_->Bye();
}

Result<std::unique_ptr<RcssPlayerEnvironment>> RcssPlayerEnvironment::Create(
    const RcssPlayerOptions& options) {
  std::unique_ptr<RcssPlayerEnvironment> env(new RcssPlayerEnvironment(options));
  MIMIC_RETURN_IF_ERROR(env->Connect());
  return env;
}

Status RcssPlayerEnvironment::Connect() {
  auto player = RcssPlayer::Connect(
      {options_.host, options_.port, 15.0, options_.timeout_ms, !options_.fullstate}, options_.team,
      options_.goalie);
  if (!player.ok()) return player.status();
  player_.emplace(std::move(*player));
  params_ = player_->server_params();
  if (!params_.synch_mode) {
    return Status::FailedPrecondition("the server must run with server::synch_mode=true");
  }
  const bool left = player_->side() == soccer::Side::kLeft;
  if (left == options_.goalie) {
    return Status::FailedPrecondition("the server gave " + options_.team + " the " +
                                      (left ? "left" : "right") +
                                      " side: the offense must connect before the defense");
  }
  if (!options_.fullstate) {
    model_.emplace(params_, WorldModelOptions{player_->side(), player_->unum(), options_.goalie,
                                              options_.team, true});
  } else if (!(left ? params_.fullstate_l : params_.fullstate_r)) {
    return Status::FailedPrecondition(std::string("the server must run with server::fullstate_") +
                                      (left ? "l" : "r") + "=true");
  }
  // The server waits for a new player's (done) in the cycle it joined: give one at once rather
  // than wait for a (think) that would come only after the server's synch timeout.
  MIMIC_RETURN_IF_ERROR(Cycle(""));
  const auto deadline = Clock::now() + std::chrono::milliseconds(options_.trainer_timeout_ms);
  while (!have_setup_ && !finished_) {
    if (options_.trainer_timeout_ms > 0 && Clock::now() > deadline) {
      return Status::Unavailable("no HFO_SETUP from the trainer within " +
                                 std::to_string(options_.trainer_timeout_ms) + " ms");
    }
    MIMIC_RETURN_IF_ERROR(Cycle(""));
  }
  if (finished_) return Status::Unavailable("the trainer said HFO_FINISHED: no more trials");
  spdlog::info(
      "event=rcss_player_connected host={} port={} team={} unum={} goalie={} num_offense={} "
      "num_defense={}",
      options_.host, options_.port, options_.team, player_->unum(), options_.goalie,
      setup_.num_offense, setup_.num_defense);
  return Status::Ok();
}

Status RcssPlayerEnvironment::Cycle(const std::string& command) {
  // As RcssEnvironment::Cycle: a cycle the server started without us is the one to answer.
  Result<bool> moved_on = player_->TakeQueued();
  if (!moved_on.ok()) return moved_on.status();
  if (*moved_on) {
    ++resyncs_;
    spdlog::warn("event=rcss_resync client={} time={} resyncs={}",
                 options_.goalie ? "goalie" : "offense", player_->fullstate().time, resyncs_);
  }
  MIMIC_RETURN_IF_ERROR(player_->SendAndDone(command));
  MIMIC_RETURN_IF_ERROR(player_->AwaitThink(options_.timeout_ms));
  for (const std::string& e : player_->TakeErrors())
    spdlog::debug("event=player_error reply={}", e);
  Listen();
  return Status::Ok();
}

void RcssPlayerEnvironment::Listen() {
  for (const std::string& m : player_->TakeHeard()) {
    if (auto setup = ParseHfoSetup(m)) {
      setup_ = *setup;
      have_setup_ = true;
    } else if (auto start = ParseTrialStart(m)) {
      pending_start_ = *start;
    } else if (auto end = ParseTrialEnd(m)) {
      heard_end_ = *end;
    } else if (m == kHfoFinished) {
      finished_ = true;
    }
  }
  // The trainer's word on a trial our referee ended: it should be the same.
  if (own_end_ && heard_end_) {
    if (*own_end_ != *heard_end_) {
      ++disagreements_;
      spdlog::warn("event=status_disagreement trial={} own={} trainer={} disagreements={}",
                   trial_id_, world::TrialStatusName(*own_end_),
                   world::TrialStatusName(*heard_end_), disagreements_);
    }
    own_end_.reset();
    heard_end_.reset();
  }
}

Status RcssPlayerEnvironment::Observe() {
  if (model_) {
    model_->Update(player_->sense_body(), player_->TakeSee(), ToGameMode(player_->play_mode()),
                   &state_);
    return Status::Ok();
  }
  if (!player_->has_fullstate() || !ToWorldState(player_->fullstate(), player_->sense_body(),
                                                 player_->side(), player_->unum(), &state_)) {
    return Status::FailedPrecondition(
        "no fullstate for this player: is server::fullstate_" +
        std::string(player_->side() == soccer::Side::kLeft ? "l" : "r") + " on?");
  }
  return Status::Ok();
}

world::TrialStatus RcssPlayerEnvironment::Fail(Status st) {
  error_ = std::move(st);
  in_trial_ = false;
  return world::TrialStatus::kServerDown;
}

void RcssPlayerEnvironment::BeginTrial() {
  TrialConfig config;
  config.max_trial_time = pending_start_->frames_per_trial;
  config.max_untouched_time = pending_start_->untouched_time;
  if (!model_) {  // without fullstate the trainer's word ends the trial
    referee_.emplace(config);
    referee_->BeginTrial(player_->fullstate().time, player_->fullstate().ball_pos);
  }
  trial_id_ = pending_start_->trial_id;
  pending_start_.reset();
  heard_end_.reset();  // a status heard with the start belongs to the trial before
  trial_steps_ = 0;
  in_trial_ = true;
  dead_cycle_due_ = false;
  action_ = world::Action::Noop();
  state_.last_action_success = false;
}

Status RcssPlayerEnvironment::Reset() {
  if (!player_) return Status::FailedPrecondition("not connected");
  in_trial_ = false;
  const auto deadline = Clock::now() + std::chrono::milliseconds(options_.trainer_timeout_ms);
  // After a trial our referee ended, the trainer places the next one in the same cycle: answer
  // that cycle without a command (the dead cycle), and its start is heard in the next.
  if (dead_cycle_due_) {
    dead_cycle_due_ = false;
    MIMIC_RETURN_IF_ERROR(Cycle(""));
  }
  while (!pending_start_ && !finished_) {
    if (options_.trainer_timeout_ms > 0 && Clock::now() > deadline) {
      return Status::Unavailable("no trial from the trainer within " +
                                 std::to_string(options_.trainer_timeout_ms) + " ms");
    }
    MIMIC_RETURN_IF_ERROR(Cycle(""));
  }
  if (finished_ && !pending_start_)
    return Status::Unavailable("the trainer said HFO_FINISHED: no more trials");
  MIMIC_RETURN_IF_ERROR(Observe());
  BeginTrial();
  error_ = Status::Ok();
  return Status::Ok();
}

world::TrialStatus RcssPlayerEnvironment::Step() {
  if (!in_trial_)
    return Fail(Status::FailedPrecondition("Step() outside a trial: call Reset() first"));
  bool success = false;
  const ServerCommand body = ToServerCommand(action_, state_, params_, &success);
  const std::string command = model_ ? CommandWithNeck(body, &*model_) : FormatCommand(body);
  if (Status st = Cycle(command); !st.ok()) return Fail(st);
  if (Status st = Observe(); !st.ok()) return Fail(st);
  ++trial_steps_;
  state_.last_action_success = success;
  action_ = world::Action::Noop();

  if (pending_start_ || (finished_ && !referee_ && heard_end_)) {
    // The trainer ended the trial a cycle ago and this cycle is the next trial's first (or, the
    // last trial, its run is over): take its word (its status, said with the start), late.
    ++late_statuses_;
    const world::TrialStatus status = heard_end_.value_or(world::TrialStatus::kOutOfTime);
    // Without fullstate this is how every trial ends.
    spdlog::log(model_ ? spdlog::level::debug : spdlog::level::warn,
                "event=status_late trial={} status={} late_statuses={}", trial_id_,
                world::TrialStatusName(status), late_statuses_);
    heard_end_.reset();
    in_trial_ = false;
    return status;
  }
  if (finished_) {
    return Fail(
        Status::Unavailable("the trainer said HFO_FINISHED (its --frames ran out) during trial " +
                            std::to_string(trial_id_)));
  }
  if (!referee_) return world::TrialStatus::kInGame;  // the trainer's word, heard later
  const rcss::Fullstate& fs = player_->fullstate();
  referee_players_.clear();
  for (const rcss::FullstatePlayer& p : fs.active_players()) {
    referee_players_.push_back({p.side, p.unum, p.goalie, p.pos});
  }
  SortForReferee(&referee_players_);  // whatever order the server lists them in
  const RefereeView view{fs.time, fs.mode == soccer::PlayMode::kPlayOn, fs.ball_pos,
                         referee_players_.data(), static_cast<int>(referee_players_.size())};
  const world::TrialStatus status = referee_->Analyse(view);
  if (status != world::TrialStatus::kInGame) {
    in_trial_ = false;
    dead_cycle_due_ = true;
    own_end_ = status;
  }
  return status;
}

}  // namespace mimic::env
