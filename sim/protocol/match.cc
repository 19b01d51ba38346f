#include "sim/protocol/match.h"

#include <algorithm>
#include <cmath>

#include "common/soccer/physics.h"
#include "sim/protocol/observation.h"

namespace mimic::protocol {
namespace {

using rcss::ErrorReply;

constexpr std::string_view kNotNullTerminated = "(warning message_not_null_terminated)";

std::string ErrorText(ErrorReply e) {
  return "(error " + std::string(rcss::ToString(e)) + ")";
}

// What a player hears back after (move X Y), or nothing.
std::string_view MoveReply(sim::CommandReply reply) {
  switch (reply) {
    case sim::CommandReply::kWarnMovingToOpponentField:
      return "(warning moving_to_opponent_field)";
    case sim::CommandReply::kTooManyMoves:
      return "(error too_many_moves)";
    default:
      return "";
  }
}

std::string QuoteSay(std::string_view msg) {
  std::string s;  // appended, not operator+: GCC 12 warns falsely there (bug 105329)
  s.reserve(msg.size() + 2);
  s.push_back('"');
  s.append(msg);
  s.push_back('"');
  return s;
}

}  // namespace

std::string_view StripNul(std::string_view d, bool* had_nul) {
  *had_nul = !d.empty() && d.back() == '\0';
  while (!d.empty() && d.back() == '\0') d.remove_suffix(1);
  return d;
}

std::vector<std::string_view> SplitTopLevel(std::string_view d) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < d.size()) {
    while (i < d.size() && (d[i] == ' ' || d[i] == '\t' || d[i] == '\n' || d[i] == '\r')) ++i;
    if (i >= d.size()) break;
    if (d[i] != '(') {
      out.push_back(d.substr(i));  // not an expression: the parser rejects it
      break;
    }
    const size_t start = i;
    int depth = 0;
    bool quoted = false;
    for (; i < d.size(); ++i) {
      const char c = d[i];
      if (quoted) {
        if (c == '"') quoted = false;
      } else if (c == '"') {
        quoted = true;
      } else if (c == '(') {
        ++depth;
      } else if (c == ')' && --depth == 0) {
        ++i;
        break;
      }
    }
    out.push_back(d.substr(start, i - start));
    if (depth != 0) break;
  }
  return out;
}

Match::Match(const soccer::ServerParams& params, uint64_t seed)
    : world_(params, seed),
      player_param_seed_(PlayerTypeSeed(params, seed)),
      hearing_rng_(Rng::DeriveSeed(seed, 0x68656172 /* "hear" */)),
      kick_off_wait_(std::max(0, params.kick_off_wait)),
      connect_wait_(std::max(0, params.connect_wait)),
      game_over_wait_(params.game_over_wait),
      visual_(params, seed) {
  types_ = soccer::DrawPlayerTypes(params, params.player, player_param_seed_);
  std::vector<soccer::ServerParams> type_params;
  std::vector<double> stretch;
  for (const soccer::PlayerType& t : types_) {
    type_params.push_back(soccer::ParamsOfType(params, t));
    stretch.push_back(t.catchable_area_l_stretch);
  }
  world_.SetPlayerTypes(std::move(type_params), std::move(stretch));
}

// ---- players ---------------------------------------------------------------------------------

void Match::AppendInitBurst(int to, double version, std::vector<Outgoing>* out) const {
  out->push_back({to, rcss::ToText(BuildServerParam(version))});
  out->push_back({to, rcss::ToText(BuildPlayerParam())});
  for (int t = 0; t < 18; ++t) out->push_back({to, rcss::ToText(BuildPlayerType(t, version))});
}

