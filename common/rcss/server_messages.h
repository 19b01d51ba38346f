// Server messages (server -> player / trainer, SPEC.md sections 8 and 9), both directions:
// mimic-server writes them, our agents' UDP client parses them. One struct per message, one
// std::variant (ServerMessage) for all.
//
// Each struct holds the message as it is on the wire, already quantized: the writer prints what it
// is given, in rcssserver 19's layout and number format ("%.6g" doubles, see numbers.h), and the
// parser accepts exactly that layout plus what a real rcssserver 19 sends (SPEC 8.1 / 8.2 / 9 are
// verified against one). Optional fields are the protocol-version differences: e.g. a v18+
// sense_body has change_focus_count and focus_point, a v15 one has neither. The simulator fills
// the fields with rcssserver's rounding (numbers.h: Quantize, Rad2IDeg, Rad2IDegRound), e.g.
// sense_body speed = Quantize(|v|, 0.01), speed_direction = Rad2IDeg(...), head_angle truncated.
//
// Writers append the message text without the NUL terminator (the transport adds it); the
// trailing "\n" of (ok recover) and (ok team_names ...) is part of the text (SPEC Q12).
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "common/core/geometry.h"
#include "common/core/status.h"
#include "common/rcss/enums.h"
#include "common/rcss/errors.h"
#include "common/rcss/sexp.h"

namespace mimic::rcss {

inline constexpr int kMaxPlayersOnField = 22;  // 11 per side (rcssserver MAX_PLAYER)

// (init SIDE UNUM PLAYMODE): the player's init reply.
struct InitReply {
  Side side = Side::kLeft;
  int unum = 0;
  PlayMode mode = PlayMode::kBeforeKickOff;
  bool operator==(const InitReply&) const = default;
};
// (reconnect SIDE PLAYMODE)
struct ReconnectReply {
  Side side = Side::kLeft;
  PlayMode mode = PlayMode::kBeforeKickOff;
  bool operator==(const ReconnectReply&) const = default;
};
// (init ok): the trainer's init reply.
struct TrainerInitReply {
  bool operator==(const TrainerInitReply&) const = default;
};

// ---- server_param, player_param, player_type ----
// A parameter value. Written: int as is, double "%.6g", bool 0/1, string quoted. Read back: an
// integer token is an int (so bools and integral doubles read as int), a real a double, a quoted
// string a string; AsDouble / AsBool convert.
using ParamValue = std::variant<int, double, bool, std::string>;
struct Param {
  std::string name;
  ParamValue value;
  bool operator==(const Param&) const = default;
};
enum class ParamGroup : uint8_t { kServer, kPlayer, kPlayerType };
// (server_param (name value)...), (player_param ...), (player_type (id N)(...)...). Order is kept
// (rcssserver sorts server_param and player_param by name; player_type has a fixed order).
struct ParamMessage {
  ParamGroup group = ParamGroup::kServer;
  std::vector<Param> params;

