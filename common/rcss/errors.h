// Why the codec rejected a message: the error rcssserver 19 would answer (so mimic-server can send
// the same "(error ...)" reply), the byte where decoding stopped and a short reason.
// Parse functions return a mimic::Status (code kInvalidArgument, message
// "<reply> at byte <N>: <reason>") and, if asked, fill a Rejection with the same facts.
#pragma once

#include <cstdint>
#include <string_view>

#include "common/core/status.h"

namespace mimic::rcss {

enum class ErrorReply : uint8_t {
  kIllegalCommandForm,  // bad syntax or arguments (players: every rejected datagram)
  kUnknownCommand,      // trainer: unknown command name; player: first datagram not init/reconnect
  kIllegalObjectForm,   // trainer move: bad object, missing coordinates, NaN
  kIllegalMode,         // trainer change_mode: unknown play mode
  kIllegalTeamname,     // player init: no valid team name
  kIllegalTeamnameOrTooLongTeamname,  // player init: a valid prefix, then junk or > 15 chars
};

// The wire word, e.g. "illegal_command_form"; the reply itself is "(error <word>)".
std::string_view ToString(ErrorReply e);

struct Rejection {
  ErrorReply reply = ErrorReply::kIllegalCommandForm;
  uint32_t position = 0;         // byte offset in the datagram
  std::string_view reason = "";  // static text, e.g. "expected a number"

  Status ToStatus() const;
};

}  // namespace mimic::rcss