std::optional<sim::PlayerId> Match::ConnectPlayer(std::string_view datagram,
                                                  std::vector<Outgoing>* out) {
  bool had_nul = false;
  datagram = StripNul(datagram, &had_nul);
  rcss::Rejection why;
  auto connect = rcss::ParsePlayerConnect(datagram, &why);
  if (!connect.ok()) {
    ++counters_.rejected_datagrams;
    out->push_back({kNewClient, ErrorText(why.reply)});
    return std::nullopt;
  }
  const std::string no_more = "(error no_more_player_or_goalie_or_illegal_client_version)";
  if (const auto* init = std::get_if<rcss::player::Init>(&*connect)) {
    const double version = init->version.value_or(3.0);
    // mimic writes the protocol 15+ formats; older clients are refused like unknown versions.
    if (version < 15.0 || version >= 20.0) {
      out->push_back({kNewClient, no_more});
      return std::nullopt;
    }
    soccer::Side side;
    if (team_left_.empty() || team_left_ == init->team) {
      team_left_ = init->team;
      side = soccer::Side::kLeft;
    } else if (team_right_.empty() || team_right_ == init->team) {
      team_right_ = init->team;
      side = soccer::Side::kRight;
    } else {
      out->push_back({kNewClient, "(error no_more_team)"});
      return std::nullopt;
    }
    auto id = world_.AddPlayer(side, init->goalie);
    if (!id.ok()) {
      out->push_back({kNewClient, no_more});
      return std::nullopt;
    }
    clients_[*id] = Client{};
    clients_[*id].connected = true;
    clients_[*id].version = version;
    clients_[*id].hear_from_team = clients_[*id].hear_from_opp = params().hear_max;
    visual_.Connect(*id, version, world_.steps());
    world_.SetVisibleAngle(*id, visual_.visible_angle(*id));
    const int u = world_.player(*id).unum;
    if (log_) log_->PlayerReceived(world_, team_name(side), u, datagram);
    out->push_back({*id, rcss::ToText(rcss::InitReply{side, u, world_.play_mode()})});
    AppendInitBurst(*id, version, out);
    if (version >= 18.0) out->push_back({*id, "(ok synch_see)"});
    return *id;
  }
  const auto& re = std::get<rcss::player::Reconnect>(*connect);
  const auto side = SideOfTeam(re.team);
  if (!side || re.unum < 1 || re.unum > soccer::kMaxPlayersPerSide ||
      world_.play_mode() == soccer::PlayMode::kPlayOn) {
    out->push_back({kNewClient, no_more});
    return std::nullopt;
  }
  const sim::PlayerId id = sim::PlayerIndex(*side, re.unum);
  if (!world_.player(id).enabled) {
    out->push_back({kNewClient, no_more});
    return std::nullopt;
  }
  clients_[id] = {true, clients_[id].version};
  visual_.Reconnect(id);
  if (log_) log_->PlayerReceived(world_, team_name(*side), re.unum, datagram);
  out->push_back({id, rcss::ToText(rcss::ReconnectReply{*side, world_.play_mode()})});
  AppendInitBurst(id, clients_[id].version, out);
  return id;
}

void Match::DisconnectPlayer(sim::PlayerId id) {
  // rcssserver keeps a disconnected player on the field until the game ends; so does mimic.
  clients_[id].connected = false;
  visual_.Disconnect(id);
}

void Match::RemovePlayer(sim::PlayerId id) {
  clients_[id] = Client{};
  visual_.Disconnect(id);
  world_.RemovePlayer(id);
}

void Match::HandlePlayer(sim::PlayerId id, std::string_view datagram, std::vector<Outgoing>* out,
                         bool* done, bool* bye) {
  ++counters_.player_datagrams;
  bool had_nul = false;
  datagram = StripNul(datagram, &had_nul);
  if (log_) {
    const sim::Player& me = world_.player(id);
    log_->PlayerReceived(world_, team_name(me.side), me.unum, datagram);
  }
  if (!had_nul && !datagram.empty()) out->push_back({id, std::string(kNotNullTerminated)});
  for (std::string_view piece : SplitTopLevel(datagram)) {
    if (!rcss::ParsePlayerCommands(piece, &scratch_, &commands_).ok()) {
      // Like rcssserver's parser: the commands before the bad one have run.
      ++counters_.rejected_datagrams;
      out->push_back({id, ErrorText(ErrorReply::kIllegalCommandForm)});
      break;
    }
    for (const rcss::player::Command& c : commands_) RunPlayerCommand(id, c, out, done, bye);
    FlushReferee(out);
    if (*bye) break;
  }
}

