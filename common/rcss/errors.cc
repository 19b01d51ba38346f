// Rejection -> Status, and the rcssserver error words; see errors.h.
#include "common/rcss/errors.h"

#include <string>

namespace mimic::rcss {

std::string_view ToString(ErrorReply e) {
  switch (e) {
    case ErrorReply::kIllegalCommandForm:
      return "illegal_command_form";
    case ErrorReply::kUnknownCommand:
      return "unknown_command";
    case ErrorReply::kIllegalObjectForm:
      return "illegal_object_form";
    case ErrorReply::kIllegalMode:
      return "illegal_mode";
    case ErrorReply::kIllegalTeamname:
      return "illegal_teamname";
    case ErrorReply::kIllegalTeamnameOrTooLongTeamname:
      return "illegal_teamname_or_too_long_teamname";
  }
  return "illegal_command_form";
}

Status Rejection::ToStatus() const {
  std::string m(ToString(reply));
  m += " at byte ";
  m += std::to_string(position);
  m += ": ";
  m += reason;
  return Status::InvalidArgument(std::move(m));
}

}  // namespace mimic::rcss
