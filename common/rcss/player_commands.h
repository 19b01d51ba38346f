// Player commands (client -> server, SPEC.md section 8 "Command grammar"), both directions: our
// agents write them, mimic-server parses them. One struct per command, one std::variant for all.
//
// Grammar: rcssserver 19's bison player-command grammar (player_command_parser.ypp), which is what
// a connected player's datagrams go through. Several commands may share a datagram, e.g.
// "(dash 100)(done)"; a datagram is accepted whole or rejected whole, and rcssserver answers every
// rejection there with "(error illegal_command_form)". Where we differ from rcssserver:
//  * rcssserver runs the commands before a syntax error and then answers the error; we reject the
//    whole datagram (the caller runs nothing).
//  * An unquoted say is the raw text of its arguments, "(say hello world)" -> "hello world". The
//    flex rule behind it is greedy, so rcssserver reads "(say hi)(done)" as one say of
//    "hi)(done"; we read a say and a done.
//  * Number tokens follow sexp.h; integers must fit in int32 (rcssserver wraps them via atoi).
//  * Keywords may be used as names: rcssserver's lexer makes "on", "l", "dash", ... keywords
//    everywhere, so e.g. a team named "l" cannot be addressed in attentionto / ear there.
// The first datagram of a new player (init / reconnect) goes through the server's sscanf-based
// parser instead, with its own errors; see ParsePlayerConnect.
//
// Writing uses the shortest exact number form (numbers.h), so Parse(Write(c)) == c. REQUIRES the
// numbers to be finite.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "common/core/status.h"
#include "common/rcss/enums.h"
#include "common/rcss/errors.h"
#include "common/rcss/sexp.h"

namespace mimic::rcss::player {

// ---- first datagram, to the server's main port ----
// (init TEAM [(version V)] [(goalie)]); no version means protocol 3.
struct Init {
  std::string team;  // 1..15 chars of [+-_a-zA-Z0-9] (see ParsePlayerConnect for the exact set)
  std::optional<double> version;
  bool goalie = false;
  bool operator==(const Init&) const = default;
};
// (reconnect TEAM UNUM)
struct Reconnect {
  std::string team;
  int unum = 0;
  bool operator==(const Reconnect&) const = default;
};
using Connect = std::variant<Init, Reconnect>;

// ---- commands on the player's dedicated port ----
// (dash P) or (dash P D): the classic dash.
struct Dash {
  double power = 0.0;
  std::optional<double> direction;
  bool operator==(const Dash&) const = default;
};
struct LegDash {
  double power = 0.0;
  double direction = 0.0;
  bool operator==(const LegDash&) const = default;
};
// (dash (l P D) (r P D)): the v19 bipedal dash; one leg may be missing, either may come first.
// At least one leg is present. Written left first.
struct BipedalDash {
  std::optional<LegDash> left;
  std::optional<LegDash> right;
  bool operator==(const BipedalDash&) const = default;
};
struct Turn {
  double moment = 0.0;
  bool operator==(const Turn&) const = default;
};
struct TurnNeck {
  double moment = 0.0;
  bool operator==(const TurnNeck&) const = default;
};
// (kick P D): both arguments are required.
struct Kick {
  double power = 0.0;
  double direction = 0.0;
  bool operator==(const Kick&) const = default;
};
// (long_kick P D): in the grammar, disabled in rcssserver 19.
struct LongKick {
  double power = 0.0;
  double direction = 0.0;
  bool operator==(const LongKick&) const = default;
};
// (tackle PorD) or (tackle PorD on|off|true|false); written with on/off.
struct Tackle {
  double power_or_direction = 0.0;
  std::optional<bool> foul;
  bool operator==(const Tackle&) const = default;
};
struct Catch {
  double direction = 0.0;
  bool operator==(const Catch&) const = default;
};
struct Move {
  double x = 0.0;
  double y = 0.0;
  bool operator==(const Move&) const = default;
};
// (change_view W) or (change_view W Q).
struct ChangeView {
  ViewWidth width = ViewWidth::kNormal;
  std::optional<ViewQuality> quality;
  bool operator==(const ChangeView&) const = default;
};
// (say "msg") or (say msg). The message uses [0-9A-Za-z().+-*/?<>_ ] and is not empty (the flex
// lexer's character set); length against say_msg_size is the server's business. REQUIRES, when
// writing an unquoted message, balanced parentheses (it is written as is).
struct Say {
  std::string message;
  bool quoted = true;
  bool operator==(const Say&) const = default;
};
// (sense_body): asks for a sense_body now (the message itself is rcss::SenseBody).
struct SenseBodyRequest {
  bool operator==(const SenseBodyRequest&) const = default;
};
struct Score {
  bool operator==(const Score&) const = default;
};
struct Bye {
  bool operator==(const Bye&) const = default;
};
struct Done {
  bool operator==(const Done&) const = default;
};
// (pointto D H) or, with on = false, (pointto off).
struct PointTo {
  bool on = true;
  double distance = 0.0;
  double direction = 0.0;
  bool operator==(const PointTo&) const = default;
};
// How attentionto / ear name a team: our, opp, l (or "left"), r (or "right"), a team name, or none.
enum class TeamRef : uint8_t { kNone, kOur, kOpp, kLeft, kRight, kNamed };
// (attentionto our|opp|l|r|TEAM UNUM) or, with on = false, (attentionto off).
struct AttentionTo {
  bool on = true;
  TeamRef team = TeamRef::kOur;  // never kNone when on
  std::string team_name;         // for kNamed
  int unum = 0;
  bool operator==(const AttentionTo&) const = default;
};
enum class EarMode : uint8_t { kUnspecified, kPartial, kComplete };
// (ear (on|off [our|opp|l|r|TEAM] [partial|complete])); "p" / "c" also mean partial / complete.
struct Ear {
  bool on = true;
  TeamRef team = TeamRef::kNone;
  std::string team_name;  // for kNamed
  EarMode mode = EarMode::kUnspecified;
  bool operator==(const Ear&) const = default;
};
// (clang (ver MIN MAX))
struct Clang {
  int min_version = 0;
  int max_version = 0;
  bool operator==(const Clang&) const = default;
};
// (compression N): an integer.
struct Compression {
  int level = 0;
  bool operator==(const Compression&) const = default;
};
struct SynchSee {
  bool operator==(const SynchSee&) const = default;
};
struct GaussianSee {
  bool operator==(const GaussianSee&) const = default;
};
// (change_focus DIST DIR): the v18 focus point.
struct ChangeFocus {
  double distance = 0.0;
  double direction = 0.0;
  bool operator==(const ChangeFocus&) const = default;
};

using Command =
    std::variant<Dash, BipedalDash, Turn, TurnNeck, Kick, LongKick, Tackle, Catch, Move, ChangeView,
                 Say, SenseBodyRequest, Score, Bye, Done, PointTo, AttentionTo, Ear, Clang,
                 Compression, SynchSee, GaussianSee, ChangeFocus>;

}  // namespace mimic::rcss::player

