// Movement and collisions, the physical phases of the step (SPEC.md section 4): the dash
// effect of both legs, rcssserver's MPObject::_inc for every object (clamps, noise, goal posts,
// move, decay), stamina, and the collision pass.
#include <algorithm>
#include <cmath>
#include <utility>

#include "common/soccer/physics.h"
#include "sim/pitch.h"
#include "sim/world.h"

namespace mimic::sim {
namespace {

// rcssserver's PVector::between: p lies in the axis-aligned box spanned by begin and end.
bool Between(Vec2 p, Vec2 begin, Vec2 end) {
  if (begin.x > end.x) std::swap(begin, end);
  if (begin.x <= p.x && p.x <= end.x) {
    return begin.y < end.y ? (begin.y <= p.y && p.y <= end.y) : (begin.y >= p.y && p.y >= end.y);
  }
  return false;
}

struct Circle {
  Vec2 center;
  double radius;
  bool operator==(const Circle& o) const { return center == o.center && radius == o.radius; }
};

// First intersection of the segment begin -> end with a circle (the post test of
// rcssserver's MPObject::_inc), computed in the circle's frame.
bool IntersectSegmentCircle(Vec2 begin, Vec2 end, const Circle& c, Vec2* inter) {
  if (begin == end) return false;
  if ((begin - end).Length() < (begin - c.center).Length() - c.radius) return false;
  const Vec2 b = begin - c.center;
  const Vec2 e = end - c.center;
  const double dx = e.x - b.x, dy = e.y - b.y;
  const double dr2 = dx * dx + dy * dy;
  const double d = b.x * e.y - e.x * b.y;
  double disc = c.radius * c.radius * dr2 - d * d;
  if (disc <= 0.0) return false;
  disc = std::sqrt(disc);
  const double x1 = (d * dy + dx * disc) / dr2;
  const double x2 = (d * dy - dx * disc) / dr2;
  const double y1 = (-d * dx + std::fabs(dy) * disc) / dr2;
  const double y2 = (-d * dx - std::fabs(dy) * disc) / dr2;
  Vec2 first = dy < 0 ? Vec2(x2, y1) : Vec2(x1, y1);
  Vec2 second = dy < 0 ? Vec2(x1, y2) : Vec2(x2, y2);
  const bool first_in = Between(first, b, e);
  const bool second_in = Between(second, b, e);
  if (!first_in && !second_in) return false;
  Vec2 hit;
  if (!first_in) {
    hit = second;
    second = first;
  } else if (!second_in) {
    hit = first;
  } else if ((b - first).Length() < (b - second).Length()) {
    hit = first;
  } else {
    hit = second;
    second = first;
  }
  if (hit == b && !Between(second, b, e)) return false;
  *inter = hit + c.center;
  return true;
}

// The goal post nearest to `pos`, grown by the object's size.
Circle NearestPost(Vec2 pos, double size, double goal_width) {
  const double px = soccer::kPitchHalfLength - soccer::kGoalPostRadius;
  const double py = goal_width * 0.5 + soccer::kGoalPostRadius;
  return {{pos.x > 0 ? px : -px, pos.y > 0 ? py : -py}, soccer::kGoalPostRadius + size};
}

// Reflects v about the normal pointing from the object to the post centre.
Vec2 Reflect(Vec2 v, Vec2 toward_center) {
  const double th = toward_center.Angle();
  Vec2 r = v.Rotated(-th);
  r.x = -r.x;
  return r.Rotated(th);
}

}  // namespace

void World::ApplyDashEffect(Player& p) {
  if (p.left_leg.command != Leg::Command::kDash && p.right_leg.command != Leg::Command::kDash) {
    return;
  }
  ++p.counts.dash;
  const double lp = p.left_leg.command == Leg::Command::kDash ? p.left_leg.dash_power : 0.0;
  const double rp = p.right_leg.command == Leg::Command::kDash ? p.right_leg.dash_power : 0.0;
  double lc = lp < 0.0 ? -lp : lp * 0.5;
  double rc = rp < 0.0 ? -rp : rp * 0.5;
  double consumed = lc + rc;
  if (consumed < 1.0e-5) return;
  consumed = std::min(consumed, p.stamina + ParamsOf(p).extra_stamina);
  // As rcssserver: the right share is computed with the left share already rescaled, so a
  // stamina-limited dash has unequal legs and turns the body (verified on 19.0.0).
  const double lc_share = consumed * lc / (lc + rc);
  const double rc_share = consumed * rc / (lc_share + rc);

  auto leg_accel = [&](double leg_power, double leg_dir, double consumed_share) {
    const double power = Clamp(leg_power < 0.0 ? -consumed_share : consumed_share * 2.0,
                               params_.min_dash_power, params_.max_dash_power);
    const double rate = soccer::DashDirectionRate(params_, leg_dir);
    double magnitude = std::fabs(p.effort * power * rate * ParamsOf(p).dash_power_rate);
    if (p.pos.y < 0.0) {
      magnitude /= (p.side == Side::kLeft ? params_.slowness_on_top_for_left_team
                                          : params_.slowness_on_top_for_right_team);
    }
    Vec2 accel =
        Vec2::Polar(magnitude, soccer::NormalizeAngle(p.body_committed + Deg2Rad(leg_dir)));
    return power < 0.0 ? -accel : accel;
  };
  const Vec2 left_accel = leg_accel(lp, p.left_leg.dash_dir, lc_share);
  const Vec2 right_accel = leg_accel(rp, p.right_leg.dash_dir, rc_share);

  const Vec2 body_unit = Vec2::Polar(1.0, p.body_committed);
  const Vec2 vel_l = p.vel + left_accel;
  const Vec2 vel_r = p.vel + right_accel;
  const Vec2 new_vel = (vel_l + vel_r) / 2.0;
  p.accel += new_vel - p.vel;

  // rcssserver tests the left leg twice here, so only a dash with the left leg rotates (Q5).
  if (p.left_leg.command == Leg::Command::kDash) {
    const double omega =
        (body_unit.Dot(vel_l) - body_unit.Dot(vel_r)) / (ParamsOf(p).player_size * 2.0);
    const double noise = 1.0 + rng_.Uniform(-params_.player_rand, params_.player_rand);
    p.body = soccer::NormalizeAngle(p.body_committed + noise * omega);
  }
  p.stamina = std::max(0.0, p.stamina - consumed);
}

void World::TurnMovableObjects() {
  // The ball keeps its velocity; players commit their angles and stand still.
  for (Player& p : players_) {
    if (!p.enabled) continue;
    p.body_committed = p.body;
    p.neck_committed = p.neck;
    p.vel = {};
    p.accel = {};
  }
}

template <typename CollidePost>
void World::IntegrateObject(Vec2& pos, Vec2& vel, Vec2& accel, double size, double decay,
                            double rand, double weight, double max_accel, double max_speed,
                            CollidePost on_post) {
  if (accel.x != 0.0 || accel.y != 0.0) {
    const double a = accel.Length();
    if (a > max_accel) accel *= max_accel / a;
    vel += accel;
    const double s = vel.Length();
    if (s > max_speed) vel *= max_speed / s;
  }
  // Noise after the clamp, so the speed may exceed its maximum (Q1).
  if (rand > 0.0 && (vel.x != 0.0 || vel.y != 0.0)) {
    const double r = rng_.Uniform(0.0, rand * vel.Length());
    vel += Vec2::Polar(r, rng_.Uniform(-kPi, kPi));
  }
  // Wind contributes nothing while wind_rand < 1e-10 (Q11); rcssserver still adds a zero vector,
  // which turns a -0 component (from the -0.1 collision factor) into +0 as it prints.
  if (params_.wind_rand < kEps) {
    vel.x += 0.0;
    vel.y += 0.0;
  } else {
    const double speed = vel.Length();
    const Vec2 wind_vec = Vec2::Polar(params_.wind_force, Deg2Rad(params_.wind_dir));
    const double w = weight * soccer::kWindWeight;
    const double wx = rng_.Uniform(-params_.wind_rand, params_.wind_rand);
    const double wy = rng_.Uniform(-params_.wind_rand, params_.wind_rand);
    vel += Vec2(speed * (wind_vec.x + wx) / w, speed * (wind_vec.y + wy) / w);
  }

  // Goal posts: push out of an overlap, then reflect the path at each post it meets.
  Circle post = NearestPost(pos, size, params_.goal_width);
  while ((pos - post.center).Length() < post.radius) {
    Vec2 diff = pos - post.center;
    diff = (diff == Vec2{}) ? Vec2::Polar(post.radius, rng_.Uniform(-kPi, kPi))
                            : diff.WithLength(post.radius);
    pos = post.center + diff;
    while ((pos - post.center).Length() < post.radius) {
      diff = diff.WithLength(diff.Length() * 1.01);
      pos = post.center + diff;
    }
    if (vel.x != 0.0 || vel.y != 0.0) vel = Reflect(vel, post.center - pos);
    post = NearestPost(pos, size, params_.goal_width);
    on_post();
  }
  Vec2 new_pos = pos + vel;
  Circle second_post = NearestPost(new_pos, size, params_.goal_width);
  Vec2 inter;
  for (int guard = 0; guard < 16 && pos != new_pos; ++guard) {
    bool second = false;
    if (!IntersectSegmentCircle(pos, new_pos, post, &inter)) {
      if (post == second_post || !IntersectSegmentCircle(pos, new_pos, second_post, &inter)) break;
      second = true;
    }
    pos = inter;
    Vec2 rem = new_pos - pos;
    const Vec2 to_center = (second ? second_post.center : post.center) - pos;
    // rcssserver adds 180 to an angle in radians here; the offset is 1e-10 m either way.
    pos += Vec2::Polar(kEps, to_center.Angle() + 180.0);
    rem = Reflect(rem, to_center);
    new_pos = pos + rem;
    post = NearestPost(pos, size, params_.goal_width);
    second_post = NearestPost(new_pos, size, params_.goal_width);
    vel = Vec2::Polar(vel.Length(), rem.Angle());
    on_post();
  }
  pos = new_pos;
  vel *= decay;
  accel = {};
}

void World::IncMovableObjects() {
  // rcssserver shuffles the objects first; each object's update is independent of the others,
  // so a fixed order (ball, then players by index) gives the same distribution of outcomes.
  IntegrateObject(ball_.pos, ball_.vel, ball_.accel, params_.ball_size, params_.ball_decay,
                  params_.ball_rand, params_.ball_weight, params_.ball_accel_max,
                  params_.ball_speed_max, [] {});
  for (Player& p : players_) {
    if (!p.enabled) continue;
    p.body_committed = p.body;
    p.neck_committed = p.neck;
    const bool on_top = p.pos.y < 0.0;
    const double slowness = p.side == Side::kLeft ? params_.slowness_on_top_for_left_team
                                                  : params_.slowness_on_top_for_right_team;
    const double max_accel = params_.player_accel_max * (on_top ? slowness : 1.0);
    const double max_speed = ParamsOf(p).player_speed_max * (on_top ? slowness : 1.0);
    IntegrateObject(p.pos, p.vel, p.accel, ParamsOf(p).player_size, ParamsOf(p).player_decay,
                    params_.player_rand, params_.player_weight, max_accel, max_speed,
                    [&p] { p.collided_post = true; });
  }
  Collisions();
  if (catcher_ >= 0) {
    const Player& g = players_[catcher_];
    // The held ball stays in front of the goalie.
    ball_.pos = g.pos + Vec2::Polar(ParamsOf(g).player_size + params_.ball_size, g.body_committed);
  }
}

void World::UpdateStamina(Player& p) {
  const ServerParams& sp = ParamsOf(p);
  if (p.stamina <= sp.recover_dec_thr * sp.stamina_max) {
    if (p.recovery > sp.recover_min) p.recovery -= sp.recover_dec;
    if (p.recovery < sp.recover_min) p.recovery = sp.recover_min;
  }
  if (p.stamina <= sp.effort_dec_thr * sp.stamina_max) {
    if (p.effort > sp.effort_min) p.effort -= sp.effort_dec;
    if (p.effort < sp.effort_min) p.effort = sp.effort_min;
  }
  if (p.stamina >= sp.effort_inc_thr * sp.stamina_max) {
    if (p.effort < sp.effort_init) {
      p.effort += sp.effort_inc;
      if (p.effort > sp.effort_init) p.effort = sp.effort_init;
    }
  }
  double inc = std::min(p.recovery * sp.stamina_inc_max, sp.stamina_max - p.stamina);
  if (sp.stamina_capacity >= 0.0 && inc > p.capacity) inc = p.capacity;
  p.stamina = std::min(p.stamina + inc, sp.stamina_max);
  if (sp.stamina_capacity >= 0.0) p.capacity = std::max(0.0, p.capacity - inc);
}

void World::CollidePair(Vec2 a_pos, double a_size, Vec2 b_pos, double b_size, Vec2* a_out,
                        Vec2* b_out) {
  const Vec2 mid = (a_pos + b_pos) / 2.0;
  Vec2 mid2a = a_pos - mid;
  Vec2 mid2b = b_pos - mid;
  const double half = (a_size + b_size) / 2.0 + kEps;
  if (a_pos == b_pos || (mid2a.Length() < kEps && mid2b.Length() < kEps)) {
    const double a_ang = rng_.Uniform(-kPi, kPi);
    mid2a = Vec2::Polar(half, a_ang);
    mid2b = Vec2::Polar(half, soccer::NormalizeAngle(a_ang + kPi));
  } else {
    mid2a = mid2a.WithLength(half);
    mid2b = mid2b.WithLength(half);
  }
  Vec2 apos = mid + mid2a;
  Vec2 bpos = mid + mid2b;
  const double min_dist2 = (a_size + b_size) * (a_size + b_size);
  for (int count = 0; count < 10 && (apos - bpos).SquaredLength() < min_dist2; ++count) {
    mid2a = mid2a.WithLength(mid2a.Length() * 1.0001);
    mid2b = mid2b.WithLength(mid2b.Length() * 1.0001);
    apos = mid + mid2a;
    bpos = mid + mid2b;
  }
  *a_out = apos;
  *b_out = bpos;
}

void World::Collisions() {
  Vec2 ball_sum;
  int ball_count = 0;
  bool ball_collided = false;
  for (int loop = 0; loop < 10; ++loop) {
    bool any = false;
    ball_sum = {};
    ball_count = 0;
    for (Player& p : players_) {
      p.collision_pos_sum = {};
      p.collision_count = 0;
    }
    for (int i = 0; i < kMaxPlayers; ++i) {
      Player& p = players_[i];
      if (!p.enabled || i == catcher_) continue;
      const double bp = params_.ball_size + ParamsOf(p).player_size;
      if ((ball_.pos - p.pos).SquaredLength() >= bp * bp) continue;
      any = true;
      p.collided_ball = true;
      OnBallTouched(p);
      Vec2 ball_new, player_new;
      if (play_mode_ == PlayMode::kPlayOn) {
        CollidePair(ball_.pos, params_.ball_size, p.pos, ParamsOf(p).player_size, &ball_new,
                    &player_new);
      } else {
        // Outside play_on the ball stays and only the player is pushed out (Q3).
        Vec2 b2p = ball_.pos == p.pos ? Vec2::Polar(bp + kEps, rng_.Uniform(-kPi, kPi))
                                      : (p.pos - ball_.pos).WithLength(bp + kEps);
        ball_new = ball_.pos;
        player_new = ball_.pos + b2p;
      }
      ball_sum += ball_new;
      ++ball_count;
      ball_collided = true;
      p.collision_pos_sum += player_new;
      ++p.collision_count;
      p.collided = true;
    }
    for (int i = 0; i < kMaxPlayers - 1; ++i) {
      Player& a = players_[i];
      if (!a.enabled) continue;
      for (int j = i + 1; j < kMaxPlayers; ++j) {
        Player& b = players_[j];
        const double pp = ParamsOf(a).player_size + ParamsOf(b).player_size;
        if (!b.enabled || (a.pos - b.pos).SquaredLength() >= pp * pp) continue;
        any = true;
        a.collided_player = b.collided_player = true;
        Vec2 a_new, b_new;
        CollidePair(a.pos, ParamsOf(a).player_size, b.pos, ParamsOf(b).player_size, &a_new, &b_new);
        a.collision_pos_sum += a_new;
        ++a.collision_count;
        a.collided = true;
        b.collision_pos_sum += b_new;
        ++b.collision_count;
        b.collided = true;
      }
    }
    // Several contacts of one object are averaged.
    if (ball_count > 0) ball_.pos = ball_sum / static_cast<double>(ball_count);
    for (Player& p : players_) {
      if (p.collision_count > 0)
        p.pos = p.collision_pos_sum / static_cast<double>(p.collision_count);
    }
    if (!any) break;
  }
  // The -0.1 factor applies to the already decayed velocity (Q2).
  if (ball_collided) ball_.vel *= -0.1;
  for (Player& p : players_) {
    if (p.collided) {
      p.vel *= -0.1;
      p.collided = false;
    }
  }
}

}  // namespace mimic::sim