void Match::PlayerSays(sim::PlayerId id, const std::string& message, std::vector<Outgoing>* out) {
  if (static_cast<int>(message.size()) > params().say_msg_size) return;
  const sim::Player& me = world_.player(id);
  world_.Say(id);
  says_.push_back({id, message});
  if (log_) log_->Say(world_, me, {team_left_, team_right_}, message);
  // The coaches hear every say at once, wherever the player is (rcssserver's AudioSenderCoachv7
  // and AudioSenderOnlineCoachv7): (hear T (p "TEAM" UNUM[ goalie]) "msg"), the player's short
  // name as see messages name it.
  std::string heard = "(hear " + std::to_string(world_.time()) + " (p \"";
  heard.append(team_name(me.side)).append("\" ").append(std::to_string(me.unum));
  heard.append(me.goalie ? " goalie) " : ") ").append(QuoteSay(message)).push_back(')');
  if (trainer_.connected && trainer_.ear) out->push_back({kTrainer, heard});
  for (const soccer::Side side : {soccer::Side::kLeft, soccer::Side::kRight}) {
    if (coaches_[side == soccer::Side::kLeft ? 0 : 1].connected) {
      out->push_back({OnlineCoachAddress(side), heard});
    }
  }
}

std::optional<soccer::Side> Match::AttentionSide(const sim::Player& me,
                                                 const rcss::player::AttentionTo& c) const {
  namespace pc = rcss::player;
  switch (c.team) {
    case pc::TeamRef::kOur:
      return me.side;
    case pc::TeamRef::kOpp:
      return soccer::Opposite(me.side);
    case pc::TeamRef::kLeft:
      return soccer::Side::kLeft;
    case pc::TeamRef::kRight:
      return soccer::Side::kRight;
    case pc::TeamRef::kNamed:
      return SideOfTeam(c.team_name);
    case pc::TeamRef::kNone:
      return std::nullopt;
  }
  return std::nullopt;
}

void Match::RunPlayerCommand(sim::PlayerId id, const rcss::player::Command& command,
                             std::vector<Outgoing>* out, bool* done, bool* bye) {
  namespace pc = rcss::player;
  const sim::Player& me = world_.player(id);
  std::visit(
      [&](const auto& c) {
        using T = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<T, pc::Dash>) {
          world_.Dash(id, c.power, c.direction.value_or(0.0));
        } else if constexpr (std::is_same_v<T, pc::BipedalDash>) {
          auto leg = [](const std::optional<pc::LegDash>& l) -> std::optional<sim::World::LegDash> {
            if (!l) return std::nullopt;
            return sim::World::LegDash{l->power, l->direction};
          };
          world_.DashLegs(id, leg(c.left), leg(c.right));
        } else if constexpr (std::is_same_v<T, pc::Turn>) {
          world_.Turn(id, c.moment);
        } else if constexpr (std::is_same_v<T, pc::TurnNeck>) {
          world_.TurnNeck(id, c.moment);
        } else if constexpr (std::is_same_v<T, pc::Kick>) {
          world_.Kick(id, c.power, c.direction);
        } else if constexpr (std::is_same_v<T, pc::LongKick>) {
          // Disabled in rcssserver 19: parsed, no effect.
        } else if constexpr (std::is_same_v<T, pc::Tackle>) {
          world_.Tackle(id, c.power_or_direction, c.foul.value_or(false));
        } else if constexpr (std::is_same_v<T, pc::Catch>) {
          world_.Catch(id, c.direction);
        } else if constexpr (std::is_same_v<T, pc::Move>) {
          const std::string_view reply = MoveReply(world_.Move(id, c.x, c.y));
          if (!reply.empty()) out->push_back({id, std::string(reply)});
        } else if constexpr (std::is_same_v<T, pc::ChangeView>) {
          std::optional<bool> high;
          if (c.quality) high = *c.quality == rcss::ViewQuality::kHigh;
          const int width = static_cast<int>(c.width);
          if (const auto quality = visual_.ChangeView(id, width, high)) {
            world_.ChangeView(id, width, *quality, visual_.visible_angle(id));
          }
        } else if constexpr (std::is_same_v<T, pc::Say>) {
          PlayerSays(id, c.message, out);
        } else if constexpr (std::is_same_v<T, pc::SenseBodyRequest>) {
          out->push_back({id, rcss::ToText(BuildSenseBody(id))});
        } else if constexpr (std::is_same_v<T, pc::Score>) {
          const soccer::Side opp = soccer::Opposite(me.side);
          out->push_back(
              {id, rcss::ToText(rcss::ScoreReply{static_cast<int>(world_.time()),
                                                 world_.score(me.side), world_.score(opp)})});
        } else if constexpr (std::is_same_v<T, pc::Bye>) {
          *bye = true;
          RemovePlayer(id);
        } else if constexpr (std::is_same_v<T, pc::Done>) {
          *done = true;
        } else if constexpr (std::is_same_v<T, pc::PointTo>) {
          if (c.on) {
            world_.PointTo(id, c.distance, c.direction);
          } else {
            world_.PointToOff(id);
          }
        } else if constexpr (std::is_same_v<T, pc::AttentionTo>) {
          if (!c.on) {
            world_.AttentionToOff(id);
            return;
          }
          const std::optional<soccer::Side> side = AttentionSide(me, c);
          if (side && c.unum >= 1 && c.unum <= soccer::kMaxPlayersPerSide &&
              !(*side == me.side && c.unum == me.unum)) {
            world_.AttentionTo(id, *side, c.unum);
          }
        } else if constexpr (std::is_same_v<T, pc::Clang>) {
          out->push_back({id, rcss::ToText(rcss::ClangReply{c.min_version, c.max_version})});
        } else if constexpr (std::is_same_v<T, pc::Compression>) {
          out->push_back({id, "(warning compression_unsupported)"});
        } else if constexpr (std::is_same_v<T, pc::SynchSee>) {
          visual_.SynchSee(id, me.view_width);
          world_.SetVisibleAngle(id, visual_.visible_angle(id));
          world_.SetViewQuality(id, true);
          out->push_back({id, "(ok synch_see)"});
        } else if constexpr (std::is_same_v<T, pc::GaussianSee>) {
          visual_.GaussianSee(id);
          out->push_back({id, "(ok gaussian_see)"});
        } else if constexpr (std::is_same_v<T, pc::ChangeFocus>) {
          world_.ChangeFocus(id, c.distance, c.direction);
        } else if constexpr (std::is_same_v<T, pc::Ear>) {
          SetEar(id, c, out);
        }
      },
      command);
}

