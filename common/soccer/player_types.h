// Heterogeneous players, as rcssserver 19 makes them from the `player::` parameters
// (player_params.h, ServerParams::player): the 18 player types drawn from them (type 0 is the
// default player; types 1-17 are drawn with rcssserver's generator, std::mt19937 seeded with
// player::random_seed, so the same seed gives rcssserver's very types), and the server parameters
// as a player of a type sees them.
#pragma once

#include <cstdint>
#include <vector>

#include "common/soccer/server_params.h"

namespace mimic::soccer {

struct PlayerType {
  int id = 0;
  double player_speed_max = 0, stamina_inc_max = 0, player_decay = 0, inertia_moment = 0,
         dash_power_rate = 0, player_size = 0, kickable_margin = 0, kick_rand = 0,
         extra_stamina = 0, effort_max = 0, effort_min = 0, kick_power_rate = 0,
         foul_detect_probability = 0, catchable_area_l_stretch = 1;
};

// Type 0 (the server's defaults) and types 1..player_types-1 drawn as rcssserver's HeteroPlayer
// draws them, in order, from std::mt19937(seed).
std::vector<PlayerType> DrawPlayerTypes(const ServerParams& server, const PlayerParams& player,
                                        uint32_t seed);
// The server parameters with a type's values in place of the default player's (speed, decay,
// inertia, dash power rate, size, kickable margin, kick noise, extra stamina, effort range, kick
// power rate, foul detection), so the physics of a player of that type reads them as usual.
ServerParams ParamsOfType(const ServerParams& server, const PlayerType& type);

}  // namespace mimic::soccer
