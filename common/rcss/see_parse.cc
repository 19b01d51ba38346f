// Parsing of (see T OBJECTS...) (server_messages.h, ParseSee): the layout Write(See) prints and
// rcssserver 19's v13+ visual serializer sends.
#include "common/rcss/numbers.h"
#include "common/rcss/server_messages.h"

namespace mimic::rcss {
namespace {

Status Bad(const SexpDocument& doc, const Node& n, const char* what) {
  return Status::InvalidArgument(std::string("see: ") + what + " at byte " +
                                 std::to_string(n.offset) + " ('" +
                                 std::string(doc.Text(n).substr(0, 24)) + "')");
}

bool Number(const SexpDocument& doc, const Node& n, double* out) {
  return n.is_number() && ParseRealToken(doc.Text(n), out);
}

// The name list of a player: (p), (p "TEAM"), (p "TEAM" UNUM), (p "TEAM" UNUM goalie).
Status ReadPlayerName(const SexpDocument& doc, uint32_t at, SeenObject* o) {
  const Node& list = doc[at];
  o->player = true;
  uint32_t i = at + 2;  // past the list and its "p"
  if (list.arity >= 2) {
    const Node& team = doc[i++];
    if (team.kind != NodeKind::kString) return Bad(doc, team, "expected a quoted team name");
    o->team = doc.Text(team);
  }
  if (list.arity >= 3) {
    const Node& unum = doc[i++];
    int32_t u = 0;
    if (unum.kind != NodeKind::kInteger || !ParseIntToken(doc.Text(unum), &u) || u <= 0) {
      return Bad(doc, unum, "expected a uniform number");
    }
    o->unum = u;
  }
  if (list.arity >= 4) {
    if (list.arity > 4 || !doc.Is(doc[i], "goalie")) return Bad(doc, doc[i], "expected goalie");
    o->goalie = true;
  }
  return Status::Ok();
}

}  // namespace

Status ParseSee(std::string_view datagram, SexpDocument* scratch, See* out) {
  out->objects.clear();
  const SexpError e = scratch->Parse(datagram);
  if (e != SexpError::kNone) return Status::InvalidArgument(std::string("see: ") + Describe(e));
  const SexpDocument& doc = *scratch;
  const Node& top = doc[0];
  if (doc.num_top_level() != 1 || top.arity < 2 || !doc.Is(doc[1], "see")) {
    return Status::InvalidArgument("see: not a (see T ...) message");
  }
  int32_t time = 0;
  if (doc[2].kind != NodeKind::kInteger || !ParseIntToken(doc.Text(doc[2]), &time)) {
    return Bad(doc, doc[2], "expected the time");
  }
  out->time = time;
  for (uint32_t i = doc[2].next; i < top.next; i = doc[i].next) {
    const Node& obj = doc[i];
    if (!obj.is_list() || obj.arity < 2) return Bad(doc, obj, "expected (NAME ... DIR ...)");
    const uint32_t name_at = i + 1;
    const Node& name = doc[name_at];
    if (!name.is_list() || name.arity < 1 || doc[name_at + 1].kind != NodeKind::kSymbol) {
      return Bad(doc, name, "expected an object name");
    }
    SeenObject& o = out->objects.emplace_back();
    if (doc.Is(doc[name_at + 1], "p")) {
      if (Status st = ReadPlayerName(doc, name_at, &o); !st.ok()) return st;
    } else {
      o.name = doc.Text(name);
    }
    // The numbers, then an optional t or k. High quality: DIST DIR [DCHG DIRCHG [BODY HEAD]]
    // [POINT]; low quality has no distance (and so one number less).
    double v[8];
    int n = 0;
    uint32_t j = name.next;
    for (; j < obj.next && doc[j].is_number(); j = doc[j].next) {
      if (n == 8 || !Number(doc, doc[j], &v[n])) return Bad(doc, doc[j], "too many numbers");
      ++n;
    }
    if (j < obj.next) {
      if (doc.Is(doc[j], "t")) {
        o.action = PlayerAction::kTackle;
      } else if (doc.Is(doc[j], "k")) {
        o.action = PlayerAction::kKick;
      } else {
        return Bad(doc, doc[j], "expected t or k");
      }
      if (doc[j].next != obj.next) return Bad(doc, doc[doc[j].next], "trailing item");
    }
    if (n == 0) return Bad(doc, obj, "no direction");
    if (n == 1) {
      o.direction = static_cast<int>(v[0]);
      continue;
    }
    o.has_distance = true;
    o.distance = v[0];
    o.direction = static_cast<int>(v[1]);
    if (n == 3 || n == 5 || n == 7) o.point_direction = static_cast<int>(v[n - 1]);
    if (n >= 4) {
      o.has_change = true;
      o.distance_change = v[2];
      o.direction_change = v[3];
    }
    if (n >= 6) {
      o.has_body = true;
      o.body_direction = static_cast<int>(v[4]);
      o.head_direction = static_cast<int>(v[5]);
    }
  }
  return Status::Ok();
}

}  // namespace mimic::rcss