// ---- trainer ---------------------------------------------------------------------------------

std::optional<soccer::Side> Match::SideOfTeam(std::string_view team) const {
  if (!team_left_.empty() && team == team_left_) return soccer::Side::kLeft;
  if (!team_right_.empty() && team == team_right_) return soccer::Side::kRight;
  return std::nullopt;
}

bool Match::ConnectTrainer(std::string_view datagram, std::vector<Outgoing>* out) {
  if (!params().coach && !params().coach_w_referee) {
    out->push_back({kNewClient, "(error connected_offline_coach_without_coach_mode)"});
    return false;
  }
  bool had_nul = false;
  const std::string_view body = StripNul(datagram, &had_nul);
  const auto pieces = SplitTopLevel(body);
  rcss::trainer::Command first;
  const bool parsed =
      !pieces.empty() && rcss::ParseTrainerCommand(pieces.front(), &scratch_, &first).ok();
  trainer_ = Trainer{};
  trainer_.connected = true;
  if (parsed) {
    if (const auto* init = std::get_if<rcss::trainer::Init>(&first)) {
      if (log_) log_->TrainerReceived(world_, body);
      trainer_.version = init->version.value_or(3.0);
      out->push_back({kTrainer, "(init ok)"});
      AppendInitBurst(kTrainer, trainer_.version < 15.0 ? 15.0 : trainer_.version, out);
      return true;
    }
  }
  // A first datagram that is not init runs as a command, after a kick-off (as rcssserver).
  KickOff(out);
  bool done = false;
  HandleTrainer(datagram, out, &done);
  return true;
}

void Match::DisconnectTrainer() {
  trainer_ = Trainer{};
}

