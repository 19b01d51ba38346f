#include "common/env/trial_referee.h"

#include <algorithm>

namespace mimic::env {
namespace {

constexpr double kHalfLength = 52.5;
constexpr double kHalfWidth = 34.0;
// The ten offense offsets (in units of 0.1 * pitch length), shuffled at every reset.
constexpr std::array<std::array<double, 2>, 10> kOffsets = {
    {{-1, -1}, {-1, 1}, {1, 1}, {1, -1}, {0, 2}, {0, -2}, {-2, -2}, {-2, 2}, {2, 2}, {2, -2}}};

}  // namespace

void SortForReferee(std::vector<RefereePlayer>* players) {
  std::stable_sort(
      players->begin(), players->end(), [](const RefereePlayer& a, const RefereePlayer& b) {
        const bool al = a.side == soccer::Side::kLeft, bl = b.side == soccer::Side::kLeft;
        return al != bl ? al : a.unum < b.unum;
      });
}

TrialReferee::TrialReferee(const TrialConfig& config) : config_(config), rng_(config.seed) {}

Placement TrialReferee::NextPlacement(const std::vector<int>& offense,
                                      const std::vector<std::pair<int, bool>>& defense) {
  ++episode_;
  Placement out;
  // A maximum below its minimum is raised to it, as HFO's resetField does.
  const double bx_lo = std::clamp(config_.min_ball_x, 0.0, 1.0) * kHalfLength;
  const double bx_hi = std::max(std::clamp(config_.max_ball_x, 0.0, 1.0) * kHalfLength, bx_lo);
  const double by_lo = std::clamp(config_.min_ball_y, -1.0, 1.0) * kHalfWidth;
  const double by_hi = std::max(std::clamp(config_.max_ball_y, -1.0, 1.0) * kHalfWidth, by_lo);
  const double bx = rng_.Uniform(bx_lo, bx_hi);
  const double by = rng_.Uniform(by_lo, by_hi);
  out.ball = {bx, by};

  std::array<std::array<double, 2>, 10> offsets = kOffsets;
  rng_.Shuffle(offsets.data(), static_cast<int>(offsets.size()));
  const double step = 0.1 * 2.0 * kHalfLength;  // 10.5, used for y too
  const double y_limit = 0.8 * kHalfWidth;      // 27.2
  int on_ball = -1;
  const int n = static_cast<int>(offense.size());
  if (config_.offense_on_ball > 0 && n > 0) {
    on_ball = config_.offense_on_ball <= n ? config_.offense_on_ball - 1
                                           : static_cast<int>(rng_.UniformInt(static_cast<uint64_t>(n)));
  }
  for (int k = 0; k < n; ++k) {
    const auto& o = offsets[static_cast<size_t>(k % 10)];
    Vec2 pos{bx + step * (rng_.Uniform01() + o[0]), by + step * (rng_.Uniform01() + o[1])};
    pos.x = std::clamp(pos.x, -0.1, kHalfLength);
    pos.y = std::clamp(pos.y, -y_limit, y_limit);
    if (k == on_ball) pos = {bx - 0.1, by};
    out.players.push_back({soccer::Side::kLeft, offense[static_cast<size_t>(k)], pos});
  }
  for (const auto& [unum, goalie] : defense) {
    Vec2 pos = goalie ? Vec2{kHalfLength, 0.0}
                      : Vec2{rng_.Uniform(42.0, kHalfLength), rng_.Uniform(-y_limit, y_limit)};
    out.players.push_back({soccer::Side::kRight, unum, pos});
  }
  return out;
}

void TrialReferee::BeginTrial(int64_t time, Vec2 ball) {
  trial_start_ = time;
  prev_ball_ = ball;
  untouched_ = 0;
  take_time_ = 0;
  holder_side_ = soccer::Side::kNeutral;
  holder_unum_ = -1;
}

world::TrialStatus TrialReferee::Analyse(const RefereeView& v) {
  using world::TrialStatus;
  TrialStatus status = TrialStatus::kInGame;
  const Vec2 prev = prev_ball_;
  prev_ball_ = v.ball;
  if (!v.play_on) return status;

  // 1. GOAL: the segment from the previous ball position crosses x = 52.585 within the mouth
  // (rcssserver's crossGoalLine for the right goal).
  if (v.ball.x > kGoalLine && prev.x <= kGoalLine && prev.x != v.ball.x &&
      !(std::fabs(prev.y) > kGoalMouth && prev.x > kHalfLength)) {
    const double gradient = (v.ball.y - prev.y) / (v.ball.x - prev.x);
    const double y = prev.y + gradient * (kGoalLine - prev.x);
    if (std::fabs(y) <= kGoalMouth) return TrialStatus::kGoal;
  }
  // 2. OUT_OF_BOUNDS, one cycle late: the previous ball position left the half field (Q15).
  if (prev.x < 0.0 || prev.x > kHalfLength || std::fabs(prev.y) > kHalfWidth) {
    return TrialStatus::kOutOfBounds;
  }
  // 3. CAPTURED_BY_DEFENSE after TURNOVER_TIME cycles of defence contact.
  if (take_time_ >= kTurnoverTime) return TrialStatus::kCapturedByDefense;
  // 4. OUT_OF_TIME.
  if ((config_.max_untouched_time > 0 && untouched_ > config_.max_untouched_time) ||
      (config_.max_trial_time > 0 && v.time - trial_start_ > config_.max_trial_time)) {
    return TrialStatus::kOutOfTime;
  }

  // As HFORef: scan left then right players; the first defender near the ball ends the scan and
  // counts a cycle of defence contact, even when an attacker is near too. Cycles with nobody near
  // leave take_time as it is (Q16).
  ++untouched_;
  bool offense_possession = false;
  const double r2 = kKickableArea * kKickableArea;
  for (int i = 0; i < v.num_players; ++i) {
    const RefereePlayer& p = v.players[i];
    if ((p.pos - v.ball).SquaredLength() >= r2) continue;
    holder_side_ = p.side;
    holder_unum_ = p.unum;
    untouched_ = 0;
    if (p.side == soccer::Side::kLeft) {
      offense_possession = true;
    } else {
      offense_possession = false;
      ++take_time_;
      break;
    }
  }
  if (offense_possession) take_time_ = 0;
  // The keeper (defense unum 1) within kickable distance captures at once (Q17).
  if (holder_side_ == soccer::Side::kRight && holder_unum_ == 1) {
    status = TrialStatus::kCapturedByDefense;
  }
  return status;
}

}  // namespace mimic::env