  const Param* Find(std::string_view name) const;
  // The value as a double / bool, if present and numeric (a string never is).
  std::optional<double> GetDouble(std::string_view name) const;
  std::optional<bool> GetBool(std::string_view name) const;
  bool operator==(const ParamMessage&) const = default;
};
std::optional<double> AsDouble(const ParamValue& v);

// ---- sense_body (SPEC 8.1) and fullstate (SPEC 8.2) ----
// Command counters. sense_body and fullstate list them in different orders; the writer knows.
struct CommandCounts {
  int kick = 0;
  int dash = 0;
  int turn = 0;
  int say = 0;
  int turn_neck = 0;
  int catch_ = 0;
  int move = 0;
  int change_view = 0;
  std::optional<int> change_focus;  // protocol 18+
  bool operator==(const CommandCounts&) const = default;
};
// (arm (movable M) (expires E) (target DIST DIR) (count N))
struct ArmState {
  int movable = 0;
  int expires = 0;
  double target_distance = 0.0;
  int target_direction = 0;
  int count = 0;
  bool operator==(const ArmState&) const = default;
};
// (focus_point DIST DIR), protocol 18+.
struct FocusPoint {
  double distance = 0.0;
  double direction = 0.0;  // degrees
  bool operator==(const FocusPoint&) const = default;
};

struct SenseBody {
  int time = 0;
  ViewQuality view_quality = ViewQuality::kHigh;
  ViewWidth view_width = ViewWidth::kNormal;
  double stamina = 0.0;
  double effort = 0.0;
  double capacity = 0.0;
  double speed = 0.0;       // quantized to 0.01
  int speed_direction = 0;  // relative to the head, truncated degrees
  int head_angle = 0;       // neck relative to body, truncated degrees
  CommandCounts counts;
  ArmState arm;
  std::optional<Side> focus_side;  // (focus (target none|l U|r U) (count N))
  int focus_unum = 0;
  int focus_count = 0;
  int tackle_expires = 0;  // (tackle (expires N) (count N))
  int tackle_count = 0;
  bool collision_ball = false;  // (collision none | (ball) (player) (post))
  bool collision_player = false;
  bool collision_post = false;
  int foul_charged = 0;  // (foul (charged N) (card none|yellow|red))
  Card card = Card::kNone;
  std::optional<FocusPoint> focus_point;  // protocol 18+
  bool operator==(const SenseBody&) const = default;
};

// The pointing arm of a fullstate player: distance and direction (rcssserver writes the
// direction in radians here, unlike everywhere else).
struct PointingArm {
  double distance = 0.0;
  double direction = 0.0;
  bool operator==(const PointingArm&) const = default;
};

// ((p SIDE UNUM [g] TYPE) X Y VX VY BODY NECK [ARM_DIST ARM_DIR] [(focus_point D A)]
//  (stamina S EFFORT RECOVERY CAPACITY) [t|k|f] [r|y])
struct FullstatePlayer {
  Side side = Side::kLeft;
  int unum = 0;
  bool goalie = false;
  int type = 0;
  Vec2 pos;
  Vec2 vel;
  double body = 0.0;  // global, degrees
  double neck = 0.0;  // relative to the body, degrees
  std::optional<PointingArm> arm;
  std::optional<FocusPoint> focus_point;  // protocol 18+
  double stamina = 0.0;
  double effort = 0.0;
  double recovery = 0.0;
  double capacity = 0.0;
  PlayerAction action = PlayerAction::kNone;
  Card card = Card::kNone;
  bool operator==(const FullstatePlayer&) const = default;
};

struct Fullstate {
  int time = 0;
  PlayMode mode = PlayMode::kBeforeKickOff;
  // pmode is written goalie_catch_ball_l|r instead of free_kick_l|r while a goalie holds the ball.
  bool goalie_catch_ball = false;
  ViewQuality view_quality = ViewQuality::kHigh;
  ViewWidth view_width = ViewWidth::kNormal;
  CommandCounts counts;
  ArmState arm;
  int score_own = 0;  // the receiver's team first
  int score_opp = 0;
  Vec2 ball_pos;
  Vec2 ball_vel;
  std::array<FullstatePlayer, kMaxPlayersOnField> players{};  // the first num_players are used
  int num_players = 0;