void Match::HandleTrainer(std::string_view datagram, std::vector<Outgoing>* out, bool* done) {
  ++counters_.trainer_datagrams;
  bool had_nul = false;
  datagram = StripNul(datagram, &had_nul);
  if (datagram.empty()) return;
  if (log_) log_->TrainerReceived(world_, datagram);
  if (!had_nul) out->push_back({kTrainer, std::string(kNotNullTerminated)});
  const auto pieces = SplitTopLevel(datagram);
  rcss::trainer::Command command;
  rcss::Rejection why;
  // One command per datagram: rcssserver's trainer reads the first and ignores the rest. A
  // datagram of whitespace holds none; the parser refuses it as it stands.
  const std::string_view first = pieces.empty() ? datagram : pieces.front();
  if (!rcss::ParseTrainerCommand(first, &scratch_, &command, &why).ok()) {
    ++counters_.rejected_datagrams;
    out->push_back({kTrainer, ErrorText(why.reply)});
    return;
  }
  RunTrainerCommand(command, out, done);
}

void Match::RunTrainerCommand(const rcss::trainer::Command& command, std::vector<Outgoing>* out,
                              bool* done) {
  namespace tc = rcss::trainer;
  std::visit(
      [&](const auto& c) {
        using T = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<T, tc::Init>) {
          out->push_back({kTrainer, ErrorText(ErrorReply::kUnknownCommand)});
        } else if constexpr (std::is_same_v<T, tc::Start>) {
          KickOff(out);
          out->push_back({kTrainer, "(ok start)"});
        } else if constexpr (std::is_same_v<T, tc::ChangeMode>) {
          world_.ChangePlayMode(c.mode);
          FlushReferee(out);
          out->push_back({kTrainer, "(ok change_mode)"});
        } else if constexpr (std::is_same_v<T, tc::MoveBall>) {
          world_.MoveBall(c.pos, c.velocity.value_or(Vec2{}));
          out->push_back({kTrainer, "(ok move)"});
        } else if constexpr (std::is_same_v<T, tc::MovePlayer>) {
          if (const auto side = SideOfTeam(c.team)) {
            world_.MovePlayer(*side, c.unum, c.pos, c.body_direction, c.velocity);
          }
          out->push_back({kTrainer, "(ok move)"});
        } else if constexpr (std::is_same_v<T, tc::Look>) {
          out->push_back({kTrainer, rcss::ToText(BuildCoachVisual(true))});
        } else if constexpr (std::is_same_v<T, tc::Eye>) {
          trainer_.eye = c.on;
          out->push_back(
              {kTrainer, rcss::ToText(rcss::OkReply{rcss::OkReply::What::kEye, c.on, 0})});
        } else if constexpr (std::is_same_v<T, tc::Ear>) {
          trainer_.ear = c.on;
          out->push_back(
              {kTrainer, rcss::ToText(rcss::OkReply{rcss::OkReply::What::kEar, c.on, 0})});
        } else if constexpr (std::is_same_v<T, tc::Recover>) {
          world_.RecoverAll();
          RecoverHearing();
          out->push_back(
              {kTrainer, rcss::ToText(rcss::OkReply{rcss::OkReply::What::kRecover, false, 0})});
        } else if constexpr (std::is_same_v<T, tc::CheckBall>) {
          out->push_back({kTrainer, rcss::ToText(rcss::CheckBallReply{
                                        static_cast<int>(world_.time()), world_.CheckBall()})});
        } else if constexpr (std::is_same_v<T, tc::TeamNames>) {
          rcss::TeamNamesReply r;
          if (!team_left_.empty()) r.left = team_left_;
          if (!team_right_.empty()) r.right = team_right_;
          out->push_back({kTrainer, rcss::ToText(r)});
        } else if constexpr (std::is_same_v<T, tc::Say>) {
          if (trainer_.ear) {
            out->push_back({kTrainer, "(hear " + std::to_string(world_.time()) + " referee " +
                                          QuoteSay(c.message) + ")"});
          }
          says_.push_back({kTrainer, c.message});
          out->push_back(
              {kTrainer, rcss::ToText(rcss::OkReply{rcss::OkReply::What::kSay, false, 0})});
        } else if constexpr (std::is_same_v<T, tc::Done>) {
          *done = true;
        } else if constexpr (std::is_same_v<T, tc::Compression>) {
          out->push_back({kTrainer, "(warning compression_unsupported)"});
        } else if constexpr (std::is_same_v<T, tc::ChangePlayerType>) {
          // As rcssserver's Coach::change_player_type: no limits but these, the substitution
          // applied and told (and counted for the team after the first kick-off).
          const auto side = SideOfTeam(c.team);
          if (!side) {
            out->push_back({kTrainer, "(warning no_team_found)"});
          } else if (c.type < 0 || c.type >= params().player.player_types) {
            out->push_back({kTrainer, "(error out_of_range_player_type)"});
          } else if (c.unum < 1 || c.unum > soccer::kMaxPlayersPerSide ||
                     !world_.player(sim::PlayerIndex(*side, c.unum)).enabled) {
            out->push_back({kTrainer, "(warning no_such_player)"});
          } else {
            Substitute(sim::PlayerIndex(*side, c.unum), c.type, out);
            out->push_back(
                {kTrainer, rcss::ToText(rcss::ChangePlayerTypeReply{c.team, c.unum, c.type})});
          }
        }
      },
      command);
}

