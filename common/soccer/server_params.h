// Simulator parameters: rcssserver 19.0.0's `server::` parameters with their defaults
// (SPEC.md section 3) for a heterogeneous type-0 player (project choice C1).
//
// One X-macro list is the single source of truth: it declares the fields of ServerParams with
// their defaults, and drives overriding by name (`server::name=value`) and the `server_param`
// message. The version column is the protocol version from which rcssserver sends a parameter;
// 999 marks parameters that it sends to game logs and monitors only (they get every parameter),
// 1000 one it never sends.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "common/core/status.h"
#include "common/soccer/player_params.h"

namespace mimic::soccer {

// X(type, name, default, version)
#define MIMIC_SERVER_PARAMS(X)                                 \
  /* timing */                                                 \
  X(int, simulator_step, 100, 7)                               \
  X(int, sense_body_step, 100, 7)                              \
  X(int, send_step, 150, 7)                                    \
  X(int, send_vi_step, 100, 7)                                 \
  X(int, recv_step, 10, 7)                                     \
  X(bool, synch_mode, false, 8)                                \
  X(int, synch_offset, 60, 8)                                  \
  X(int, synch_see_offset, 0, 12)                              \
  X(int, synch_micro_sleep, 1, 8)                              \
  X(int, half_time, 300, 7)                                    \
  X(int, extra_half_time, 100, 13)                             \
  X(int, nr_normal_halfs, 2, 9)                                \
  X(int, nr_extra_halfs, 2, 9)                                 \
  X(bool, penalty_shoot_outs, true, 9)                         \
  X(bool, golden_goal, false, 14)                              \
  X(int, drop_ball_time, 100, 7)                               \
  X(int, slow_down_factor, 1, 7)                               \
  X(bool, auto_mode, false, 9)                                 \
  X(int, connect_wait, 300, 9)                                 \
  X(int, kick_off_wait, 100, 9)                                \
  X(int, game_over_wait, 100, 9)                               \
  /* ports and coach */                                        \
  X(int, port, 6000, 8)                                        \
  X(int, coach_port, 6001, 8)                                  \
  X(int, olcoach_port, 6002, 8)                                \
  X(bool, coach, false, 7)                                     \
  X(bool, coach_w_referee, false, 7)                           \
  X(bool, fullstate_l, false, 7)                               \
  X(bool, fullstate_r, false, 7)                               \
  /* ball */                                                   \
  X(double, ball_size, 0.085, 7)                               \
  X(double, ball_decay, 0.94, 7)                               \
  X(double, ball_rand, 0.05, 7)                                \
  X(double, ball_weight, 0.2, 7)                               \
  X(double, ball_speed_max, 3.0, 7)                            \
  X(double, ball_accel_max, 2.7, 7)                            \
  /* player (type 0) */                                        \
  X(double, player_size, 0.3, 7)                               \
  X(double, player_decay, 0.4, 7)                              \
  X(double, player_rand, 0.1, 7)                               \
  X(double, player_weight, 60.0, 7)                            \
  X(double, player_speed_max, 1.05, 7)                         \
  X(double, player_accel_max, 1.0, 7)                          \
  X(double, player_speed_max_min, 0.75, 12)                    \
  X(double, inertia_moment, 5.0, 7)                            \
  X(double, dash_power_rate, 0.006, 7)                         \
  X(double, kick_power_rate, 0.027, 7)                         \
  X(double, kickable_margin, 0.7, 7)                           \
  X(double, kick_rand, 0.1, 7)                                 \
  X(double, control_radius, 2.0, 7)                            \
  X(double, extra_stamina, 50.0, 12)                           \
  X(double, effort_init, 1.0, 7)                               \
  X(double, effort_min, 0.6, 7)                                \
  /* stamina */                                                \
  X(double, stamina_max, 8000.0, 7)                            \
  X(double, stamina_inc_max, 45.0, 7)                          \
  X(double, stamina_capacity, 130600.0, 13)                    \
  X(double, recover_init, 1.0, 9)                              \
  X(double, recover_dec_thr, 0.3, 7)                           \
  X(double, recover_dec, 0.002, 7)                             \
  X(double, recover_min, 0.5, 7)                               \
  X(double, effort_dec_thr, 0.3, 7)                            \
  X(double, effort_dec, 0.005, 7)                              \
  X(double, effort_inc_thr, 0.6, 7)                            \
  X(double, effort_inc, 0.01, 7)                               \
  /* command ranges */                                         \
  X(double, maxpower, 100.0, 7)                                \
  X(double, minpower, -100.0, 7)                               \
  X(double, max_dash_power, 100.0, 13)                         \
  X(double, min_dash_power, 0.0, 13)                           \
  X(double, max_dash_angle, 180.0, 13)                         \
  X(double, min_dash_angle, -180.0, 13)                        \
  X(double, dash_angle_step, 1.0, 13)                          \
  X(double, side_dash_rate, 0.4, 13)                           \
  X(double, back_dash_rate, 0.7, 13)                           \
  X(double, maxmoment, 180.0, 7)                               \
  X(double, minmoment, -180.0, 7)                              \
  X(double, maxneckmoment, 180.0, 7)                           \
  X(double, minneckmoment, -180.0, 7)                          \
  X(double, maxneckang, 90.0, 7)                               \
  X(double, minneckang, -90.0, 7)                              \
  X(double, max_catch_angle, 90.0, 17)                         \
  X(double, min_catch_angle, -90.0, 17)                        \
  /* tackle and foul */                                        \
  X(double, tackle_dist, 2.0, 8)                               \
  X(double, tackle_back_dist, 0.0, 8)                          \
  X(double, tackle_width, 1.25, 8)                             \
  X(double, tackle_exponent, 6.0, 8)                           \
  X(int, tackle_cycles, 10, 8)                                 \
  X(double, tackle_power_rate, 0.027, 8)                       \
  X(double, max_tackle_power, 100.0, 12)                       \
  X(double, max_back_tackle_power, 0.0, 12)                    \
  X(double, tackle_rand_factor, 2.0, 14)                       \
  X(double, foul_exponent, 10.0, 14)                           \
  X(int, foul_cycles, 5, 14)                                   \
  X(double, foul_detect_probability, 0.5, 14)                  \
  X(double, red_card_probability, 0.0, 15)                     \
  /* goalie */                                                 \
  X(double, catchable_area_l, 1.2, 7)                          \
  X(double, catchable_area_w, 1.0, 7)                          \
  X(double, catch_probability, 1.0, 7)                         \
  X(int, catch_ban_cycle, 5, 7)                                \
  X(int, goalie_max_moves, 2, 7)                               \
  /* vision and hearing */                                     \
  X(double, visible_angle, 90.0, 7)                            \
  X(double, visible_distance, 3.0, 7)                          \
  X(double, quantize_step, 0.1, 7)                             \
  X(double, quantize_step_l, 0.01, 7)                          \
  X(double, audio_cut_dist, 50.0, 7)                           \
  X(int, say_msg_size, 10, 7)                                  \
  X(int, hear_max, 1, 7)                                       \
  X(int, hear_inc, 1, 7)                                       \
  X(int, hear_decay, 1, 7)                                     \
  X(double, dist_noise_rate, 0.0125, 19)                       \
  X(double, focus_dist_noise_rate, 0.0125, 19)                 \
  X(double, land_dist_noise_rate, 0.00125, 19)                 \
  X(double, land_focus_dist_noise_rate, 0.00125, 19)           \
  /* wind (zero with the defaults) */                          \
  X(double, wind_force, 0.0, 7)                                \
  X(double, wind_dir, 0.0, 7)                                  \
  X(double, wind_rand, 0.0, 7)                                 \
  X(bool, wind_none, false, 7)                                 \
  X(bool, wind_random, false, 7)                               \
  /* rules */                                                  \
  X(double, goal_width, 14.02, 7)                              \
  X(double, ckick_margin, 1.0, 7)                              \
  X(bool, use_offside, true, 7)                                \
  X(double, offside_active_area_size, 2.5, 7)                  \
  X(double, offside_kick_margin, 9.15, 7)                      \
  X(bool, forbid_kick_off_offside, true, 7)                    \
  X(bool, free_kick_faults, true, 8)                           \
  X(bool, back_passes, true, 8)                                \
  X(bool, proper_goal_kicks, false, 8)                         \
  X(double, stopped_ball_vel, 0.01, 8)                         \
  X(int, max_goal_kicks, 3, 8)                                 \
  X(double, ball_stuck_area, 3.0, 11)                          \
  X(int, illegal_defense_number, 0, 16)                        \
  X(bool, team_actuator_noise, false, 7)                       \
  X(double, slowness_on_top_for_left_team, 1.0, 8)             \
  X(double, slowness_on_top_for_right_team, 1.0, 8)            \
  X(int, random_seed, -1, 1000)

struct ServerParams {
#define MIMIC_DECLARE_PARAM(type, name, def, version) type name = def;
  MIMIC_SERVER_PARAMS(MIMIC_DECLARE_PARAM)
#undef MIMIC_DECLARE_PARAM

