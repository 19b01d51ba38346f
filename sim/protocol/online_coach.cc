// The online coaches (rcssserver 19's OnlineCoach): one per team on server::olcoach_port.
// Part of Match (match.h): connection, commands, what a coach is sent each cycle.
#include <algorithm>
#include <utility>

#include "common/rcss/numbers.h"
#include "sim/protocol/match.h"

namespace mimic::protocol {
namespace {

// The children of the list node at `i` (its atoms and sublists, in order).
std::vector<uint32_t> Children(const rcss::SexpDocument& doc, uint32_t i) {
  std::vector<uint32_t> out;
  for (uint32_t k = i + 1; k < doc[i].next; k = doc[k].next) out.push_back(k);
  return out;
}

std::optional<double> Number(const rcss::SexpDocument& doc, uint32_t i) {
  double v = 0;
  if (!doc[i].is_number() || !rcss::ParseRealToken(doc.Text(doc[i]), &v)) return std::nullopt;
  return v;
}

}  // namespace

int Match::OnlineCoachAddress(soccer::Side side) {
  return side == soccer::Side::kLeft ? kOnlineCoachLeft : kOnlineCoachRight;
}

std::optional<soccer::Side> Match::ConnectOnlineCoach(std::string_view datagram,
                                                      std::vector<Outgoing>* out) {
  bool had_nul = false;
  const std::string_view text = StripNul(datagram, &had_nul);
  // (init TEAM [COACH_NAME] (version V))
  if (!(scratch_.Parse(text) == rcss::SexpError::kNone) || scratch_.num_top_level() != 1 ||
      !scratch_[0].is_list()) {
    out->push_back({kNewClient, "(error illegal_command_form)"});
    return std::nullopt;
  }
  const auto parts = Children(scratch_, 0);
  if (parts.size() < 2 || !scratch_.Is(scratch_[parts[0]], "init") ||
      scratch_[parts[1]].is_list()) {
    out->push_back({kNewClient, "(error illegal_command_form)"});
    return std::nullopt;
  }
  const std::string team(scratch_.Text(scratch_[parts[1]]));
  double version = 5.0;
  std::string name;
  for (size_t k = 2; k < parts.size(); ++k) {
    const rcss::Node& n = scratch_[parts[k]];
    if (!n.is_list()) {
      name = scratch_.Text(n);
      continue;
    }
    const auto v = Children(scratch_, parts[k]);
    if (v.size() == 2 && scratch_.Is(scratch_[v[0]], "version") && Number(scratch_, v[1])) {
      version = *Number(scratch_, v[1]);
    }
  }
  const auto side = SideOfTeam(team);
  if (!side) {
    out->push_back({kNewClient, "(error no_such_team)"});
    return std::nullopt;
  }
  OnlineCoach& c = coaches_[*side == soccer::Side::kLeft ? 0 : 1];
  if (c.connected) {
    out->push_back({kNewClient, "(error already_have_coach)"});
    return std::nullopt;
  }
  c = OnlineCoach{};
  c.connected = true;
  c.version = version;
  c.name = name;
  const int to = OnlineCoachAddress(*side);
  out->push_back({to, std::string("(init ") + (*side == soccer::Side::kLeft ? "l" : "r") + " ok)"});
  AppendInitBurst(to, std::min(version, 19.0), out);
  // The team's players that have a type of their own (rcssserver's sendChangedPlayers).
  for (int i = 0; i < sim::kMaxPlayers; ++i) {
    const sim::Player& p = world_.player(i);
    if (p.enabled && p.side == *side && clients_[i].substituted) {
      out->push_back({to, "(change_player_type " + std::to_string(p.unum) + " " +
                              std::to_string(p.type) + ")"});
    }
  }
  if (log_) log_->OnlineCoachReceived(world_, team, text);
  return side;
}

void Match::DisconnectOnlineCoach(soccer::Side side) {
  coaches_[side == soccer::Side::kLeft ? 0 : 1] = OnlineCoach{};
}

void Match::HandleOnlineCoach(soccer::Side side, std::string_view datagram,
                              std::vector<Outgoing>* out, bool* done) {
  OnlineCoach& c = coaches_[side == soccer::Side::kLeft ? 0 : 1];
  const int to = OnlineCoachAddress(side);
  bool had_nul = false;
  const std::string_view text = StripNul(datagram, &had_nul);
  if (log_) log_->OnlineCoachReceived(world_, team_name(side), text);
  if (!had_nul && c.version >= 8.0) out->push_back({to, "(warning message_not_null_terminated)"});
  if (!(scratch_.Parse(text) == rcss::SexpError::kNone) || scratch_.num_top_level() < 1 ||
      !scratch_[0].is_list() || scratch_[0].next == 1 || scratch_[1].is_list()) {
    out->push_back({to, "(error illegal_command_form)"});
    return;
  }
  const auto args = Children(scratch_, 0);
  const std::string_view command = scratch_.Text(scratch_[args[0]]);
  const auto int_arg = [&](size_t k) -> std::optional<int> {
    if (k >= args.size()) return std::nullopt;
    const auto v = Number(scratch_, args[k]);
    if (!v || *v != static_cast<int>(*v)) return std::nullopt;
    return static_cast<int>(*v);
  };
  const soccer::PlayMode mode = world_.play_mode();
  if (command == "done") {
    *done = true;
  } else if (command == "check_ball") {
    out->push_back({to, rcss::ToText(rcss::CheckBallReply{static_cast<int>(world_.time()),
                                                          world_.CheckBall()})});
  } else if (command == "look") {
    out->push_back({to, rcss::ToText(BuildCoachVisual(true))});
  } else if (command == "team_names") {
    rcss::TeamNamesReply r;
    if (!team_left_.empty()) r.left = team_left_;
    if (!team_right_.empty()) r.right = team_right_;
    out->push_back({to, rcss::ToText(r)});
  } else if (command == "eye" && args.size() == 2 &&
             (scratch_.Is(scratch_[args[1]], "on") || scratch_.Is(scratch_[args[1]], "off"))) {
    c.eye = scratch_.Is(scratch_[args[1]], "on");
    out->push_back({to, std::string("(ok eye ") + (c.eye ? "on" : "off") + ")"});
  } else if (command == "change_player_type") {
    const auto unum = int_arg(1);
    const auto type = int_arg(2);
    if (!unum || !type || args.size() != 3) {
      out->push_back({to, "(error illegal_command_form)"});
    } else {
      CoachChangesType(side, *unum, *type, out);
    }
  } else if (command == "change_player_types") {
    // (change_player_types (UNUM TYPE) ...): the whole assignment, checked first.
    std::vector<std::pair<int, int>> pairs;
    for (size_t k = 1; k < args.size(); ++k) {
      const auto pair = Children(scratch_, args[k]);
      const auto u = pair.size() == 2 ? Number(scratch_, pair[0]) : std::nullopt;
      const auto t = pair.size() == 2 ? Number(scratch_, pair[1]) : std::nullopt;
      if (!u || !t) {
        pairs.clear();
        break;
      }
      pairs.emplace_back(static_cast<int>(*u), static_cast<int>(*t));
    }
    CoachChangesTypes(side, pairs, out);
  } else if (command == "team_graphic") {
    // (team_graphic (X Y "XPM line" ...)): accepted (monitors would draw it; mimic's do not).
    const auto tile = args.size() == 2 ? Children(scratch_, args[1]) : std::vector<uint32_t>{};
    const auto x = tile.size() >= 2 ? Number(scratch_, tile[0]) : std::nullopt;
    const auto y = tile.size() >= 2 ? Number(scratch_, tile[1]) : std::nullopt;
    if (!x || !y) {
      out->push_back({to, "(error illegal_command_form)"});
    } else {
      out->push_back({to, "(ok team_graphic " + std::to_string(static_cast<int>(*x)) + " " +
                              std::to_string(static_cast<int>(*y)) + ")"});
    }
  } else if (command == "say") {
    // The coach language's messages go to the team's players as they were said; a freeform one
    // only outside play_on or in the freeform windows of play_on, as rcssserver.
    if (args.size() < 2 || !scratch_[args[1]].is_list()) {
      out->push_back({to, "(error could_not_parse_say)"});
      return;
    }
    const auto inner = Children(scratch_, args[1]);
    const bool freeform = !inner.empty() && scratch_.Is(scratch_[inner[0]], "freeform");
    if (freeform && mode == soccer::PlayMode::kPlayOn && !FreeformWindowOpen()) {
      out->push_back({to, "(error cannot_say_freeform_while_playon)"});
      return;
    }
    std::string message;
    for (size_t k = 1; k < args.size(); ++k) {
      if (k > 1) message += ' ';
      message += scratch_.Text(scratch_[args[k]]);
    }
    coach_says_.push_back({side, std::move(message), world_.time()});
    out->push_back({to, "(ok say)"});
  } else if (command == "compression") {
    out->push_back({to, "(warning compression_unsupported)"});
  } else if (command == "bye") {
    // The transport lets the coach go.
  } else {
    out->push_back({to, "(error illegal_command_form)"});
  }
}

bool Match::FreeformWindowOpen() const {
  const int64_t period = world_.time() - play_on_start_;
  const int64_t wait = soccer::EchoInt(params(), "freeform_wait_period");
  if (wait <= 0 || period <= wait) return false;
  return period % wait < soccer::EchoInt(params(), "freeform_send_period");
}

void Match::CoachChangesType(soccer::Side side, int unum, int type, std::vector<Outgoing>* out) {
  const int to = OnlineCoachAddress(side);
  TeamSubs& c = team_subs_[side == soccer::Side::kLeft ? 0 : 1];
  const soccer::PlayerParams& pp = params().player;
  if (world_.play_mode() == soccer::PlayMode::kPlayOn) {
    out->push_back({to, "(warning cannot_sub_while_playon)"});
    return;
  }
  const int64_t game_length =
      static_cast<int64_t>(params().half_time_cycles()) * params().nr_normal_halfs +
      static_cast<int64_t>(params().extra_half_time_cycles()) * params().nr_extra_halfs;
  if (params().half_time >= 0 && world_.time() >= game_length) {
    out->push_back({to, "(warning cannot_sub_while_penalty_shootouts)"});
    return;
  }
  // Substitutions count from the first kick-off on, as rcssserver's Team::substitute counts them
  // (only once the time is past 0): before it a coach may change every player.
  if (c.subs >= pp.subs_max) {
    out->push_back({to, "(warning no_subs_left)"});
    return;
  }
  if (type < 0 || type >= pp.player_types) {
    out->push_back({to, "(error out_of_range_player_type)"});
    return;
  }
  const bool default_unlimited = type == 0 && pp.allow_mult_default_type;
  const size_t slot = static_cast<size_t>(type + 1);
  const int used_ever = slot < c.type_used.size() ? c.type_used[slot] : 0;
  if (!default_unlimited && used_ever > 0 && used_ever >= pp.pt_max) {
    out->push_back({to, "(warning no_left_of_that_type)"});
    return;
  }
  int used = 0;
  for (int i = 0; i < sim::kMaxPlayers; ++i) {
    const sim::Player& p = world_.player(i);
    if (p.enabled && p.side == side && clients_[i].substituted && p.type == type) ++used;
  }
  if (unum < 1 || unum > soccer::kMaxPlayersPerSide ||
      !world_.player(sim::PlayerIndex(side, unum)).enabled) {
    out->push_back({to, "(warning no_such_player)"});
    return;
  }
  const sim::PlayerId id = sim::PlayerIndex(side, unum);
  const bool same = clients_[id].substituted && world_.player(id).type == type;
  if (!default_unlimited && used >= pp.pt_max && !same) {
    out->push_back({to, "(warning max_of_that_type_on_field)"});
    return;
  }
  Substitute(id, type, out);
  out->push_back(
      {to, "(ok change_player_type " + std::to_string(unum) + " " + std::to_string(type) + ")"});
}

void Match::CoachChangesTypes(soccer::Side side, const std::vector<std::pair<int, int>>& pairs,
                              std::vector<Outgoing>* out) {
  // rcssserver's OnlineCoach::change_player_types: only before the kick-off; each pair a type in
  // range for a player that is there (a goalie only to type 0), the first pair for a player
  // counting; then no type beyond pt_max on the field once the others keep theirs; then each
  // substituted, in the team's order.
  const int to = OnlineCoachAddress(side);
  const soccer::PlayerParams& pp = params().player;
  if (world_.time() > 0) {
    out->push_back({to, "(warning only_before_kick_off)"});
    return;
  }
  if (team_subs_[side == soccer::Side::kLeft ? 0 : 1].subs >= pp.subs_max) {
    out->push_back({to, "(warning no_subs_left)"});
    return;
  }
  std::array<int, soccer::kMaxPlayersPerSide + 1> asked;  // [unum]: the type, or -1
  asked.fill(-1);
  for (const auto& [unum, type] : pairs) {
    if (type < 0 || type >= pp.player_types) {
      out->push_back({to, "(error out_of_range_player_type)"});
      return;
    }
    if (unum < 1 || unum > soccer::kMaxPlayersPerSide ||
        !world_.player(sim::PlayerIndex(side, unum)).enabled) {
      out->push_back({to, "(error no_such_player)"});
      return;
    }
    if (world_.player(sim::PlayerIndex(side, unum)).goalie && type != 0) {
      out->push_back({to, "(warning cannot_change_goalie)"});
      return;
    }
    if (asked[static_cast<size_t>(unum)] < 0) asked[static_cast<size_t>(unum)] = type;
  }
  if (pairs.empty()) {
    out->push_back({to, "(error illegal_command_form)"});
    return;
  }
  std::vector<int> count(static_cast<size_t>(std::max(pp.player_types, 1)), 0);
  for (int unum = 1; unum <= soccer::kMaxPlayersPerSide; ++unum) {
    const sim::Player& p = world_.player(sim::PlayerIndex(side, unum));
    const int type = asked[static_cast<size_t>(unum)] >= 0 ? asked[static_cast<size_t>(unum)]
                                                           : (p.enabled ? p.type : -1);
    if (type >= 0 && type < static_cast<int>(count.size())) ++count[static_cast<size_t>(type)];
  }
  for (size_t type = 0; type < count.size(); ++type) {
    if (type == 0 && pp.allow_mult_default_type) continue;
    if (count[type] > pp.pt_max) {
      out->push_back({to, "(warning max_of_type_" + std::to_string(type) + "_on_field)"});
      return;
    }
  }
  for (int unum = 1; unum <= soccer::kMaxPlayersPerSide; ++unum) {
    const int type = asked[static_cast<size_t>(unum)];
    if (type < 0) continue;
    Substitute(sim::PlayerIndex(side, unum), type, out);
    out->push_back(
        {to, "(ok change_player_type " + std::to_string(unum) + " " + std::to_string(type) + ")"});
  }
}

void Match::DeliverCoachSays(std::vector<Outgoing>* out) {
  if (world_.play_mode() == soccer::PlayMode::kPlayOn && last_mode_ != soccer::PlayMode::kPlayOn) {
    play_on_start_ = world_.time();
  }
  last_mode_ = world_.play_mode();
  if (coach_says_.empty()) return;  // every step: no parameter lookup without a say queued
  const int64_t delay = soccer::EchoInt(params(), "clang_mess_delay");
  size_t sent = 0;
  for (; sent < coach_says_.size(); ++sent) {
    const CoachSay& s = coach_says_[sent];
    if (world_.play_mode() == soccer::PlayMode::kPlayOn && world_.time() - s.time < delay) break;
    const std::string text =
        "(hear " + std::to_string(world_.time()) +
        (s.side == soccer::Side::kLeft ? " online_coach_left " : " online_coach_right ") +
        s.message + ")";
    for (int i = 0; i < sim::kMaxPlayers; ++i) {
      if (clients_[i].connected && world_.player(i).side == s.side) out->push_back({i, text});
    }
  }
  coach_says_.erase(coach_says_.begin(), coach_says_.begin() + static_cast<std::ptrdiff_t>(sent));
}

void Match::AppendOnlineCoachMessages(std::vector<Outgoing>* out) {
  for (int k = 0; k < 2; ++k) {
    const OnlineCoach& c = coaches_[k];
    if (!c.connected || !c.eye) continue;
    out->push_back(
        {k == 0 ? kOnlineCoachLeft : kOnlineCoachRight, rcss::ToText(BuildCoachVisual(false))});
  }
}

}  // namespace mimic::protocol
