// Trainer (offline coach) commands (client -> server, SPEC.md section 9), both directions: our
// trainer writes them, mimic-server parses them.
//
// rcssserver reads trainer datagrams with sscanf (coach.cpp), one command per datagram, and
// distinguishes four errors, which the Rejection reports:
//  * illegal_command_form: no "(name" at all; bad or missing arguments (e.g. (eye maybe),
//    (change_mode), a quoted say, (move (ball) X Y VX VY): SPEC Q9, velocity needs a DIR first).
//  * unknown_command: a name that is not a trainer command, including "init" after connecting.
//  * illegal_object_form: move with a bad object ((ball) or (player TEAM UNUM), 1 <= UNUM <= 11),
//    with fewer than two coordinates, or with a non-number where a coordinate should be
//    (rcssserver: NaN; our number grammar has no NaN).
//  * illegal_mode: change_mode with an unknown play mode.
// Stricter than rcssserver, which ignores whatever follows what it scanned: extra arguments,
// trailing junk and a second command in the datagram are rejected (illegal_command_form); integers
// must be integer tokens ("3.5" is not 3). Numbers follow sexp.h, not scanf's %lf: "1.", hex
// floats, "nan" and "inf" are not numbers (rcssserver rejects only NaN in move, and would move the
// ball to infinity).
//
// Writing uses the shortest exact number form (numbers.h). REQUIRES finite numbers.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "common/core/geometry.h"
#include "common/core/status.h"
#include "common/rcss/enums.h"
#include "common/rcss/errors.h"
#include "common/rcss/sexp.h"

namespace mimic::rcss::trainer {

// (init) or (init (version V)). rcssserver accepts it only as the first datagram on the trainer
// port (answer: (init ok) ...); afterwards it answers unknown_command. The caller decides.
struct Init {
  std::optional<double> version;  // none: protocol 3
  bool operator==(const Init&) const = default;
};
struct Start {
  bool operator==(const Start&) const = default;
};
struct ChangeMode {
  PlayMode mode = PlayMode::kPlayOn;
  bool operator==(const ChangeMode&) const = default;
};
// (move (ball) X Y), (move (ball) X Y DIR), (move (ball) X Y DIR VX VY). DIR is ignored by the
// server; a velocity without a direction is written with DIR 0 (and so reads back as 0).
struct MoveBall {
  Vec2 pos;
  std::optional<double> direction;
  std::optional<Vec2> velocity;
  bool operator==(const MoveBall&) const = default;
};
// (move (player TEAM UNUM) X Y [DIR [VX VY]]): global frame, DIR = body angle in degrees.
// REQUIRES body_direction when velocity is set.
struct MovePlayer {
  std::string team;
  int unum = 0;
  Vec2 pos;
  std::optional<double> body_direction;
  std::optional<Vec2> velocity;
  bool operator==(const MovePlayer&) const = default;
};
struct Look {
  bool operator==(const Look&) const = default;
};
struct Eye {
  bool on = true;
  bool operator==(const Eye&) const = default;
};
struct Ear {
  bool on = true;
  bool operator==(const Ear&) const = default;
};
struct Recover {
  bool operator==(const Recover&) const = default;
};
struct CheckBall {
  bool operator==(const CheckBall&) const = default;
};
struct TeamNames {
  bool operator==(const TeamNames&) const = default;
};
// (say MSG): unquoted, [0-9A-Za-z().+-*/?<>_ ] (rcssserver's scanf set; a quote is an error).
// REQUIRES balanced parentheses when writing (the message is written as is).
struct Say {
  std::string message;
  bool operator==(const Say&) const = default;
};
struct Done {
  bool operator==(const Done&) const = default;
};
struct Compression {
  int level = 0;
  bool operator==(const Compression&) const = default;
};
// (change_player_type TEAM UNUM TYPE)
struct ChangePlayerType {
  std::string team;
  int unum = 0;
  int type = 0;
  bool operator==(const ChangePlayerType&) const = default;
};

using Command = std::variant<Init, Start, ChangeMode, MoveBall, MovePlayer, Look, Eye, Ear, Recover,
                             CheckBall, TeamNames, Say, Done, Compression, ChangePlayerType>;

}  // namespace mimic::rcss::trainer

namespace mimic::rcss {

// Parses the one command of a trainer datagram. `scratch` holds the token array between calls.
Status ParseTrainerCommand(std::string_view datagram, SexpDocument* scratch, trainer::Command* out,
                           Rejection* why = nullptr);
Result<trainer::Command> ParseTrainerCommand(std::string_view datagram, Rejection* why = nullptr);

// Appends the command text (no NUL terminator: the transport adds it).
void Write(const trainer::Command& command, std::string* out);

}  // namespace mimic::rcss
