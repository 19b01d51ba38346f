// Finding a non-finite number in text a server wrote: shared by mimic-server's finite-output test
// and the match fuzzer's checks.
#pragma once

#include <cctype>
#include <string>
#include <string_view>

namespace mimic::test {

// The first token of text that is a non-finite number as printf writes one ("inf", "-nan", ...),
// or "". Tokens end at spaces, parentheses, newlines and quotes.
inline std::string NonFiniteToken(std::string_view text) {
  std::string token;
  for (size_t i = 0; i <= text.size(); ++i) {
    const char c = i < text.size() ? text[i] : ' ';
    if (c == ' ' || c == '(' || c == ')' || c == '\n' || c == '"') {
      std::string number;
      for (char t : token) number += static_cast<char>(std::tolower(static_cast<unsigned char>(t)));
      if (!number.empty() && (number[0] == '-' || number[0] == '+')) number.erase(0, 1);
      if (number == "inf" || number == "infinity" || number == "nan") return token;
      token.clear();
    } else {
      token += c;
    }
  }
  return "";
}

}  // namespace mimic::test
