#include "common/env/hfo_messages.h"

#include <charconv>
#include <vector>

namespace mimic::env {
namespace {

std::vector<std::string_view> Words(std::string_view text) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && text[i] == ' ') ++i;
    const size_t start = i;
    while (i < text.size() && text[i] != ' ') ++i;
    if (i > start) out.push_back(text.substr(start, i - start));
  }
  return out;
}

template <typename T>
bool Number(std::string_view text, T* out) {
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *out);
  return ec == std::errc() && end == text.data() + text.size();
}

}  // namespace

std::string TrialEndMessage(world::TrialStatus status, int unum) {
  switch (status) {
    case world::TrialStatus::kGoal:
      return "GOAL-" + std::to_string(unum);
    case world::TrialStatus::kCapturedByDefense:
      return "CAPTURED_BY_DEFENSE-" + std::to_string(unum);
    case world::TrialStatus::kOutOfBounds:
      return "OUT_OF_BOUNDS";
    default:
      return "OUT_OF_TIME";
  }
}

std::optional<world::TrialStatus> ParseTrialEnd(std::string_view m) {
  // HFO's order: GOAL and CAPTURED_BY_DEFENSE anywhere in the text, the other two exactly.
  if (m.find("GOAL") != std::string_view::npos) return world::TrialStatus::kGoal;
  if (m.find("CAPTURED_BY_DEFENSE") != std::string_view::npos) {
    return world::TrialStatus::kCapturedByDefense;
  }
  if (m == "OUT_OF_BOUNDS") return world::TrialStatus::kOutOfBounds;
  if (m == "OUT_OF_TIME") return world::TrialStatus::kOutOfTime;
  return std::nullopt;
}

std::string HfoSetupMessage(const HfoSetup& s) {
  std::string m = "HFO_SETUP offense_name " + s.offense_name + " defense_name " + s.defense_name +
                  " num_offense " + std::to_string(s.num_offense) + " num_defense " +
                  std::to_string(s.num_defense) + " offense_nums";
  // Offense numbers from 1 (mimic has no inactive offense goalie); the keeper is defense 1.
  for (int i = 1; i <= s.num_offense; ++i) m += " " + std::to_string(i);
  m += " defense_nums";
  for (int i = 1; i <= s.num_defense; ++i) m += " " + std::to_string(i);
  return m;
}

std::optional<HfoSetup> ParseHfoSetup(std::string_view message) {
  const std::vector<std::string_view> w = Words(message);
  if (w.empty() || w[0] != "HFO_SETUP") return std::nullopt;
  HfoSetup s;
  bool have_offense = false, have_defense = false;
  for (size_t i = 1; i + 1 < w.size(); ++i) {
    if (w[i] == "offense_name")
      s.offense_name = std::string(w[++i]);
    else if (w[i] == "defense_name")
      s.defense_name = std::string(w[++i]);
    else if (w[i] == "num_offense")
      have_offense = Number(w[++i], &s.num_offense);
    else if (w[i] == "num_defense")
      have_defense = Number(w[++i], &s.num_defense);
  }
  if (!have_offense || !have_defense) return std::nullopt;
  return s;
}

std::string TrialStartMessage(const TrialStart& t) {
  return "MIMIC_TRIAL " + std::to_string(t.trial_id) + " frames_per_trial " +
         std::to_string(t.frames_per_trial) + " untouched_time " + std::to_string(t.untouched_time);
}

std::optional<TrialStart> ParseTrialStart(std::string_view message) {
  const std::vector<std::string_view> w = Words(message);
  TrialStart t;
  if (w.size() != 6 || w[0] != "MIMIC_TRIAL" || w[2] != "frames_per_trial" ||
      w[4] != "untouched_time" || !Number(w[1], &t.trial_id) ||
      !Number(w[3], &t.frames_per_trial) || !Number(w[5], &t.untouched_time)) {
    return std::nullopt;
  }
  return t;
}

}  // namespace mimic::env
