// Player command parsing and writing; the grammar and its deviations are in player_commands.h.
#include "common/rcss/player_commands.h"

#include <array>

#include "common/rcss/decode.h"
#include "common/rcss/numbers.h"

namespace mimic::rcss {
namespace {

using internal::Args;
using internal::Decoder;
using player::TeamRef;

// The characters of a say message: [0-9A-Za-z().+-*/?<>_ ] (the flex lexer's set).
constexpr std::array<bool, 256> MakeSayChars() {
  std::array<bool, 256> t{};
  for (int c = '0'; c <= '9'; ++c) t[c] = true;
  for (int c = 'a'; c <= 'z'; ++c) t[c] = true;
  for (int c = 'A'; c <= 'Z'; ++c) t[c] = true;
  for (char c : {'(', ')', '.', '+', '-', '*', '/', '?', '<', '>', '_', ' '}) {
    t[static_cast<uint8_t>(c)] = true;
  }
  return t;
}
constexpr std::array<bool, 256> kSayChars = MakeSayChars();

bool ValidSayMessage(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!kSayChars[static_cast<uint8_t>(c)]) return false;
  }
  return true;
}

// Team-name characters of rcssserver's init scanf "%15[+-_a-zA-Z0-9]": the range '+'..'_' plus
// the lower-case letters.
bool IsTeamChar(char c) {
  return (c >= '+' && c <= '_') || (c >= 'a' && c <= 'z');
}
constexpr size_t kMaxTeamNameLength = 15;

std::optional<TeamRef> ParseTeamKeyword(std::string_view s) {
  if (s == "our") return TeamRef::kOur;
  if (s == "opp") return TeamRef::kOpp;
  if (s == "l" || s == "left") return TeamRef::kLeft;
  if (s == "r" || s == "right") return TeamRef::kRight;
  return std::nullopt;
}

std::optional<player::EarMode> ParseEarMode(std::string_view s) {
  if (s == "partial" || s == "p") return player::EarMode::kPartial;
  if (s == "complete" || s == "c") return player::EarMode::kComplete;
  return std::nullopt;
}

// Reads a real and stores it; the pattern of most commands.
bool Reals(Decoder& d, Args& a, std::initializer_list<double*> outs) {
  for (double* o : outs) {
    if (!d.Real(a, o)) return false;
  }
  return d.End(a);
}

bool DecodeDash(Decoder& d, Args& a, std::vector<player::Command>* out) {
  if (a.empty() || !a.peek().is_list()) {
    player::Dash c;
    if (!d.Real(a, &c.power)) return false;
    if (!a.empty()) {
      double dir = 0.0;
      if (!d.Real(a, &dir)) return false;
      c.direction = dir;
    }
    if (!d.End(a)) return false;
    out->emplace_back(c);
    return true;
  }
  player::BipedalDash b;
  while (!a.empty()) {
    const uint32_t pos = a.position();
    Args leg = a;
    if (!d.List(a, &leg)) return false;
    std::string_view side;
    if (!d.Symbol(leg, &side)) return false;
    const std::optional<TeamRef> t = ParseTeamKeyword(side);
    std::optional<player::LegDash>* slot = nullptr;
    if (t == TeamRef::kLeft) slot = &b.left;
    if (t == TeamRef::kRight) slot = &b.right;
    if (slot == nullptr) return d.Fail(pos, "expected a leg (l P D) or (r P D)");
    if (slot->has_value()) return d.Fail(pos, "leg given twice");
    player::LegDash ld;
    if (!d.Real(leg, &ld.power) || !d.Real(leg, &ld.direction) || !d.End(leg)) return false;
    *slot = ld;
  }
  out->emplace_back(b);
  return true;
}

bool DecodeSay(Decoder& d, Args& a, std::vector<player::Command>* out) {
  if (a.empty()) return d.Fail(a.position(), "missing message");
  player::Say say;
  if (a.remaining() == 1 && a.peek().kind == NodeKind::kString) {
    const Node& n = a.Next();
    say.message = d.Text(n);
    say.quoted = true;
    if (!ValidSayMessage(say.message)) return d.Fail(n.offset, "invalid say message");
  } else {
    // Unquoted: the raw text from the first argument to the end of the last.
    const uint32_t begin = a.position();
    uint32_t end = begin;
    while (!a.empty()) {
      const Node& n = a.Next();
      if (n.kind == NodeKind::kString) return d.Fail(n.offset, "invalid say message");
      end = n.offset + n.length;
    }
    const std::string_view raw = d.doc().text().substr(begin, end - begin);
    if (!ValidSayMessage(raw)) return d.Fail(begin, "invalid say message");
    say.message = raw;
    say.quoted = false;
  }
  out->emplace_back(std::move(say));
  return true;
}

