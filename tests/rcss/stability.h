// Shared by the mutation test and the libFuzzer target: feed one byte string to every parser and
// check what must hold for any input. A parser either rejects cleanly (a non-ok Status with a
// reason) or accepts; whatever it accepts must write, re-parse and re-write stably:
//  * commands are written exactly, so Parse(Write(x)) == x;
//  * server messages are written with 6 digits, so Write(Parse(Write(x))) == Write(x).
// Returns an empty string when all holds, else a description of the first violation.
#pragma once

#include <string>
#include <string_view>

#include "common/rcss/codec.h"

namespace mimic::rcss::testing {

inline std::string CheckPlayerCommands(std::string_view input) {
  Rejection why;
  auto r = ParsePlayerCommands(input, &why);
  if (!r.ok()) {
    if (why.reason.empty() || r.status().ok()) return "player: rejection without a reason";
    return "";
  }
  std::string text;
  Write(*r, &text);
  auto back = ParsePlayerCommands(text);
  if (!back.ok()) return "player: written text does not parse: " + text;
  if (*back != *r) return "player: round trip changed the commands: " + text;
  return "";
}

inline std::string CheckPlayerConnect(std::string_view input) {
  auto r = ParsePlayerConnect(input);
  if (!r.ok()) return "";
  std::string text;
  Write(*r, &text);
  auto back = ParsePlayerConnect(text);
  if (!back.ok()) return "connect: written text does not parse: " + text;
  if (*back != *r) return "connect: round trip changed the init: " + text;
  return "";
}

inline std::string CheckTrainerCommand(std::string_view input) {
  Rejection why;
  auto r = ParseTrainerCommand(input, &why);
  if (!r.ok()) {
    if (why.reason.empty()) return "trainer: rejection without a reason";
    return "";
  }
  std::string text;
  Write(*r, &text);
  auto back = ParseTrainerCommand(text);
  if (!back.ok()) return "trainer: written text does not parse: " + text;
  if (*back != *r) return "trainer: round trip changed the command: " + text;
  return "";
}

inline std::string CheckServerMessage(std::string_view input) {
  Rejection why;
  auto r = ParseServerMessage(input, &why);
  if (!r.ok()) {
    if (why.reason.empty()) return "server: rejection without a reason";
    return "";
  }
  std::string first;
  Write(*r, &first);
  auto again = ParseServerMessage(first);
  if (!again.ok()) return "server: written text does not parse: " + first;
  std::string second;
  Write(*again, &second);
  if (second != first) return "server: writing is not stable:\n" + first + "\n" + second;
  return "";
}

inline std::string CheckAll(std::string_view input) {
  for (auto check :
       {CheckPlayerCommands, CheckPlayerConnect, CheckTrainerCommand, CheckServerMessage}) {
    std::string e = check(input);
    if (!e.empty()) return e;
  }
  return "";
}

}  // namespace mimic::rcss::testing
