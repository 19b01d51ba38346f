// Trainer command parsing and writing; the error rules are in trainer_commands.h.
#include "common/rcss/trainer_commands.h"

#include <algorithm>
#include <array>
#include <cassert>

#include "common/rcss/decode.h"
#include "common/rcss/numbers.h"

namespace mimic::rcss {
namespace {

using internal::Args;
using internal::Decoder;

constexpr int kMaxUnum = 11;

// rcssserver's trainer say set: [-0-9a-zA-Z ().+*/?<>_].
bool ValidSayMessage(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    const bool ok = (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                    c == ' ' || c == '(' || c == ')' || c == '.' || c == '+' || c == '-' ||
                    c == '*' || c == '/' || c == '?' || c == '<' || c == '>' || c == '_';
    if (!ok) return false;
  }
  return true;
}

bool IsAtom(const Node& n) {
  return !n.is_list() && n.kind != NodeKind::kString;
}

bool OnOff(Decoder& d, Args& a, bool* on) {
  const uint32_t pos = a.position();
  std::string_view w;
  if (!d.Symbol(a, &w)) return false;
  if (w == "on") {
    *on = true;
  } else if (w == "off") {
    *on = false;
  } else {
    return d.Fail(pos, "expected on or off");
  }
  return d.End(a);
}

bool DecodeMove(Decoder& d, Args& a, trainer::Command* out) {
  constexpr ErrorReply kObj = ErrorReply::kIllegalObjectForm;
  if (a.empty() || !a.peek().is_list()) return d.Fail(kObj, a.position(), "expected an object");
  const Node& object = a.Next();
  Args o = d.ArgsOf(object);
  bool ball = false;
  std::string team;
  int unum = 0;
  if (o.remaining() == 1 && d.Is(o.peek(), "ball")) {
    ball = true;
  } else if (o.remaining() == 3 && d.Is(o.peek(), "player")) {
    o.Next();
    const Node& t = o.Next();
    const Node& u = o.Next();
    int32_t v = 0;
    if (!IsAtom(t) || u.kind != NodeKind::kInteger || !ParseIntToken(d.Text(u), &v) || v < 1 ||
        v > kMaxUnum) {
      return d.Fail(kObj, object.offset, "expected (ball) or (player TEAM UNUM)");
    }
    team = d.Text(t);
    unum = v;
  } else {
    return d.Fail(kObj, object.offset, "expected (ball) or (player TEAM UNUM)");
  }
  std::array<double, 5> v{};
  int count = 0;
  while (!a.empty()) {
    const Node& n = a.Next();
    if (!n.is_number() || !ParseRealToken(d.Text(n), &v[std::min(count, 4)])) {
      return d.Fail(kObj, n.offset, "expected a coordinate");
    }
    ++count;
  }
  if (count < 2) return d.Fail(kObj, a.close_position(), "missing coordinates");
  if (count == 4 || count > 5) return d.Fail(a.close_position(), "expected X Y [DIR [VX VY]]");
  if (ball) {
    trainer::MoveBall m;
    m.pos = {v[0], v[1]};
    if (count >= 3) m.direction = v[2];
    if (count == 5) m.velocity = Vec2{v[3], v[4]};
    *out = m;
  } else {
    trainer::MovePlayer m;
    m.team = std::move(team);
    m.unum = unum;
    m.pos = {v[0], v[1]};
    if (count >= 3) m.body_direction = v[2];
    if (count == 5) m.velocity = Vec2{v[3], v[4]};
    *out = std::move(m);
  }
  return true;
}

bool DecodeCommand(Decoder& d, const Node& list, trainer::Command* out) {
  Args a = d.ArgsOf(list);
  if (a.empty()) return d.Fail(list.offset, "empty command");
  const Node& head = a.Next();
  if (!IsAtom(head)) return d.Fail(head.offset, "expected a command name");
  const std::string_view name = d.Text(head);
  const auto simple = [&](auto command) {
    if (!d.End(a)) return false;
    *out = command;
    return true;
  };
  if (name == "move") return DecodeMove(d, a, out);
  if (name == "look") return simple(trainer::Look{});
  if (name == "done") return simple(trainer::Done{});
  if (name == "start") return simple(trainer::Start{});
  if (name == "recover") return simple(trainer::Recover{});
  if (name == "check_ball") return simple(trainer::CheckBall{});
  if (name == "team_names") return simple(trainer::TeamNames{});
  if (name == "change_mode") {
    if (a.empty() || !IsAtom(a.peek())) return d.Fail(a.position(), "expected a play mode");
    const Node& m = a.Next();
    const auto mode = ParsePlayMode(d.Text(m));
    if (!d.End(a)) return false;
    if (!mode) return d.Fail(ErrorReply::kIllegalMode, m.offset, "unknown play mode");
    *out = trainer::ChangeMode{*mode};
    return true;
  }
  if (name == "eye") {
    trainer::Eye c;
    return OnOff(d, a, &c.on) && (*out = c, true);
  }
  if (name == "ear") {
    trainer::Ear c;
    return OnOff(d, a, &c.on) && (*out = c, true);
  }
  if (name == "say") {
    if (a.empty()) return d.Fail(a.position(), "missing message");
    const uint32_t begin = a.position();
    uint32_t end = begin;
    while (!a.empty()) {
      const Node& n = a.Next();
      if (n.kind == NodeKind::kString) return d.Fail(n.offset, "invalid say message");
      end = n.offset + n.length;
    }
    const std::string_view raw = d.doc().text().substr(begin, end - begin);
    if (!ValidSayMessage(raw)) return d.Fail(begin, "invalid say message");
    *out = trainer::Say{std::string(raw)};
    return true;
  }
  if (name == "compression") {
    trainer::Compression c;
    return d.Int(a, &c.level) && d.End(a) && (*out = c, true);
  }
  if (name == "change_player_type") {
    trainer::ChangePlayerType c;
    if (a.empty() || !IsAtom(a.peek())) return d.Fail(a.position(), "expected a team name");
    c.team = d.Text(a.Next());
    if (!d.Int(a, &c.unum) || !d.Int(a, &c.type) || !d.End(a)) return false;
    *out = std::move(c);
    return true;
  }
  if (name == "init") {
    trainer::Init c;
    if (!a.empty()) {
      Args item = a;
      double v = 0.0;
      if (!d.Item(a, "version", &item)) return false;
      const uint32_t pos = item.position();
      if (!d.Real(item, &v) || !d.End(item) || !d.End(a)) return false;
      if (v < 1.0) return d.Fail(pos, "version below 1");
      c.version = v;
    }
    *out = c;
    return true;
  }
  return d.Fail(ErrorReply::kUnknownCommand, head.offset, "unknown command");
}

void PutReal(double v, std::string* out) {
  out->push_back(' ');
  AppendDoubleShortest(v, out);
}

struct CommandWriter {
  std::string* out;

