#include "sim/protocol/visual.h"

#include <cmath>
#include <numeric>

#include "common/rcss/numbers.h"
#include "common/soccer/physics.h"

namespace mimic::protocol {
namespace {

using sim::Player;
using soccer::NormalizeAngle;

constexpr double kEps = 1.0e-10;  // rcssserver's EPS
constexpr double kRad2Deg = 180.0 / 3.14159265358979323846;
constexpr int kTimerDeltaMs = 10;  // rcssserver's TIMEDELTA: its timers advance in 10 ms steps

// The pitch's half sizes and diagonal (rcssserver's PITCH_LENGTH, PITCH_WIDTH: fixed).
constexpr double kHalfLength = 52.5;
constexpr double kHalfWidth = 34.0;

struct Landmark {
  const char* name;
  const char* close_name;  // (F) or (G): seen behind, within visible_distance
  double x;
  double y;
};

// rcssserver's default landmarks, in the order its field holds them (LandmarkReader's defaults:
// corners and centre, the right and left goals with their posts, the penalty areas, then the
// outer flags: top, bottom, right, left). Negative y is the top (the left team's right).
constexpr Landmark kLandmarks[] = {
    {"(f c)", "(F)", 0.0, 0.0},          {"(f c t)", "(F)", 0.0, -34.0},
    {"(f c b)", "(F)", 0.0, 34.0},       {"(f r t)", "(F)", 52.5, -34.0},
    {"(f r b)", "(F)", 52.5, 34.0},      {"(f l t)", "(F)", -52.5, -34.0},
    {"(f l b)", "(F)", -52.5, 34.0},     {"(f g r b)", "(F)", 52.5, 7.01},
    {"(g r)", "(G)", 52.5, 0.0},         {"(f g r t)", "(F)", 52.5, -7.01},
    {"(f g l b)", "(F)", -52.5, 7.01},   {"(g l)", "(G)", -52.5, 0.0},
    {"(f g l t)", "(F)", -52.5, -7.01},  {"(f p r b)", "(F)", 36.0, 20.16},
    {"(f p r c)", "(F)", 36.0, 0.0},     {"(f p r t)", "(F)", 36.0, -20.16},
    {"(f p l b)", "(F)", -36.0, 20.16},  {"(f p l c)", "(F)", -36.0, 0.0},
    {"(f p l t)", "(F)", -36.0, -20.16}, {"(f t 0)", "(F)", 0.0, -39.0},
    {"(f t r 10)", "(F)", 10.0, -39.0},  {"(f t r 20)", "(F)", 20.0, -39.0},
    {"(f t r 30)", "(F)", 30.0, -39.0},  {"(f t r 40)", "(F)", 40.0, -39.0},
    {"(f t r 50)", "(F)", 50.0, -39.0},  {"(f t l 10)", "(F)", -10.0, -39.0},
    {"(f t l 20)", "(F)", -20.0, -39.0}, {"(f t l 30)", "(F)", -30.0, -39.0},
    {"(f t l 40)", "(F)", -40.0, -39.0}, {"(f t l 50)", "(F)", -50.0, -39.0},
    {"(f b 0)", "(F)", 0.0, 39.0},       {"(f b r 10)", "(F)", 10.0, 39.0},
    {"(f b r 20)", "(F)", 20.0, 39.0},   {"(f b r 30)", "(F)", 30.0, 39.0},
    {"(f b r 40)", "(F)", 40.0, 39.0},   {"(f b r 50)", "(F)", 50.0, 39.0},
    {"(f b l 10)", "(F)", -10.0, 39.0},  {"(f b l 20)", "(F)", -20.0, 39.0},
    {"(f b l 30)", "(F)", -30.0, 39.0},  {"(f b l 40)", "(F)", -40.0, 39.0},
    {"(f b l 50)", "(F)", -50.0, 39.0},  {"(f r 0)", "(F)", 57.5, 0.0},
    {"(f r t 10)", "(F)", 57.5, -10.0},  {"(f r t 20)", "(F)", 57.5, -20.0},
    {"(f r t 30)", "(F)", 57.5, -30.0},  {"(f r b 10)", "(F)", 57.5, 10.0},
    {"(f r b 20)", "(F)", 57.5, 20.0},   {"(f r b 30)", "(F)", 57.5, 30.0},
    {"(f l 0)", "(F)", -57.5, 0.0},      {"(f l t 10)", "(F)", -57.5, -10.0},
    {"(f l t 20)", "(F)", -57.5, -20.0}, {"(f l t 30)", "(F)", -57.5, -30.0},
    {"(f l b 10)", "(F)", -57.5, 10.0},  {"(f l b 20)", "(F)", -57.5, 20.0},
    {"(f l b 30)", "(F)", -57.5, 30.0},
};
static_assert(std::size(kLandmarks) == 55);

// Player type 0's observation lengths (rcssserver 19's HeteroPlayer defaults; protocol 18+ uses
// them for the far-length probabilities too). The maximum is the pitch's diagonal.
const double kMaxObservation = std::sqrt(std::pow(105.0, 2) + std::pow(68.0, 2));
constexpr double kUnumFar = 20.0;
constexpr double kUnumTooFar = 40.0;
constexpr double kVelFar = 20.0;  // ball_vel_far_length, flag_chg_far_length
constexpr double kVelTooFar = 40.0;
// Before protocol 18 the team lengths were the player's own (40, 60).
constexpr double kOldTeamFar = 40.0;
constexpr double kOldTeamTooFar = 60.0;

double Far(double dist, double far, double too_far) {
  return (dist - far) / (too_far - far);
}

// rcssserver's angle of `target` seen from `me`: from the body, normalised, then from the head.
double RelativeDirection(const Player& me, double my_body, Vec2 target) {
  const double from_body = NormalizeAngle((target - me.pos).Angle() - my_body);
  return NormalizeAngle(from_body - me.neck_committed);
}

int Degrees(double rad) {
  return rcss::Rad2IDegRound(rad);
}

}  // namespace

VisualTimeline MakeVisualTimeline(const soccer::ServerParams& p) {
  // Replays one period of rcssserver's synch timer (SyncTimer::run): every 10 ms a step when due,
  // then the visual tick when due, then the think when due; the period is the lcm of the steps.
  const int sim_step = std::max(1, p.simulator_step);
  int lcm = std::lcm(sim_step, std::max(1, p.send_step));
  lcm = std::lcm(lcm, std::max(1, p.recv_step));
  lcm = std::lcm(lcm, std::max(1, p.sense_body_step));
  lcm = std::lcm(lcm, std::max(1, p.send_vi_step));
  lcm = std::lcm(lcm, std::max(1, p.synch_see_offset));
  if (p.synch_mode) lcm = std::lcm(lcm, std::max(1, p.synch_offset));
  const int cycles = std::max(1, lcm / sim_step);
  VisualTimeline t;
  t.phases.resize(cycles);
  t.synch_see_before_think = p.synch_see_offset < p.synch_offset;
  const double tick = p.send_step * 0.25;
  const int ticks_per_period = static_cast<int>(lcm / tick);
  int c_simt = 1, c_sent = 1, c_synch = 1;
  int phase = 0;  // the cycle of the period's last step (that of the previous period)
  bool thought = false;
  for (int ms = kTimerDeltaMs; ms <= lcm; ms += kTimerDeltaMs) {
    const double now = ms;
    if (now >= sim_step * c_simt) {
      phase = (c_simt % cycles);
      thought = false;
      c_simt = (cycles <= c_simt) ? 1 : c_simt + 1;
    }
    if (tick > 0 && now >= tick * c_sent) {
      VisualTimeline::Phase& ph = t.phases[phase];
      ++(thought ? ph.ticks_after_think : ph.ticks_before_think);
      c_sent = static_cast<int>(std::floor(now / tick));
      c_sent = (ticks_per_period <= c_sent) ? 1 : c_sent + 1;
    }
    if (now >= sim_step * (c_synch - 1) + p.synch_offset) {
      thought = true;
      ++c_synch;
    }
  }
  return t;
}

VisualSensor::VisualSensor(const soccer::ServerParams& params, uint64_t seed)
    : params_(params), timeline_(MakeVisualTimeline(params)), rng_(Rng::DeriveSeed(seed, 0x5ee)) {}

void VisualSensor::SetWidth(Client& c, int width) const {
  const double base = Deg2Rad(params_.visible_angle);
  static constexpr double kAngle[2][3] = {{0.5, 1.0, 2.0}, {2.0 / 3.0, 4.0 / 3.0, 6.0 / 3.0}};
  static constexpr int kInterval[2][3] = {{2, 4, 8}, {1, 2, 3}};
  width = std::clamp(width, 0, 2);
  c.visible_angle = base * kAngle[c.synch_see][width];
  c.send_interval = kInterval[c.synch_see][width];
}

void VisualSensor::Connect(sim::PlayerId id, double version, uint64_t steps) {
  Client& c = clients_[id];
  c = Client{};
  c.active = true;
  c.version = version;
  c.connect_steps = steps;
  SetWidth(c, 1);
  if (version >= 18.0) SynchSee(id, 1);
}

double VisualSensor::CommittedBody(sim::PlayerId id, const Player& p, uint64_t steps) const {
  // rcssserver commits a new player's body angle to its side's direction (pi on the right) and
  // the pending one (0) at its first step; mimic's World faces +x at once (the same from the
  // first step on), so a see in between shows rcssserver's angle.
  const Client& c = clients_[id];
  if (c.active && c.connect_steps == steps && p.side == soccer::Side::kRight && p.body == 0.0 &&
      p.body_committed == 0.0) {
    return kPi;
  }
  return p.body_committed;
}

void VisualSensor::SynchSee(sim::PlayerId id, int width) {
  Client& c = clients_[id];
  c.synch_see = true;
  SetWidth(c, width);
}

std::optional<bool> VisualSensor::ChangeView(sim::PlayerId id, int width,
                                             std::optional<bool> high_quality) {
  Client& c = clients_[id];
  // rcssserver's two forms: with a quality, low is refused in synch_see mode (nothing changes);
  // without one, the width changes and the quality becomes high.
  if (high_quality && !*high_quality && c.synch_see) return std::nullopt;
  SetWidth(c, width);
  if (high_quality && !*high_quality) {
    c.send_interval /= 2;
    return false;
  }
  return true;
}

void VisualSensor::Due(Moment moment, uint64_t steps, std::vector<sim::PlayerId>* due) {
  due->clear();
  if (!enabled_) return;
  const auto& phase = timeline_.phases[steps % timeline_.phases.size()];
  const bool after_step = moment == Moment::kAfterStep;
  const int ticks = after_step ? phase.ticks_before_think : phase.ticks_after_think;
  const auto visit = [&](bool synch) {
    for (int i = 0; i < sim::kMaxPlayers; ++i) {
      Client& c = clients_[i];
      if (!c.active || c.synch_see != synch) continue;
      if (++c.send_count >= c.send_interval) {
        c.send_count = 0;
        due->push_back(i);
      }
    }
  };
  for (int k = 0; k < ticks; ++k) visit(false);
  if (timeline_.synch_see_before_think == after_step) visit(true);
}

bool VisualSensor::Decide(double probability) {
  // rcssserver's decide(): certain outside (0, 1) (and so never drawing), else a Bernoulli draw.
  if (probability >= 1.0) return true;
  if (probability <= 0.0) return false;
  return rng_.Bernoulli(probability);
}

double VisualSensor::Normal(double mean, double stddev) {
  // Marsaglia's polar method on the visual generator.
  double u, v, s;
  do {
    u = rng_.Uniform(-1.0, 1.0);
    v = rng_.Uniform(-1.0, 1.0);
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  return mean + stddev * u * std::sqrt(-2.0 * std::log(s) / s);
}

double VisualSensor::NoisyDistance(const Client& c, double actual, double focus, bool landmark) {
  if (c.gaussian_see) {
    // rcssserver's GaussianObservation: N(actual, actual * rate + focus * focus_rate), >= 0.
    const double sd =
        landmark
            ? actual * params_.land_dist_noise_rate + focus * params_.land_focus_dist_noise_rate
            : actual * params_.dist_noise_rate + focus * params_.focus_dist_noise_rate;
    return std::max(0.0, Normal(actual, sd));
  }
  // QuantizeObservation: both distances quantised on a log scale, their errors averaged, 0.1.
  const double q = landmark ? params_.quantize_step_l : params_.quantize_step;
  const double quant = std::exp(rcss::Quantize(std::log(actual + kEps), q));
  const double quant_focus = std::exp(rcss::Quantize(std::log(focus + kEps), q));
  const double observed = std::max(0.0, actual - ((focus - quant_focus) + (actual - quant)) / 2.0);
  return rcss::Quantize(observed, 0.1);
}

void VisualSensor::Change(const Client& c, const Player& me, Vec2 obj_vel, Vec2 obj_pos,
                          double actual, double noisy, double* dist_chg, double* dir_chg) const {
  if (actual == 0.0) {
    *dist_chg = 0.0;
    *dir_chg = 0.0;
    return;
  }
  const Vec2 v = obj_vel - me.vel;
  Vec2 e = obj_pos - me.pos;
  e.x /= actual;
  e.y /= actual;
  double dist = v.x * e.x + v.y * e.y;
  double dir = v.y * e.x - v.x * e.y;
  dir /= actual;
  dir *= kRad2Deg;
  *dir_chg = dir == 0.0 ? 0.0 : rcss::Quantize(dir, 0.1);
  if (c.gaussian_see) {
    dist *= noisy / actual;
    *dist_chg = rcss::Quantize(dist, 0.01);
  } else {
    *dist_chg = noisy * rcss::Quantize(dist / actual, 0.02);
  }
}

void VisualSensor::AddLines(const Player& me, double my_body, bool high, rcss::See* out) const {
  struct Line {
    const char* name;
    bool vertical;
    double at;  // x of a vertical line, y of a horizontal one
  };
  static constexpr Line kLines[] = {{"(l l)", true, -kHalfLength},
                                    {"(l r)", true, kHalfLength},
                                    {"(l t)", false, -kHalfWidth},
                                    {"(l b)", false, kHalfWidth}};
  // Inside the pitch a player sees the one line ahead; outside it up to two.
  const bool inside = std::fabs(me.pos.x) < kHalfLength && std::fabs(me.pos.y) < kHalfWidth;
  const int max_lines = inside ? 1 : 2;
  int lines = 0;
  for (const Line& l : kLines) {
    if (lines >= max_lines) break;
    // The outward normal of the line as the player faces it, and its perpendicular distance.
    const double mine = l.vertical ? me.pos.x : me.pos.y;
    double normal;
    if (l.vertical) {
      normal = l.at < 0 ? (mine < l.at ? 0.0 : kPi) : (mine > l.at ? kPi : 0.0);
    } else {
      normal = l.at < 0 ? (mine < l.at ? kPi * 0.5 : -kPi * 0.5)
                        : (mine > l.at ? -kPi * 0.5 : kPi * 0.5);
    }
    const double to_line = l.at - mine;
    const double sight = NormalizeAngle(normal - my_body - me.neck_committed);
    if (std::fabs(sight) >= kPi * 0.5) continue;
    double cross = to_line * std::tan(sight);
    cross = l.vertical ? me.pos.y - cross : cross + me.pos.x;
    const double half = l.vertical ? kHalfWidth : kHalfLength;
    if (cross < -half || cross > half) continue;
    rcss::SeenObject& o = out->objects.emplace_back();
    o.name = l.name;
    o.direction = Degrees(sight > 0 ? sight - kPi * 0.5 : sight + kPi * 0.5);
    if (high) {
      o.has_distance = true;
      o.distance = rcss::Quantize(
          std::exp(rcss::Quantize(std::log(std::fabs(to_line / std::cos(sight)) + kEps),
                                  params_.quantize_step_l)),
          0.1);
    }
    ++lines;
  }
}

void VisualSensor::Build(const sim::World& world, sim::PlayerId id, const std::string& left_team,
                         const std::string& right_team, rcss::See* out) {
  const Client& c = clients_[id];
  const Player& me = world.player(id);
  const bool high = me.view_quality_high;
  const double half_angle = c.visible_angle * 0.5;
  const double visible = params_.visible_distance;
  const bool v18 = c.version >= 18.0;
  const double my_body = CommittedBody(id, me, world.steps());
  // Distances are quantised about the focus point (protocol 18's change_focus); before 18 it is
  // the player itself, as in rcssserver.
  const Vec2 focus =
      v18 ? me.pos +
                Vec2::Polar(me.focus_dist, soccer::NormalizeAngle(me.body_committed +
                                                                  me.neck_committed + me.focus_dir))
          : me.pos;
  out->time = static_cast<int>(world.time());
  out->objects.clear();

  for (const Landmark& l : kLandmarks) {
    const Vec2 pos{l.x, l.y};
    const double ang = RelativeDirection(me, my_body, pos);
    const double actual = (me.pos - pos).Length();
    const bool in_view = std::fabs(ang) < half_angle && actual < kMaxObservation;
    if (!in_view && actual > visible) continue;
    rcss::SeenObject& o = out->objects.emplace_back();
    o.name = in_view ? l.name : l.close_name;
    o.direction = Degrees(ang);
    if (!high) continue;
    o.has_distance = true;
    o.distance = NoisyDistance(c, actual, (pos - focus).Length(), true);
    if (in_view && !Decide(Far(o.distance, kVelFar, kVelTooFar))) {
      o.has_change = true;
      Change(c, me, Vec2{}, pos, actual, o.distance, &o.distance_change, &o.direction_change);
    }
  }

  {
    const sim::Ball& ball = world.ball();
    const double ang = RelativeDirection(me, my_body, ball.pos);
    const double actual = (me.pos - ball.pos).Length();
    const bool in_view = std::fabs(ang) < half_angle && actual < kMaxObservation;
    if (in_view || actual <= visible) {
      rcss::SeenObject& o = out->objects.emplace_back();
      o.name = in_view ? "(b)" : "(B)";
      o.direction = Degrees(ang);
      if (high) {
        o.has_distance = true;
        o.distance = NoisyDistance(c, actual, (ball.pos - focus).Length(), false);
        if (in_view && !Decide(Far(o.distance, kVelFar, kVelTooFar))) {
          o.has_change = true;
          Change(c, me, ball.vel, ball.pos, actual, o.distance, &o.distance_change,
                 &o.direction_change);
        }
      }
    }
  }

  const double team_far = v18 ? kMaxObservation : kOldTeamFar;
  const double team_too_far = v18 ? kMaxObservation : kOldTeamTooFar;
  for (int i = 0; i < sim::kMaxPlayers; ++i) {
    const Player& p = world.player(i);
    if (i == id || !p.enabled) continue;
    const double ang = RelativeDirection(me, my_body, p.pos);
    const double actual = (me.pos - p.pos).Length();
    const bool in_view = std::fabs(ang) < half_angle && actual < kMaxObservation;
    if (!in_view && actual > visible) continue;
    rcss::SeenObject& o = out->objects.emplace_back();
    o.direction = Degrees(ang);
    if (!in_view) {
      o.name = "(P)";
      if (high) {
        o.has_distance = true;
        o.distance = NoisyDistance(c, actual, (p.pos - focus).Length(), false);
      }
      continue;
    }
    o.player = true;
    const double noisy = NoisyDistance(c, actual, (p.pos - focus).Length(), false);
    if (high) {
      o.has_distance = true;
      o.distance = noisy;
    }
    if (Decide(Far(noisy, team_far, team_too_far))) continue;  // (p): not even the team
    o.team = p.side == soccer::Side::kLeft ? left_team : right_team;
    const bool unum = !Decide(Far(noisy, kUnumFar, kUnumTooFar));
    if (unum) {
      o.unum = p.unum;
      o.goalie = p.goalie;
    }
    if (!high) continue;
    if (unum) {
      o.has_change = true;
      Change(c, me, p.vel, p.pos, actual, noisy, &o.distance_change, &o.direction_change);
      o.has_body = true;
      const double body = CommittedBody(i, p, world.steps());
      o.body_direction = Degrees(NormalizeAngle(body - my_body - me.neck_committed));
      o.head_direction =
          Degrees(NormalizeAngle(p.neck_committed + body - my_body - me.neck_committed));
    }
    if (p.arm_pointing) {
      // rcssserver's noisy arm: N(direction, sigma), sigma from 1.25 degrees near to 180 far.
      const double head = CommittedBody(i, p, world.steps()) + p.neck_committed;
      double dir = NormalizeAngle((p.arm_target - p.pos).Angle() - head);
      dir += head - my_body - me.neck_committed;
      double sigma = std::pow(actual / kMaxObservation, 4);  // type 0's team_too_far_length
      const double min_noise = Deg2Rad(2.5) * 0.5;
      sigma = sigma * (kPi - min_noise) + min_noise;
      o.point_direction = Degrees(NormalizeAngle(Normal(dir, sigma)));
    }
    o.action = p.Tackling() ? rcss::PlayerAction::kTackle
               : p.Kicked() ? rcss::PlayerAction::kKick
                            : rcss::PlayerAction::kNone;
  }

  AddLines(me, my_body, high, out);
}

}  // namespace mimic::protocol