  std::span<const FullstatePlayer> active_players() const {
    return {players.data(), static_cast<size_t>(num_players)};
  }
  bool operator==(const Fullstate&) const = default;
};

// (think): synch mode, the server waits for (done).
struct Think {
  bool operator==(const Think&) const = default;
};

// ---- hearing ----
// What a player hears:
//   (hear T referee MSG)                   referee (MSG a bare word such as kick_off_l, goal_l_1)
//   (hear T coach "MSG")                   the trainer's say, protocol 7+ (SPEC 8 says "referee";
//                                          rcssserver 19 names the offline coach "coach")
//   (hear T online_coach_left|right "MSG") an online coach (or a clang list instead of "MSG")
//   (hear T self "MSG")
//   (hear T DIR our UNUM "MSG") / (hear T our UNUM)   a teammate, full / short form
//   (hear T DIR opp "MSG")      / (hear T opp)        an opponent, full / short form
struct Hear {
  enum class Sender : uint8_t {
    kReferee,
    kCoach,
    kOnlineCoachLeft,
    kOnlineCoachRight,
    kSelf,
    kTeammate,
    kOpponent,
  };
  int time = 0;
  Sender sender = Sender::kReferee;
  std::optional<double> direction;     // full teammate / opponent form
  int unum = 0;                        // teammate
  std::optional<std::string> message;  // none in the short forms
  bool quoted = false;                 // the message was "..." on the wire (else raw text)
  bool operator==(const Hear&) const = default;
};
// What the trainer hears:
//   (hear referee T MSG)                     referee (name first, then time)
//   (hear T (p "TEAM" UNUM [goalie]) "MSG")   a player's say
// (A coach's say reaches the trainer as (hear T coach "MSG"), which parses as Hear.)
struct TrainerHear {
  enum class Sender : uint8_t { kReferee, kPlayer };
  int time = 0;
  Sender sender = Sender::kReferee;
  std::string team;  // kPlayer
  int unum = 0;
  bool goalie = false;
  std::string message;
  bool quoted = false;
  bool operator==(const TrainerHear&) const = default;
};

// ---- replies ----
// The short (ok ...) replies.
struct OkReply {
  enum class What : uint8_t {
    kStart,        // (ok start)
    kChangeMode,   // (ok change_mode)
    kMove,         // (ok move)
    kSay,          // (ok say)
    kRecover,      // (ok recover)\n
    kEar,          // (ok ear on|off)
    kEye,          // (ok eye on|off)
    kSynchSee,     // (ok synch_see)
    kGaussianSee,  // (ok gaussian_see)
    kCompression,  // (ok compression N)
  };
  What what = What::kStart;
  bool on = false;  // kEar, kEye
  int level = 0;    // kCompression
  bool operator==(const OkReply&) const = default;
};
// (error WORDS...), e.g. (error illegal_command_form); `text` is everything after "error ".
struct ErrorMessage {
  std::string text;
  bool operator==(const ErrorMessage&) const = default;
};
// (warning WORDS...), e.g. (warning message_not_null_terminated).
struct WarningMessage {
  std::string text;
  bool operator==(const WarningMessage&) const = default;
};

// A player in (ok look ...) / (see_global ...):
// ((p "TEAM" UNUM [goalie]) X Y VX VY BODY NECK [POINT_DIR] [t|k|f] [r|y]), BODY global and NECK
// relative, rounded integer degrees.
struct VisualPlayer {
  std::string team;
  int unum = 0;
  bool goalie = false;
  Vec2 pos;
  Vec2 vel;
  int body = 0;
  int neck = 0;
  std::optional<int> point_direction;
  PlayerAction action = PlayerAction::kNone;
  Card card = Card::kNone;
  bool operator==(const VisualPlayer&) const = default;
};
// (ok look T GOALS BALL PLAYERS...) or (see_global T GOALS BALL PLAYERS...), with
// GOALS = ((g r) 52.5 0) ((g l) -52.5 0) (constant; written, skipped when read).
// rcssserver 19 writes less in look than in see_global: look players carry only the "t" flag;
// see_global carries t|k|f and r|y, but no "f" when pointing. The writer does the same; the parser
// accepts any flags in both.
struct CoachVisual {
  bool look = false;  // true: (ok look ...), false: (see_global ...)
  int time = 0;
  Vec2 ball_pos;
  Vec2 ball_vel;
  std::array<VisualPlayer, kMaxPlayersOnField> players{};
  int num_players = 0;

