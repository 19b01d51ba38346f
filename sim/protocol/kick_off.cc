// The kick-off's work in Match (match.h): the world's kick-off with full hearing, the teams'
// player types at the first one (rcssserver's assignPlayerTypes), substitutions, and
// server::auto_mode's kick-offs and game over (rcssserver's checkAutoMode).
#include <algorithm>

#include "sim/protocol/match.h"

namespace mimic::protocol {

void Match::KickOff(std::vector<Outgoing>* out) {
  const bool first = world_.time() == 0;
  world_.KickOff();
  RecoverHearing();
  FlushReferee(out);
  const soccer::PlayMode mode = world_.play_mode();
  if (!first || (mode != soccer::PlayMode::kKickOffL && mode != soccer::PlayMode::kKickOffR)) {
    return;
  }
  const bool assign = !params().player.allow_mult_default_type &&
                      (params().nr_normal_halfs != 0 || params().nr_extra_halfs != 0);
  for (const soccer::Side side : {soccer::Side::kLeft, soccer::Side::kRight}) {
    // The team's players, the goalie first, then by number; each keeps a type it was given by a
    // coach unless that type is over-used, else takes the lowest type fielded < pt_max times.
    // The counts stay with the team (rcssserver resets them here even when it assigns no types).
    std::vector<sim::PlayerId> team;
    std::vector<int>& used = team_subs_[side == soccer::Side::kLeft ? 0 : 1].type_used;
    used.assign(types_.size() + 1, 0);  // [type + 1]: -1 for "never substituted"
    for (int i = 0; i < sim::kMaxPlayers; ++i) {
      const sim::Player& p = world_.player(i);
      if (!p.enabled || p.side != side) continue;
      if (p.goalie) {
        team.insert(team.begin(), i);
      } else {
        team.push_back(i);
      }
      ++used[static_cast<size_t>((clients_[i].substituted ? p.type : -1) + 1)];
    }
    if (!assign) continue;
    for (const sim::PlayerId id : team) {
      const int old_type = clients_[id].substituted ? world_.player(id).type : -1;
      if (old_type >= 0 && used[static_cast<size_t>(old_type + 1)] <= params().player.pt_max)
        continue;
      for (int type = 0; type < static_cast<int>(types_.size()); ++type) {
        if (used[static_cast<size_t>(type + 1)] >= params().player.pt_max) continue;
        ++used[static_cast<size_t>(type + 1)];
        --used[static_cast<size_t>(old_type + 1)];
        // rcssserver substitutes (and tells) only a player whose type changes.
        if (world_.player(id).type != type) Substitute(id, type, out);
        break;
      }
    }
  }
}

void Match::Substitute(sim::PlayerId id, int type, std::vector<Outgoing>* out) {
  world_.ChangePlayerType(id, type);
  clients_[id].substituted = true;
  const sim::Player& p = world_.player(id);
  // rcssserver's Team::substitute counts it from the first kick-off on (the kick-off's own
  // assignment comes at time 0).
  TeamSubs& team = team_subs_[p.side == soccer::Side::kLeft ? 0 : 1];
  if (world_.time() > 0) {
    ++team.subs;
    const size_t slot = static_cast<size_t>(type + 1);
    if (slot < team.type_used.size()) ++team.type_used[slot];
  }
  // Its broadcastSubstitution: the type to the team and its coach, the number to the others.
  const std::string unum = std::to_string(p.unum);
  const std::string ally = "(change_player_type " + unum + " " + std::to_string(type) + ")";
  const std::string enemy = "(change_player_type " + unum + ")";
  for (int i = 0; i < sim::kMaxPlayers; ++i) {
    if (!clients_[i].connected || !world_.player(i).enabled) continue;
    out->push_back({i, world_.player(i).side == p.side ? ally : enemy});
  }
  for (const soccer::Side side : {soccer::Side::kLeft, soccer::Side::kRight}) {
    const OnlineCoach& c = coaches_[side == soccer::Side::kLeft ? 0 : 1];
    if (c.connected && c.version >= 7.0) {
      out->push_back({OnlineCoachAddress(side), side == p.side ? ally : enemy});
    }
  }
}

void Match::CheckAutoMode(std::vector<Outgoing>* out) {
  const soccer::ServerParams& p = params();
  if (!p.auto_mode) return;
  const int64_t game_length = static_cast<int64_t>(p.half_time_cycles()) * p.nr_normal_halfs +
                              static_cast<int64_t>(p.extra_half_time_cycles()) * p.nr_extra_halfs;
  if (world_.play_mode() == soccer::PlayMode::kBeforeKickOff && world_.time() < game_length) {
    int connected = 0;
    for (const Client& c : clients_) connected += c.connected ? 1 : 0;
    if (connected == sim::kMaxPlayers || world_.time() > 0) {
      if (kick_off_wait_ > 0) --kick_off_wait_;
    } else if (connect_wait_ > 0) {
      --connect_wait_;
    }
    if (kick_off_wait_ <= 0 || connect_wait_ <= 0) KickOff(out);
  } else {
    kick_off_wait_ = std::max(0, p.kick_off_wait);
    connect_wait_ = std::max(0, p.connect_wait);
  }
  if (world_.play_mode() == soccer::PlayMode::kTimeOver) {
    if (game_over_wait_ > 0) --game_over_wait_;
    if (game_over_wait_ <= 0) game_over_ = true;
  } else {
    game_over_wait_ = p.game_over_wait;
  }
}

}  // namespace mimic::protocol
