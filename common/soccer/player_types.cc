#include "common/soccer/player_types.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace mimic::soccer {
namespace {

// rcssserver's HeteroPlayer::delta: uniform in [min, max] (either order), min when they are equal.
double Delta(std::mt19937& engine, double min, double max) {
  if (min == max) return min;
  if (min > max) std::swap(min, max);
  std::uniform_real_distribution<double> uniform(min, max);
  return uniform(engine);
}

PlayerType DefaultType(const ServerParams& s) {
  PlayerType t;
  t.player_speed_max = s.player_speed_max;
  t.stamina_inc_max = s.stamina_inc_max;
  t.player_decay = s.player_decay;
  t.inertia_moment = s.inertia_moment;
  t.dash_power_rate = s.dash_power_rate;
  t.player_size = s.player_size;
  t.kickable_margin = s.kickable_margin;
  t.kick_rand = s.kick_rand;
  t.extra_stamina = s.extra_stamina;
  t.effort_max = s.effort_init;
  t.effort_min = s.effort_min;
  t.kick_power_rate = s.kick_power_rate;
  t.foul_detect_probability = s.foul_detect_probability;
  t.catchable_area_l_stretch = 1.0;
  return t;
}

}  // namespace

std::vector<PlayerType> DrawPlayerTypes(const ServerParams& s, const PlayerParams& pp,
                                        uint32_t seed) {
  std::vector<PlayerType> types;
  types.push_back(DefaultType(s));
  std::mt19937 engine(seed);
  constexpr double kEps = 1.0e-10;  // rcssserver's EPS
  for (int id = 1; id < pp.player_types; ++id) {
    PlayerType t;
    t.id = id;
    bool made = false;
    // Up to 1000 draws, each checked as rcssserver checks it; then the default player.
    for (int trial = 1; trial <= 1000 && !made; ++trial) {
      double d = Delta(engine, pp.player_speed_max_delta_min, pp.player_speed_max_delta_max);
      t.player_speed_max = s.player_speed_max + d;
      if (t.player_speed_max <= 0.0) continue;
      t.stamina_inc_max = s.stamina_inc_max + d * pp.stamina_inc_max_delta_factor;
      if (t.stamina_inc_max <= 0.0) continue;
      d = Delta(engine, pp.player_decay_delta_min, pp.player_decay_delta_max);
      t.player_decay = s.player_decay + d;
      if (t.player_decay <= 0.0) continue;
      t.inertia_moment = s.inertia_moment + d * pp.inertia_moment_delta_factor;
      if (t.inertia_moment < 0.0) continue;
      d = Delta(engine, pp.dash_power_rate_delta_min, pp.dash_power_rate_delta_max);
      t.dash_power_rate = s.dash_power_rate + d;
      if (t.dash_power_rate <= 0.0) continue;
      t.player_size = s.player_size + d * pp.player_size_delta_factor;
      if (t.player_size <= 0.0) continue;
      d = Delta(engine, pp.new_dash_power_rate_delta_min, pp.new_dash_power_rate_delta_max);
      t.dash_power_rate = s.dash_power_rate + d;
      if (t.dash_power_rate <= 0.0) continue;
      t.stamina_inc_max = s.stamina_inc_max + d * pp.new_stamina_inc_max_delta_factor;
      if (t.stamina_inc_max <= 0.0) continue;
      d = Delta(engine, pp.kickable_margin_delta_min, pp.kickable_margin_delta_max);
      t.kickable_margin = s.kickable_margin + d;
      if (t.kickable_margin <= 0.0) continue;
      t.kick_rand = s.kick_rand + d * pp.kick_rand_delta_factor;
      if (t.kick_rand < 0.0) continue;
      d = Delta(engine, pp.extra_stamina_delta_min, pp.extra_stamina_delta_max);
      t.extra_stamina = s.extra_stamina + d;
      if (t.extra_stamina < 0.0) continue;
      t.effort_max = s.effort_init + d * pp.effort_max_delta_factor;
      t.effort_min = s.effort_min + d * pp.effort_min_delta_factor;
      if (t.effort_max <= 0.0 || t.effort_min <= 0.0) continue;
      d = Delta(engine, pp.kick_power_rate_delta_min, pp.kick_power_rate_delta_max);
      t.kick_power_rate = s.kick_power_rate + d;
      t.foul_detect_probability =
          s.foul_detect_probability + d * pp.foul_detect_probability_delta_factor;
      t.catchable_area_l_stretch =
          Delta(engine, pp.catchable_area_l_stretch_min, pp.catchable_area_l_stretch_max);
      const double real_speed_max =
          s.maxpower * t.dash_power_rate * t.effort_max / (1.0 - t.player_decay);
      made = s.player_speed_max_min - kEps < real_speed_max &&
             real_speed_max < t.player_speed_max + kEps;
    }
    if (!made) {
      t = DefaultType(s);
      t.id = id;
    }
    types.push_back(t);
  }
  return types;
}

ServerParams ParamsOfType(const ServerParams& server, const PlayerType& t) {
  ServerParams p = server;
  p.player_speed_max = t.player_speed_max;
  p.stamina_inc_max = t.stamina_inc_max;
  p.player_decay = t.player_decay;
  p.inertia_moment = t.inertia_moment;
  p.dash_power_rate = t.dash_power_rate;
  p.player_size = t.player_size;
  p.kickable_margin = t.kickable_margin;
  p.kick_rand = t.kick_rand;
  p.extra_stamina = t.extra_stamina;
  p.effort_init = t.effort_max;
  p.effort_min = t.effort_min;
  p.kick_power_rate = t.kick_power_rate;
  p.foul_detect_probability = t.foul_detect_probability;
  return p;
}

}  // namespace mimic::soccer
