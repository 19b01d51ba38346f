#include "common/soccer/server_params.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <tuple>

namespace mimic::soccer {
namespace {

Status ParseValue(std::string_view name, std::string_view text, int* out) {
  int v = 0;
  const char* end = text.data() + text.size();
  auto [p, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || p != end) {
    // rcssserver's configuration accepts integral reals such as "6000.0" for integers.
    double d = 0.0;
    auto [p2, ec2] = std::from_chars(text.data(), end, d);
    if (ec2 != std::errc() || p2 != end || d != std::floor(d) || std::fabs(d) > 2e9) {
      return Status::InvalidArgument("server::" + std::string(name) + ": '" + std::string(text) +
                                     "' is not an integer");
    }
    v = static_cast<int>(d);
  }
  *out = v;
  return Status::Ok();
}

Status ParseValue(std::string_view name, std::string_view text, double* out) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  auto [p, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || p != end || !std::isfinite(v)) {
    return Status::InvalidArgument("server::" + std::string(name) + ": '" + std::string(text) +
                                   "' is not a finite number");
  }
  *out = v;
  return Status::Ok();
}

Status ParseValue(std::string_view name, std::string_view text, bool* out) {
  if (text == "true" || text == "on" || text == "1" || text == "yes") {
    *out = true;
  } else if (text == "false" || text == "off" || text == "0" || text == "no") {
    *out = false;
  } else {
    return Status::InvalidArgument("server::" + std::string(name) + ": '" + std::string(text) +
                                   "' is not a boolean (true/false/on/off/1/0)");
  }
  return Status::Ok();
}

struct EchoParam {
  const char* name;
  int version;
  const char* default_text;
};
constexpr EchoParam kEchoParams[] = {
#include "common/soccer/echo_params.inc"
};

const EchoParam* FindEcho(std::string_view name) {
  for (const EchoParam& e : kEchoParams) {
    if (name == e.name) return &e;
  }
  return nullptr;
}

}  // namespace

std::vector<ParamValue> ListServerParams(const ServerParams& p) {
  std::vector<ParamValue> out;
#define MIMIC_LIST_PARAM(type, name, def, version) out.push_back({#name, version, p.name});
  MIMIC_SERVER_PARAMS(MIMIC_LIST_PARAM)
#undef MIMIC_LIST_PARAM
  for (const EchoParam& e : kEchoParams) {
    auto it = p.echo_overrides.find(e.name);
    out.push_back({e.name, e.version,
                   std::string(it != p.echo_overrides.end() ? it->second : e.default_text)});
  }
  std::sort(out.begin(), out.end(),
            [](const ParamValue& a, const ParamValue& b) { return a.name < b.name; });
  return out;
}

Status SetServerParam(ServerParams& params, std::string_view name, std::string_view value) {
  ServerParams candidate = params;
  bool found = false;
  Status st;
#define MIMIC_SET_PARAM(type, pname, def, version)  \
  if (!found && name == #pname) {                   \
    found = true;                                   \
    st = ParseValue(name, value, &candidate.pname); \
  }
  MIMIC_SERVER_PARAMS(MIMIC_SET_PARAM)
#undef MIMIC_SET_PARAM
  if (!found) {
    const EchoParam* echo = FindEcho(name);
    if (!echo) return Status::NotFound("unknown parameter server::" + std::string(name));
    // Echo-only: keep the text (quoted when the default is a string), refuse anything that
    // would break the server_param message.
    if (value.find_first_of("()\"\n\r") != std::string_view::npos || value.size() > 256) {
      return Status::InvalidArgument("server::" + std::string(name) + ": '" + std::string(value) +
                                     "' has characters server_param cannot carry");
    }
    const bool quoted = echo->default_text[0] == '"';
    std::string text = quoted ? "\"" + std::string(value) + "\"" : std::string(value);
    // A switch (default 0 or 1) goes on the wire as 0 or 1, as rcssserver sends it, however
    // it was spelled (true, on, ...).
    bool on = false;
    const std::string_view def = echo->default_text;
    if ((def == "0" || def == "1") && ParseValue(name, value, &on).ok()) text = on ? "1" : "0";
    candidate.echo_overrides[std::string(name)] = std::move(text);
    // The logging parameters are read by mimic-server: refuse a value it could not use now.
    if (auto log = ReadLogSettings(candidate); !log.ok()) return log.status();
    params = candidate;
    return Status::Ok();
  }
  MIMIC_RETURN_IF_ERROR(st);
  MIMIC_RETURN_IF_ERROR(ValidateServerParams(candidate));
  params = candidate;
  return Status::Ok();
}

int64_t EchoInt(const ServerParams& params, std::string_view name) {
  auto it = params.echo_overrides.find(name);
  const EchoParam* echo = FindEcho(name);
  const std::string text = it != params.echo_overrides.end() ? it->second
                           : echo                            ? echo->default_text
                                                             : "0";
  int64_t v = 0;
  std::from_chars(text.data(), text.data() + text.size(), v);
  return v;
}