namespace mimic::rcss {

// Parses every command of a datagram from a connected player. On failure `*out` is empty and the
// Status (and `*why`, if given) says where and why; rcssserver's reply is always
// "(error illegal_command_form)" here. `scratch` holds the token array between calls.
Status ParsePlayerCommands(std::string_view datagram, SexpDocument* scratch,
                           std::vector<player::Command>* out, Rejection* why = nullptr);
// Convenience form; allocates its own scratch.
Result<std::vector<player::Command>> ParsePlayerCommands(std::string_view datagram,
                                                         Rejection* why = nullptr);

// Parses the first datagram of a new player: (init ...) or (reconnect ...), one of them only.
// Errors as rcssserver's Stadium answers them: anything else -> unknown_command (also "(init)"
// with no team, which rcssserver does not recognize as an init); a team name that does not start
// with a valid character -> illegal_teamname; a valid start followed by other characters or more
// than 15 of them -> illegal_teamname_or_too_long_teamname; a bad (version V) or any other item ->
// illegal_command_form. The team characters are [+-_a-zA-Z0-9] read as rcssserver's scanf does:
// "+-_" is a range, so 0x2b..0x5f, i.e. also . / : ; < = > ? @ [ \ ] ^. Stricter than rcssserver:
// junk between items (which rcssserver skips) is rejected, the version must be a finite number.
Result<player::Connect> ParsePlayerConnect(std::string_view datagram, Rejection* why = nullptr);

// Appends the command text (no NUL terminator: the transport adds it).
void Write(const player::Command& command, std::string* out);
// Appends all commands back to back, e.g. "(dash 100)(done)".
void Write(const std::vector<player::Command>& commands, std::string* out);
void Write(const player::Init& init, std::string* out);
void Write(const player::Reconnect& reconnect, std::string* out);
void Write(const player::Connect& connect, std::string* out);

}  // namespace mimic::rcss
