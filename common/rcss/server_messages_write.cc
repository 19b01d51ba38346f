// Writing of server messages in rcssserver 19's exact layout (see server_messages.h).
#include "common/rcss/encode.h"
#include "common/rcss/server_messages.h"

namespace mimic::rcss {
namespace {

using internal::Out;

void ViewMode(Out& o, ViewQuality q, ViewWidth w) {
  o.Str(ToString(q));
  o.Ch(' ');
  o.Str(ToString(w));
}

// " (arm (movable M) (expires E) (target D H) (count N))"
void Arm(Out& o, const ArmState& a) {
  o.Lit(" (arm (movable ");
  o.Int(a.movable);
  o.Lit(") (expires ");
  o.Int(a.expires);
  o.Lit(") (target ");
  o.Real(a.target_distance);
  o.SpInt(a.target_direction);
  o.Lit(") (count ");
  o.Int(a.count);
  o.Lit("))");
}

void FocusPointItem(Out& o, const FocusPoint& f) {
  o.Lit(" (focus_point ");
  o.Real(f.distance);
  o.SpReal(f.direction);
  o.Ch(')');
}

void Flags(Out& o, PlayerAction action, Card card, bool with_foul) {
  switch (action) {
    case PlayerAction::kTackle:
      o.Lit(" t");
      break;
    case PlayerAction::kKick:
      o.Lit(" k");
      break;
    case PlayerAction::kFoulCharged:
      if (with_foul) o.Lit(" f");
      break;
    case PlayerAction::kNone:
      break;
  }
  if (card == Card::kRed) o.Lit(" r");
  if (card == Card::kYellow) o.Lit(" y");
}

void Counter(Out& o, const char* name, size_t len, int v) {
  o.Lit(" (");
  o.Str(std::string_view(name, len));
  o.SpInt(v);
  o.Ch(')');
}

void WriteParam(Out& o, const rcss::Param& p) {
  o.Ch('(');
  o.Str(p.name);
  o.Ch(' ');
  if (const int* i = std::get_if<int>(&p.value)) {
    o.Int(*i);
  } else if (const double* x = std::get_if<double>(&p.value)) {
    o.Real(*x);
  } else if (const bool* b = std::get_if<bool>(&p.value)) {
    o.Ch(*b ? '1' : '0');
  } else {
    o.Ch('"');
    o.Str(std::get<std::string>(p.value));
    o.Ch('"');
  }
  o.Ch(')');
}

void Message(Out& o, const std::string& text, bool quoted) {
  if (quoted) o.Ch('"');
  o.Str(text);
  if (quoted) o.Ch('"');
}

void PlayerName(Out& o, const std::string& team, int unum, bool goalie) {
  o.Lit("(p \"");
  o.Str(team);
  o.Lit("\" ");
  o.Int(unum);
  if (goalie) o.Lit(" goalie");
  o.Ch(')');
}

}  // namespace

void Write(const InitReply& m, std::string* out) {
  Out o(out);
  o.Lit("(init ");
  o.Str(ToString(m.side));
  o.SpInt(m.unum);
  o.Ch(' ');
  o.Str(ToString(m.mode));
  o.Ch(')');
}

void Write(const ReconnectReply& m, std::string* out) {
  Out o(out);
  o.Lit("(reconnect ");
  o.Str(ToString(m.side));
  o.Ch(' ');
  o.Str(ToString(m.mode));
  o.Ch(')');
}

void Write(const TrainerInitReply&, std::string* out) {
  out->append("(init ok)");
}

void Write(const ParamMessage& m, std::string* out) {
  Out o(out);
  switch (m.group) {
    case ParamGroup::kServer:
      o.Lit("(server_param ");
      break;
    case ParamGroup::kPlayer:
      o.Lit("(player_param ");
      break;
    case ParamGroup::kPlayerType:
      o.Lit("(player_type ");
      break;
  }
  for (const rcss::Param& p : m.params) WriteParam(o, p);
  o.Ch(')');
}

void Write(const SenseBody& m, std::string* out) {
  Out o(out);
  o.Lit("(sense_body ");
  o.Int(m.time);
  o.Lit(" (view_mode ");
  ViewMode(o, m.view_quality, m.view_width);
  o.Lit(") (stamina ");
  o.Real(m.stamina);
  o.SpReal(m.effort);
  o.SpReal(m.capacity);
  o.Lit(") (speed ");
  o.Real(m.speed);
  o.SpInt(m.speed_direction);
  o.Lit(") (head_angle ");
  o.Int(m.head_angle);
  o.Ch(')');
  const CommandCounts& c = m.counts;
  Counter(o, "kick", 4, c.kick);
  Counter(o, "dash", 4, c.dash);
  Counter(o, "turn", 4, c.turn);
  Counter(o, "say", 3, c.say);
  Counter(o, "turn_neck", 9, c.turn_neck);
  Counter(o, "catch", 5, c.catch_);
  Counter(o, "move", 4, c.move);
  Counter(o, "change_view", 11, c.change_view);
  if (c.change_focus) Counter(o, "change_focus", 12, *c.change_focus);
  Arm(o, m.arm);
  o.Lit(" (focus (target ");
  if (m.focus_side) {
    o.Str(ToString(*m.focus_side));
    o.SpInt(m.focus_unum);
  } else {
    o.Lit("none");
  }
  o.Lit(") (count ");
  o.Int(m.focus_count);
  o.Lit(")) (tackle (expires ");
  o.Int(m.tackle_expires);
  o.Lit(") (count ");
  o.Int(m.tackle_count);
  o.Lit(")) (collision");
  if (m.collision_ball) o.Lit(" (ball)");
  if (m.collision_player) o.Lit(" (player)");
  if (m.collision_post) o.Lit(" (post)");
  if (!m.collision_ball && !m.collision_player && !m.collision_post) o.Lit(" none");
  o.Lit(") (foul (charged ");
  o.Int(m.foul_charged);
  o.Lit(") (card ");
  o.Str(ToString(m.card));
  o.Lit("))");
  if (m.focus_point) FocusPointItem(o, *m.focus_point);
  o.Ch(')');
}

void Write(const Fullstate& m, std::string* out) {
  WriteFullstateOwn(m, out);
  WriteFullstateObjects(m, out);
}

void WriteFullstateOwn(const Fullstate& m, std::string* out) {
  Out o(out);
  o.Lit("(fullstate ");
  o.Int(m.time);
  o.Lit(" (pmode ");
  if (m.goalie_catch_ball && m.mode == PlayMode::kFreeKickL) {
    o.Lit("goalie_catch_ball_l");
  } else if (m.goalie_catch_ball && m.mode == PlayMode::kFreeKickR) {
    o.Lit("goalie_catch_ball_r");
  } else {
    o.Str(ToString(m.mode));
  }
  o.Lit(") (vmode ");
  ViewMode(o, m.view_quality, m.view_width);
  const CommandCounts& c = m.counts;
  o.Lit(") (count ");
  o.Int(c.kick);
  o.SpInt(c.dash);
  o.SpInt(c.turn);
  o.SpInt(c.catch_);
  o.SpInt(c.move);
  o.SpInt(c.turn_neck);
  o.SpInt(c.change_view);
  o.SpInt(c.say);
  if (c.change_focus) o.SpInt(*c.change_focus);
  o.Ch(')');
  Arm(o, m.arm);
  o.Lit(" (score ");
  o.Int(m.score_own);
  o.SpInt(m.score_opp);
  o.Ch(')');
}

void WriteFullstateObjects(const Fullstate& m, std::string* out) {
  Out o(out);
  o.Lit(" ((b) ");
  o.Real(m.ball_pos.x);
  o.SpReal(m.ball_pos.y);
  o.SpReal(m.ball_vel.x);
  o.SpReal(m.ball_vel.y);
  o.Ch(')');
  for (const FullstatePlayer& p : m.active_players()) {
    o.Lit(" ((p ");
    o.Str(ToString(p.side));
    o.SpInt(p.unum);
    if (p.goalie) o.Lit(" g");
    o.SpInt(p.type);
    o.Lit(") ");
    o.Real(p.pos.x);
    o.SpReal(p.pos.y);
    o.SpReal(p.vel.x);
    o.SpReal(p.vel.y);
    o.SpReal(p.body);
    o.SpReal(p.neck);
    if (p.arm) {
      o.SpReal(p.arm->distance);
      o.SpReal(p.arm->direction);
    }
    if (p.focus_point) FocusPointItem(o, *p.focus_point);
    o.Lit(" (stamina ");
    o.Real(p.stamina);
    o.SpReal(p.effort);
    o.SpReal(p.recovery);
    o.SpReal(p.capacity);
    o.Ch(')');
    Flags(o, p.action, p.card, /*with_foul=*/true);
    o.Ch(')');
  }
  o.Ch(')');
}

void Write(const Think&, std::string* out) {
  out->append("(think)");
}

void Write(const Hear& m, std::string* out) {
  Out o(out);
  o.Lit("(hear ");
  o.Int(m.time);
  using S = Hear::Sender;
  switch (m.sender) {
    case S::kTeammate:
    case S::kOpponent:
      if (m.message) {
        o.SpReal(m.direction.value_or(0.0));
        if (m.sender == S::kTeammate) {
          o.Lit(" our");
          o.SpInt(m.unum);
        } else {
          o.Lit(" opp");
        }
        o.Ch(' ');
        Message(o, *m.message, m.quoted);
      } else if (m.sender == S::kTeammate) {
        o.Lit(" our");
        o.SpInt(m.unum);
      } else {
        o.Lit(" opp");
      }
      break;
    default:
      switch (m.sender) {
        case S::kReferee:
          o.Lit(" referee ");
          break;
        case S::kCoach:
          o.Lit(" coach ");
          break;
        case S::kOnlineCoachLeft:
          o.Lit(" online_coach_left ");
          break;
        case S::kOnlineCoachRight:
          o.Lit(" online_coach_right ");
          break;
        default:
          o.Lit(" self ");
          break;
      }
      Message(o, m.message.value_or(std::string()), m.quoted);
      break;
  }
  o.Ch(')');
}

void Write(const TrainerHear& m, std::string* out) {
  Out o(out);
  if (m.sender == TrainerHear::Sender::kReferee) {
    o.Lit("(hear referee ");
    o.Int(m.time);
  } else {
    o.Lit("(hear ");
    o.Int(m.time);
    o.Ch(' ');
    PlayerName(o, m.team, m.unum, m.goalie);
  }
  o.Ch(' ');
  Message(o, m.message, m.quoted);
  o.Ch(')');
}

void Write(const OkReply& m, std::string* out) {
  using W = OkReply::What;
  switch (m.what) {
    case W::kStart:
      out->append("(ok start)");
      break;
    case W::kChangeMode:
      out->append("(ok change_mode)");
      break;
    case W::kMove:
      out->append("(ok move)");
      break;
    case W::kSay:
      out->append("(ok say)");
      break;
    case W::kRecover:
      out->append("(ok recover)\n");
      break;
    case W::kEar:
      out->append(m.on ? "(ok ear on)" : "(ok ear off)");
      break;
    case W::kEye:
      out->append(m.on ? "(ok eye on)" : "(ok eye off)");
      break;
    case W::kSynchSee:
      out->append("(ok synch_see)");
      break;
    case W::kGaussianSee:
      out->append("(ok gaussian_see)");
      break;
    case W::kCompression:
      out->append("(ok compression ");
      AppendInt(m.level, out);
      out->push_back(')');
      break;
  }
}

void Write(const ErrorMessage& m, std::string* out) {
  out->append("(error ");
  out->append(m.text);
  out->push_back(')');
}

void Write(const WarningMessage& m, std::string* out) {
  out->append("(warning ");
  out->append(m.text);
  out->push_back(')');
}

void Write(const CoachVisual& m, std::string* out) {
  Out o(out);
  if (m.look) {
    o.Lit("(ok look ");
  } else {
    o.Lit("(see_global ");
  }
  o.Int(m.time);
  o.Lit(" ((g r) 52.5 0) ((g l) -52.5 0) ((b) ");
  o.Real(m.ball_pos.x);
  o.SpReal(m.ball_pos.y);
  o.SpReal(m.ball_vel.x);
  o.SpReal(m.ball_vel.y);
  o.Ch(')');
  for (const VisualPlayer& p : m.active_players()) {
    o.Lit(" (");
    PlayerName(o, p.team, p.unum, p.goalie);
    o.SpReal(p.pos.x);
    o.SpReal(p.pos.y);
    o.SpReal(p.vel.x);
    o.SpReal(p.vel.y);
    o.SpInt(p.body);
    o.SpInt(p.neck);
    if (p.point_direction) o.SpInt(*p.point_direction);
    if (m.look) {
      if (p.action == PlayerAction::kTackle) o.Lit(" t");
    } else {
      Flags(o, p.action, p.card, /*with_foul=*/!p.point_direction);
    }
    o.Ch(')');
  }
  o.Ch(')');
}

void Write(const See& m, std::string* out) {
  Out o(out);
  o.Lit("(see ");
  o.Int(m.time);
  for (const SeenObject& s : m.objects) {
    o.Lit(" (");
    if (!s.player) {
      o.Str(s.name);
    } else if (s.team.empty()) {
      o.Lit("(p)");
    } else {
      o.Lit("(p \"");
      o.Str(s.team);
      o.Ch('"');
      if (s.unum > 0) {
        o.SpInt(s.unum);
        if (s.goalie) o.Lit(" goalie");
      }
      o.Ch(')');
    }
    if (s.has_distance) o.SpReal(s.distance);
    o.SpInt(s.direction);
    if (s.has_change) {
      o.SpReal(s.distance_change);
      o.SpReal(s.direction_change);
    }
    if (s.has_body) {
      o.SpInt(s.body_direction);
      o.SpInt(s.head_direction);
    }
    if (s.point_direction) o.SpInt(*s.point_direction);
    if (s.action == PlayerAction::kTackle) {
      o.Lit(" t");
    } else if (s.action == PlayerAction::kKick) {
      o.Lit(" k");
    }
    o.Ch(')');
  }
  o.Ch(')');
}

void Write(const CheckBallReply& m, std::string* out) {
  Out o(out);
  o.Lit("(ok check_ball ");
  o.Int(m.time);
  o.Ch(' ');
  o.Str(ToString(m.position));
  o.Ch(')');
}

void Write(const TeamNamesReply& m, std::string* out) {
  Out o(out);
  o.Lit("(ok team_names");
  if (m.left) {
    o.Lit(" (team l ");
    o.Str(*m.left);
    o.Ch(')');
  }
  if (m.right) {
    o.Lit(" (team r ");
    o.Str(*m.right);
    o.Ch(')');
  }
  o.Lit(")\n");
}

void Write(const ChangePlayerTypeReply& m, std::string* out) {
  Out o(out);
  o.Lit("(ok change_player_type ");
  o.Str(m.team);
  o.SpInt(m.unum);
  o.SpInt(m.type);
  o.Ch(')');
}

void Write(const ChangePlayerTypeNotice& m, std::string* out) {
  Out o(out);
  o.Lit("(change_player_type ");
  o.Int(m.unum);
  if (m.type) o.SpInt(*m.type);
  o.Ch(')');
}

void Write(const ScoreReply& m, std::string* out) {
  Out o(out);
  o.Lit("(score ");
  o.Int(m.time);
  o.SpInt(m.our);
  o.SpInt(m.opp);
  o.Ch(')');
}

void Write(const ClangReply& m, std::string* out) {
  Out o(out);
  o.Lit("(ok clang (ver ");
  o.Int(m.min_version);
  o.SpInt(m.max_version);
  o.Lit("))");
}

void Write(const OtherMessage& m, std::string* out) {
  out->push_back('(');
  out->append(m.name);
  out->push_back(')');
}

void Write(const ServerMessage& m, std::string* out) {
  std::visit([out](const auto& msg) { Write(msg, out); }, m);
}

}  // namespace mimic::rcss