bool DecodeEar(Decoder& d, Args& a, std::vector<player::Command>* out) {
  Args in = a;
  if (!d.List(a, &in) || !d.End(a)) return false;
  player::Ear ear;
  const uint32_t on_pos = in.position();
  std::string_view w;
  if (!d.Symbol(in, &w)) return false;
  if (w == "on") {
    ear.on = true;
  } else if (w == "off") {
    ear.on = false;
  } else {
    return d.Fail(on_pos, "expected on or off");
  }
  if (!in.empty()) {
    const uint32_t pos = in.position();
    if (!d.Symbol(in, &w)) return false;
    if (auto mode = ParseEarMode(w)) {
      ear.mode = *mode;
    } else if (auto team = ParseTeamKeyword(w)) {
      ear.team = *team;
    } else if (w == "on" || w == "off") {
      return d.Fail(pos, "expected a team");
    } else {
      ear.team = TeamRef::kNamed;
      ear.team_name = w;
    }
    if (!in.empty() && ear.mode == player::EarMode::kUnspecified) {
      const uint32_t mpos = in.position();
      if (!d.Symbol(in, &w)) return false;
      auto mode = ParseEarMode(w);
      if (!mode) return d.Fail(mpos, "expected partial or complete");
      ear.mode = *mode;
    }
  }
  if (!d.End(in)) return false;
  out->emplace_back(std::move(ear));
  return true;
}

bool DecodeAttentionTo(Decoder& d, Args& a, std::vector<player::Command>* out) {
  player::AttentionTo at;
  const uint32_t pos = a.position();
  std::string_view w;
  if (!d.Symbol(a, &w)) return false;
  if (w == "off") {
    at.on = false;
    at.team = TeamRef::kNone;
    if (!d.End(a)) return false;
    out->emplace_back(std::move(at));
    return true;
  }
  if (auto team = ParseTeamKeyword(w)) {
    at.team = *team;
  } else if (w == "on") {
    return d.Fail(pos, "expected a team");
  } else {
    at.team = TeamRef::kNamed;
    at.team_name = w;
  }
  if (!d.Int(a, &at.unum) || !d.End(a)) return false;
  out->emplace_back(std::move(at));
  return true;
}

