// Parsing of sense_body and of fullstate (server_messages.h, ParseServerMessage): items matched by
// name, each exactly once, the version-dependent ones optional, so both protocol 14-17 and 18+
// messages parse.
#include <array>

#include "common/rcss/server_messages_decode.h"

namespace mimic::rcss::internal {
namespace {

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

}  // namespace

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

namespace {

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

}  // namespace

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

}  // namespace mimic::rcss::internal
