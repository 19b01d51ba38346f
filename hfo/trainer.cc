#include "hfo/trainer.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "common/env/hfo_messages.h"
#include "common/env/task.h"
#include "common/rcss/codec.h"

namespace mimic::launch {
namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

Trainer::Trainer(const TrainerOptions& options) : options_(options) {}

Trainer::~Trainer() {
  if (trainer_) (void)trainer_->Bye();
}

Result<std::unique_ptr<Trainer>> Trainer::Connect(const TrainerOptions& options) {
  if (options.defense_npcs < 0 || options.defense_npcs > 1) {
    return Status::InvalidArgument("defense NPCs: 0 (the empty goal) or 1 (the keeper)");
  }
  std::unique_ptr<Trainer> t(new Trainer(options));
  bool taken = false;
  auto trainer =
      env::RcssTrainer::Connect({options.host, options.port + 1, 15.0, options.timeout_ms}, &taken);
  if (!trainer.ok()) {
    if (taken) {
      return Status::FailedPrecondition("another trainer is on " + options.host + ":" +
                                        std::to_string(options.port + 1) + " (another launcher?)");
    }
    return trainer.status();
  }
  t->trainer_.emplace(std::move(*trainer));
  const soccer::ServerParams& p = t->trainer_->server_params();
  auto require = [](bool ok, const char* flag) {
    return ok ? Status::Ok()
              : Status::FailedPrecondition(std::string("the server must run with ") + flag);
  };
  MIMIC_RETURN_IF_ERROR(require(p.synch_mode, "server::synch_mode=true"));
  MIMIC_RETURN_IF_ERROR(require(!p.coach_w_referee, "server::coach_w_referee=false (no referees)"));
  MIMIC_RETURN_IF_ERROR(require(p.fullstate_l, "server::fullstate_l=true"));
  if (options.defense_npcs > 0)
    MIMIC_RETURN_IF_ERROR(require(p.fullstate_r, "server::fullstate_r=true"));
  // The server now waits for this trainer's (done): give it one at once rather than wait for a
  // (think) that would come only after the server's synch timeout.
  MIMIC_RETURN_IF_ERROR(t->Cycle());
  return t;
}

Status Trainer::Cycle() {
  if (Result<bool> moved_on = trainer_->TakeQueued(); !moved_on.ok()) return moved_on.status();
  MIMIC_RETURN_IF_ERROR(trainer_->Done());
  MIMIC_RETURN_IF_ERROR(trainer_->AwaitThink(options_.timeout_ms));
  for (const std::string& e : trainer_->TakeErrors())
    spdlog::warn("event=trainer_error reply={}", e);
  return Status::Ok();
}

bool Trainer::PlayersPresent() const {
  bool offense = false, keeper = options_.defense_npcs == 0;
  for (const rcss::VisualPlayer& p : trainer_->see_global().active_players()) {
    if (p.team == options_.offense_team && p.unum == 1) offense = true;
    if (p.team == options_.defense_team && p.unum == 1 && p.goalie) keeper = true;
  }
  return offense && keeper;
}

Status Trainer::Finish(const std::string& reason) {
  end_reason_ = reason;
  MIMIC_RETURN_IF_ERROR(trainer_->Command("(say " + std::string(env::kHfoFinished) + ")"));
  // One more cycle, so that every player hears it with that cycle's messages.
  Status st = Cycle();
  spdlog::info(
      "event=finished reason={} trials={} goals={} captured={} out_of_bounds={} out_of_time={} "
      "frames={}",
      reason, counts_.trials, counts_.goals, counts_.captured, counts_.out_of_bounds,
      counts_.out_of_time, counts_.frames);
  return st;
}

Status Trainer::PlaceTrial(uint64_t trial_id, std::optional<std::string> said_end) {
  // In one think phase: the last trial's status, the placement, (recover), the next trial's start.
  if (said_end) MIMIC_RETURN_IF_ERROR(trainer_->Command("(say " + *said_end + ")"));
  env::TrialConfig config = options_.trial;
  config.seed = env::SeedsFor(options_.seed, env::kEvaluationStream, trial_id).placement;
  referee_.emplace(config);
  std::vector<std::pair<int, bool>> defense;
  if (options_.defense_npcs > 0) defense.push_back({1, true});
  const env::Placement placement = referee_->NextPlacement({1}, defense);
  for (const env::Placement::Player& p : placement.players) {
    // Facing +x, as every player of a fresh simulator (the embedded back end's trials).
    const rcss::trainer::MovePlayer move{
        p.side == soccer::Side::kLeft ? options_.offense_team : options_.defense_team, p.unum,
        p.pos, 0.0, Vec2{}};
    MIMIC_RETURN_IF_ERROR(trainer_->Command(rcss::ToText(rcss::trainer::Command(move))));
  }
  const rcss::trainer::MoveBall ball{placement.ball, 0.0, Vec2{}};
  MIMIC_RETURN_IF_ERROR(trainer_->Command(rcss::ToText(rcss::trainer::Command(ball))));
  MIMIC_RETURN_IF_ERROR(trainer_->Command("(recover)"));
  const env::TrialStart start{trial_id, options_.trial.max_trial_time,
                              options_.trial.max_untouched_time};
  MIMIC_RETURN_IF_ERROR(trainer_->Command("(say " + env::TrialStartMessage(start) + ")"));
  MIMIC_RETURN_IF_ERROR(Cycle());  // the dead cycle
  const rcss::CoachVisual& v = trainer_->see_global();
  referee_->BeginTrial(v.time, v.ball_pos);
  trial_start_ = v.time;
  spdlog::debug("event=trial_start trial={} time={} ball_x={} ball_y={}", trial_id, v.time,
                placement.ball.x, placement.ball.y);
  return Status::Ok();
}

Status Trainer::Run(const std::function<bool()>& stop, std::FILE* progress) {
  auto say = [&](const std::string& line) {
    if (progress) {
      std::fprintf(progress, "%s\n", line.c_str());
      std::fflush(progress);
    }
  };
  say("Waiting for player-controlled agent " + options_.offense_team +
      "-0: server_port=" + std::to_string(options_.port) +
      ", server_addr=localhost, team_name=" + options_.offense_team + ", play_goalie=False");
  spdlog::info("event=waiting_for_players port={} defense_npcs={}", options_.port,
               options_.defense_npcs);
  const auto deadline = Clock::now() + std::chrono::duration<double>(options_.wait_timeout_s);
  // As HFO's trainer: the offense first, then the defense (the first team to connect gets the
  // left side, so the launcher starts the keeper only once the agent is on the field).
  bool offense_seen = false;
  while (!PlayersPresent()) {
    if (!offense_seen) {
      for (const rcss::VisualPlayer& p : trainer_->see_global().active_players()) {
        if (p.team == options_.offense_team && p.unum == 1) offense_seen = true;
      }
      if (offense_seen) say("Agent Connected: " + options_.offense_team + " 1");
    }
    if (stop()) return Finish("stopped");
    if (options_.wait_timeout_s > 0 && Clock::now() > deadline) {
      return Status::Unavailable("the players did not connect within " +
                                 std::to_string(options_.wait_timeout_s) + " s");
    }
    MIMIC_RETURN_IF_ERROR(Cycle());
  }
  if (!offense_seen) say("Agent Connected: " + options_.offense_team + " 1");
  env::HfoSetup setup;
  setup.offense_name = options_.offense_team;
  setup.defense_name = options_.defense_team;
  setup.num_defense = options_.defense_npcs;
  MIMIC_RETURN_IF_ERROR(trainer_->Command("(say " + env::HfoSetupMessage(setup) + ")"));
  MIMIC_RETURN_IF_ERROR(trainer_->Command("(start)"));
  MIMIC_RETURN_IF_ERROR(trainer_->Command("(change_mode play_on)"));
  MIMIC_RETURN_IF_ERROR(Cycle());
  say("Starting game");
  spdlog::info("event=start trials={} seed={} frames_per_trial={} untouched_time={}",
               options_.trials, options_.seed, options_.trial.max_trial_time,
               options_.trial.max_untouched_time);

  if (options_.trials == 0) return Finish("trials");
  first_frame_ = trainer_->see_global().time;
  MIMIC_RETURN_IF_ERROR(PlaceTrial(0, std::nullopt));
  std::vector<env::RefereePlayer> players;
  for (;;) {
    if (stop()) return Finish("stopped");
    MIMIC_RETURN_IF_ERROR(Cycle());
    const rcss::CoachVisual& v = trainer_->see_global();
    if (!PlayersPresent()) {
      spdlog::warn("event=player_left time={} trials={}", v.time, counts_.trials);
      say("Something necessary closed (a player left), exiting");
      return Finish("player_left");
    }
    players.clear();
    for (const rcss::VisualPlayer& p : v.active_players()) {
      const soccer::Side side =
          p.team == options_.offense_team ? soccer::Side::kLeft : soccer::Side::kRight;
      players.push_back({side, p.unum, p.goalie, p.pos});
    }
    env::SortForReferee(&players);
    // No referee changes the play mode with server::coach=true: after (change_mode play_on) it
    // stays play_on.
    const env::RefereeView view{v.time, true, v.ball_pos, players.data(),
                                static_cast<int>(players.size())};
    const world::TrialStatus status = referee_->Analyse(view);
    const bool out_of_frames = options_.frames >= 0 && v.time - first_frame_ >= options_.frames;
    if (status == world::TrialStatus::kInGame) {
      if (out_of_frames) return Finish("frames");
      continue;
    }
    const int64_t frames = v.time - trial_start_;
    ++counts_.trials;
    counts_.frames += frames;
    int unum = 1;
    switch (status) {
      case world::TrialStatus::kGoal:
        ++counts_.goals;
        counts_.goal_frames += frames;
        if (referee_->holder_side() == soccer::Side::kLeft) unum = referee_->holder_unum();
        break;
      case world::TrialStatus::kCapturedByDefense:
        ++counts_.captured;
        if (referee_->holder_side() == soccer::Side::kRight) unum = referee_->holder_unum();
        break;
      case world::TrialStatus::kOutOfBounds:
        ++counts_.out_of_bounds;
        break;
      default:
        ++counts_.out_of_time;
        break;
    }
    const std::string word = env::TrialEndMessage(status, unum);
    say("EndOfTrial: " + std::to_string(counts_.goals) + " / " + std::to_string(counts_.trials) +
        " " + std::to_string(v.time) + " " + word);
    spdlog::info("event=trial_end trial={} status={} frames={} trials={} goals={}",
                 counts_.trials - 1, world::TrialStatusName(status), frames, counts_.trials,
                 counts_.goals);
    if ((options_.trials > 0 && counts_.trials >= options_.trials) || out_of_frames) {
      MIMIC_RETURN_IF_ERROR(trainer_->Command("(say " + word + ")"));
      return Finish(out_of_frames ? "frames" : "trials");
    }
    MIMIC_RETURN_IF_ERROR(PlaceTrial(static_cast<uint64_t>(counts_.trials), word));
  }
}

void Trainer::PrintStats(std::FILE* out) const {
  const double n = static_cast<double>(counts_.trials);
  std::fprintf(
      out, "TotalFrames = %lld, AvgFramesPerTrial = %.1f, AvgFramesPerGoal = %.1f\n",
      static_cast<long long>(counts_.frames), n > 0 ? counts_.frames / n : std::nan(""),
      counts_.goals > 0 ? static_cast<double>(counts_.goal_frames) / counts_.goals : std::nan(""));
  std::fprintf(out, "Trials             : %lld\n", static_cast<long long>(counts_.trials));
  std::fprintf(out, "Goals              : %lld\n", static_cast<long long>(counts_.goals));
  std::fprintf(out, "Defense Captured   : %lld\n", static_cast<long long>(counts_.captured));
  std::fprintf(out, "Balls Out of Bounds: %lld\n", static_cast<long long>(counts_.out_of_bounds));
  std::fprintf(out, "Out of Time        : %lld\n", static_cast<long long>(counts_.out_of_time));
  std::fflush(out);
}

}  // namespace mimic::launch
