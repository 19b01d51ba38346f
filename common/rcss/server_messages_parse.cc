// Parsing of server messages (see server_messages.h). Items of sense_body and of the fullstate
// header are matched by name (each exactly once; the version-dependent ones optional), objects and
// player entries by their shape, so the parser takes both protocol 14-17 and 18+ messages.
#include <algorithm>
#include <array>

#include "common/rcss/decode.h"
#include "common/rcss/numbers.h"
#include "common/rcss/server_messages.h"

namespace mimic::rcss {
namespace {

using internal::Args;
using internal::Decoder;

bool IsAtom(const Node& n) {
  return !n.is_list() && n.kind != NodeKind::kString;
}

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

bool ReadViewMode(Decoder& d, Args& a, ViewQuality* q, ViewWidth* w) {
  const uint32_t qpos = a.position();
  std::string_view s;
  if (!d.Symbol(a, &s)) return false;
  const auto quality = ParseViewQuality(s);
  if (!quality) return d.Fail(qpos, "expected high or low");
  const uint32_t wpos = a.position();
  if (!d.Symbol(a, &s)) return false;
  const auto width = ParseViewWidth(s);
  if (!width) return d.Fail(wpos, "expected narrow, normal or wide");
  *q = *quality;
  *w = *width;
  return d.End(a);
}

// (name N)
bool IntItem(Decoder& d, Args& a, std::string_view name, int* v) {
  Args in = a;
  return d.Item(a, name, &in) && d.Int(in, v) && d.End(in);
}

// (movable M) (expires E) (target DIST DIR) (count N), then the end of the list.
bool ReadArm(Decoder& d, Args& a, ArmState* arm) {
  Args t = a;
  return IntItem(d, a, "movable", &arm->movable) && IntItem(d, a, "expires", &arm->expires) &&
         d.Item(a, "target", &t) && d.Real(t, &arm->target_distance) &&
         d.Int(t, &arm->target_direction) && d.End(t) && IntItem(d, a, "count", &arm->count) &&
         d.End(a);
}

bool ReadFocusPoint(Decoder& d, Args& a, FocusPoint* f) {
  return d.Real(a, &f->distance) && d.Real(a, &f->direction) && d.End(a);
}

// Finds `name` in a table of item names; returns its index or -1. Items usually come in table
// order, so the one after `previous` is tried first.
template <size_t N>
int ItemIndex(const std::array<std::string_view, N>& names, std::string_view name, int previous) {
  const size_t next = static_cast<size_t>(previous + 1);
  if (next < N && names[next] == name) return static_cast<int>(next);
  for (size_t i = 0; i < N; ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

// ---- sense_body ----

enum SenseItem {
  kSbViewMode,
  kSbStamina,
  kSbSpeed,
  kSbHeadAngle,
  kSbKick,
  kSbDash,
  kSbTurn,
  kSbSay,
  kSbTurnNeck,
  kSbCatch,
  kSbMove,
  kSbChangeView,
  kSbChangeFocus,
  kSbArm,
  kSbFocus,
  kSbTackle,
  kSbCollision,
  kSbFoul,
  kSbFocusPoint,
  kSbNumItems,
};
constexpr std::array<std::string_view, kSbNumItems> kSenseItemNames = {
    "view_mode", "stamina",   "speed",     "head_angle", "kick",        "dash",         "turn",
    "say",       "turn_neck", "catch",     "move",       "change_view", "change_focus", "arm",
    "focus",     "tackle",    "collision", "foul",       "focus_point"};
constexpr uint32_t kSenseOptional = (1u << kSbChangeFocus) | (1u << kSbFocusPoint);
constexpr uint32_t kSenseRequired = ((1u << kSbNumItems) - 1) & ~kSenseOptional;

bool ReadSenseItem(Decoder& d, int item, Args& in, SenseBody* m) {
  CommandCounts& c = m->counts;
  switch (item) {
    case kSbViewMode:
      return ReadViewMode(d, in, &m->view_quality, &m->view_width);
    case kSbStamina:
      return d.Real(in, &m->stamina) && d.Real(in, &m->effort) && d.Real(in, &m->capacity) &&
             d.End(in);
    case kSbSpeed:
      return d.Real(in, &m->speed) && d.Int(in, &m->speed_direction) && d.End(in);
    case kSbHeadAngle:
      return d.Int(in, &m->head_angle) && d.End(in);
    case kSbKick:
      return d.Int(in, &c.kick) && d.End(in);
    case kSbDash:
      return d.Int(in, &c.dash) && d.End(in);
    case kSbTurn:
      return d.Int(in, &c.turn) && d.End(in);
    case kSbSay:
      return d.Int(in, &c.say) && d.End(in);
    case kSbTurnNeck:
      return d.Int(in, &c.turn_neck) && d.End(in);
    case kSbCatch:
      return d.Int(in, &c.catch_) && d.End(in);
    case kSbMove:
      return d.Int(in, &c.move) && d.End(in);
    case kSbChangeView:
      return d.Int(in, &c.change_view) && d.End(in);
    case kSbChangeFocus: {
      int v = 0;
      if (!d.Int(in, &v) || !d.End(in)) return false;
      c.change_focus = v;
      return true;
    }
    case kSbArm:
      return ReadArm(d, in, &m->arm);
    case kSbFocus: {
      Args t = in;
      if (!d.Item(in, "target", &t)) return false;
      if (!t.empty() && d.Is(t.peek(), "none")) {
        t.Next();
        m->focus_side.reset();
      } else {
        Side s = Side::kLeft;
        if (!ReadSide(d, t, &s) || !d.Int(t, &m->focus_unum)) return false;
        m->focus_side = s;
      }
      return d.End(t) && IntItem(d, in, "count", &m->focus_count) && d.End(in);
    }
    case kSbTackle:
      return IntItem(d, in, "expires", &m->tackle_expires) &&
             IntItem(d, in, "count", &m->tackle_count) && d.End(in);
    case kSbCollision: {
      if (!in.empty() && d.Is(in.peek(), "none")) {
        in.Next();
        return d.End(in);
      }
      if (in.empty()) return d.Fail(in.position(), "missing collision");
      while (!in.empty()) {
        const uint32_t pos = in.position();
        Args o = in;
        if (!d.List(in, &o)) return false;
        std::string_view w;
        if (!d.Symbol(o, &w) || !d.End(o)) return false;
        bool* flag = w == "ball"     ? &m->collision_ball
                     : w == "player" ? &m->collision_player
                     : w == "post"   ? &m->collision_post
                                     : nullptr;
        if (flag == nullptr) return d.Fail(pos, "expected (ball), (player) or (post)");
        if (*flag) return d.Fail(pos, "collision given twice");
        *flag = true;
      }
      return true;
    }
    case kSbFoul: {
      if (!IntItem(d, in, "charged", &m->foul_charged)) return false;
      Args t = in;
      if (!d.Item(in, "card", &t)) return false;
      const uint32_t pos = t.position();
      std::string_view w;
      if (!d.Symbol(t, &w)) return false;
      const auto card = ParseCard(w);
      if (!card) return d.Fail(pos, "expected none, yellow or red");
      m->card = *card;
      return d.End(t) && d.End(in);
    }
    case kSbFocusPoint: {
      FocusPoint f;
      if (!ReadFocusPoint(d, in, &f)) return false;
      m->focus_point = f;
      return true;
    }
    default:
      return false;
  }
}

bool DecodeSenseBody(Decoder& d, Args& a, SenseBody* m) {
  if (!d.Int(a, &m->time)) return false;
  uint32_t seen = 0;
  int item = -1;
  while (!a.empty()) {
    const uint32_t pos = a.position();
    Args in = a;
    std::string_view name;
    if (!d.List(a, &in) || !d.Symbol(in, &name)) return false;
    item = ItemIndex(kSenseItemNames, name, item);
    if (item < 0) return d.Fail(pos, "unknown sense_body item");
    if (seen & (1u << item)) return d.Fail(pos, "sense_body item given twice");
    seen |= 1u << item;
    if (!ReadSenseItem(d, item, in, m)) return false;
  }
  if ((seen & kSenseRequired) != kSenseRequired) {
    return d.Fail(a.close_position(), "missing sense_body item");
  }
  return true;
}

// ---- fullstate ----

enum FullstateItem { kFsPmode, kFsVmode, kFsCount, kFsArm, kFsScore, kFsBall, kFsNumItems };
constexpr std::array<std::string_view, 5> kFullstateItemNames = {"pmode", "vmode", "count", "arm",
                                                                 "score"};
constexpr uint32_t kFullstateRequired = (1u << kFsNumItems) - 1;

bool ReadPmode(Decoder& d, Args& a, Fullstate* m) {
  const uint32_t pos = a.position();
  std::string_view w;
  if (!d.Symbol(a, &w) || !d.End(a)) return false;
  if (w == "goalie_catch_ball_l" || w == "goalie_catch_ball_r") {
    m->mode = w.back() == 'l' ? PlayMode::kFreeKickL : PlayMode::kFreeKickR;
    m->goalie_catch_ball = true;
    return true;
  }
  const auto mode = ParsePlayMode(w);
  if (!mode) return d.Fail(pos, "unknown play mode");
  m->mode = *mode;
  m->goalie_catch_ball = false;
  return true;
}

bool ReadFullstateCounts(Decoder& d, Args& a, CommandCounts* c) {
  if (!d.Int(a, &c->kick) || !d.Int(a, &c->dash) || !d.Int(a, &c->turn) || !d.Int(a, &c->catch_) ||
      !d.Int(a, &c->move) || !d.Int(a, &c->turn_neck) || !d.Int(a, &c->change_view) ||
      !d.Int(a, &c->say)) {
    return false;
  }
  if (!a.empty()) {
    int v = 0;
    if (!d.Int(a, &v)) return false;
    c->change_focus = v;
  }
  return d.End(a);
}

// [t|k|f] [r|y] at the end of a player entry.
bool ReadPlayerFlags(Decoder& d, Args& a, PlayerAction* action, Card* card) {
  bool have_card = false;
  while (!a.empty()) {
    const uint32_t pos = a.position();
    std::string_view w;
    if (!d.Symbol(a, &w)) return false;
    if (w.size() != 1) return d.Fail(pos, "unexpected player flag");
    switch (w[0]) {
      case 't':
      case 'k':
      case 'f':
        if (*action != PlayerAction::kNone || have_card) {
          return d.Fail(pos, "unexpected player flag");
        }
        *action = w[0] == 't'   ? PlayerAction::kTackle
                  : w[0] == 'k' ? PlayerAction::kKick
                                : PlayerAction::kFoulCharged;
        break;
      case 'r':
      case 'y':
        if (have_card) return d.Fail(pos, "unexpected player flag");
        *card = w[0] == 'r' ? Card::kRed : Card::kYellow;
        have_card = true;
        break;
      default:
        return d.Fail(pos, "unexpected player flag");
    }
  }
  return true;
}

bool ReadFullstatePlayer(Decoder& d, Args& name, Args& a, FullstatePlayer* p) {
  if (!ReadSide(d, name, &p->side) || !d.Int(name, &p->unum)) return false;
  if (!name.empty() && d.Is(name.peek(), "g")) {
    name.Next();
    p->goalie = true;
  }
  if (!d.Int(name, &p->type) || !d.End(name)) return false;
  if (!ReadVec(d, a, &p->pos) || !ReadVec(d, a, &p->vel) || !d.Real(a, &p->body) ||
      !d.Real(a, &p->neck)) {
    return false;
  }
  if (!a.empty() && a.peek().is_number()) {
    PointingArm arm;
    if (!d.Real(a, &arm.distance) || !d.Real(a, &arm.direction)) return false;
    p->arm = arm;
  }
  Args in = a;
  if (!a.empty() && a.peek().is_list() && a.peek().arity > 0 &&
      d.Is(d.doc()[a.index() + 1], "focus_point")) {
    FocusPoint f;
    if (!d.Item(a, "focus_point", &in) || !ReadFocusPoint(d, in, &f)) return false;
    p->focus_point = f;
  }
  if (!d.Item(a, "stamina", &in) || !d.Real(in, &p->stamina) || !d.Real(in, &p->effort) ||
      !d.Real(in, &p->recovery) || !d.Real(in, &p->capacity) || !d.End(in)) {
    return false;
  }
  return ReadPlayerFlags(d, a, &p->action, &p->card);
}

bool DecodeFullstate(Decoder& d, Args& a, Fullstate* m) {
  if (!d.Int(a, &m->time)) return false;
  uint32_t seen = 0;
  int item = -1;
  while (!a.empty()) {
    const uint32_t pos = a.position();
    Args in = a;
    if (!d.List(a, &in)) return false;
    if (in.empty()) return d.Fail(pos, "empty item");
    if (in.peek().is_list()) {  // ((b) ...) or ((p ...) ...)
      Args name = in;
      if (!d.List(in, &name)) return false;
      std::string_view w;
      if (!d.Symbol(name, &w)) return false;
      if (w == "b") {
        if (seen & (1u << kFsBall)) return d.Fail(pos, "ball given twice");
        seen |= 1u << kFsBall;
        if (!d.End(name) || !ReadVec(d, in, &m->ball_pos) || !ReadVec(d, in, &m->ball_vel) ||
            !d.End(in)) {
          return false;
        }
      } else if (w == "p") {
        if (m->num_players == kMaxPlayersOnField) return d.Fail(pos, "too many players");
        if (!ReadFullstatePlayer(d, name, in, &m->players[m->num_players])) return false;
        ++m->num_players;
      } else {
        return d.Fail(pos, "unknown fullstate object");
      }
      continue;
    }
    std::string_view name;
    if (!d.Symbol(in, &name)) return false;
    item = ItemIndex(kFullstateItemNames, name, item);
    if (item < 0) return d.Fail(pos, "unknown fullstate item");
    if (seen & (1u << item)) return d.Fail(pos, "fullstate item given twice");
    seen |= 1u << item;
    bool ok = false;
    switch (item) {
      case kFsPmode:
        ok = ReadPmode(d, in, m);
        break;
      case kFsVmode:
        ok = ReadViewMode(d, in, &m->view_quality, &m->view_width);
        break;
      case kFsCount:
        ok = ReadFullstateCounts(d, in, &m->counts);
        break;
      case kFsArm:
        ok = ReadArm(d, in, &m->arm);
        break;
      case kFsScore:
        ok = d.Int(in, &m->score_own) && d.Int(in, &m->score_opp) && d.End(in);
        break;
      default:
        break;
    }
    if (!ok) return false;
  }
  if ((seen & kFullstateRequired) != kFullstateRequired) {
    return d.Fail(a.close_position(), "missing fullstate item");
  }
  return true;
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