// ---- the cycle -------------------------------------------------------------------------------

void Match::FlushReferee(std::vector<Outgoing>* out) {
  for (const sim::RefereeMessage& m : world_.TakeRefereeMessages()) {
    if (log_) log_->Referee(world_, m);
    const std::string t = std::to_string(m.time);
    for (int i = 0; i < sim::kMaxPlayers; ++i) {
      if (clients_[i].connected) out->push_back({i, "(hear " + t + " referee " + m.text + ")"});
    }
    if (trainer_.connected && trainer_.ear) {
      out->push_back({kTrainer, "(hear referee " + t + " " + m.text + ")"});
    }
    for (int k = 0; k < 2; ++k) {
      if (coaches_[k].connected) {
        out->push_back({k == 0 ? kOnlineCoachLeft : kOnlineCoachRight,
                        "(hear " + t + " referee " + m.text + ")"});
      }
    }
  }
}

void Match::MonitorKickOff(std::vector<Outgoing>* out) {
  KickOff(out);
}

void Match::SetEar(sim::PlayerId id, const rcss::player::Ear& c, std::vector<Outgoing>* out) {
  namespace pc = rcss::player;
  const soccer::Side me = world_.player(id).side;
  std::optional<soccer::Side> side;  // nullopt: both
  switch (c.team) {
    case pc::TeamRef::kOur:
      side = me;
      break;
    case pc::TeamRef::kOpp:
      side = soccer::Opposite(me);
      break;
    case pc::TeamRef::kLeft:
      side = soccer::Side::kLeft;
      break;
    case pc::TeamRef::kRight:
      side = soccer::Side::kRight;
      break;
    case pc::TeamRef::kNamed:
      side = SideOfTeam(c.team_name);
      if (!side) {
        out->push_back({id, "(error no team with name " + c.team_name + ")"});
        return;
      }
      break;
    case pc::TeamRef::kNone:
      break;
  }
  const bool complete = c.mode != pc::EarMode::kPartial;
  const bool partial = c.mode != pc::EarMode::kComplete;
  Client& cl = clients_[id];
  if (side != soccer::Side::kRight) {
    if (complete) cl.ear_left_complete = c.on;
    if (partial) cl.ear_left_partial = c.on;
  }
  if (side != soccer::Side::kLeft) {
    if (complete) cl.ear_right_complete = c.on;
    if (partial) cl.ear_right_partial = c.on;
  }
}

void Match::RecoverHearing() {
  for (Client& c : clients_) c.hear_from_team = c.hear_from_opp = params().hear_max;
}

void Match::AppendSees(VisualSensor::Moment moment, std::vector<Outgoing>* out) {
  visual_.Due(moment, world_.steps(), &due_);
  for (const sim::PlayerId id : due_) {
    visual_.Build(world_, id, team_left_, team_right_, &see_);
    out->push_back({id, rcss::ToText(see_)});
  }
}

