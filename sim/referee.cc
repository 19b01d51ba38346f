// The referees of rcssserver 19 that mimic implements (SPEC.md section 7): time (halves and the
// end of normal time), free kicks and set plays (including goal kicks, drop balls and free-kick
// faults), touch (goals, kick-ins, corners, goal kicks) and catch (free kick, catch fault, back
// pass) and ball stuck (drop ball). Not implemented, each said in docs/SIMULATOR.md: offside,
// fouls and cards, illegal defense, extra time and penalty shoot-outs, keepaway.
// With server::coach=true (and not coach_w_referee) no referee runs at all, as in rcssserver.
//
// This file: the referees that watch the ball each cycle (time, ball stuck, free kicks, touch,
// catch) and the ball events they judge (kicks, touches, catches). The play-mode changes and
// set-play placements they award are in set_plays.cc.
#include <algorithm>
#include <cmath>
#include <string>

#include "common/soccer/physics.h"
#include "sim/pitch.h"
#include "sim/world.h"

namespace mimic::sim {
namespace {

constexpr int kAfterGoalWait = 50;
constexpr int kAfterFaultWait = 30;  // free-kick fault and catch fault
constexpr int kClearPlayerTime = 5;

// "goal_l_N". (Built with append: GCC 12 warns falsely about operator+ on a literal, bug 105329.)
std::string GoalMessage(const char* prefix, int score) {
  std::string s(prefix);
  s.append(std::to_string(score));
  return s;
}

}  // namespace

void World::RunReferees() {
  if (!params_.referees_on()) return;
  RefereeTime();
  RefereeBallStuck();
  RefereeFreeKick();
  RefereeTouch();
  RefereeCatch();
}

void World::RefereeTime() {
  const PlayMode pm = play_mode_;
  if (pm == PlayMode::kBeforeKickOff || pm == PlayMode::kTimeOver || soccer::IsStoppageMode(pm))
    return;
  const int half = params_.half_time_cycles();
  if (half <= 0) return;
  const int64_t normal_time = static_cast<int64_t>(half) * params_.nr_normal_halfs;
  if (time_ >= normal_time) {
    // mimic ends the game at the end of normal time: no extra time, no penalty shoot-out.
    Announce("time_up");
    SetPlayMode(PlayMode::kTimeOver);
    return;
  }
  if (time_ >= static_cast<int64_t>(half) * (half_time_count_ + 1)) {
    ++half_time_count_;
    const Side kick_off = half_time_count_ % 2 == 0 ? Side::kLeft : Side::kRight;
    Announce("half_time");
    catcher_ = -1;
    ball_.pos = {};
    ball_.vel = {};
    ball_.accel = {};
    kick_off_side_ = kick_off;
    SetPlayMode(PlayMode::kBeforeKickOff);
    time_ = static_cast<int64_t>(half) * half_time_count_;
    PlacePlayersInTheirField();
  }
}

// A ball that stays within ball_stuck_area of where it was for drop_ball_time cycles of play_on is
// dropped where it is.
void World::RefereeBallStuck() {
  if (params_.ball_stuck_area <= 0.0 || params_.drop_ball_time <= 0) return;
  if (play_mode_ != PlayMode::kPlayOn ||
      (ball_.pos - stuck_ball_pos_).SquaredLength() > params_.ball_stuck_area * params_.ball_stuck_area) {
    stuck_ball_pos_ = ball_.pos;
    stuck_counter_ = 0;
    return;
  }
  if (++stuck_counter_ >= params_.drop_ball_time) {
    stuck_ball_pos_ = ball_.pos;
    stuck_counter_ = 0;
    AwardDropBall(ball_.pos);
  }
}

void World::RefereeFreeKick() {
  const PlayMode pm = play_mode_;
  if (soccer::IsPenaltyShootOut(pm)) return;
  if (pm == PlayMode::kFreeKickFaultL || pm == PlayMode::kFreeKickFaultR) {
    const Side offender = pm == PlayMode::kFreeKickFaultL ? Side::kLeft : Side::kRight;
    ++after_free_kick_fault_time_;
    if (after_free_kick_fault_time_ > kAfterFaultWait - kClearPlayerTime) ClearPlayersFromBall(offender);
    if (after_free_kick_fault_time_ > kAfterFaultWait) {
      SetPlayMode(offender == Side::kLeft ? PlayMode::kFreeKickR : PlayMode::kFreeKickL);
    }
    return;
  }
  if (pm == PlayMode::kBackPassL || pm == PlayMode::kBackPassR ||
      pm == PlayMode::kCatchFaultL || pm == PlayMode::kCatchFaultR) {
    return;  // the catch referee's
  }
  if (soccer::IsGoalKick(pm)) {
    PlacePlayersForGoalKick();
    PlacePlayersInField();
    if (!InPenaltyArea(Side::kNeutral, ball_.pos, params_.ball_size)) {
      SetPlayMode(PlayMode::kPlayOn);
    } else if (!(kick_taken_ && params_.proper_goal_kicks)) {
      if (free_kick_timer_ > -1) --free_kick_timer_;
      if (free_kick_timer_ == 0) AwardDropBall(ball_.pos);
    }
    return;
  }
  if (pm != PlayMode::kPlayOn && pm != PlayMode::kBeforeKickOff && pm != PlayMode::kTimeOver &&
      !soccer::IsStoppageMode(pm)) {
    if (ball_.vel.x != 0.0 || ball_.vel.y != 0.0) SetPlayMode(PlayMode::kPlayOn);
  }
  PlacePlayersInField();
  const PlayMode now = play_mode_;
  if (now == pm && pm != PlayMode::kPlayOn && pm != PlayMode::kTimeOver &&
      !soccer::IsGoalKick(pm) && !soccer::IsStoppageMode(pm) && pm != PlayMode::kOffsideL &&
      pm != PlayMode::kOffsideR) {
    ClearPlayersFromBall(Opposite(kick_off_side_));
  }
  if (soccer::IsFreeKickLike(pm)) {
    if (free_kick_timer_ > -1) --free_kick_timer_;
    if (free_kick_timer_ == 0) AwardDropBall(ball_.pos);
  }
}

bool World::CrossedGoalLine(Side side, Vec2 prev) const {
  const Vec2 b = ball_.pos;
  const double line = soccer::kPitchHalfLength + params_.ball_size;
  const double mouth = params_.goal_width * 0.5 + soccer::kGoalPostRadius;
  if (prev.x == b.x) return false;
  if (std::fabs(b.x) <= line) return false;
  if (std::fabs(prev.x) > line) return false;
  if (static_cast<double>(side) * b.x >= 0) return false;
  if (std::fabs(prev.y) > mouth && std::fabs(prev.x) > soccer::kPitchHalfLength) return false;
  const double gradient = (b.y - prev.y) / (b.x - prev.x);
  const double offset = prev.y - gradient * prev.x;
  const double x = line * -static_cast<double>(side);
  return std::fabs(gradient * x + offset) <= mouth;
}

void World::RefereeTouch() {
  const PlayMode pm = play_mode_;
  const Vec2 prev = prev_ball_pos_;
  prev_ball_pos_ = ball_.pos;
  if (soccer::IsPenaltyShootOut(pm)) return;
  if (pm == PlayMode::kGoalL || pm == PlayMode::kGoalR) {
    if (++after_goal_time_ > kAfterGoalWait) {
      const bool left_scored = pm == PlayMode::kGoalL;
      PlaceBallForSetPlay(left_scored ? PlayMode::kKickOffR : PlayMode::kKickOffL,
                          left_scored ? Side::kRight : Side::kLeft, {});
      PlacePlayersInTheirField();
    }
    return;
  }
  if (pm == PlayMode::kTimeOver) return;

  const double line = soccer::kPitchHalfLength + params_.ball_size;
  if (std::fabs(ball_.pos.x) > line) {
    const Player* holder = catcher_ >= 0 ? &players_[catcher_] : nullptr;
    // A goal: Side::kLeft's goal is at x = -52.5, so crossing it scores for the right team.
    if ((!holder || holder->side == Side::kLeft) && CrossedGoalLine(Side::kLeft, prev)) {
      ++score_right_;
      Announce(GoalMessage("goal_r_", score_right_));
      after_goal_time_ = 0;
      ball_.vel = {};
      ball_.accel = {};
      kick_off_side_ = Side::kLeft;
      SetPlayMode(params_.golden_goal && time_ >= static_cast<int64_t>(params_.half_time_cycles()) *
                                                      params_.nr_normal_halfs
                      ? PlayMode::kTimeOver
                      : PlayMode::kGoalR);
      prev_ball_pos_ = ball_.pos;
      return;
    }
    if ((!holder || holder->side == Side::kRight) && CrossedGoalLine(Side::kRight, prev)) {
      ++score_left_;
      Announce(GoalMessage("goal_l_", score_left_));
      after_goal_time_ = 0;
      ball_.vel = {};
      ball_.accel = {};
      kick_off_side_ = Side::kRight;
      SetPlayMode(params_.golden_goal && time_ >= static_cast<int64_t>(params_.half_time_cycles()) *
                                                      params_.nr_normal_halfs
                      ? PlayMode::kTimeOver
                      : PlayMode::kGoalL);
      prev_ball_pos_ = ball_.pos;
      return;
    }
    const Side touched = last_toucher_ >= 0 ? players_[last_toucher_].side : Side::kNeutral;
    if (ball_.pos.x > line) {
      if (touched == Side::kRight) {
        AwardCornerKick(Side::kLeft, ball_.pos);
      } else if (!holder) {
        AwardGoalKick(Side::kRight, ball_.pos);
      }
    } else if (ball_.pos.x < soccer::kPitchHalfLength - params_.ball_size) {
      if (touched == Side::kLeft) {
        AwardCornerKick(Side::kRight, ball_.pos);
      } else if (!holder) {
        AwardGoalKick(Side::kLeft, ball_.pos);
      }
    }
  } else if (std::fabs(ball_.pos.y) > soccer::kPitchHalfWidth + params_.ball_size) {
    const Side touched = last_toucher_ >= 0 ? players_[last_toucher_].side : Side::kNeutral;
    if (touched == Side::kNeutral) {
      AwardDropBall(ball_.pos);
    } else {
      AwardKickIn(Opposite(touched), ball_.pos);
    }
  }
  prev_ball_pos_ = ball_.pos;
}

void World::RefereeCatch() {
  const PlayMode pm = play_mode_;
  team_l_touched_ = team_r_touched_ = false;
  if (soccer::IsPenaltyShootOut(pm)) return;
  if (pm == PlayMode::kBackPassL || pm == PlayMode::kBackPassR) {
    const Side offender = pm == PlayMode::kBackPassL ? Side::kLeft : Side::kRight;
    ++after_back_pass_time_;
    if (after_back_pass_time_ > kAfterFaultWait - kClearPlayerTime) ClearPlayersFromBall(offender);
    if (after_back_pass_time_ > kAfterFaultWait) {
      SetPlayMode(offender == Side::kLeft ? PlayMode::kIndirectFreeKickR : PlayMode::kIndirectFreeKickL);
    }
    return;
  }
  if (pm == PlayMode::kCatchFaultL || pm == PlayMode::kCatchFaultR) {
    const Side offender = pm == PlayMode::kCatchFaultL ? Side::kLeft : Side::kRight;
    ++after_catch_fault_time_;
    if (after_catch_fault_time_ > kAfterFaultWait - kClearPlayerTime) ClearPlayersFromBall(offender);
    if (after_catch_fault_time_ > kAfterFaultWait) {
      SetPlayMode(offender == Side::kLeft ? PlayMode::kFreeKickR : PlayMode::kFreeKickL);
    }
    return;
  }
  if (catcher_ >= 0 && pm != PlayMode::kGoalL && pm != PlayMode::kGoalR &&
      pm != PlayMode::kTimeOver) {
    const Player& g = players_[catcher_];
    if (!InPenaltyArea(g.side, ball_.pos, params_.ball_size)) {
      PlaceBallForSetPlay(g.side == Side::kLeft ? PlayMode::kCatchFaultL : PlayMode::kCatchFaultR,
                          Opposite(g.side), MoveOutOfPenalty(g.side, TruncateToPitch(ball_.pos)));
    }
  }
}

void World::OnKickTaken(const Player& kicker, double accel_r) {
  if (!params_.referees_on()) return;
  const int id = PlayerIndex(kicker.side, kicker.unum);
  // FreeKickRef
  const PlayMode pm = play_mode_;
  if (soccer::IsPenaltyShootOut(pm)) {
  } else if (soccer::IsGoalKick(pm)) {
    const Side taker_side = pm == PlayMode::kGoalKickL ? Side::kLeft : Side::kRight;
    if (kicker.side != taker_side) {
      AwardGoalKick(Opposite(kicker.side), ball_.pos);
      goal_kick_count_ = -1;
      kick_taken_ = false;
      return;
    }
    if (kick_taken_ && kick_taker_ >= 0) {
      const Player& taker = players_[kick_taker_];
      if (kick_taker_ != id) {
        if (params_.proper_goal_kicks) AwardGoalKick(taker.side, ball_.pos);
      } else if (kick_taker_dashes_ != taker.counts.dash) {
        if (params_.free_kick_faults) {
          PlaceBallForSetPlay(
              kicker.side == Side::kLeft ? PlayMode::kFreeKickFaultL : PlayMode::kFreeKickFaultR,
              Opposite(kicker.side), MoveOutOfPenalty(kicker.side, TruncateToPitch(ball_.pos)));
        } else if (params_.proper_goal_kicks) {
          AwardGoalKick(taker.side, ball_.pos);
        }
      }
    }
    kick_taken_ = true;
    kick_taker_ = id;
    kick_taker_dashes_ = kicker.counts.dash;
  } else if (pm == PlayMode::kOffsideL || pm == PlayMode::kOffsideR) {
  } else if (pm != PlayMode::kPlayOn) {
    kick_taken_ = true;
    kick_taker_ = id;
    kick_taker_dashes_ = kicker.counts.dash;
    SetPlayMode(PlayMode::kPlayOn);
  } else if (kick_taken_) {
    if (kick_taker_ == id && params_.free_kick_faults) {
      if (kicker.counts.dash > kick_taker_dashes_) {
        PlaceBallForSetPlay(
            kicker.side == Side::kLeft ? PlayMode::kFreeKickFaultL : PlayMode::kFreeKickFaultR,
            Opposite(kicker.side), MoveOutOfPenalty(kicker.side, TruncateToPitch(ball_.pos)));
      }
    } else {
      kick_taken_ = false;
    }
  }
  // CatchRef: who kicked last, for back passes.
  NoteTeamTouch(kicker.side);
  if (team_l_touched_ && team_r_touched_) {
    last_back_passer_ = before_last_back_passer_ = -1;
  } else {
    if (last_back_passer_ != id) {
      before_last_back_passer_ = last_back_passer_;
      last_back_passer_ = id;
    }
    last_back_passer_time_ = time_;
  }
  // TouchRef: the last toucher; for simultaneous kicks the larger acceleration wins.
  if (std::fabs(ball_.pos.x) <= soccer::kPitchHalfLength + params_.ball_size) {
    if (last_touched_time_ == time_ && last_touched_accel_r_ <= accel_r) {
      last_toucher_ = id;
      last_touched_accel_r_ = accel_r;
    } else if (last_touched_time_ < time_) {
      last_toucher_ = id;
      last_touched_time_ = time_;
      last_touched_accel_r_ = accel_r;
    }
  }
}

void World::OnBallTouched(const Player& player) {
  if (!params_.referees_on()) return;
  const int id = PlayerIndex(player.side, player.unum);
  // FreeKickRef
  if ((play_mode_ == PlayMode::kGoalKickL && player.side != Side::kLeft) ||
      (play_mode_ == PlayMode::kGoalKickR && player.side != Side::kRight)) {
    AwardGoalKick(Opposite(player.side), ball_.pos);
    goal_kick_count_ = -1;
    kick_taken_ = false;
    return;
  }
  if (kick_taken_) {
    if (kick_taker_ == id && params_.free_kick_faults) {
      if (player.counts.dash > kick_taker_dashes_) {
        PlaceBallForSetPlay(
            player.side == Side::kLeft ? PlayMode::kFreeKickFaultL : PlayMode::kFreeKickFaultR,
            Opposite(player.side), MoveOutOfPenalty(player.side, TruncateToPitch(ball_.pos)));
      }
    } else {
      kick_taken_ = false;
    }
  }
  // CatchRef: a touch by both teams ends a back-pass chain.
  NoteTeamTouch(player.side);
  if (team_l_touched_ && team_r_touched_) last_back_passer_ = before_last_back_passer_ = -1;
  // TouchRef
  if (std::fabs(ball_.pos.x) <= soccer::kPitchHalfLength + params_.ball_size) {
    if (last_touched_time_ == time_ && last_touched_accel_r_ <= 0.0) {
      last_toucher_ = id;
      last_touched_accel_r_ = 0.0;
    } else if (last_touched_time_ < time_) {
      last_toucher_ = id;
      last_touched_time_ = time_;
      last_touched_accel_r_ = 0.0;
    }
  }
}

void World::NoteTeamTouch(Side side) {
  if (side == Side::kLeft) team_l_touched_ = true;
  if (side == Side::kRight) team_r_touched_ = true;
}

void World::CallBackPass(Side side) {
  const Vec2 pos = MoveOutOfGoalArea(side, TruncateToPitch(ball_.pos));
  catcher_ = -1;
  PlaceBallForSetPlay(side == Side::kLeft ? PlayMode::kBackPassL : PlayMode::kBackPassR,
                      Opposite(side), pos);
  last_back_passer_ = -1;
  after_back_pass_time_ = 0;
}

void World::OnBallCaught(const Player& catcher) {
  if (!soccer::IsPenaltyShootOut(play_mode_)) {
    Announce(std::string("goalie_catch_ball_") + (catcher.side == Side::kLeft ? "l" : "r"));
  }
  Collisions();
  OnBallTouched(catcher);
  if (params_.referees_on() && !soccer::IsPenaltyShootOut(play_mode_)) {
    const int id = PlayerIndex(catcher.side, catcher.unum);
    const bool live = play_mode_ != PlayMode::kGoalL && play_mode_ != PlayMode::kGoalR &&
                      play_mode_ != PlayMode::kTimeOver;
    // CatchRef: outside the own penalty area a catch is a fault; a teammate's (or the goalie's
    // own earlier) kick makes it a back pass; otherwise the goalie gets a free kick.
    if (live && !InPenaltyArea(catcher.side, ball_.pos, params_.ball_size)) {
      PlaceBallForSetPlay(
          catcher.side == Side::kLeft ? PlayMode::kCatchFaultL : PlayMode::kCatchFaultR,
          Opposite(catcher.side), MoveOutOfPenalty(catcher.side, TruncateToPitch(ball_.pos)));
      catcher_ = -1;
      return;
    }
    if (params_.back_passes && live && last_back_passer_ >= 0 &&
        players_[last_back_passer_].side == catcher.side) {
      const bool before_is_opponent =
          before_last_back_passer_ >= 0 && players_[before_last_back_passer_].side != catcher.side;
      const bool own_kick_after_opponent = last_back_passer_ == id && before_is_opponent;
      const bool simultaneous =
          time_ == last_back_passer_time_ && (before_last_back_passer_ < 0 || before_is_opponent);
      if (!own_kick_after_opponent && !simultaneous) {
        CallBackPass(catcher.side);
        return;
      }
    }
    last_back_passer_ = before_last_back_passer_ = -1;
    AwardFreeKick(catcher.side, ball_.pos);
  }
  if (play_mode_ == PlayMode::kFreeKickL || play_mode_ == PlayMode::kFreeKickR) {
    catcher_ = PlayerIndex(catcher.side, catcher.unum);
  }
}

void World::OnBallPunched(const Player& catcher) {
  OnBallTouched(catcher);
  if (!params_.referees_on() || soccer::IsPenaltyShootOut(play_mode_)) return;
  const int id = PlayerIndex(catcher.side, catcher.unum);
  const bool live = play_mode_ != PlayMode::kGoalL && play_mode_ != PlayMode::kGoalR &&
                    play_mode_ != PlayMode::kTimeOver;
  if (live && !InPenaltyArea(catcher.side, ball_.pos, params_.ball_size)) {
    PlaceBallForSetPlay(
        catcher.side == Side::kLeft ? PlayMode::kCatchFaultL : PlayMode::kCatchFaultR,
        Opposite(catcher.side), MoveOutOfPenalty(catcher.side, TruncateToPitch(ball_.pos)));
    return;
  }
  if (live && time_ != last_back_passer_time_ && last_back_passer_ >= 0 &&
      players_[last_back_passer_].side == catcher.side && params_.back_passes) {
    const bool own_kick_after_opponent = last_back_passer_ == id && before_last_back_passer_ >= 0 &&
                                         players_[before_last_back_passer_].side != catcher.side;
    if (!own_kick_after_opponent) CallBackPass(catcher.side);
    return;
  }
  last_back_passer_ = before_last_back_passer_ = -1;
}

}  // namespace mimic::sim
