#include "common/env/world_model.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <vector>

#include "common/rcss/codec.h"
#include "common/soccer/field.h"
#include "common/soccer/physics.h"

namespace mimic::env {
namespace {

using Cov = std::array<double, 3>;  // xx, xy, yy

constexpr double kSqrt12 = 3.4641016151377544;
// rcssserver's largest observation distance (the pitch's diagonal).
const double kMaxObservation = std::hypot(105.0, 68.0);

Cov Add(const Cov& a, const Cov& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
Cov Isotropic(double var) {
  return {var, 0.0, var};
}

// The covariance of an error of sd `radial` along `angle` and `tangential` across it.
Cov Oriented(double angle, double radial, double tangential) {
  const double c = std::cos(angle), s = std::sin(angle);
  const double r2 = radial * radial, t2 = tangential * tangential;
  return {r2 * c * c + t2 * s * s, (r2 - t2) * c * s, r2 * s * s + t2 * c * c};
}

// Kalman update of x (covariance P) with z (covariance R). Returns the squared Mahalanobis
// distance of the innovation (before the update).
double KalmanUpdate(Vec2* x, Cov* P, Vec2 z, const Cov& R) {
  const Cov S = Add(*P, R);
  const double det = S[0] * S[2] - S[1] * S[1];
  if (det <= 0.0) return 0.0;
  const double i0 = S[2] / det, i1 = -S[1] / det, i2 = S[0] / det;  // S^-1
  const Vec2 e = z - *x;
  const double m = e.x * (i0 * e.x + i1 * e.y) + e.y * (i1 * e.x + i2 * e.y);
  // K = P S^-1 (2x2, not symmetric in general)
  const Cov& p = *P;
  const double k00 = p[0] * i0 + p[1] * i1, k01 = p[0] * i1 + p[1] * i2;
  const double k10 = p[1] * i0 + p[2] * i1, k11 = p[1] * i1 + p[2] * i2;
  *x = {x->x + k00 * e.x + k01 * e.y, x->y + k10 * e.x + k11 * e.y};
  // P = (I - K) P, kept symmetric
  const double n0 = (1.0 - k00) * p[0] - k01 * p[1];
  const double n1 = (1.0 - k00) * p[1] - k01 * p[2];
  const double n2 = -k10 * p[1] + (1.0 - k11) * p[2];
  *P = {n0, n1, n2};
  return m;
}

double Mahalanobis(Vec2 e, const Cov& S) {
  const double det = S[0] * S[2] - S[1] * S[1];
  if (det <= 0.0) return 0.0;
  return (e.x * (S[2] * e.x - S[1] * e.y) + e.y * (-S[1] * e.x + S[0] * e.y)) / det;
}

std::vector<std::string_view> Words(std::string_view name) {
  std::vector<std::string_view> w;
  if (name.size() < 2 || name.front() != '(' || name.back() != ')') return w;
  name = name.substr(1, name.size() - 2);
  size_t i = 0;
  while (i < name.size()) {
    const size_t j = name.find(' ', i);
    const size_t end = j == std::string_view::npos ? name.size() : j;
    if (end > i) w.push_back(name.substr(i, end - i));
    i = end + 1;
  }
  return w;
}

// +1 for r or b, -1 for l or t, 0 otherwise.
int SideSign(std::string_view w) {
  if (w == "r" || w == "b") return 1;
  if (w == "l" || w == "t") return -1;
  return 0;
}

// The sight line's direction (relative to the head) from a seen line's direction: rcssserver
// reports the angle between the line and the sight line, sight - 90 for sight > 0 and
// sight + 90 otherwise; 0 (a sight line along the line) cannot be told apart.
std::optional<double> SightFromLine(int direction) {
  if (direction < 0) return Deg2Rad(direction + 90.0);
  if (direction > 0) return Deg2Rad(direction - 90.0);
  return std::nullopt;
}

}  // namespace

std::optional<Vec2> LandmarkPosition(std::string_view name) {
  using namespace soccer;
  const std::vector<std::string_view> w = Words(name);
  const size_t n = w.size();
  if (n == 2 && w[0] == "g" && (w[1] == "l" || w[1] == "r")) {
    return Vec2{SideSign(w[1]) * kPitchHalfLength, 0.0};
  }
  if (n < 2 || w[0] != "f") return std::nullopt;
  auto number = [](std::string_view s) -> std::optional<double> {
    int v = -1;
    auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size() || v % 10 != 0 || v < 0 || v > 50) {
      return std::nullopt;
    }
    return v;
  };
  const bool lr = w[1] == "l" || w[1] == "r";
  const bool tb = w[1] == "t" || w[1] == "b";
  const double outer = kPitchMargin;  // the outer flags stand 5 m beyond the lines
  if (w[1] == "c") {                  // (f c), (f c t), (f c b)
    if (n == 2) return Vec2{0.0, 0.0};
    if (n == 3 && (w[2] == "t" || w[2] == "b")) {
      return Vec2{0.0, SideSign(w[2]) * kPitchHalfWidth};
    }
    return std::nullopt;
  }
  if ((w[1] == "g" || w[1] == "p") && n == 4 && (w[2] == "l" || w[2] == "r")) {
    // goal posts (f g r t), penalty area corners and centre (f p l c)
    const bool goal = w[1] == "g";
    const double x =
        SideSign(w[2]) * (goal ? kPitchHalfLength : kPitchHalfLength - kPenaltyAreaLength);
    const double half = goal ? kGoalHalfWidth : kPenaltyAreaHalfWidth;
    if (w[3] == "t" || w[3] == "b") return Vec2{x, SideSign(w[3]) * half};
    if (w[3] == "c" && !goal) return Vec2{x, 0.0};
    return std::nullopt;
  }
  if (lr && n == 3 && (w[2] == "t" || w[2] == "b")) {  // corners (f r t)
    return Vec2{SideSign(w[1]) * kPitchHalfLength, SideSign(w[2]) * kPitchHalfWidth};
  }
  if (lr && n == 3 && w[2] == "0") return Vec2{SideSign(w[1]) * (kPitchHalfLength + outer), 0.0};
  if (lr && n == 4 && (w[2] == "t" || w[2] == "b")) {  // (f r t 10)
    const auto v = number(w[3]);
    if (!v || *v == 0 || *v > 30) return std::nullopt;
    return Vec2{SideSign(w[1]) * (kPitchHalfLength + outer), SideSign(w[2]) * *v};
  }
  if (tb && n == 3 && w[2] == "0") return Vec2{0.0, SideSign(w[1]) * (kPitchHalfWidth + outer)};
  if (tb && n == 4 && (w[2] == "l" || w[2] == "r")) {  // (f t r 10)
    const auto v = number(w[3]);
    if (!v || *v == 0) return std::nullopt;
    return Vec2{SideSign(w[2]) * *v, SideSign(w[1]) * (kPitchHalfWidth + outer)};
  }
  return std::nullopt;
}

// ---- WorldModel ------------------------------------------------------------------------------

WorldModel::WorldModel(const soccer::ServerParams& params, const WorldModelOptions& options)
    : params_(params), options_(options) {}

void WorldModel::Commanded(const ServerCommand& body) {
  last_body_ = body;
  kick_pos_ = pos_;
  kick_body_ = body_;
}

void WorldModel::PredictSelf(const rcss::SenseBody& sb) {
  if (last_body_.kind == ServerCommand::Kind::kTurn) {
    // rcssserver: moment / (1 + inertia_moment * speed), speed before the step (the last report).
    body_ = NormalizeRad(body_ +
                         Deg2Rad(last_body_.direction) / (1.0 + params_.inertia_moment * speed_));
  }
  neck_ = Deg2Rad(sb.head_angle);
  speed_ = sb.speed;
  vel_ = Vec2::Polar(sb.speed, body_ + neck_ + Deg2Rad(sb.speed_direction));
  if (localised_) {
    // The step moved the player by its velocity before the decay the report includes.
    pos_ += vel_ / params_.player_decay;
    // The report's rounding (0.01, and truncated degrees) and, after a turn, its noise.
    const double sd = 0.015 + 0.03 * sb.speed / params_.player_decay;
    pos_cov_ = Add(pos_cov_, Isotropic(sd * sd));
  }
  ++pos_age_;
}

std::optional<double> WorldModel::HeadFromLines(const rcss::See& see) const {
  using namespace soccer;
  for (const rcss::SeenObject& o : see.objects) {
    if (o.player || o.name.size() != 5 || o.name.substr(0, 3) != "(l ") continue;
    const std::optional<double> sight = SightFromLine(o.direction);
    if (!sight) continue;
    // The line's normal as the player faces it: outward from inside the pitch; a player beyond
    // the line faces it from outside (the predicted position tells, once localised).
    const char which = o.name[3];
    double normal;
    bool beyond = false;
    switch (which) {
      case 'l':
        normal = kPi;
        beyond = localised_ && pos_.x < -kPitchHalfLength;
        break;
      case 'r':
        normal = 0.0;
        beyond = localised_ && pos_.x > kPitchHalfLength;
        break;
      case 't':
        normal = -kPi / 2;
        beyond = localised_ && pos_.y < -kPitchHalfWidth;
        break;
      case 'b':
        normal = kPi / 2;
        beyond = localised_ && pos_.y > kPitchHalfWidth;
        break;
      default:
        continue;
    }
    if (beyond) normal += kPi;
    return NormalizeRad(normal - *sight);
  }
  return std::nullopt;
}

void WorldModel::Localise(const rcss::See& see) {
  struct Seen {
    Vec2 global;
    double dist;
    double dir;  // radians, relative to the head
  };
  std::vector<Seen> flags;
  for (const rcss::SeenObject& o : see.objects) {
    if (o.player || !o.has_distance) continue;
    if (const std::optional<Vec2> at = LandmarkPosition(o.name)) {
      flags.push_back({*at, o.distance, Deg2Rad(o.direction)});
    }
  }
  // The head direction: a line is the best (its direction is off by the rounding, half a
  // degree); else the pair of flags farthest apart (their offset's direction in the head frame
  // against the known one); else one flag and the predicted position.
  std::optional<double> head = HeadFromLines(see);
  double head_sd = Deg2Rad(0.3);
  if (!head && flags.size() >= 2) {
    double best = 0.0;
    for (size_t i = 0; i < flags.size(); ++i) {
      for (size_t j = i + 1; j < flags.size(); ++j) {
        const double sep = (flags[j].global - flags[i].global).Length();
        if (sep <= best) continue;
        const Vec2 rel =
            Vec2::Polar(flags[j].dist, flags[j].dir) - Vec2::Polar(flags[i].dist, flags[i].dir);
        best = sep;
        head = NormalizeRad((flags[j].global - flags[i].global).Angle() - rel.Angle());
        head_sd = (0.003 * (flags[i].dist + flags[j].dist) + 0.05) / sep;
      }
    }
  }
  if (!head && flags.size() == 1 && localised_) {
    head = NormalizeRad((flags[0].global - pos_).Angle() - flags[0].dir);
    head_sd = std::sqrt(pos_cov_[0] + pos_cov_[2]) / std::max(1.0, flags[0].dist);
  }
  if (head) body_ = NormalizeRad(*head - neck_);
  if (flags.empty() || (!head && !localised_)) return;
  double h = body_ + neck_;
  // Each flag's implied position, weighted by its error: the distance's quantisation (half of
  // quantize_step_l on the log scale, then 0.1), the direction's rounding and the head's error.
  auto estimate = [&](const std::vector<bool>& use, Vec2* mean, double* var) {
    double wsum = 0.0;
    Vec2 sum;
    double dsum = 0.0;
    for (size_t i = 0; i < flags.size(); ++i) {
      if (!use[i]) continue;
      const double d = flags[i].dist;
      const double radial = 0.5 * d * params_.quantize_step_l / kSqrt12 + 0.1 / kSqrt12;
      const double tangential = d * Deg2Rad(1.0) / kSqrt12;
      const double w = 1.0 / (radial * radial + tangential * tangential);
      sum += (flags[i].global - Vec2::Polar(d, h + flags[i].dir)) * w;
      wsum += w;
      dsum += d * w;
    }
    if (wsum <= 0.0) return false;
    *mean = sum / wsum;
    const double mean_dist = dsum / wsum;
    *var = 1.0 / wsum + std::pow(head_sd * mean_dist, 2);
    return true;
  };
  std::vector<bool> use(flags.size(), true);
  Vec2 mean;
  double var = 0.0;
  if (!estimate(use, &mean, &var)) return;
  // One pass against outliers: flags more than 3 sd (and 0.5 m) from the mean are dropped.
  int used = 0;
  for (size_t i = 0; i < flags.size(); ++i) {
    const Vec2 p = flags[i].global - Vec2::Polar(flags[i].dist, h + flags[i].dir);
    const double d = flags[i].dist;
    const double sd = 0.01 * d + 0.1;
    use[i] = (p - mean).Length() <= std::max(0.5, 3.0 * sd);
    used += use[i];
  }
  if (used == 0 || !estimate(use, &mean, &var)) return;
  if (used >= 2) {
    // The head and the position together: the rotation that best lays the flags' observed
    // offsets onto their known places (weighted least squares, 2-D Procrustes), its error
    // about the flags' noise over their spread, fused with the first estimate (a line's is
    // off by its rounding alone).
    double wsum = 0.0;
    Vec2 fbar, rbar;
    std::vector<double> w(flags.size(), 0.0);
    for (size_t i = 0; i < flags.size(); ++i) {
      if (!use[i]) continue;
      const double d = flags[i].dist;
      const double sd =
          0.5 * d * params_.quantize_step_l / kSqrt12 + 0.1 / kSqrt12 + d * Deg2Rad(1.0) / kSqrt12;
      w[i] = 1.0 / (sd * sd);
      wsum += w[i];
      fbar += flags[i].global * w[i];
      rbar += Vec2::Polar(d, neck_ + flags[i].dir) * w[i];  // in the body frame
    }
    fbar = fbar / wsum;
    rbar = rbar / wsum;
    double dot = 0.0, cross = 0.0, lever = 0.0;
    for (size_t i = 0; i < flags.size(); ++i) {
      if (!use[i]) continue;
      const Vec2 f = flags[i].global - fbar;
      const Vec2 r = Vec2::Polar(flags[i].dist, neck_ + flags[i].dir) - rbar;
      dot += w[i] * r.Dot(f);
      cross += w[i] * r.Cross(f);
      lever += w[i] * f.SquaredLength();
    }
    if (lever > 0.0) {
      const double fitted = std::atan2(cross, dot);  // the body direction
      const double fitted_var = 1.0 / lever;
      const double first_var = head_sd * head_sd;
      const double k = fitted_var / (fitted_var + first_var);
      body_ = NormalizeRad(fitted + k * NormalizeRad(body_ - fitted));
      head_sd = std::sqrt(fitted_var * first_var / (fitted_var + first_var));
      h = body_ + neck_;
      if (!estimate(use, &mean, &var)) return;
    }
  }
  flags_used_ = used;
  const Cov R = Isotropic(var);
  const bool jumped = localised_ && Mahalanobis(mean - pos_, Add(pos_cov_, R)) > 25.0 &&
                      (mean - pos_).Length() > 1.0;
  if (!localised_ || jumped) {
    // First localisation, or moved by someone else (the trainer's placement): take the sees.
    pos_ = mean;
    pos_cov_ = R;
  } else {
    KalmanUpdate(&pos_, &pos_cov_, mean, R);
  }
  localised_ = true;
  pos_age_ = 0;
}

WorldModel::Observation WorldModel::Observe(const rcss::SeenObject& o) const {
  Observation z;
  const double h = body_ + neck_;
  const double d = o.distance;
  const double angle = h + Deg2Rad(o.direction);
  const Vec2 e = Vec2::Polar(1.0, angle);
  z.pos = pos_ + e * d;
  // quantize_step on the log scale, halved by rcssserver's averaging with the focus point (the
  // player itself), then 0.1; the direction's rounding; the own position's error.
  const double radial = 0.5 * d * params_.quantize_step / kSqrt12 + 0.1 / kSqrt12;
  const double tangential = d * Deg2Rad(1.0) / kSqrt12 + d * Deg2Rad(0.3);
  z.cov = Add(Oriented(angle, radial, tangential), pos_cov_);
  if (o.has_change) {
    const Vec2 normal{-e.y, e.x};
    // distance change: d_q * round(v_r / d, 0.02); direction change: round(v_t / d, 0.1 deg)
    const Vec2 rel = e * o.distance_change + normal * (Deg2Rad(o.direction_change) * d);
    z.vel = vel_ + rel;
    const double vr = 0.02 * d / kSqrt12 + 0.05 * std::fabs(o.distance_change) + 0.01;
    const double vt =
        Deg2Rad(0.1) * d / kSqrt12 + 0.01 + std::fabs(Deg2Rad(o.direction_change) * d) * 0.02;
    z.vel_cov = Oriented(angle, vr, vt);
  }
  return z;
}

void WorldModel::Predict(Track* t, double decay, double pos_noise, double vel_noise) const {
  if (!t->known) return;
  t->pos += t->vel;
  t->pos_cov = Add(Add(t->pos_cov, t->vel_cov), Isotropic(pos_noise * pos_noise));
  t->vel *= decay;
  const double d2 = decay * decay;
  t->vel_cov = Add({t->vel_cov[0] * d2, t->vel_cov[1] * d2, t->vel_cov[2] * d2},
                   Isotropic(vel_noise * vel_noise));
  ++t->pos_age;
  ++t->vel_age;
  t->seen_this_cycle = false;
}

void WorldModel::Fuse(Track* t, const Observation& z) {
  const bool jumped = !t->known || (Mahalanobis(z.pos - t->pos, Add(t->pos_cov, z.cov)) > 25.0 &&
                                    (z.pos - t->pos).Length() > 1.0);
  if (jumped) {
    t->pos = z.pos;
    t->pos_cov = z.cov;
    t->vel = z.vel.value_or(Vec2{});
    t->vel_cov = z.vel ? z.vel_cov : Isotropic(1.0);
    t->vel_age = z.vel ? 0 : 1000;
  } else {
    KalmanUpdate(&t->pos, &t->pos_cov, z.pos, z.cov);
    if (z.vel) {
      KalmanUpdate(&t->vel, &t->vel_cov, *z.vel, z.vel_cov);
      t->vel_age = 0;
    }
  }
  t->known = true;
  t->pos_age = 0;
  t->seen_this_cycle = true;
}

bool WorldModel::ShouldSee(Vec2 pos, const Cov& cov) const {
  const Vec2 rel = pos - pos_;
  const double d = rel.Length();
  const double sd = std::sqrt(std::max(0.0, cov[0] + cov[2]));
  if (d + 2.0 * sd < params_.visible_distance - 0.5) return true;  // seen as (B) or (P) all around
  if (d >= kMaxObservation) return false;
  static constexpr double kSynch[3] = {60.0, 120.0, 180.0};
  static constexpr double kTimer[3] = {45.0, 90.0, 180.0};
  const int w = view_width_ < 0 ? 0 : view_width_ > 2 ? 2 : view_width_;
  const double width = (options_.synch_see ? kSynch : kTimer)[w];
  const double half = Deg2Rad(width * params_.visible_angle / 90.0 * 0.5);
  const double off = std::fabs(NormalizeRad(rel.Angle() - body_ - neck_));
  return off < half - Deg2Rad(5.0) - std::atan2(1.0 + 2.0 * sd, d);
}

void WorldModel::SeeBall(const rcss::See& see) {
  for (const rcss::SeenObject& o : see.objects) {
    if (o.player || !o.has_distance || (o.name != "(b)" && o.name != "(B)")) continue;
    Fuse(&ball_, Observe(o));
    return;
  }
  if (ball_.known && ShouldSee(ball_.pos, ball_.pos_cov)) {
    // Not where we thought: forget where it is (its velocity goes with it).
    ball_.known = false;
    ball_.pos_age = ball_.vel_age = 1000;
  }
}

void WorldModel::SeePlayers(const rcss::See& see) {
  const soccer::Side own = options_.side;
  const soccer::Side other =
      own == soccer::Side::kLeft ? soccer::Side::kRight : soccer::Side::kLeft;
  const double h = body_ + neck_;
  for (const rcss::SeenObject& o : see.objects) {
    if (!(o.player || o.name == "(P)") || !o.has_distance) continue;
    const bool side_known = !o.team.empty();
    const soccer::Side side = o.team == options_.team ? own : other;
    Observation z = Observe(o);
    Track* match = nullptr;
    if (side_known && o.unum > 0) {
      for (Track& t : players_) {
        if (t.known && t.side_known && t.side == side && t.unum == o.unum) match = &t;
      }
    }
    if (!match) {
      // The nearest tracked player this one can be: not seen yet in this see, of the same team
      // when both are told, numbered alike when both are, within what it can have run.
      double best = 1e9;
      for (Track& t : players_) {
        if (!t.known || t.seen_this_cycle) continue;
        if (side_known && t.side_known && t.side != side) continue;
        if (o.unum > 0 && t.unum > 0) continue;
        const double gate = 2.0 + 1.2 * t.pos_age + 3.0 * std::sqrt(z.cov[0] + z.cov[2]);
        const double d = (t.pos - z.pos).Length();
        if (d < gate && d < best) {
          best = d;
          match = &t;
        }
      }
    }
    if (!match) {
      for (Track& t : players_) {
        if (!t.known) {
          t = Track{};
          match = &t;
          break;
        }
      }
    }
    if (!match) continue;  // more players than slots: ignore the rest
    if (side_known) {
      match->side = side;
      match->side_known = true;
    }
    if (o.unum > 0) {
      match->unum = o.unum;
      match->goalie = o.goalie;
    }
    if (o.has_body) {
      match->body = NormalizeRad(Deg2Rad(o.body_direction) + h);
      match->body_known = true;
    }
    Fuse(match, z);
  }
  for (Track& t : players_) {
    if (!t.known) continue;
    t.missed = t.seen_this_cycle ? 0 : t.missed + ShouldSee(t.pos, t.pos_cov);
    if (t.missed >= 2) t.known = false;
  }
}

void WorldModel::Update(const rcss::SenseBody& sb, const rcss::See* see, world::GameMode mode,
                        world::WorldState* out) {
  cycle_ = sb.time;
  view_width_ = sb.view_width == rcss::ViewWidth::kNarrow ? 0
                : sb.view_width == rcss::ViewWidth::kWide ? 2
                                                          : 1;
  // The ball: moved by its velocity and by our kick of the last cycle, then decayed. The server
  // counts a kick only when the ball was kickable, so sense_body's kick count tells whether it
  // was, whatever the quantised sees said: a ball thought kickable that was not is put just
  // beyond the kickable area (and the other way round).
  const bool kick_done = have_sense_ && sb.counts.kick != kick_count_;
  kick_count_ = sb.counts.kick;
  have_sense_ = true;
  if (ball_.known && last_body_.kind == ServerCommand::Kind::kKick) {
    const Vec2 rel = ball_.pos - kick_pos_;
    const double ka = params_.kickable_area();
    if (kick_done && rel.Length() > ka) ball_.pos = kick_pos_ + rel.WithLength(ka - 0.02);
    if (!kick_done && rel.Length() <= ka) ball_.pos = kick_pos_ + rel.WithLength(ka + 0.02);
  }
  if (ball_.known && last_body_.kind == ServerCommand::Kind::kKick && kick_done) {
    Vec2 accel = soccer::KickAcceleration(params_, kick_pos_, kick_body_, ball_.pos,
                                          last_body_.power, last_body_.direction);
    if (accel.Length() > params_.ball_accel_max) accel = accel.WithLength(params_.ball_accel_max);
    ball_.vel += accel;
    if (ball_.vel.Length() > params_.ball_speed_max)
      ball_.vel = ball_.vel.WithLength(params_.ball_speed_max);
    ball_.vel_cov = Add(ball_.vel_cov, Isotropic(std::pow(params_.kick_rand * 0.5 + 0.05, 2)));
  }
  Predict(&ball_, params_.ball_decay, 0.02, 0.02);
  // A player's process noise per cycle: what a positioning player typically changes (0.1 m,
  // 0.05 m/cycle), not a full dash's 0.24 m/cycle (the filter follows within a few sees). Larger
  // values follow the change information's noise (0.006 of the distance per cycle) and cost the
  // stochastic teacher 8 points against the keeper (an overrated keeper speed).
  for (Track& t : players_) Predict(&t, params_.player_decay, 0.1, 0.05);
  PredictSelf(sb);
  last_body_ = ServerCommand{};
  if (see != nullptr && see->time == sb.time) {
    Localise(*see);
    vel_ = Vec2::Polar(sb.speed, body_ + neck_ + Deg2Rad(sb.speed_direction));
    if (localised_) {
      SeeBall(*see);
      SeePlayers(*see);
    }
  } else if (see != nullptr) {
    ++stale_sees_;
  }
  for (Track& t : players_) {
    if (t.known && t.pos_age > kPlayerMemoryCycles) t.known = false;
  }
  Write(mode, sb, out);
}

void WorldModel::Write(world::GameMode mode, const rcss::SenseBody& sb,
                       world::WorldState* out) const {
  const bool mirror = options_.side == soccer::Side::kRight;
  auto pos = [&](Vec2 v) { return mirror ? -v : v; };
  auto angle = [&](double rad) { return NormalizeDeg(Rad2Deg(rad) + (mirror ? 180.0 : 0.0)); };
  out->cycle = cycle_;
  out->mode = mode;
  world::PlayerState& me = out->self;
  me = world::PlayerState{};
  me.side = options_.side;
  me.unum = options_.unum;
  me.goalie = options_.goalie;
  me.pos = pos(pos_);
  me.vel = pos(vel_);
  me.body_deg = angle(body_);
  me.neck_deg = Rad2Deg(neck_);
  me.stamina = sb.stamina;
  me.effort = sb.effort;
  me.capacity = sb.capacity;
  me.vel_valid = localised_ && pos_age_ < 10;
  out->self_invalidated = !localised_;
  out->self_pos_valid = localised_ && pos_age_ < kSelfPosValidCycles;
  out->self_vel_valid = me.vel_valid;
  out->collision_ball = sb.collision_ball;
  out->collision_player = sb.collision_player;
  out->collision_post = sb.collision_post;
  out->tackle_expires = sb.tackle_expires;
  out->foul_charged_expires = sb.foul_charged;
  out->ball.pos = pos(ball_.pos);
  out->ball.vel = pos(ball_.vel);
  out->ball.pos_valid = ball_.known && ball_.pos_age < kBallPosValidCycles;
  out->ball.vel_valid = ball_.known && ball_.vel_age < kBallVelValidCycles;
  out->ball.seen_this_cycle = ball_.known && ball_.pos_age == 0;
  out->num_teammates = out->num_opponents = 0;
  for (const Track& t : players_) {
    if (!t.known || !t.side_known) continue;
    const bool mate = t.side == options_.side;
    int& n = mate ? out->num_teammates : out->num_opponents;
    if (n >= soccer::kMaxPlayersPerSide) continue;
    world::PlayerState& p = (mate ? out->teammates : out->opponents)[n++];
    p = world::PlayerState{};
    p.side = t.side;
    p.unum = t.unum;
    p.goalie = t.goalie;
    p.pos = pos(t.pos);
    p.vel = pos(t.vel);
    p.vel_valid = t.vel_age < 5;
    p.body_deg = t.body_known ? angle(t.body) : angle(t.vel.Angle());
  }
}

double WorldModel::NeckMoment(const ServerCommand& body) {
  double next_body = body_;
  if (body.kind == ServerCommand::Kind::kTurn) {
    next_body += Deg2Rad(body.direction) / (1.0 + params_.inertia_moment * speed_);
  }
  double target;  // the neck angle wanted, degrees
  const Vec2 next_self = pos_ + vel_;
  const Vec2 next_ball = ball_.pos + ball_.vel;
  const bool ball_valid = ball_.known && ball_.pos_age < kBallPosValidCycles;
  if (ball_valid && (next_ball - next_self).Length() < params_.visible_distance - 0.7 &&
      cycle_ % 2 == 0) {
    // The ball is seen all around this close (without its change information, though): every
    // other cycle look at the nearest opponent (the keeper), or at the goal to attack when none
    // is known, as librcsc's Neck_TurnToBallOrScan scans while the ball is near and seen.
    const soccer::Side other =
        options_.side == soccer::Side::kLeft ? soccer::Side::kRight : soccer::Side::kLeft;
    Vec2 look{
        options_.side == soccer::Side::kLeft ? soccer::kPitchHalfLength : -soccer::kPitchHalfLength,
        0.0};
    double best = 1e9;
    for (const Track& t : players_) {
      if (t.known && t.side_known && t.side == other && (t.pos - next_self).Length() < best) {
        best = (t.pos - next_self).Length();
        look = t.pos + t.vel;
      }
    }
    target = Rad2Deg(NormalizeRad((look - next_self).Angle() - next_body));
  } else if (ball_valid) {
    target = Rad2Deg(NormalizeRad((next_ball - next_self).Angle() - next_body));
  } else {
    // Scan: sweep the neck from one end of its range to the other, a view width at a time.
    const double step = 50.0;
    if (neck_ == 0.0) {  // a fresh scan: first toward the side the ball was last on
      scan_direction_ = NormalizeRad((ball_.pos - pos_).Angle() - body_) < 0.0 ? -1 : 1;
    }
    target = Rad2Deg(neck_) + scan_direction_ * step;
    if (target >= params_.maxneckang || target <= params_.minneckang)
      scan_direction_ = -scan_direction_;
  }
  target = std::clamp(target, params_.minneckang, params_.maxneckang);
  const double moment = std::round(target - Rad2Deg(neck_));
  return std::clamp(moment, params_.minneckmoment, params_.maxneckmoment);
}

std::string CommandWithNeck(const ServerCommand& body, WorldModel* model) {
  std::string text = FormatCommand(body);
  const double neck = model->NeckMoment(body);
  if (neck != 0.0) text += rcss::ToText(rcss::player::Command(rcss::player::TurnNeck{neck}));
  model->Commanded(body);
  return text;
}

}  // namespace mimic::env
