// The rcss protocol codec in one include: s-expressions, numbers, enums, player and trainer
// commands, server messages. ToText(x) returns the wire text of any of them (no NUL terminator).
#pragma once

#include <string>

#include "common/rcss/enums.h"
#include "common/rcss/errors.h"
#include "common/rcss/numbers.h"
#include "common/rcss/player_commands.h"
#include "common/rcss/server_messages.h"
#include "common/rcss/sexp.h"
#include "common/rcss/trainer_commands.h"

namespace mimic::rcss {

template <typename T>
std::string ToText(const T& message) {
  std::string s;
  Write(message, &s);
  return s;
}

}  // namespace mimic::rcss
