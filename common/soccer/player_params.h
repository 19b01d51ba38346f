// rcssserver 19's `player::` parameters (its player_param message): what heterogeneous player
// types are drawn from (player_types.h), how many of a type a team may field, substitutions.
#pragma once

#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "common/core/status.h"

namespace mimic::soccer {

// X(type, name, default): rcssserver 19.0.0's player:: parameters (its player_param message).
#define MIMIC_PLAYER_PARAMS(X)                         \
  X(bool, allow_mult_default_type, false)              \
  X(double, catchable_area_l_stretch_max, 1.3)         \
  X(double, catchable_area_l_stretch_min, 1.0)         \
  X(double, dash_power_rate_delta_max, 0.0)            \
  X(double, dash_power_rate_delta_min, 0.0)            \
  X(double, effort_max_delta_factor, -0.004)           \
  X(double, effort_min_delta_factor, -0.004)           \
  X(double, extra_stamina_delta_max, 50.0)             \
  X(double, extra_stamina_delta_min, 0.0)              \
  X(double, foul_detect_probability_delta_factor, 0.0) \
  X(double, inertia_moment_delta_factor, 25.0)         \
  X(double, kick_power_rate_delta_max, 0.0)            \
  X(double, kick_power_rate_delta_min, 0.0)            \
  X(double, kick_rand_delta_factor, 1.0)               \
  X(double, kickable_margin_delta_max, 0.1)            \
  X(double, kickable_margin_delta_min, -0.1)           \
  X(double, new_dash_power_rate_delta_max, 0.0008)     \
  X(double, new_dash_power_rate_delta_min, -0.0012)    \
  X(double, new_stamina_inc_max_delta_factor, -6000.0) \
  X(double, player_decay_delta_max, 0.1)               \
  X(double, player_decay_delta_min, -0.1)              \
  X(double, player_size_delta_factor, -100.0)          \
  X(double, player_speed_max_delta_max, 0.0)           \
  X(double, player_speed_max_delta_min, 0.0)           \
  X(int, player_types, 18)                             \
  X(int, pt_max, 1)                                    \
  X(int, random_seed, -1)                              \
  X(double, stamina_inc_max_delta_factor, 0.0)         \
  X(int, subs_max, 3)

struct PlayerParams {
#define MIMIC_DECLARE_PLAYER_PARAM(type, name, def) type name = def;
  MIMIC_PLAYER_PARAMS(MIMIC_DECLARE_PLAYER_PARAM)
#undef MIMIC_DECLARE_PLAYER_PARAM
};

// Sets `name` (without "player::"); unknown names and bad values are refused naming them.
// player_types stays 18 (mimic's messages and logs have 18 types).
Status SetPlayerParam(PlayerParams& params, std::string_view name, std::string_view value);
// Every parameter with its value, sorted by name, as player_param lists them.
std::vector<std::pair<std::string_view, std::variant<int, double, bool>>> ListPlayerParams(
    const PlayerParams& params);

}  // namespace mimic::soccer
