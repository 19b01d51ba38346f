// The parameter messages (server_param, player_param, player_type) a client, a monitor and a
// game log get, and the seed the player types are drawn from (match.h).
#include <charconv>
#include <string>

#include "sim/protocol/match.h"

namespace mimic::protocol {
namespace {

// A wire value: quoted text is a string, a number with '.', 'e' or "inf" a real, else an integer.
rcss::ParamValue ParseEchoValue(const std::string& text) {
  if (!text.empty() && text.front() == '"') return text.substr(1, text.size() - 2);
  int i = 0;
  auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), i);
  if (ec == std::errc() && p == text.data() + text.size()) return i;
  double d = 0.0;
  std::from_chars(text.data(), text.data() + text.size(), d);
  return d;
}

}  // namespace

rcss::ParamMessage ServerParamMessage(const soccer::ServerParams& params, double version) {
  rcss::ParamMessage m;
  m.group = rcss::ParamGroup::kServer;
  for (const soccer::ParamValue& p : soccer::ListServerParams(params)) {
    if (p.version > version) continue;
    rcss::ParamValue v = std::visit(
        [](const auto& x) -> rcss::ParamValue {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, std::string>) {
            return ParseEchoValue(x);
          } else {
            return x;
          }
        },
        p.value);
    m.params.push_back({std::string(p.name), std::move(v)});
  }
  return m;
}

uint32_t PlayerTypeSeed(const soccer::ServerParams& params, uint64_t match_seed) {
  if (params.player.random_seed >= 0) return static_cast<uint32_t>(params.player.random_seed);
  if (params.random_seed >= 0) return static_cast<uint32_t>(params.random_seed);
  return static_cast<uint32_t>(match_seed & 0x7fffffff);
}

rcss::ParamMessage PlayerParamMessage(const soccer::PlayerParams& params, uint64_t seed) {
  rcss::ParamMessage m;
  m.group = rcss::ParamGroup::kPlayer;
  for (const auto& [name, value] : soccer::ListPlayerParams(params)) {
    if (name == "random_seed") {
      m.params.push_back({std::string(name), static_cast<int>(seed & 0x7fffffff)});
    } else {
      m.params.push_back(
          {std::string(name), std::visit([](auto v) -> rcss::ParamValue { return v; }, value)});
    }
  }
  return m;
}

rcss::ParamMessage PlayerTypeMessage(const soccer::ServerParams& s, const soccer::PlayerType& t,
                                     double version) {
  rcss::ParamMessage m;
  m.group = rcss::ParamGroup::kPlayerType;
  m.params = {{"id", t.id},
              {"player_speed_max", t.player_speed_max},
              {"stamina_inc_max", t.stamina_inc_max},
              {"player_decay", t.player_decay},
              {"inertia_moment", t.inertia_moment},
              {"dash_power_rate", t.dash_power_rate},
              {"player_size", t.player_size},
              {"kickable_margin", t.kickable_margin},
              {"kick_rand", t.kick_rand},
              {"extra_stamina", t.extra_stamina},
              {"effort_max", t.effort_max},
              {"effort_min", t.effort_min},
              {"kick_power_rate", t.kick_power_rate},
              {"foul_detect_probability", t.foul_detect_probability},
              {"catchable_area_l_stretch", t.catchable_area_l_stretch}};
  if (version >= 18.0) {
    // Observation lengths of rcssserver 19's type 0 (v18+), then its noise rates (v19).
    const double max_len = 125.096;
    m.params.insert(m.params.end(), {{"unum_far_length", 20.0},
                                     {"unum_too_far_length", 40.0},
                                     {"team_far_length", max_len},
                                     {"team_too_far_length", max_len},
                                     {"player_max_observation_length", max_len},
                                     {"ball_vel_far_length", 20.0},
                                     {"ball_vel_too_far_length", 40.0},
                                     {"ball_max_observation_length", max_len},
                                     {"flag_chg_far_length", 20.0},
                                     {"flag_chg_too_far_length", 40.0},
                                     {"flag_max_observation_length", max_len}});
  }
  if (version >= 19.0) {
    m.params.insert(m.params.end(), {{"dist_noise_rate", s.dist_noise_rate},
                                     {"focus_dist_noise_rate", s.focus_dist_noise_rate},
                                     {"land_dist_noise_rate", s.land_dist_noise_rate},
                                     {"land_focus_dist_noise_rate", s.land_focus_dist_noise_rate}});
  }
  return m;
}

}  // namespace mimic::protocol