Result<LogSettings> ReadLogSettings(const ServerParams& params) {
  LogSettings s;
  // The echo text of `name` (override or default), without the quotes of a string.
  const auto text = [&](std::string_view name) {
    auto it = params.echo_overrides.find(name);
    std::string t = it != params.echo_overrides.end() ? it->second : FindEcho(name)->default_text;
    if (t.size() >= 2 && t.front() == '"' && t.back() == '"') t = t.substr(1, t.size() - 2);
    return t;
  };
  const auto read = [&](std::string_view name, auto* out) {
    return ParseValue(name, text(name), out);
  };
  MIMIC_RETURN_IF_ERROR(read("game_logging", &s.game_logging));
  MIMIC_RETURN_IF_ERROR(read("text_logging", &s.text_logging));
  MIMIC_RETURN_IF_ERROR(read("game_log_version", &s.game_log_version));
  MIMIC_RETURN_IF_ERROR(read("game_log_fixed", &s.game_log_fixed));
  MIMIC_RETURN_IF_ERROR(read("text_log_fixed", &s.text_log_fixed));
  MIMIC_RETURN_IF_ERROR(read("game_log_dated", &s.game_log_dated));
  MIMIC_RETURN_IF_ERROR(read("text_log_dated", &s.text_log_dated));
  MIMIC_RETURN_IF_ERROR(read("record_messages", &s.record_messages));
  MIMIC_RETURN_IF_ERROR(read("game_log_compression", &s.game_log_compression));
  MIMIC_RETURN_IF_ERROR(read("text_log_compression", &s.text_log_compression));
  s.game_log_dir = text("game_log_dir");
  s.text_log_dir = text("text_log_dir");
  s.game_log_fixed_name = text("game_log_fixed_name");
  s.text_log_fixed_name = text("text_log_fixed_name");
  s.log_date_format = text("log_date_format");
  if (s.game_log_version != 5 && s.game_log_version != 6) {
    return Status::InvalidArgument(
        "server::game_log_version: " + std::to_string(s.game_log_version) +
        " is not supported (mimic-server writes versions 5 and 6)");
  }
  // The folders and the fixed file names must be there; a file name must not be a path.
  for (const auto& [name, value, is_file_name] :
       {std::tuple<const char*, const std::string*, bool>{"game_log_dir", &s.game_log_dir, false},
        {"text_log_dir", &s.text_log_dir, false},
        {"game_log_fixed_name", &s.game_log_fixed_name, true},
        {"text_log_fixed_name", &s.text_log_fixed_name, true}}) {
    if (value->empty()) {
      return Status::InvalidArgument(std::string("server::") + name + " is empty");
    }
    if (is_file_name && value->find('/') != std::string::npos) {
      return Status::InvalidArgument(std::string("server::") + name + ": '" + *value +
                                     "' is a file name, not a path (the folder is *_log_dir)");
    }
  }
  if (s.game_log_compression < 0 || s.game_log_compression > 9 || s.text_log_compression < 0 ||
      s.text_log_compression > 9) {
    return Status::InvalidArgument(
        "server::game_log_compression and text_log_compression are gzip levels 0..9");
  }
  return s;
}

Status ValidateServerParams(const ServerParams& p) {
  auto require = [](bool ok, const char* what) {
    return ok ? Status::Ok() : Status::InvalidArgument(std::string("server::") + what);
  };
  MIMIC_RETURN_IF_ERROR(require(p.simulator_step > 0, "simulator_step must be > 0"));
  MIMIC_RETURN_IF_ERROR(
      require(p.ball_size > 0 && p.player_size > 0, "ball_size and player_size must be > 0"));
  MIMIC_RETURN_IF_ERROR(
      require(p.ball_decay >= 0 && p.ball_decay <= 1, "ball_decay must be in [0, 1]"));
  MIMIC_RETURN_IF_ERROR(
      require(p.player_decay >= 0 && p.player_decay <= 1, "player_decay must be in [0, 1]"));
  MIMIC_RETURN_IF_ERROR(
      require(p.ball_rand >= 0 && p.player_rand >= 0 && p.kick_rand >= 0 && p.wind_rand >= 0,
              "noise rates (ball_rand, player_rand, kick_rand, wind_rand) must be >= 0"));
  MIMIC_RETURN_IF_ERROR(
      require(p.ball_speed_max > 0 && p.player_speed_max > 0, "max speeds must be > 0"));
  MIMIC_RETURN_IF_ERROR(require(p.kickable_margin > 0, "kickable_margin must be > 0"));
  MIMIC_RETURN_IF_ERROR(require(p.stamina_max > 0, "stamina_max must be > 0"));
  MIMIC_RETURN_IF_ERROR(
      require(p.min_dash_power <= p.max_dash_power, "min_dash_power must be <= max_dash_power"));
  MIMIC_RETURN_IF_ERROR(require(p.minpower <= p.maxpower, "minpower must be <= maxpower"));
  MIMIC_RETURN_IF_ERROR(require(p.minmoment <= p.maxmoment, "minmoment must be <= maxmoment"));
  MIMIC_RETURN_IF_ERROR(require(p.dash_angle_step >= 0, "dash_angle_step must be >= 0"));
  MIMIC_RETURN_IF_ERROR(require(p.tackle_width > 0, "tackle_width must be > 0"));
  MIMIC_RETURN_IF_ERROR(
      require(p.catchable_area_l > 0 && p.catchable_area_w > 0, "catchable area must be > 0"));
  MIMIC_RETURN_IF_ERROR(require(p.port > 0 && p.port < 65536 && p.coach_port > 0 &&
                                    p.coach_port < 65536 && p.olcoach_port > 0 &&
                                    p.olcoach_port < 65536,
                                "ports must be in 1..65535"));
  return Status::Ok();
}

}  // namespace mimic::soccer