  std::span<const VisualPlayer> active_players() const {
    return {players.data(), static_cast<size_t>(num_players)};
  }
  bool operator==(const CoachVisual&) const = default;
};
// ---- see (the visual sensor, protocol 7+ short names) ----
// One object of a see message, written as " (NAME [DIST] DIR [DIST_CHG DIR_CHG [BODY HEAD]]
// [POINT] [t|k])". NAME is `name` as it stands ("(f c)", "(g r)", "(l b)", "(b)", and "(F)",
// "(G)", "(B)", "(P)" for objects close behind the player) unless `player` is set: then it is
// (p "TEAM" UNUM [goalie]), (p "TEAM") when unum is 0, (p) when team is empty. Text views refer to
// storage that outlives the message (static names, the match's team names).
struct SeenObject {
  std::string_view name;
  bool player = false;
  std::string_view team;      // player: empty when the team is not told
  int unum = 0;               // player: 0 when the number is not told
  bool goalie = false;        // player: written with a number only
  bool has_distance = false;  // low view quality gives directions only
  double distance = 0.0;
  int direction = 0;
  bool has_change = false;  // distance change and direction change
  double distance_change = 0.0;
  double direction_change = 0.0;
  bool has_body = false;  // body and head directions (players with a number)
  int body_direction = 0;
  int head_direction = 0;
  std::optional<int> point_direction;         // a pointing player
  PlayerAction action = PlayerAction::kNone;  // t or k (players); the others are not written
  bool operator==(const SeenObject&) const = default;
};
// (see T OBJECTS...): what a player sees (rcssserver 19's v13+ visual serializer, which every
// protocol 15-19 client gets). ParseServerMessage reads it as OtherMessage "see"; ParseSee
// decodes it (a client that plays without fullstate asks for that).
struct See {
  int time = 0;
  std::vector<SeenObject> objects;
  bool operator==(const See&) const = default;
};
// Decodes a (see T ...) datagram into `*out`. The names and teams of its objects are views into
// `datagram`, which must outlive them. Reads high-quality sees (DIST DIR ...) and low-quality
// ones of one number (DIR); a low-quality object with a pointing arm (DIR POINT) reads as DIST
// DIR (mimic's client never asks for low quality). kInvalidArgument says where it is wrong.
Status ParseSee(std::string_view datagram, SexpDocument* scratch, See* out);

// (ok check_ball T in_field|goal_l|goal_r|out_of_field)
struct CheckBallReply {
  int time = 0;
  BallPosition position = BallPosition::kInField;
  bool operator==(const CheckBallReply&) const = default;
};
// (ok team_names [(team l NAME)] [(team r NAME)])\n  (a side without a team is left out)
struct TeamNamesReply {
  std::optional<std::string> left;
  std::optional<std::string> right;
  bool operator==(const TeamNamesReply&) const = default;
};
// (ok change_player_type TEAM UNUM TYPE): to the trainer.
struct ChangePlayerTypeReply {
  std::string team;
  int unum = 0;
  int type = 0;
  bool operator==(const ChangePlayerTypeReply&) const = default;
};
// (change_player_type UNUM TYPE) about a teammate, (change_player_type UNUM) about an opponent.
struct ChangePlayerTypeNotice {
  int unum = 0;
  std::optional<int> type;
  bool operator==(const ChangePlayerTypeNotice&) const = default;
};
// (score T OUR OPP): the reply to (score).
struct ScoreReply {
  int time = 0;
  int our = 0;
  int opp = 0;
  bool operator==(const ScoreReply&) const = default;
};
// (ok clang (ver MIN MAX))
struct ClangReply {
  int min_version = 0;
  int max_version = 0;
  bool operator==(const ClangReply&) const = default;
};
// A well-formed message this codec does not decode (e.g. see, online-coach messages): its name.
struct OtherMessage {
  std::string name;
  bool operator==(const OtherMessage&) const = default;
};

using ServerMessage =
    std::variant<InitReply, ReconnectReply, TrainerInitReply, ParamMessage, SenseBody, Fullstate,
                 Think, Hear, TrainerHear, OkReply, ErrorMessage, WarningMessage, CoachVisual,
                 CheckBallReply, TeamNamesReply, ChangePlayerTypeReply, ChangePlayerTypeNotice,
                 ScoreReply, ClangReply, OtherMessage>;

// Parses one server datagram (one message; trailing NULs and whitespace are fine). `scratch`
// holds the token array between calls; `*out` is overwritten (unspecified after a failure).
// A rejection's position and reason say what is wrong; its `reply` has no meaning here.
Status ParseServerMessage(std::string_view datagram, SexpDocument* scratch, ServerMessage* out,
                          Rejection* why = nullptr);
Result<ServerMessage> ParseServerMessage(std::string_view datagram, Rejection* why = nullptr);

// Append the message text (no NUL terminator).
void Write(const InitReply& m, std::string* out);
void Write(const ReconnectReply& m, std::string* out);
void Write(const TrainerInitReply& m, std::string* out);
void Write(const ParamMessage& m, std::string* out);
void Write(const SenseBody& m, std::string* out);
void Write(const Fullstate& m, std::string* out);
// A fullstate's text in its two parts: the receiver's own (time to score) and the ball and the
// players, which every receiver of one cycle and protocol class gets alike (a server writes
// them once a cycle). Write(Fullstate) is WriteFullstateOwn then WriteFullstateObjects.
void WriteFullstateOwn(const Fullstate& m, std::string* out);
void WriteFullstateObjects(const Fullstate& m, std::string* out);
void Write(const Think& m, std::string* out);
void Write(const Hear& m, std::string* out);
void Write(const TrainerHear& m, std::string* out);
void Write(const OkReply& m, std::string* out);
void Write(const ErrorMessage& m, std::string* out);
void Write(const WarningMessage& m, std::string* out);
void Write(const CoachVisual& m, std::string* out);
void Write(const CheckBallReply& m, std::string* out);
void Write(const TeamNamesReply& m, std::string* out);
void Write(const ChangePlayerTypeReply& m, std::string* out);
void Write(const ChangePlayerTypeNotice& m, std::string* out);
void Write(const ScoreReply& m, std::string* out);
void Write(const ClangReply& m, std::string* out);
void Write(const See& m, std::string* out);
void Write(const OtherMessage& m, std::string* out);  // "(name)"
void Write(const ServerMessage& m, std::string* out);

}  // namespace mimic::rcss