  // Derived quantities (SPEC.md section 2).
  double kickable_area() const {
    return player_size + ball_size + kickable_margin;
  }
  // Half-time in cycles (the parameter is in seconds).
  int half_time_cycles() const {
    return half_time * 1000 / simulator_step;
  }
  int extra_half_time_cycles() const {
    return extra_half_time * 1000 / simulator_step;
  }
  // The referees run unless the trainer was started in plain coach mode (SPEC.md section 9).
  bool referees_on() const {
    return !coach || coach_w_referee;
  }
  // All noise off: the deterministic mode of HFO.
  void DisableNoise() {
    player_rand = ball_rand = kick_rand = wind_rand = 0.0;
  }

  // The player:: parameters (heterogeneous player types; player_params.h).
  PlayerParams player;

  // Overrides of parameters mimic only echoes in server_param (logging, clang, penalties, ...):
  // name -> value text as it goes on the wire.
  std::map<std::string, std::string, std::less<>> echo_overrides;
};

// One parameter's name, protocol version and current value (for `server_param`). Echo-only
// parameters carry their wire text (strings quoted).
struct ParamValue {
  std::string_view name;
  int version;
  std::variant<int, double, bool, std::string> value;
};

// Every parameter rcssserver 19 sends in server_param (typed and echo-only), sorted by name.
std::vector<ParamValue> ListServerParams(const ServerParams& params);

// Sets `name` (without the "server::" prefix) from its text form. Booleans accept
// true/false/on/off/1/0. Unknown names and unparsable or out-of-range values are refused with a
// Status naming the parameter; `params` is then unchanged.
Status SetServerParam(ServerParams& params, std::string_view name, std::string_view value);

// The logging parameters (echo-only in ServerParams, typed here), as mimic-server and the
// recorders read them. rcssserver 19's names and defaults, but logging is off unless asked.
struct LogSettings {
  bool game_logging = false;
  bool text_logging = false;
  int game_log_version = 6;  // 5 or 6 (rcssserver also has 1-4 and JSON; mimic refuses those)
  std::string game_log_dir = "./";
  std::string text_log_dir = "./";
  bool game_log_fixed = false;  // true: <fixed_name>.rcg, never renamed
  bool text_log_fixed = false;
  std::string game_log_fixed_name = "rcssserver";
  std::string text_log_fixed_name = "rcssserver";
  bool game_log_dated = true;  // the final name starts with the start time in log_date_format
  bool text_log_dated = true;
  std::string log_date_format = "%Y%m%d%H%M%S-";
  bool record_messages = false;  // says and referee messages as (msg ...) records
  int game_log_compression = 0;  // gzip level; mimic writes uncompressed (and says so)
  int text_log_compression = 0;
};
// kInvalidArgument naming the parameter for a value that is not what its name needs.
Result<LogSettings> ReadLogSettings(const ServerParams& params);

// An echo-only parameter's value as an integer (its override or rcssserver's default; 0 when it
// is not an integer). REQUIRES an echo-only parameter's name.
int64_t EchoInt(const ServerParams& params, std::string_view name);

// Checks cross-parameter sanity (positive sizes, decays in [0, 1], ...).
Status ValidateServerParams(const ServerParams& params);

}  // namespace mimic::soccer