  void operator()(const trainer::Init& c) const {
    if (!c.version) {
      out->append("(init)");
      return;
    }
    out->append("(init (version");
    PutReal(*c.version, out);
    out->append("))");
  }
  void operator()(const trainer::Start&) const { out->append("(start)"); }
  void operator()(const trainer::ChangeMode& c) const {
    out->append("(change_mode ");
    out->append(ToString(c.mode));
    out->push_back(')');
  }
  void operator()(const trainer::MoveBall& c) const {
    out->append("(move (ball)");
    PutReal(c.pos.x, out);
    PutReal(c.pos.y, out);
    if (c.direction || c.velocity) PutReal(c.direction.value_or(0.0), out);
    if (c.velocity) {
      PutReal(c.velocity->x, out);
      PutReal(c.velocity->y, out);
    }
    out->push_back(')');
  }
  void operator()(const trainer::MovePlayer& c) const {
    assert(c.body_direction || !c.velocity);
    out->append("(move (player ");
    out->append(c.team);
    out->push_back(' ');
    AppendInt(c.unum, out);
    out->push_back(')');
    PutReal(c.pos.x, out);
    PutReal(c.pos.y, out);
    if (c.body_direction || c.velocity) PutReal(c.body_direction.value_or(0.0), out);
    if (c.velocity) {
      PutReal(c.velocity->x, out);
      PutReal(c.velocity->y, out);
    }
    out->push_back(')');
  }
  void operator()(const trainer::Look&) const { out->append("(look)"); }
  void operator()(const trainer::Eye& c) const { out->append(c.on ? "(eye on)" : "(eye off)"); }
  void operator()(const trainer::Ear& c) const { out->append(c.on ? "(ear on)" : "(ear off)"); }
  void operator()(const trainer::Recover&) const { out->append("(recover)"); }
  void operator()(const trainer::CheckBall&) const { out->append("(check_ball)"); }
  void operator()(const trainer::TeamNames&) const { out->append("(team_names)"); }
  void operator()(const trainer::Say& c) const {
    out->append("(say ");
    out->append(c.message);
    out->push_back(')');
  }
  void operator()(const trainer::Done&) const { out->append("(done)"); }
  void operator()(const trainer::Compression& c) const {
    out->append("(compression ");
    AppendInt(c.level, out);
    out->push_back(')');
  }
  void operator()(const trainer::ChangePlayerType& c) const {
    out->append("(change_player_type ");
    out->append(c.team);
    out->push_back(' ');
    AppendInt(c.unum, out);
    out->push_back(' ');
    AppendInt(c.type, out);
    out->push_back(')');
  }
};

Status Reject(const Rejection& r, Rejection* why) {
  if (why != nullptr) *why = r;
  return r.ToStatus();
}

}  // namespace

Status ParseTrainerCommand(std::string_view datagram, SexpDocument* scratch, trainer::Command* out,
                           Rejection* why) {
  Rejection r;
  const SexpError e = scratch->Parse(datagram);
  if (e != SexpError::kNone) {
    internal::FailSexp(e, *scratch, &r);
    return Reject(r, why);
  }
  Decoder d(*scratch, &r, ErrorReply::kIllegalCommandForm);
  if (scratch->num_top_level() != 1) {
    d.Fail((*scratch)[(*scratch)[0].next].offset, "one trainer command per datagram");
    return Reject(r, why);
  }
  if (!DecodeCommand(d, (*scratch)[0], out)) return Reject(r, why);
  return Status::Ok();
}

Result<trainer::Command> ParseTrainerCommand(std::string_view datagram, Rejection* why) {
  SexpDocument doc;
  trainer::Command command;
  Status s = ParseTrainerCommand(datagram, &doc, &command, why);
  if (!s.ok()) return s;
  return command;
}

void Write(const trainer::Command& command, std::string* out) {
  std::visit(CommandWriter{out}, command);
}

}  // namespace mimic::rcss