void Match::Step(std::vector<Outgoing>* out) {
  AppendSees(VisualSensor::Moment::kBeforeStep, out);
  world_.Step();
  // rcssserver's updateCapacity: every player on the field regains hear_inc, up to hear_max.
  for (int i = 0; i < sim::kMaxPlayers; ++i) {
    if (!world_.player(i).enabled) continue;
    Client& c = clients_[i];
    c.hear_from_team = std::min(c.hear_from_team + params().hear_inc, params().hear_max);
    c.hear_from_opp = std::min(c.hear_from_opp + params().hear_inc, params().hear_max);
  }
  FlushReferee(out);
  CheckAutoMode(out);
  DeliverCoachSays(out);
  if (log_) log_->AfterStep(world_, teams());
}

rcss::SenseBody Match::BuildSenseBody(sim::PlayerId id) const {
  rcss::SenseBody m;
  MakeSenseBody(world_, id, clients_[id].version, &m);
  return m;
}

rcss::Fullstate Match::BuildFullstate(sim::PlayerId receiver) const {
  rcss::Fullstate m;
  MakeFullstate(world_, receiver, clients_[receiver].version, &m);
  return m;
}

void Match::AppendHeard(sim::PlayerId listener, std::vector<Outgoing>* out) {
  if (says_.empty()) return;
  const std::string t = std::to_string(world_.time());
  const sim::Player& me = world_.player(listener);
  for (const PendingSay& s : says_) {
    if (s.from == kTrainer)
      out->push_back({listener, "(hear " + t + " coach " + QuoteSay(s.message) + ")"});
  }
  for (const PendingSay& s : says_) {
    if (s.from == listener)
      out->push_back({listener, "(hear " + t + " self " + QuoteSay(s.message) + ")"});
  }
  Client& ear = clients_[listener];
  // The others' says within reach that some ear setting takes (rcssserver caches only those).
  std::vector<const PendingSay*> heard;
  for (const PendingSay& s : says_) {
    if (s.from == kTrainer || s.from == listener) continue;
    const sim::Player& from = world_.player(s.from);
    const Vec2 d = from.pos - me.pos;
    if (d.x * d.x + d.y * d.y > params().audio_cut_dist * params().audio_cut_dist) continue;
    const bool left = from.side == soccer::Side::kLeft;
    if (left ? !ear.ear_left_complete && !ear.ear_left_partial
             : !ear.ear_right_complete && !ear.ear_right_partial) {
      continue;
    }
    heard.push_back(&s);
  }
  while (!heard.empty()) {
    // The attention target's says first (one of them at random), then any at random.
    size_t pick = heard.size();
    if (me.focus_side != soccer::Side::kNeutral) {
      std::vector<size_t> focused;
      for (size_t k = 0; k < heard.size(); ++k) {
        const sim::Player& from = world_.player(heard[k]->from);
        if (from.side == me.focus_side && from.unum == me.focus_unum) focused.push_back(k);
      }
      if (focused.size() == 1) pick = focused[0];
      if (focused.size() > 1) pick = focused[hearing_rng_.UniformInt(focused.size())];
    }
    if (pick == heard.size()) {
      pick = heard.size() == 1 ? 0 : static_cast<size_t>(hearing_rng_.UniformInt(heard.size()));
    }
    const PendingSay& s = *heard[pick];
    heard.erase(heard.begin() + static_cast<std::ptrdiff_t>(pick));
    const sim::Player& from = world_.player(s.from);
    const bool team = from.side == me.side;
    const bool left = from.side == soccer::Side::kLeft;
    int& capacity = team ? ear.hear_from_team : ear.hear_from_opp;
    if (capacity >= params().hear_decay) {
      if (!(left ? ear.ear_left_complete : ear.ear_right_complete)) continue;
      // Truncated degrees, as rcssserver writes them from protocol 8 on.
      const Vec2 d = from.pos - me.pos;
      const int dir =
          rcss::Rad2IDeg(soccer::NormalizeAngle(d.Angle() - me.body_committed - me.neck_committed));
      out->push_back({listener, "(hear " + t + " " + std::to_string(dir) +
                                    (team ? " our " + std::to_string(from.unum) : " opp") + " " +
                                    QuoteSay(s.message) + ")"});
      capacity -= params().hear_decay;
    } else if (left ? ear.ear_left_partial : ear.ear_right_partial) {
      out->push_back(
          {listener, "(hear " + t + (team ? " our " + std::to_string(from.unum) : " opp") + ")"});
    }
  }
}

}  // namespace mimic::protocol
