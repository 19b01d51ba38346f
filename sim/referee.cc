// The referees of rcssserver 19 that mimic implements (SPEC.md section 7): time (halves and the
// end of normal time), free kicks and set plays (including goal kicks, drop balls and free-kick
// faults), touch (goals, kick-ins, corners, goal kicks) and catch (free kick, catch fault, back
// pass) and ball stuck (drop ball). Not implemented, each said in docs/SIMULATOR.md: offside,
// fouls and cards, illegal defense, extra time and penalty shoot-outs, keepaway.
// With server::coach=true (and not coach_w_referee) no referee runs at all, as in rcssserver.
#include <algorithm>
#include <cmath>

#include "sim/world.h"

namespace mimic::sim {
namespace {

constexpr int kAfterGoalWait = 50;
constexpr int kAfterFaultWait = 30;  // free-kick fault and catch fault
constexpr int kClearPlayerTime = 5;

bool IsFreeKickLike(PlayMode m) {
  switch (m) {
    case PlayMode::kKickOffL:
    case PlayMode::kKickOffR:
    case PlayMode::kKickInL:
    case PlayMode::kKickInR:
    case PlayMode::kFreeKickL:
    case PlayMode::kFreeKickR:
    case PlayMode::kCornerKickL:
    case PlayMode::kCornerKickR:
    case PlayMode::kIndirectFreeKickL:
    case PlayMode::kIndirectFreeKickR:
      return true;
    default:
      return false;
  }
}

bool IsGoalKick(PlayMode m) { return m == PlayMode::kGoalKickL || m == PlayMode::kGoalKickR; }

// The side whose set play `m` is, or kNeutral.
Side SetPlaySide(PlayMode m) {
  switch (m) {
    case PlayMode::kKickOffL:
    case PlayMode::kKickInL:
    case PlayMode::kFreeKickL:
    case PlayMode::kIndirectFreeKickL:
    case PlayMode::kCornerKickL:
    case PlayMode::kGoalKickL:
    case PlayMode::kIllegalDefenseR:
      return Side::kLeft;
    case PlayMode::kKickOffR:
    case PlayMode::kKickInR:
    case PlayMode::kFreeKickR:
    case PlayMode::kIndirectFreeKickR:
    case PlayMode::kCornerKickR:
    case PlayMode::kGoalKickR:
    case PlayMode::kIllegalDefenseL:
      return Side::kRight;
    default:
      return Side::kNeutral;
  }
}

Vec2 TruncateToPitch(Vec2 p) {
  return {std::clamp(p.x, -soccer::kPitchHalfLength, soccer::kPitchHalfLength),
          std::clamp(p.y, -soccer::kPitchHalfWidth, soccer::kPitchHalfWidth)};
}

// Moves a free-kick spot out of the penalty area of `side` (kNeutral: both).
Vec2 MoveOutOfPenalty(Side side, Vec2 p) {
  const double edge = soccer::kPitchHalfLength - soccer::kPenaltyAreaLength;
  auto out = [&](double sign) {
    if (sign * p.x >= edge && std::fabs(p.y) <= soccer::kPenaltyAreaHalfWidth) {
      p.x = sign * (edge + kEps);
      p.y = p.y > 0 ? soccer::kPenaltyAreaHalfWidth + kEps : -soccer::kPenaltyAreaHalfWidth - kEps;
    }
  };
  if (side != Side::kRight) out(-1.0);
  if (side != Side::kLeft) out(1.0);
  return p;
}

// Moves a spot out of the goal area of `side` (kNeutral: both), along x only.
Vec2 MoveOutOfGoalArea(Side side, Vec2 p) {
  const double edge = soccer::kPitchHalfLength - soccer::kGoalAreaLength;
  if (side != Side::kRight && p.x <= -edge && std::fabs(p.y) <= soccer::kGoalAreaHalfWidth)
    p.x = -edge + kEps;
  if (side != Side::kLeft && p.x >= edge && std::fabs(p.y) <= soccer::kGoalAreaHalfWidth)
    p.x = edge - kEps;
  return p;
}

// Inside the penalty area of `side` (kNeutral: either), grown by the ball's size.
bool InPenaltyArea(Side side, Vec2 p, double ball_size) {
  const double x0 = soccer::kPitchHalfLength - soccer::kPenaltyAreaLength - ball_size;
  const double x1 = soccer::kPitchHalfLength + ball_size;
  const double hw = soccer::kPenaltyAreaHalfWidth + ball_size;
  if (side != Side::kRight && p.x >= -x1 && p.x <= -x0 && std::fabs(p.y) <= hw) return true;
  if (side != Side::kLeft && p.x >= x0 && p.x <= x1 && std::fabs(p.y) <= hw) return true;
  return false;
}

// "goal_l_N". (Built with append: GCC 12 warns falsely about operator+ on a literal, bug 105329.)
std::string GoalMessage(const char* prefix, int score) {
  std::string s(prefix);
  s.append(std::to_string(score));
  return s;
}

Vec2 NearestCircleEdge(Vec2 center, double radius, Vec2 p) {
  const Vec2 d = p - center;
  if (d == Vec2{}) return center + Vec2(radius, 0.0);
  return center + d.WithLength(radius);
}

}  // namespace

void World::Announce(std::string text) { messages_.push_back({time_, std::move(text)}); }

void World::SetPlayMode(PlayMode mode) {
  play_mode_ = mode;
  OnPlayModeChange(mode);
  const Side s = SetPlaySide(mode);
  if (s != Side::kNeutral) kick_off_side_ = s;
  if (mode == PlayMode::kDropBall) kick_off_side_ = Side::kNeutral;
  if (mode != PlayMode::kGoalL && mode != PlayMode::kGoalR) {
    Announce(std::string(soccer::PlayModeName(mode)));
  }
}

void World::PlaceBallForSetPlay(PlayMode mode, Side kick_off_side, Vec2 pos) {
  ball_.pos = pos;
  ball_.vel = {};
  ball_.accel = {};
  kick_off_side_ = kick_off_side;
  SetPlayMode(mode);
}

void World::RunReferees() {
  if (!params_.referees_on()) return;
  RefereeTime();
  RefereeBallStuck();
  RefereeFreeKick();
  RefereeTouch();
  RefereeCatch();
}

// ---- hooks -------------------------------------------------------------------------------------

void World::OnPlayModeChange(PlayMode mode) {
  if (!params_.referees_on()) return;
  // FreeKickRef
  if (mode != PlayMode::kPlayOn) kick_taken_ = false;
  const Side s = SetPlaySide(mode);
  if (IsFreeKickLike(mode) || IsGoalKick(mode)) ClearPlayersFromBall(Opposite(s));
  if (mode == PlayMode::kDropBall) ClearPlayersFromBall(Side::kNeutral);
  if (IsGoalKick(mode)) {
    goal_kick_count_ = IsGoalKick(play_mode_) ? goal_kick_count_ + 1 : 0;
  } else {
    goal_kick_count_ = 0;
  }
  free_kick_timer_ = (IsFreeKickLike(mode) || IsGoalKick(mode)) ? params_.drop_ball_time : -1;
  if (mode == PlayMode::kFreeKickFaultL || mode == PlayMode::kFreeKickFaultR) {
    catcher_ = -1;
    after_free_kick_fault_time_ = 0;
  }
  // TouchRef
  if (mode != PlayMode::kPlayOn) last_toucher_ = -1;
  // CatchRef
  if (mode != PlayMode::kPlayOn) last_back_passer_ = before_last_back_passer_ = -1;
  if (mode == PlayMode::kCatchFaultL || mode == PlayMode::kCatchFaultR) {
    catcher_ = -1;
    after_catch_fault_time_ = 0;
  }
}

void World::OnKickTaken(const Player& kicker, double accel_r) {
  if (!params_.referees_on()) return;
  const int id = PlayerIndex(kicker.side, kicker.unum);
  // FreeKickRef
  const PlayMode pm = play_mode_;
  if (soccer::IsPenaltyShootOut(pm)) {
  } else if (IsGoalKick(pm)) {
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
          PlaceBallForSetPlay(kicker.side == Side::kLeft ? PlayMode::kFreeKickFaultL
                                                         : PlayMode::kFreeKickFaultR,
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
        PlaceBallForSetPlay(kicker.side == Side::kLeft ? PlayMode::kFreeKickFaultL
                                                       : PlayMode::kFreeKickFaultR,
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
        PlaceBallForSetPlay(player.side == Side::kLeft ? PlayMode::kFreeKickFaultL
                                                       : PlayMode::kFreeKickFaultR,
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
  PlaceBallForSetPlay(side == Side::kLeft ? PlayMode::kBackPassL : PlayMode::kBackPassR, Opposite(side), pos);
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
      PlaceBallForSetPlay(catcher.side == Side::kLeft ? PlayMode::kCatchFaultL : PlayMode::kCatchFaultR,
                          Opposite(catcher.side), MoveOutOfPenalty(catcher.side, TruncateToPitch(ball_.pos)));
      catcher_ = -1;
      return;
    }
    if (params_.back_passes && live && last_back_passer_ >= 0 &&
        players_[last_back_passer_].side == catcher.side) {
      const bool before_is_opponent = before_last_back_passer_ >= 0 &&
                                      players_[before_last_back_passer_].side != catcher.side;
      const bool own_kick_after_opponent = last_back_passer_ == id && before_is_opponent;
      const bool simultaneous = time_ == last_back_passer_time_ &&
                                (before_last_back_passer_ < 0 || before_is_opponent);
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
    PlaceBallForSetPlay(catcher.side == Side::kLeft ? PlayMode::kCatchFaultL : PlayMode::kCatchFaultR,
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

// ---- awards ------------------------------------------------------------------------------------

void World::AwardFreeKick(Side side, Vec2 pos) {
  pos = MoveOutOfPenalty(Opposite(side), TruncateToPitch(pos));
  PlaceBallForSetPlay(side == Side::kLeft ? PlayMode::kFreeKickL : PlayMode::kFreeKickR, side, pos);
}

void World::AwardGoalKick(Side side, Vec2 pos) {
  pos.y = pos.y > 0 ? soccer::kGoalAreaHalfWidth : -soccer::kGoalAreaHalfWidth;
  catcher_ = -1;
  if (side == Side::kLeft) {
    pos.x = -soccer::kPitchHalfLength + soccer::kGoalAreaLength;
    PlaceBallForSetPlay(PlayMode::kGoalKickL, Side::kLeft, pos);
  } else {
    pos.x = soccer::kPitchHalfLength - soccer::kGoalAreaLength;
    PlaceBallForSetPlay(PlayMode::kGoalKickR, Side::kRight, pos);
  }
}

void World::AwardDropBall(Vec2 pos) {
  catcher_ = -1;
  pos = MoveOutOfPenalty(Side::kNeutral, TruncateToPitch(pos));
  PlaceBallForSetPlay(PlayMode::kDropBall, Side::kNeutral, pos);
  PlacePlayersInField();
  if (!soccer::IsPenaltyShootOut(play_mode_)) SetPlayMode(PlayMode::kPlayOn);
}

void World::AwardKickIn(Side side, Vec2 pos) {
  catcher_ = -1;
  pos = TruncateToPitch(pos);
  PlaceBallForSetPlay(side == Side::kLeft ? PlayMode::kKickInL : PlayMode::kKickInR, side, pos);
}

void World::AwardCornerKick(Side side, Vec2 pos) {
  catcher_ = -1;
  pos.y = pos.y > 0 ? soccer::kPitchHalfWidth - params_.ckick_margin
                    : -soccer::kPitchHalfWidth + params_.ckick_margin;
  if (side == Side::kLeft) {
    pos.x = soccer::kPitchHalfLength - params_.ckick_margin;
    PlaceBallForSetPlay(PlayMode::kCornerKickL, Side::kLeft, pos);
  } else {
    pos.x = -soccer::kPitchHalfLength + params_.ckick_margin;
    PlaceBallForSetPlay(PlayMode::kCornerKickR, Side::kRight, pos);
  }
}

// ---- TimeRef -----------------------------------------------------------------------------------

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

// ---- BallStuckRef ------------------------------------------------------------------------------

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

// ---- FreeKickRef -------------------------------------------------------------------------------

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
  if (IsGoalKick(pm)) {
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
  if (now == pm && pm != PlayMode::kPlayOn && pm != PlayMode::kTimeOver && !IsGoalKick(pm) &&
      !soccer::IsStoppageMode(pm) && pm != PlayMode::kOffsideL && pm != PlayMode::kOffsideR) {
    ClearPlayersFromBall(Opposite(kick_off_side_));
  }
  if (IsFreeKickLike(pm)) {
    if (free_kick_timer_ > -1) --free_kick_timer_;
    if (free_kick_timer_ == 0) AwardDropBall(ball_.pos);
  }
}

// ---- TouchRef ----------------------------------------------------------------------------------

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

// ---- CatchRef ----------------------------------------------------------------------------------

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

// ---- player placement --------------------------------------------------------------------------

void World::ClearPlayersFromBall(Side side) {
  const PlayMode pm = play_mode_;
  const bool near_goal_rule = pm == PlayMode::kIllegalDefenseL || pm == PlayMode::kIllegalDefenseR ||
                              pm == PlayMode::kBackPassL || pm == PlayMode::kBackPassR;
  const double clear = near_goal_rule ? soccer::kGoalAreaLength : soccer::kKickOffClearDistance;
  const bool indirect = pm == PlayMode::kBackPassL || pm == PlayMode::kBackPassR ||
                        pm == PlayMode::kFoulChargeL || pm == PlayMode::kFoulChargeR ||
                        pm == PlayMode::kFoulPushL || pm == PlayMode::kFoulPushR ||
                        pm == PlayMode::kIndirectFreeKickL || pm == PlayMode::kIndirectFreeKickR;
  const double max_x = soccer::kPitchHalfLength + soccer::kPitchMargin;
  const double max_y = soccer::kPitchHalfWidth + soccer::kPitchMargin;
  const Vec2 b = ball_.pos;
  const bool ball_at_corner = std::fabs(b.x) > max_x - clear && std::fabs(b.y) > max_y - clear;
  auto mirror_through_ball = [&](Vec2 q) { return b - (q - b); };
  for (int loop = 0; loop < 10; ++loop) {
    bool moved = false;
    for (Player& p : players_) {
      if (!p.enabled || (side != Side::kNeutral && p.side != side)) continue;
      // A defender may stand on its goal line against an indirect kick.
      if (indirect && std::fabs(p.pos.x) >= soccer::kPitchHalfLength) continue;
      const double r = clear + params_.player_size;
      if (p.pos.DistanceTo(b) > r) continue;
      Vec2 np = NearestCircleEdge(b, r + 1.0e-5, p.pos);
      if (ball_at_corner && std::fabs(np.x) > soccer::kPitchHalfLength &&
          std::fabs(np.y) > soccer::kPitchHalfWidth) {
        np = mirror_through_ball(np);
      }
      if (indirect && std::fabs(np.x) > soccer::kPitchHalfLength) {
        // Onto the goal line, along the line from the ball.
        const double tangent = (np.y - b.y) / (np.x - b.x);
        np.x = np.x > 0.0 ? soccer::kPitchHalfLength : -soccer::kPitchHalfLength;
        np.y = b.y + tangent * (np.x - b.x);
      }
      if (std::fabs(np.x) > max_x) {
        const double theta = std::acos((max_x - std::fabs(b.x)) / r);
        const double dy = std::fabs(r * std::sin(theta));
        np.x = np.x < 0.0 ? -max_x : max_x;
        np.y = b.y + (np.y < b.y ? -dy - 1.0e-5 : dy + 1.0e-5);
      }
      if (std::fabs(np.y) > max_y) {
        const double theta = std::acos((max_y - std::fabs(b.y)) / r);
        const double dx = std::fabs(r * std::sin(theta));
        np.x = b.x + (np.x < b.x ? -dx - 1.0e-5 : dx + 1.0e-5);
        np.y = np.y < 0.0 ? -max_y : max_y;
      }
      if (std::fabs(np.x) > max_x || std::fabs(np.y) > max_y) np = mirror_through_ball(np);
      p.pos = np;
      p.vel = {};
      p.accel = {};
      moved = true;
    }
    if (!moved) break;
    Collisions();
  }
}

void World::PlacePlayersInTheirField() {
  const bool kick_off_offside = params_.forbid_kick_off_offside &&
                                (play_mode_ == PlayMode::kKickOffL || play_mode_ == PlayMode::kKickOffR);
  for (Player& p : players_) {
    if (!p.enabled) continue;
    const double s = static_cast<double>(p.side);
    if (s * p.pos.x > 0) {
      if (kick_off_offside) {
        p.pos = {-s * params_.player_size, p.pos.y};
      } else {
        p.pos = {-s * rng_.Uniform(0.0, soccer::kPitchHalfLength),
                 rng_.Uniform(-soccer::kPitchHalfWidth, soccer::kPitchHalfWidth)};
      }
      p.vel = {};
      p.accel = {};
    }
    if (p.side != kick_off_side_) {
      const double r = soccer::kKickOffClearDistance + params_.player_size;
      if (p.pos.Length() <= r) {
        p.pos = NearestCircleEdge({}, r, p.pos);
        p.vel = {};
        p.accel = {};
      }
    }
  }
}

void World::PlacePlayersInField() {
  const double max_x = soccer::kPitchHalfLength + soccer::kPitchMargin;
  const double max_y = soccer::kPitchHalfWidth + soccer::kPitchMargin;
  for (Player& p : players_) {
    if (!p.enabled) continue;
    if (std::fabs(p.pos.x) <= max_x && std::fabs(p.pos.y) <= max_y) continue;
    // Move to the nearest edge of the field-plus-margin rectangle.
    const double dx = std::min(std::fabs(p.pos.x - max_x), std::fabs(p.pos.x + max_x));
    const double dy = std::min(std::fabs(p.pos.y - max_y), std::fabs(p.pos.y + max_y));
    if (dx < dy) {
      p.pos = {std::fabs(p.pos.x - max_x) < std::fabs(p.pos.x + max_x) ? max_x : -max_x,
               std::clamp(p.pos.y, -max_y, max_y)};
    } else {
      p.pos = {std::clamp(p.pos.x, -max_x, max_x),
               std::fabs(p.pos.y + max_y) < std::fabs(p.pos.y - max_y) ? -max_y : max_y};
    }
    p.vel = {};
    p.accel = {};
  }
}

void World::PlacePlayersForGoalKick() {
  const bool left_kick = play_mode_ == PlayMode::kGoalKickL;
  const Side opp = left_kick ? Side::kRight : Side::kLeft;
  const double sign = left_kick ? -1.0 : 1.0;  // which penalty area
  for (Player& p : players_) {
    if (!p.enabled || p.side != opp) continue;
    const double size = params_.player_size;
    const double x_in = sign * (soccer::kPitchHalfLength - soccer::kPenaltyAreaLength);
    const double x_out = sign * soccer::kPitchHalfLength;
    const double left = std::min(x_in, x_out) - size, right = std::max(x_in, x_out) + size;
    const double top = -soccer::kPenaltyAreaHalfWidth - size,
                 bottom = soccer::kPenaltyAreaHalfWidth + size;
    if (!(p.pos.x >= left && p.pos.x <= right && p.pos.y >= top && p.pos.y <= bottom)) continue;
    const double dl = std::fabs(p.pos.x - left), dr = std::fabs(p.pos.x - right);
    const double dt = std::fabs(p.pos.y - top), db = std::fabs(p.pos.y - bottom);
    Vec2 np;
    if (std::min(dl, dr) < std::min(dt, db)) {
      np = {dl < dr ? left : right, p.pos.y};
    } else {
      np = {p.pos.x, dt < db ? top : bottom};
    }
    const double os = static_cast<double>(opp);
    if (np.x * os >= soccer::kPitchHalfLength)
      np.x = (soccer::kPitchHalfLength - soccer::kPenaltyAreaLength - size) * os;
    p.pos = np;
    p.vel = {};
    p.accel = {};
  }
}

}  // namespace mimic::sim
