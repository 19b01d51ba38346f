#include "sim/protocol/game_log.h"

#include <cmath>
#include <cstdio>
#include <utility>

#include "common/rcss/codec.h"
#include "common/rcss/numbers.h"
#include "sim/protocol/match.h"

namespace mimic::protocol {
namespace {

using soccer::PlayMode;
using soccer::Side;

constexpr double kPosPrec = 0.0001;  // rcssserver's SerializerMonitorStdv3::PREC
constexpr double kDirPrec = 0.001;   // DPREC
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// rcssserver's player state bits (its types.h) that mimic's simulator knows.
constexpr unsigned kStand = 0x1;
constexpr unsigned kKick = 0x2;
constexpr unsigned kKickFault = 0x4;
constexpr unsigned kGoalie = 0x8;
constexpr unsigned kCatch = 0x10;
constexpr unsigned kCatchFault = 0x20;
constexpr unsigned kTackle = 0x1000;
constexpr unsigned kTackleFault = 0x2000;
constexpr unsigned kBallCollide = 0x400;
constexpr unsigned kPlayerCollide = 0x800;
constexpr unsigned kPostCollide = 0x10000;
constexpr unsigned kFoulCharged = 0x20000;
constexpr unsigned kYellowCard = 0x40000;
constexpr unsigned kRedCard = 0x80000;

// A number as rcssserver's ostream writes it ("%.6g", "-0" kept), and its Quantize.
void Num(std::string* out, double v) {
  rcss::AppendDouble(v, out);
}
using rcss::Quantize;
void Sp(std::string* out) {
  out->push_back(' ');
}

unsigned StateBits(const sim::World& world, const sim::Player& p) {
  unsigned s = kStand;
  if (p.goalie) s |= kGoalie;
  // The events of the commands before the step just taken; a tackle's while its lock holds.
  const bool fresh = p.events_step + 1 == world.steps();
  const unsigned e = fresh ? p.events : 0;
  // rcssserver keeps a tackle's state for tackle_cycles shows.
  const bool locked =
      world.steps() - p.events_step <= static_cast<uint64_t>(world.params().tackle_cycles);
  const unsigned tackle = locked ? p.events : 0;
  if (e & sim::kEventKick) s |= kKick;
  if (e & sim::kEventKickFault) s |= kKickFault;
  if (e & sim::kEventCatch) s |= kCatch;
  if (e & sim::kEventCatchFault) s |= kCatchFault;
  if (tackle & sim::kEventTackle) s |= kTackle;
  if (tackle & sim::kEventTackleFault) s |= kTackleFault;
  if (p.collided_ball) s |= kBallCollide;
  if (p.collided_player) s |= kPlayerCollide;
  if (p.collided_post) s |= kPostCollide;
  if (p.FoulCharged()) s |= kFoulCharged;
  if (p.card == soccer::Card::kYellow) s |= kYellowCard;
  if (p.card == soccer::Card::kRed) s |= kRedCard;
  return s;
}

const char* SideChar(Side side) {
  return side == Side::kLeft ? "l" : "r";
}
const std::string& NameOrNull(const std::string& name) {
  static const std::string kNull = "null";
  return name.empty() ? kNull : name;
}

// The ball and every player on the field, as DispSenderLoggerV4 / MonitorV3 write them, in
// monitor serializer `v` (4: no focus point and 11 counters; 5: both).
void ShowBody(const sim::World& world, int v, std::string* out) {
  const sim::Ball& b = world.ball();
  out->append(" ((b)");
  for (const double x : {b.pos.x, b.pos.y, b.vel.x, b.vel.y})
    Sp(out), Num(out, Quantize(x, kPosPrec));
  out->push_back(')');
  // All 22 players, as rcssserver lists them: one not on the field (never connected, or gone) has
  // state 0 and waits off the pitch at (-+3 unum, -37).
  for (sim::PlayerId id = 0; id < sim::kMaxPlayers; ++id) {
    const sim::Player& p = world.player(id);
    const Side side = id < soccer::kMaxPlayersPerSide ? Side::kLeft : Side::kRight;
    const int unum = id % soccer::kMaxPlayersPerSide + 1;
    char head[48];
    // The player's type id, then the state in hex with 0x.
    const unsigned state = p.enabled ? StateBits(world, p) : 0;
    std::snprintf(head, sizeof head, " ((%s %d) %d %s%x", SideChar(side), unum, p.type,
                  state == 0 ? "" : "0x", state);
    out->append(head);
    const double bench_x = (side == Side::kLeft ? -3.0 : 3.0) * unum;
    const Vec2 pos = p.enabled ? p.pos : Vec2{bench_x, -37.0};
    const Vec2 vel = p.enabled ? p.vel : Vec2{0.0, 0.0};
    for (const double x : {pos.x, pos.y, vel.x, vel.y}) Sp(out), Num(out, Quantize(x, kPosPrec));
    Sp(out), Num(out, Quantize(p.body_committed * kRadToDeg, kDirPrec));
    Sp(out), Num(out, Quantize(p.neck_committed * kRadToDeg, kDirPrec));
    if (p.arm_pointing) {
      Sp(out), Num(out, Quantize(p.arm_target.x, kPosPrec));
      Sp(out), Num(out, Quantize(p.arm_target.y, kPosPrec));
    }
    out->append(p.view_quality_high ? " (v h " : " (v l ");
    Num(out, Quantize(p.visible_angle * kRadToDeg, kDirPrec));
    out->push_back(')');
    if (v >= 5) {
      out->append(" (fp ");
      Num(out, Quantize(p.focus_dist, kPosPrec));
      Sp(out), Num(out, Quantize(p.focus_dir * kRadToDeg, kPosPrec));  // rcssserver's PREC both
      out->push_back(')');
    }
    out->append(" (s ");
    Num(out, p.stamina), Sp(out), Num(out, p.effort), Sp(out), Num(out, p.recovery);
    if (v >= 4) Sp(out), Num(out, p.capacity);
    out->push_back(')');
    if (p.focus_side != Side::kNeutral) {
      out->append(" (f ").append(SideChar(p.focus_side)).append(" ");
      out->append(std::to_string(p.focus_unum)).push_back(')');
    }
    const sim::CommandCounts& c = p.counts;
    out->append(" (c");
    for (const int n : {c.kick, c.dash, c.turn, c.catch_ball, c.move, c.turn_neck, c.change_view,
                        c.say, c.tackle, c.pointto, c.attentionto}) {
      out->append(" ").append(std::to_string(n));
    }
    if (v >= 5) out->append(" ").append(std::to_string(c.change_focus));
    out->append("))");
  }
}

std::string Score(const sim::World& world, const TeamNames& teams) {
  return NameOrNull(teams.left) + " " + NameOrNull(teams.right) + " " +
         std::to_string(world.score(Side::kLeft)) + " " + std::to_string(world.score(Side::kRight));
}

}  // namespace

std::string ResultName(const sim::World& world, const TeamNames& teams) {
  const auto side = [&](const std::string& name, Side s) {
    return name.empty() ? std::string("null") : name + "_" + std::to_string(world.score(s));
  };
  return side(teams.left, Side::kLeft) + "-vs-" + side(teams.right, Side::kRight);
}

GameLog::GameLog(int version, bool record_messages)
    : version_(version), record_messages_(record_messages) {}

void GameLog::Begin(const soccer::ServerParams& params, uint64_t player_seed,
                    const std::vector<soccer::PlayerType>& types) {
  game_ += "ULG" + std::to_string(version_) + "\n";
  game_ += rcss::ToText(ServerParamMessage(params, 999)) + "\n";
  game_ += rcss::ToText(PlayerParamMessage(params.player, player_seed)) + "\n";
  for (const soccer::PlayerType& t : types) {
    game_ += rcss::ToText(PlayerTypeMessage(params, t, 999)) + "\n";
  }
}

void GameLog::AfterStep(const sim::World& world, const TeamNames& teams) {
  const PlayMode mode = world.play_mode();
  if (mode == PlayMode::kBeforeKickOff) return;
  if (mode == PlayMode::kTimeOver) {
    if (wrote_time_over_) return;
    wrote_time_over_ = true;
  }
  if (!wrote_any_ || mode != last_mode_) {
    wrote_any_ = true;
    last_mode_ = mode;
    game_ += PlayModeRecord(world) + "\n";
  }
  const int sl = world.score(Side::kLeft), sr = world.score(Side::kRight);
  if (sl != last_score_left_ || sr != last_score_right_ || teams.left != last_teams_.left ||
      teams.right != last_teams_.right) {
    last_score_left_ = sl;
    last_score_right_ = sr;
    last_teams_ = teams;
    game_ += TeamRecord(world, teams) + "\n";
  }
  game_ += "(show " + std::to_string(world.time());
  ShowBody(world, version_ - 1, &game_);
  game_ += ")\n";
}

void GameLog::Referee(const sim::World& world, const sim::RefereeMessage& message) {
  const std::string msg = "(referee " + message.text + ")";
  // At the time of the announcement: a mode change inside a step is logged before the clock
  // moves, as rcssserver's referees log it.
  TextLine(message.time, message.stoppage_time, msg);
  const PlayMode mode = world.play_mode();
  if (record_messages_ && mode != PlayMode::kBeforeKickOff && mode != PlayMode::kTimeOver) {
    game_ += MessageRecord(message.time, kMsgBoard, msg) + "\n";
  }
}

void GameLog::Say(const sim::World& world, const sim::Player& player, const TeamNames& teams,
                  std::string_view message) {
  const PlayMode mode = world.play_mode();
  if (!record_messages_ || mode == PlayMode::kBeforeKickOff || mode == PlayMode::kTimeOver) return;
  // rcssserver names the speaker as players see it: (player TEAM UNUM).
  const std::string& team = player.side == Side::kLeft ? teams.left : teams.right;
  game_ += MessageRecord(world.time(), kMsgBoard,
                         "((player " + team + " " + std::to_string(player.unum) + ") " +
                             std::string(message) + ")") +
           "\n";
}

void GameLog::End(const sim::World& world, const TeamNames& teams,
                  std::optional<std::time_t> start) {
  if (start) {
    char stamp[32];
    std::tm tm{};
    localtime_r(&*start, &tm);
    std::strftime(stamp, sizeof stamp, "%Y%m%d%H%M", &tm);
    game_ += MessageRecord(world.time(), kMsgBoard,
                           "(result " + std::string(stamp) + " " + ResultName(world, teams) + ")") +
             "\n";
  }
  game_ += TeamRecord(world, teams) + "\n";
}

void GameLog::PlayerReceived(const sim::World& world, std::string_view team, int unum,
                             std::string_view datagram) {
  Received(world,
           "Recv " + std::string(team) + "_" + std::to_string(unum) + ": " + std::string(datagram));
}

void GameLog::TrainerReceived(const sim::World& world, std::string_view datagram) {
  Received(world, "Recv Coach: " + std::string(datagram));
}

void GameLog::OnlineCoachReceived(const sim::World& world, std::string_view team,
                                  std::string_view datagram) {
  Received(world, "Recv " + std::string(team) + "_Coach: " + std::string(datagram));
}

void GameLog::Received(const sim::World& world, const std::string& line) {
  TextLine(world, line);
  // With record_messages rcssserver also copies what it received to the game log's log board
  // (its copies carry stale bytes of earlier, longer datagrams: it does not terminate them;
  // mimic writes the datagram alone).
  if (record_messages_ && world.play_mode() != PlayMode::kTimeOver) {
    game_ += MessageRecord(world.time(), kLogBoard, line) + "\n";
  }
}

void GameLog::TextLine(const sim::World& world, std::string_view message) {
  TextLine(world.time(), world.stoppage_time(), message);
}

void GameLog::TextLine(int64_t time, int64_t stoppage_time, std::string_view message) {
  text_ += std::to_string(time) + "," + std::to_string(stoppage_time) + "\t";
  text_ += message;
  text_ += '\n';
}

std::string GameLog::MonitorShow(const sim::World& world, const TeamNames& teams,
                                 int monitor_version) {
  std::string out = "(show " + std::to_string(world.time()) + " (pm " +
                    std::to_string(static_cast<int>(world.play_mode()) + 1) + ") (tm " +
                    Score(world, teams) + ")";
  ShowBody(world, monitor_version, &out);
  out += ')';
  return out;
}

std::string GameLog::PlayModeRecord(const sim::World& world) {
  return "(playmode " + std::to_string(world.time()) + " " +
         std::string(soccer::PlayModeName(world.play_mode())) + ")";
}

std::string GameLog::TeamRecord(const sim::World& world, const TeamNames& teams) {
  return "(team " + std::to_string(world.time()) + " " + Score(world, teams) + ")";
}

std::string GameLog::MessageRecord(int64_t time, int board, std::string_view text) {
  std::string t(text);
  for (char& c : t) {
    if (c == '\n') c = ' ';
  }
  return "(msg " + std::to_string(time) + " " + std::to_string(board) + " \"" + t + "\")";
}

}  // namespace mimic::protocol
