#include "common/soccer/player_params.h"

#include <charconv>
#include <cmath>
#include <string>
#include <type_traits>

namespace mimic::soccer {
namespace {

template <typename T>
Status Parse(std::string_view name, std::string_view text, T* out) {
  const std::string t(text);
  if constexpr (std::is_same_v<T, bool>) {
    if (t == "1" || t == "true" || t == "on") return *out = true, Status::Ok();
    if (t == "0" || t == "false" || t == "off") return *out = false, Status::Ok();
    return Status::InvalidArgument("player::" + std::string(name) + ": '" + t +
                                   "' is not a boolean (true/false/on/off/1/0)");
  } else {
    T v{};
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size() ||
        (std::is_floating_point_v<T> && !std::isfinite(static_cast<double>(v)))) {
      return Status::InvalidArgument("player::" + std::string(name) + ": '" + t + "' is not a" +
                                     (std::is_integral_v<T> ? "n integer" : " finite number"));
    }
    *out = v;
    return Status::Ok();
  }
}

}  // namespace

Status SetPlayerParam(PlayerParams& params, std::string_view name, std::string_view value) {
  PlayerParams candidate = params;
  Status st = Status::NotFound("unknown parameter player::" + std::string(name));
#define MIMIC_SET_PLAYER_PARAM(type, pname, def) \
  if (name == #pname) st = Parse(name, value, &candidate.pname);
  MIMIC_PLAYER_PARAMS(MIMIC_SET_PLAYER_PARAM)
#undef MIMIC_SET_PLAYER_PARAM
  MIMIC_RETURN_IF_ERROR(st);
  if (candidate.player_types != 18) {
    return Status::InvalidArgument("player::player_types: mimic has 18 player types");
  }
  if (candidate.pt_max < 1 || candidate.subs_max < 0) {
    return Status::InvalidArgument("player::pt_max must be >= 1 and player::subs_max >= 0");
  }
  params = candidate;
  return Status::Ok();
}

std::vector<std::pair<std::string_view, std::variant<int, double, bool>>> ListPlayerParams(
    const PlayerParams& params) {
  std::vector<std::pair<std::string_view, std::variant<int, double, bool>>> out;
#define MIMIC_LIST_PLAYER_PARAM(type, name, def) out.emplace_back(#name, params.name);
  MIMIC_PLAYER_PARAMS(MIMIC_LIST_PLAYER_PARAM)
#undef MIMIC_LIST_PLAYER_PARAM
  return out;  // the list is in name order
}

}  // namespace mimic::soccer