bool DecodeCommand(Decoder& d, const Node& list, std::vector<player::Command>* out) {
  Args a = d.ArgsOf(list);
  if (a.empty()) return d.Fail(list.offset, "empty command");
  const Node& head = a.Next();
  if (head.kind != NodeKind::kSymbol) return d.Fail(head.offset, "expected a command name");
  const std::string_view name = d.Text(head);
  const auto simple = [&](auto command) {
    if (!d.End(a)) return false;
    out->emplace_back(command);
    return true;
  };
  switch (name[0]) {
    case 'd':
      if (name == "dash") return DecodeDash(d, a, out);
      if (name == "done") return simple(player::Done{});
      break;
    case 't':
      if (name == "turn") {
        player::Turn c;
        return Reals(d, a, {&c.moment}) && (out->emplace_back(c), true);
      }
      if (name == "turn_neck") {
        player::TurnNeck c;
        return Reals(d, a, {&c.moment}) && (out->emplace_back(c), true);
      }
      if (name == "tackle") {
        player::Tackle c;
        if (!d.Real(a, &c.power_or_direction)) return false;
        if (!a.empty()) {
          const uint32_t pos = a.position();
          std::string_view w;
          if (!d.Symbol(a, &w)) return false;
          if (w == "on" || w == "true") {
            c.foul = true;
          } else if (w == "off" || w == "false") {
            c.foul = false;
          } else {
            return d.Fail(pos, "expected on, off, true or false");
          }
        }
        return d.End(a) && (out->emplace_back(c), true);
      }
      break;
    case 'k':
      if (name == "kick") {
        player::Kick c;
        return Reals(d, a, {&c.power, &c.direction}) && (out->emplace_back(c), true);
      }
      break;
    case 'l':
      if (name == "long_kick") {
        player::LongKick c;
        return Reals(d, a, {&c.power, &c.direction}) && (out->emplace_back(c), true);
      }
      break;
    case 'c':
      if (name == "catch") {
        player::Catch c;
        return Reals(d, a, {&c.direction}) && (out->emplace_back(c), true);
      }
      if (name == "change_view") {
        player::ChangeView c;
        const uint32_t pos = a.position();
        std::string_view w;
        if (!d.Symbol(a, &w)) return false;
        const auto width = ParseViewWidth(w);
        if (!width) return d.Fail(pos, "expected narrow, normal or wide");
        c.width = *width;
        if (!a.empty()) {
          const uint32_t qpos = a.position();
          if (!d.Symbol(a, &w)) return false;
          const auto quality = ParseViewQuality(w);
          if (!quality) return d.Fail(qpos, "expected high or low");
          c.quality = *quality;
        }
        return d.End(a) && (out->emplace_back(c), true);
      }
      if (name == "change_focus") {
        player::ChangeFocus c;
        return Reals(d, a, {&c.distance, &c.direction}) && (out->emplace_back(c), true);
      }
      if (name == "clang") {
        player::Clang c;
        Args in = a;
        if (!d.Item(a, "ver", &in) || !d.Int(in, &c.min_version) || !d.Int(in, &c.max_version) ||
            !d.End(in) || !d.End(a)) {
          return false;
        }
        out->emplace_back(c);
        return true;
      }
      if (name == "compression") {
        player::Compression c;
        return d.Int(a, &c.level) && d.End(a) && (out->emplace_back(c), true);
      }
      break;
    case 'm':
      if (name == "move") {
        player::Move c;
        return Reals(d, a, {&c.x, &c.y}) && (out->emplace_back(c), true);
      }
      break;
    case 's':
      if (name == "say") return DecodeSay(d, a, out);
      if (name == "sense_body") return simple(player::SenseBodyRequest{});
      if (name == "score") return simple(player::Score{});
      if (name == "synch_see") return simple(player::SynchSee{});
      break;
    case 'b':
      if (name == "bye") return simple(player::Bye{});
      break;
    case 'p':
      if (name == "pointto") {
        player::PointTo c;
        if (!a.empty() && d.Is(a.peek(), "off")) {
          a.Next();
          c.on = false;
          return d.End(a) && (out->emplace_back(c), true);
        }
        return Reals(d, a, {&c.distance, &c.direction}) && (out->emplace_back(c), true);
      }
      break;
    case 'a':
      if (name == "attentionto") return DecodeAttentionTo(d, a, out);
      break;
    case 'e':
      if (name == "ear") return DecodeEar(d, a, out);
      break;
    case 'g':
      if (name == "gaussian_see") return simple(player::GaussianSee{});
      break;
    default:
      break;
  }
  return d.Fail(head.offset, "unknown command");
}

// ---- writing ----

void PutReal(double v, std::string* out) {
  out->push_back(' ');
  AppendDoubleShortest(v, out);
}

std::string_view TeamKeyword(TeamRef t) {
  switch (t) {
    case TeamRef::kOur:
      return "our";
    case TeamRef::kOpp:
      return "opp";
    case TeamRef::kLeft:
      return "l";
    case TeamRef::kRight:
      return "r";
    default:
      return "";
  }
}

struct CommandWriter {
  std::string* out;

