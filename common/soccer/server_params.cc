#include "common/soccer/server_params.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>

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
    params.echo_overrides[std::string(name)] =
        quoted ? "\"" + std::string(value) + "\"" : std::string(value);
    return Status::Ok();
  }
  MIMIC_RETURN_IF_ERROR(st);
  MIMIC_RETURN_IF_ERROR(ValidateServerParams(candidate));
  params = candidate;
  return Status::Ok();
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
