// Parsing of server messages (see server_messages.h): the dispatch by name, hear, see_global,
// the parameter messages and the replies; sense_body and fullstate are in body_parse.cc, see in
// see_parse.cc.
#include <algorithm>
#include <array>

#include "common/rcss/server_messages_decode.h"

namespace mimic::rcss {
namespace internal {

bool ReadSide(Decoder& d, Args& a, Side* out) {
  const uint32_t pos = a.position();
  std::string_view w;
  if (!d.Symbol(a, &w)) return false;
  const auto side = ParseSide(w);
  if (!side) return d.Fail(pos, "expected l or r");
  *out = *side;
  return true;
}

bool ReadMode(Decoder& d, Args& a, PlayMode* out) {
  const uint32_t pos = a.position();
  std::string_view w;
  if (!d.Symbol(a, &w)) return false;
  const auto mode = ParsePlayMode(w);
  if (!mode) return d.Fail(pos, "unknown play mode");
  *out = *mode;
  return true;
}

bool ReadVec(Decoder& d, Args& a, Vec2* v) {
  return d.Real(a, &v->x) && d.Real(a, &v->y);
}

}  // namespace internal
namespace {

using internal::Args;
using internal::DecodeFullstate;
using internal::Decoder;
using internal::DecodeSenseBody;
using internal::ReadMode;
using internal::ReadPlayerFlags;
using internal::ReadSide;
using internal::ReadVec;

bool IsAtom(const Node& n) {
  return !n.is_list() && n.kind != NodeKind::kString;
}

// ---- hearing ----

// The message: one quoted string, or the raw text of all remaining arguments.
bool ReadMessage(Decoder& d, Args& a, std::string* text, bool* quoted) {
  if (a.empty()) return d.Fail(a.position(), "missing message");
  if (a.remaining() == 1 && a.peek().kind == NodeKind::kString) {
    *text = d.Text(a.Next());
    *quoted = true;
    return true;
  }
  // A string in raw text keeps its quotes.
  const uint32_t begin = a.peek().kind == NodeKind::kString ? a.peek().offset - 1 : a.peek().offset;
  uint32_t end = begin;
  while (!a.empty()) {
    const Node& n = a.Next();
    end = n.kind == NodeKind::kString ? n.offset + n.length + 1 : n.offset + n.length;
  }
  *text = d.doc().text().substr(begin, end - begin);
  *quoted = false;
  return true;
}

// (p "TEAM" UNUM [goalie]) in a trainer's hear, look and see_global.
bool ReadPlayerName(Decoder& d, Args& name, std::string* team, int* unum, bool* goalie) {
  if (name.empty() || name.peek().kind != NodeKind::kString) {
    return d.Fail(name.position(), "expected a quoted team name");
  }
  *team = d.Text(name.Next());
  if (!d.Int(name, unum)) return false;
  if (!name.empty()) {
    if (!d.Expect(name, "goalie")) return false;
    *goalie = true;
  }
  return d.End(name);
}

bool DecodeHear(Decoder& d, Args& a, ServerMessage* out) {
  if (!a.empty() && d.Is(a.peek(), "referee")) {  // (hear referee T MSG): the trainer form
    a.Next();
    TrainerHear& h = out->emplace<TrainerHear>();
    h.sender = TrainerHear::Sender::kReferee;
    return d.Int(a, &h.time) && ReadMessage(d, a, &h.message, &h.quoted);
  }
  int time = 0;
  if (!d.Int(a, &time)) return false;
  if (a.empty()) return d.Fail(a.position(), "missing sender");
  const Node& who = a.peek();
  if (who.is_list()) {  // (hear T (p "TEAM" UNUM) "MSG")
    TrainerHear& h = out->emplace<TrainerHear>();
    h.time = time;
    h.sender = TrainerHear::Sender::kPlayer;
    Args name = a;
    if (!d.Item(a, "p", &name) || !ReadPlayerName(d, name, &h.team, &h.unum, &h.goalie)) {
      return false;
    }
    return ReadMessage(d, a, &h.message, &h.quoted);
  }
  Hear& h = out->emplace<Hear>();
  h.time = time;
  if (who.is_number()) {  // (hear T DIR our UNUM "MSG") / (hear T DIR opp "MSG")
    double dir = 0.0;
    if (!d.Real(a, &dir)) return false;
    h.direction = dir;
    const uint32_t pos = a.position();
    std::string_view w;
    if (!d.Symbol(a, &w)) return false;
    if (w == "our") {
      h.sender = Hear::Sender::kTeammate;
      if (!d.Int(a, &h.unum)) return false;
    } else if (w == "opp") {
      h.sender = Hear::Sender::kOpponent;
    } else {
      return d.Fail(pos, "expected our or opp");
    }
    std::string text;
    if (!ReadMessage(d, a, &text, &h.quoted)) return false;
    h.message = std::move(text);
    return true;
  }
  const uint32_t pos = a.position();
  std::string_view w;
  if (!d.Symbol(a, &w)) return false;
  if (w == "our") {  // short forms
    h.sender = Hear::Sender::kTeammate;
    return d.Int(a, &h.unum) && d.End(a);
  }
  if (w == "opp") {
    h.sender = Hear::Sender::kOpponent;
    return d.End(a);
  }
  if (w == "referee") {
    h.sender = Hear::Sender::kReferee;
  } else if (w == "coach") {
    h.sender = Hear::Sender::kCoach;
  } else if (w == "online_coach_left") {
    h.sender = Hear::Sender::kOnlineCoachLeft;
  } else if (w == "online_coach_right") {
    h.sender = Hear::Sender::kOnlineCoachRight;
  } else if (w == "self") {
    h.sender = Hear::Sender::kSelf;
  } else {
    return d.Fail(pos, "unknown sender");
  }
  std::string text;
  if (!ReadMessage(d, a, &text, &h.quoted)) return false;
  h.message = std::move(text);
  return true;
}

// ---- trainer visual ----

bool DecodeCoachVisual(Decoder& d, Args& a, CoachVisual* m) {
  if (!d.Int(a, &m->time)) return false;
  bool have_ball = false;
  while (!a.empty()) {
    const uint32_t pos = a.position();
    Args in = a;
    Args name = a;
    std::string_view w;
    if (!d.List(a, &in) || !d.List(in, &name) || !d.Symbol(name, &w)) return false;
    if (w == "g") {
      std::string_view side;
      double x = 0.0, y = 0.0;
      if (!d.Symbol(name, &side) || !d.End(name) || !d.Real(in, &x) || !d.Real(in, &y) ||
          !d.End(in)) {
        return false;
      }
      if (side != "l" && side != "r") return d.Fail(pos, "unknown goal");
    } else if (w == "b") {
      if (have_ball) return d.Fail(pos, "ball given twice");
      have_ball = true;
      if (!d.End(name) || !ReadVec(d, in, &m->ball_pos) || !ReadVec(d, in, &m->ball_vel) ||
          !d.End(in)) {
        return false;
      }
    } else if (w == "p") {
      if (m->num_players == kMaxPlayersOnField) return d.Fail(pos, "too many players");
      VisualPlayer& p = m->players[m->num_players];
      if (!ReadPlayerName(d, name, &p.team, &p.unum, &p.goalie) || !ReadVec(d, in, &p.pos) ||
          !ReadVec(d, in, &p.vel) || !d.Int(in, &p.body) || !d.Int(in, &p.neck)) {
        return false;
      }
      if (!in.empty() && in.peek().is_number()) {
        int point = 0;
        if (!d.Int(in, &point)) return false;
        p.point_direction = point;
      }
      if (!ReadPlayerFlags(d, in, &p.action, &p.card)) return false;
      ++m->num_players;
    } else {
      return d.Fail(pos, "unknown object");
    }
  }
  if (!have_ball) return d.Fail(a.close_position(), "missing ball");
  return true;
}

// ---- the rest ----

bool DecodeParams(Decoder& d, Args& a, ParamMessage* m) {
  m->params.reserve(a.remaining());
  while (!a.empty()) {
    Args in = a;
    std::string_view name;
    if (!d.List(a, &in) || !d.Symbol(in, &name)) return false;
    if (in.empty()) return d.Fail(in.position(), "missing value");
    const Node& v = in.Next();
    Param& p = m->params.emplace_back();
    p.name = name;
    switch (v.kind) {
      case NodeKind::kInteger: {
        int32_t i = 0;
        if (!ParseIntToken(d.Text(v), &i)) return d.Fail(v.offset, "integer out of range");
        if (i == 0 && d.Text(v)[0] == '-') {
          p.value = -0.0;  // only a double prints as "-0"
        } else {
          p.value = static_cast<int>(i);
        }
        break;
      }
      case NodeKind::kReal: {
        double x = 0.0;
        if (!ParseRealToken(d.Text(v), &x)) return d.Fail(v.offset, "number out of range");
        p.value = x;
        break;
      }
      case NodeKind::kString:
        p.value = std::string(d.Text(v));
        break;
      default:
        return d.Fail(v.offset, "expected a number or a quoted string");
    }
    if (!d.End(in)) return false;
  }
  return true;
}

bool DecodeOk(Decoder& d, Args& a, ServerMessage* out) {
  const uint32_t pos = a.position();
  std::string_view w;
  if (!d.Symbol(a, &w)) return false;
  using What = OkReply::What;
  const auto ok = [&](What what) {
    if (!d.End(a)) return false;
    out->emplace<OkReply>().what = what;
    return true;
  };
  if (w == "look") {
    CoachVisual& m = out->emplace<CoachVisual>();
    m.look = true;
    return DecodeCoachVisual(d, a, &m);
  }
  if (w == "check_ball") {
    CheckBallReply& m = out->emplace<CheckBallReply>();
    if (!d.Int(a, &m.time)) return false;
    const uint32_t ppos = a.position();
    std::string_view s;
    if (!d.Symbol(a, &s)) return false;
    const auto where = ParseBallPosition(s);
    if (!where) return d.Fail(ppos, "unknown ball position");
    m.position = *where;
    return d.End(a);
  }
  if (w == "team_names") {
    TeamNamesReply& m = out->emplace<TeamNamesReply>();
    while (!a.empty()) {
      const uint32_t tpos = a.position();
      Args in = a;
      Side side = Side::kLeft;
      if (!d.Item(a, "team", &in) || !ReadSide(d, in, &side)) return false;
      if (in.empty() || !IsAtom(in.peek())) return d.Fail(in.position(), "expected a team name");
      std::optional<std::string>& slot = side == Side::kLeft ? m.left : m.right;
      if (slot) return d.Fail(tpos, "team given twice");
      slot = std::string(d.Text(in.Next()));
      if (!d.End(in)) return false;
    }
    return true;
  }
  if (w == "change_player_type") {
    ChangePlayerTypeReply& m = out->emplace<ChangePlayerTypeReply>();
    if (a.empty() || !IsAtom(a.peek())) return d.Fail(a.position(), "expected a team name");
    m.team = d.Text(a.Next());
    return d.Int(a, &m.unum) && d.Int(a, &m.type) && d.End(a);
  }
  if (w == "clang") {
    ClangReply& m = out->emplace<ClangReply>();
    Args in = a;
    return d.Item(a, "ver", &in) && d.Int(in, &m.min_version) && d.Int(in, &m.max_version) &&
           d.End(in) && d.End(a);
  }
  if (w == "start") return ok(What::kStart);
  if (w == "change_mode") return ok(What::kChangeMode);
  if (w == "move") return ok(What::kMove);
  if (w == "say") return ok(What::kSay);
  if (w == "recover") return ok(What::kRecover);
  if (w == "synch_see") return ok(What::kSynchSee);
  if (w == "gaussian_see") return ok(What::kGaussianSee);
  if (w == "ear" || w == "eye") {
    const uint32_t opos = a.position();
    std::string_view s;
    if (!d.Symbol(a, &s) || !d.End(a)) return false;
    if (s != "on" && s != "off") return d.Fail(opos, "expected on or off");
    OkReply& m = out->emplace<OkReply>();
    m.what = w == "ear" ? What::kEar : What::kEye;
    m.on = s == "on";
    return true;
  }
  if (w == "compression") {
    int level = 0;
    if (!d.Int(a, &level) || !d.End(a)) return false;
    OkReply& m = out->emplace<OkReply>();
    m.what = What::kCompression;
    m.level = level;
    return true;
  }
  return d.Fail(pos, "unknown ok reply");
}

bool DecodeMessage(Decoder& d, const Node& list, ServerMessage* out) {
  Args a = d.ArgsOf(list);
  if (a.empty()) return d.Fail(list.offset, "empty message");
  const Node& head = a.Next();
  if (head.kind != NodeKind::kSymbol) return d.Fail(head.offset, "expected a message name");
  const std::string_view name = d.Text(head);
  if (name == "sense_body") return DecodeSenseBody(d, a, &out->emplace<SenseBody>());
  if (name == "fullstate") return DecodeFullstate(d, a, &out->emplace<Fullstate>());
  if (name == "think") {
    out->emplace<Think>();
    return d.End(a);
  }
  if (name == "hear") return DecodeHear(d, a, out);
  if (name == "see_global") return DecodeCoachVisual(d, a, &out->emplace<CoachVisual>());
  if (name == "ok") return DecodeOk(d, a, out);
  if (name == "error" || name == "warning") {
    std::string text;
    bool quoted = false;
    if (!ReadMessage(d, a, &text, &quoted)) return false;
    if (quoted) text = "\"" + text + "\"";
    if (name == "error") {
      out->emplace<ErrorMessage>().text = std::move(text);
    } else {
      out->emplace<WarningMessage>().text = std::move(text);
    }
    return true;
  }
  if (name == "init") {
    if (a.remaining() == 1 && d.Is(a.peek(), "ok")) {
      out->emplace<TrainerInitReply>();
      return true;
    }
    InitReply& m = out->emplace<InitReply>();
    return ReadSide(d, a, &m.side) && d.Int(a, &m.unum) && ReadMode(d, a, &m.mode) && d.End(a);
  }
  if (name == "reconnect") {
    ReconnectReply& m = out->emplace<ReconnectReply>();
    return ReadSide(d, a, &m.side) && ReadMode(d, a, &m.mode) && d.End(a);
  }
  if (name == "server_param" || name == "player_param" || name == "player_type") {
    ParamMessage& m = out->emplace<ParamMessage>();
    m.group = name == "server_param"   ? ParamGroup::kServer
              : name == "player_param" ? ParamGroup::kPlayer
                                       : ParamGroup::kPlayerType;
    return DecodeParams(d, a, &m);
  }
  if (name == "change_player_type") {
    ChangePlayerTypeNotice& m = out->emplace<ChangePlayerTypeNotice>();
    if (!d.Int(a, &m.unum)) return false;
    if (!a.empty()) {
      int type = 0;
      if (!d.Int(a, &type)) return false;
      m.type = type;
    }
    return d.End(a);
  }
  if (name == "score") {
    ScoreReply& m = out->emplace<ScoreReply>();
    return d.Int(a, &m.time) && d.Int(a, &m.our) && d.Int(a, &m.opp) && d.End(a);
  }
  out->emplace<OtherMessage>().name = name;
  return true;
}

Status Reject(const Rejection& r, Rejection* why) {
  if (why != nullptr) *why = r;
  return r.ToStatus();
}

}  // namespace

const Param* ParamMessage::Find(std::string_view name) const {
  for (const Param& p : params) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

std::optional<double> AsDouble(const ParamValue& v) {
  if (const int* i = std::get_if<int>(&v)) return *i;
  if (const double* x = std::get_if<double>(&v)) return *x;
  if (const bool* b = std::get_if<bool>(&v)) return *b ? 1.0 : 0.0;
  return std::nullopt;
}

std::optional<double> ParamMessage::GetDouble(std::string_view name) const {
  const Param* p = Find(name);
  if (p == nullptr) return std::nullopt;
  return AsDouble(p->value);
}

std::optional<bool> ParamMessage::GetBool(std::string_view name) const {
  const std::optional<double> v = GetDouble(name);
  if (!v) return std::nullopt;
  return *v != 0.0;
}

Status ParseServerMessage(std::string_view datagram, SexpDocument* scratch, ServerMessage* out,
                          Rejection* why) {
  Rejection r;
  const SexpError e = scratch->Parse(datagram);
  if (e != SexpError::kNone) {
    internal::FailSexp(e, *scratch, &r);
    return Reject(r, why);
  }
  Decoder d(*scratch, &r, ErrorReply::kIllegalCommandForm);
  if (scratch->num_top_level() != 1) {
    d.Fail((*scratch)[(*scratch)[0].next].offset, "one message per datagram");
    return Reject(r, why);
  }
  if (!DecodeMessage(d, (*scratch)[0], out)) return Reject(r, why);
  return Status::Ok();
}

Result<ServerMessage> ParseServerMessage(std::string_view datagram, Rejection* why) {
  SexpDocument doc;
  ServerMessage message;
  Status s = ParseServerMessage(datagram, &doc, &message, why);
  if (!s.ok()) return s;
  return message;
}

}  // namespace mimic::rcss