  void operator()(const player::Dash& c) const {
    out->append("(dash");
    PutReal(c.power, out);
    if (c.direction) PutReal(*c.direction, out);
    out->push_back(')');
  }
  void operator()(const player::BipedalDash& c) const {
    out->append("(dash");
    if (c.left) {
      out->append(" (l");
      PutReal(c.left->power, out);
      PutReal(c.left->direction, out);
      out->push_back(')');
    }
    if (c.right) {
      out->append(" (r");
      PutReal(c.right->power, out);
      PutReal(c.right->direction, out);
      out->push_back(')');
    }
    out->push_back(')');
  }
  void operator()(const player::Turn& c) const { Reals1("(turn", c.moment); }
  void operator()(const player::TurnNeck& c) const { Reals1("(turn_neck", c.moment); }
  void operator()(const player::Kick& c) const { Reals2("(kick", c.power, c.direction); }
  void operator()(const player::LongKick& c) const { Reals2("(long_kick", c.power, c.direction); }
  void operator()(const player::Tackle& c) const {
    out->append("(tackle");
    PutReal(c.power_or_direction, out);
    if (c.foul) out->append(*c.foul ? " on" : " off");
    out->push_back(')');
  }
  void operator()(const player::Catch& c) const { Reals1("(catch", c.direction); }
  void operator()(const player::Move& c) const { Reals2("(move", c.x, c.y); }
  void operator()(const player::ChangeView& c) const {
    out->append("(change_view ");
    out->append(ToString(c.width));
    if (c.quality) {
      out->push_back(' ');
      out->append(ToString(*c.quality));
    }
    out->push_back(')');
  }
  void operator()(const player::Say& c) const {
    out->append(c.quoted ? "(say \"" : "(say ");
    out->append(c.message);
    out->append(c.quoted ? "\")" : ")");
  }
  void operator()(const player::SenseBodyRequest&) const { out->append("(sense_body)"); }
  void operator()(const player::Score&) const { out->append("(score)"); }
  void operator()(const player::Bye&) const { out->append("(bye)"); }
  void operator()(const player::Done&) const { out->append("(done)"); }
  void operator()(const player::PointTo& c) const {
    if (!c.on) {
      out->append("(pointto off)");
      return;
    }
    Reals2("(pointto", c.distance, c.direction);
  }
  void operator()(const player::AttentionTo& c) const {
    if (!c.on) {
      out->append("(attentionto off)");
      return;
    }
    out->append("(attentionto ");
    out->append(c.team == TeamRef::kNamed ? std::string_view(c.team_name) : TeamKeyword(c.team));
    out->push_back(' ');
    AppendInt(c.unum, out);
    out->push_back(')');
  }
  void operator()(const player::Ear& c) const {
    out->append(c.on ? "(ear (on" : "(ear (off");
    if (c.team == TeamRef::kNamed) {
      out->push_back(' ');
      out->append(c.team_name);
    } else if (c.team != TeamRef::kNone) {
      out->push_back(' ');
      out->append(TeamKeyword(c.team));
    }
    if (c.mode == player::EarMode::kPartial) out->append(" partial");
    if (c.mode == player::EarMode::kComplete) out->append(" complete");
    out->append("))");
  }
  void operator()(const player::Clang& c) const {
    out->append("(clang (ver ");
    AppendInt(c.min_version, out);
    out->push_back(' ');
    AppendInt(c.max_version, out);
    out->append("))");
  }
  void operator()(const player::Compression& c) const {
    out->append("(compression ");
    AppendInt(c.level, out);
    out->push_back(')');
  }
  void operator()(const player::SynchSee&) const { out->append("(synch_see)"); }
  void operator()(const player::GaussianSee&) const { out->append("(gaussian_see)"); }
  void operator()(const player::ChangeFocus& c) const {
    Reals2("(change_focus", c.distance, c.direction);
  }

  void Reals1(std::string_view head, double a) const {
    out->append(head);
    PutReal(a, out);
    out->push_back(')');
  }
  void Reals2(std::string_view head, double a, double b) const {
    out->append(head);
    PutReal(a, out);
    PutReal(b, out);
    out->push_back(')');
  }
};

Status Reject(const Rejection& r, Rejection* why) {
  if (why != nullptr) *why = r;
  return r.ToStatus();
}

bool StartsWithCommand(std::string_view text, std::string_view word) {
  size_t i = text.find_first_not_of(" \t\n\r\v\f");
  if (i == std::string_view::npos || text[i] != '(') return false;
  return text.substr(i + 1, word.size()) == word;
}

bool DecodeTeamName(Decoder& d, Args& a, std::string* team) {
  if (a.empty()) return d.Fail(ErrorReply::kIllegalTeamname, a.position(), "missing team name");
  const Node& n = a.Next();
  const uint32_t pos = n.offset;
  if (n.is_list() || n.kind == NodeKind::kString) {
    return d.Fail(ErrorReply::kIllegalTeamname, pos, "illegal team name");
  }
  const std::string_view name = d.Text(n);
  if (!IsTeamChar(name[0])) return d.Fail(ErrorReply::kIllegalTeamname, pos, "illegal team name");
  for (char c : name) {
    if (!IsTeamChar(c)) {
      return d.Fail(ErrorReply::kIllegalTeamnameOrTooLongTeamname, pos, "illegal team name");
    }
  }
  if (name.size() > kMaxTeamNameLength) {
    return d.Fail(ErrorReply::kIllegalTeamnameOrTooLongTeamname, pos, "team name too long");
  }
  *team = name;
  return true;
}

bool DecodeConnect(Decoder& d, player::Connect* out) {
  const SexpDocument& doc = d.doc();
  const Node& list = doc[0];
  Args a = d.ArgsOf(list);
  const bool is_init = a.remaining() >= 2 && d.Is(a.peek(), "init");
  const bool is_reconnect = a.remaining() >= 2 && d.Is(a.peek(), "reconnect");
  if (!is_init && !is_reconnect) {
    return d.Fail(ErrorReply::kUnknownCommand, list.offset, "expected init or reconnect");
  }
  if (doc.num_top_level() != 1) {
    return d.Fail(doc[list.next].offset, "one command per connect datagram");
  }
  a.Next();
  if (is_reconnect) {
    player::Reconnect r;
    if (a.peek().is_list() || a.peek().kind == NodeKind::kString) {
      return d.Fail(a.position(), "expected a team name");
    }
    r.team = d.Text(a.Next());
    if (!d.Int(a, &r.unum) || !d.End(a)) return false;
    *out = std::move(r);
    return true;
  }
  player::Init init;
  if (!DecodeTeamName(d, a, &init.team)) return false;
  while (!a.empty()) {
    Args item = a;
    if (!d.List(a, &item)) return false;
    const uint32_t pos = item.position();
    std::string_view w;
    if (!d.Symbol(item, &w)) return false;
    if (w == "version") {
      double v = 0.0;
      if (!d.Real(item, &v) || !d.End(item)) return false;
      init.version = v;
    } else if (w == "goalie") {
      if (!d.End(item)) return false;
      init.goalie = true;
    } else {
      return d.Fail(pos, "expected (version V) or (goalie)");
    }
  }
  *out = std::move(init);
  return true;
}

}  // namespace

Status ParsePlayerCommands(std::string_view datagram, SexpDocument* scratch,
                           std::vector<player::Command>* out, Rejection* why) {
  out->clear();
  Rejection r;
  const SexpError e = scratch->Parse(datagram);
  if (e != SexpError::kNone) {
    internal::FailSexp(e, *scratch, &r);
    return Reject(r, why);
  }
  Decoder d(*scratch, &r, ErrorReply::kIllegalCommandForm);
  for (uint32_t i = 0; i < scratch->size(); i = (*scratch)[i].next) {
    if (!DecodeCommand(d, (*scratch)[i], out)) {
      out->clear();
      return Reject(r, why);
    }
  }
  return Status::Ok();
}

Result<std::vector<player::Command>> ParsePlayerCommands(std::string_view datagram,
                                                         Rejection* why) {
  SexpDocument doc;
  std::vector<player::Command> commands;
  Status s = ParsePlayerCommands(datagram, &doc, &commands, why);
  if (!s.ok()) return s;
  return commands;
}

Result<player::Connect> ParsePlayerConnect(std::string_view datagram, Rejection* why) {
  SexpDocument doc;
  Rejection r;
  const SexpError e = doc.Parse(datagram);
  if (e != SexpError::kNone) {
    internal::FailSexp(e, doc, &r);
    if (!StartsWithCommand(datagram, "init ") && !StartsWithCommand(datagram, "reconnect ")) {
      r.reply = ErrorReply::kUnknownCommand;
    }
    return Reject(r, why);
  }
  Decoder d(doc, &r, ErrorReply::kIllegalCommandForm);
  player::Connect connect;
  if (!DecodeConnect(d, &connect)) return Reject(r, why);
  return connect;
}

void Write(const player::Command& command, std::string* out) {
  std::visit(CommandWriter{out}, command);
}

void Write(const std::vector<player::Command>& commands, std::string* out) {
  for (const player::Command& c : commands) Write(c, out);
}

void Write(const player::Init& init, std::string* out) {
  out->append("(init ");
  out->append(init.team);
  if (init.version) {
    out->append(" (version");
    PutReal(*init.version, out);
    out->push_back(')');
  }
  if (init.goalie) out->append(" (goalie)");
  out->push_back(')');
}

void Write(const player::Reconnect& reconnect, std::string* out) {
  out->append("(reconnect ");
  out->append(reconnect.team);
  out->push_back(' ');
  AppendInt(reconnect.unum, out);
  out->push_back(')');
}

void Write(const player::Connect& connect, std::string* out) {
  std::visit([out](const auto& c) { Write(c, out); }, connect);
}

}  // namespace mimic::rcss
