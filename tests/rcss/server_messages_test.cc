// Server messages: the verified examples of SPEC.md 8.1 / 8.2 / 9 parse to the right values and
// re-serialize byte for byte; every message type round-trips; malformed messages are rejected.
#include "common/rcss/server_messages.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>

#include "common/rcss/codec.h"
#include "tests/testing/status.h"

namespace mimic::rcss {
namespace {

ServerMessage ParseOk(std::string_view text) {
  auto r = ParseServerMessage(text);
  EXPECT_OK(r) << text << "\n" << r.status().ToString();
  return r.ok() ? *r : ServerMessage{OtherMessage{"<failed>"}};
}

template <typename T>
T ParseAs(std::string_view text) {
  ServerMessage m = ParseOk(text);
  EXPECT_TRUE(std::holds_alternative<T>(m)) << text;
  return std::holds_alternative<T>(m) ? std::get<T>(m) : T{};
}

// Parses, checks the type, and checks that writing gives the same bytes back.
template <typename T>
T RoundTripText(std::string_view text) {
  T m = ParseAs<T>(text);
  EXPECT_EQ(ToText(m), text);
  return m;
}

template <typename T>
void RoundTripValue(const T& m) {
  const std::string text = ToText(m);
  EXPECT_EQ(ParseAs<T>(text), m) << text;
}

constexpr std::string_view kSenseBodyV15 =
    "(sense_body 2 (view_mode high normal) (stamina 7945 1 130555) (speed 0.23 4) (head_angle 0) "
    "(kick 0) (dash 1) (turn 0) (say 0) (turn_neck 0) (catch 0) (move 0) (change_view 0) "
    "(arm (movable 0) (expires 0) (target 0 0) (count 0)) (focus (target none) (count 0)) "
    "(tackle (expires 0) (count 0)) (collision none) (foul (charged 0) (card none)))";

TEST(ServerMessages, SenseBodyV15Example) {
  const SenseBody m = RoundTripText<SenseBody>(kSenseBodyV15);
  EXPECT_EQ(m.time, 2);
  EXPECT_EQ(m.view_quality, ViewQuality::kHigh);
  EXPECT_EQ(m.view_width, ViewWidth::kNormal);
  EXPECT_EQ(m.stamina, 7945);
  EXPECT_EQ(m.effort, 1);
  EXPECT_EQ(m.capacity, 130555);
  EXPECT_EQ(m.speed, 0.23);
  EXPECT_EQ(m.speed_direction, 4);
  EXPECT_EQ(m.head_angle, 0);
  EXPECT_EQ(m.counts.dash, 1);
  EXPECT_EQ(m.counts.kick, 0);
  EXPECT_FALSE(m.counts.change_focus.has_value());
  EXPECT_FALSE(m.focus_side.has_value());
  EXPECT_FALSE(m.collision_ball || m.collision_player || m.collision_post);
  EXPECT_EQ(m.card, Card::kNone);
  EXPECT_FALSE(m.focus_point.has_value());
}

TEST(ServerMessages, SenseBodyV19Form) {
  const std::string text =
      "(sense_body 120 (view_mode low wide) (stamina 4000.5 0.8 100000) (speed 1.05 -179) "
      "(head_angle -90) (kick 3) (dash 40) (turn 7) (say 1) (turn_neck 2) (catch 1) (move 1) "
      "(change_view 2) (change_focus 5) (arm (movable 3) (expires 18) (target 12.3 -45) "
      "(count 2)) (focus (target l 7) (count 4)) (tackle (expires 9) (count 1)) (collision "
      "(ball) (post)) (foul (charged 4) (card yellow)) (focus_point 12.5 -30))";
  const SenseBody m = RoundTripText<SenseBody>(text);
  EXPECT_EQ(m.counts.change_focus, 5);
  EXPECT_EQ(m.arm.target_distance, 12.3);
  EXPECT_EQ(m.arm.target_direction, -45);
  EXPECT_EQ(m.focus_side, Side::kLeft);
  EXPECT_EQ(m.focus_unum, 7);
  EXPECT_TRUE(m.collision_ball);
  EXPECT_FALSE(m.collision_player);
  EXPECT_TRUE(m.collision_post);
  EXPECT_EQ(m.card, Card::kYellow);
  ASSERT_TRUE(m.focus_point.has_value());
  EXPECT_EQ(m.focus_point->direction, -30);
}

constexpr std::string_view kFullstateV15 =
    "(fullstate 2 (pmode kick_off_l) (vmode high normal) (count 0 1 0 0 0 0 0 0) (arm (movable 0) "
    "(expires 0) (target 0 0) (count 0)) (score 0 0) ((b) 0 0 0 0) ((p l 1 0) -9.42579 0.0428063 "
    "0.229683 0.0171225 0 0 (stamina 7945 1 1 130555)))";

TEST(ServerMessages, FullstateV15Example) {
  const Fullstate m = RoundTripText<Fullstate>(kFullstateV15);
  EXPECT_EQ(m.time, 2);
  EXPECT_EQ(m.mode, PlayMode::kKickOffL);
  EXPECT_FALSE(m.goalie_catch_ball);
  EXPECT_EQ(m.counts.dash, 1);
  EXPECT_FALSE(m.counts.change_focus.has_value());
  EXPECT_EQ(m.score_own, 0);
  EXPECT_EQ(m.ball_pos, Vec2(0, 0));
  ASSERT_EQ(m.num_players, 1);
  const FullstatePlayer& p = m.players[0];
  EXPECT_EQ(p.side, Side::kLeft);
  EXPECT_EQ(p.unum, 1);
  EXPECT_FALSE(p.goalie);
  EXPECT_EQ(p.type, 0);
  EXPECT_EQ(p.pos, Vec2(-9.42579, 0.0428063));
  EXPECT_EQ(p.vel, Vec2(0.229683, 0.0171225));
  EXPECT_EQ(p.stamina, 7945);
  EXPECT_EQ(p.capacity, 130555);
  EXPECT_FALSE(p.arm.has_value());
  EXPECT_FALSE(p.focus_point.has_value());
  EXPECT_EQ(p.action, PlayerAction::kNone);
}

TEST(ServerMessages, FullstateGoalieEntryAndFlags) {
  const std::string text =
      "(fullstate 30 (pmode goalie_catch_ball_r) (vmode high normal) (count 0 0 0 1 0 0 0 0) "
      "(arm (movable 0) (expires 0) (target 0 0) (count 0)) (score 1 0) ((b) 49 0 -0 0) "
      "((p l 1 0) 48.5 0.2 0 0 -0 0 (stamina 7000 1 1 130000) t) "
      "((p r 1 g 0) 49.385 0 0 0 180 0 (stamina 8000 1 1 130600) k y) "
      "((p r 2 0) 30 -5 0.1 0 90 -45 (stamina 8000 1 1 130600) r))";
  const Fullstate m = RoundTripText<Fullstate>(text);
  EXPECT_EQ(m.mode, PlayMode::kFreeKickR);
  EXPECT_TRUE(m.goalie_catch_ball);
  EXPECT_TRUE(std::signbit(m.ball_vel.x));
  ASSERT_EQ(m.num_players, 3);
  EXPECT_EQ(m.players[0].action, PlayerAction::kTackle);
  EXPECT_TRUE(m.players[1].goalie);
  EXPECT_EQ(m.players[1].side, Side::kRight);
  EXPECT_EQ(m.players[1].body, 180);
  EXPECT_EQ(m.players[1].action, PlayerAction::kKick);
  EXPECT_EQ(m.players[1].card, Card::kYellow);
  EXPECT_EQ(m.players[2].card, Card::kRed);
  EXPECT_EQ(m.players[2].action, PlayerAction::kNone);
}

TEST(ServerMessages, FullstateV18PointingAndFocus) {
  const std::string text =
      "(fullstate 7 (pmode play_on) (vmode high wide) (count 1 2 3 4 5 6 7 8 9) (arm (movable 0) "
      "(expires 0) (target 0 0) (count 0)) (score 2 3) ((b) 1.5 -2 0.3 1e-05) ((p l 2 17) -1 2 "
      "0.5 -0.5 45.5 -10 3.5 -0.785398 (focus_point 10 -20) (stamina 5000 0.9 0.95 100000) f))";
  const Fullstate m = RoundTripText<Fullstate>(text);
  EXPECT_EQ(m.counts.change_focus, 9);
  EXPECT_EQ(m.counts.say, 8);
  EXPECT_EQ(m.counts.catch_, 4);
  EXPECT_EQ(m.score_opp, 3);
  EXPECT_EQ(m.ball_vel.y, 1e-05);
  const FullstatePlayer& p = m.players[0];
  EXPECT_EQ(p.type, 17);
  ASSERT_TRUE(p.arm.has_value());
  EXPECT_EQ(p.arm->distance, 3.5);
  ASSERT_TRUE(p.focus_point.has_value());
  EXPECT_EQ(p.focus_point->distance, 10);
  EXPECT_EQ(p.action, PlayerAction::kFoulCharged);
}

Fullstate RandomFullstate(std::mt19937_64& rng, bool v18) {
  std::uniform_real_distribution<double> u(-60.0, 60.0);
  std::uniform_int_distribution<int> n(0, 50);
  Fullstate m;
  m.time = n(rng) * 100;
  m.mode = static_cast<PlayMode>(n(rng) % soccer::kNumPlayModes);
  m.counts = {n(rng), n(rng), n(rng),
              n(rng), n(rng), n(rng),
              n(rng), n(rng), v18 ? std::optional<int>(n(rng)) : std::nullopt};
  m.arm = {n(rng), n(rng), u(rng), n(rng), n(rng)};
  m.score_own = n(rng) % 5;
  m.score_opp = n(rng) % 5;
  m.ball_pos = {u(rng), u(rng)};
  m.ball_vel = {u(rng) / 20, u(rng) / 20};
  m.num_players = kMaxPlayersOnField;
  for (int i = 0; i < m.num_players; ++i) {
    FullstatePlayer& p = m.players[i];
    p.side = i < 11 ? Side::kLeft : Side::kRight;
    p.unum = i % 11 + 1;
    p.goalie = p.unum == 1;
    p.type = n(rng) % 18;
    p.pos = {u(rng), u(rng)};
    p.vel = {u(rng) / 60, u(rng) / 60};
    p.body = u(rng) * 3;
    p.neck = u(rng) * 1.5;
    if (n(rng) % 3 == 0) p.arm = PointingArm{u(rng) + 60, u(rng) / 20};
    if (v18) p.focus_point = FocusPoint{u(rng) + 60, u(rng)};
    p.stamina = 8000 - n(rng) * 10;
    p.effort = 1;
    p.recovery = 1;
    p.capacity = 130600 - n(rng);
    p.action = static_cast<PlayerAction>(n(rng) % 4);
    p.card = static_cast<Card>(n(rng) % 3);
  }
  return m;
}

TEST(ServerMessages, FullstateRoundTripsTextually) {
  // Values are written with 6 digits, so value equality holds only from the second trip on.
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 200; ++trial) {
    const Fullstate m = RandomFullstate(rng, trial % 2 == 0);
    const std::string text = ToText(m);
    const Fullstate back = ParseAs<Fullstate>(text);
    EXPECT_EQ(ToText(back), text);
    RoundTripValue(back);
  }
}

TEST(ServerMessages, PlayerTypeExample) {
  const std::string text =
      "(player_type (id 0)(player_speed_max 1.05)(stamina_inc_max 45)(player_decay 0.4)"
      "(inertia_moment 5)(dash_power_rate 0.006)(player_size 0.3)(kickable_margin 0.7)"
      "(kick_rand 0.1)(extra_stamina 50)(effort_max 1)(effort_min 0.6)(kick_power_rate 0.027)"
      "(foul_detect_probability 0.5)(catchable_area_l_stretch 1))";
  const ParamMessage m = RoundTripText<ParamMessage>(text);
  EXPECT_EQ(m.group, ParamGroup::kPlayerType);
  ASSERT_EQ(m.params.size(), 15u);
  EXPECT_EQ(m.params[0].name, "id");
  EXPECT_EQ(m.GetDouble("id"), 0.0);
  EXPECT_EQ(m.GetDouble("player_speed_max"), 1.05);
  EXPECT_EQ(m.GetDouble("stamina_inc_max"), 45.0);
  EXPECT_EQ(m.GetDouble("dash_power_rate"), 0.006);
  EXPECT_FALSE(m.GetDouble("missing").has_value());

  // The same message built by the simulator from doubles writes the same bytes.
  ParamMessage built;
  built.group = ParamGroup::kPlayerType;
  built.params = {{"id", 0},
                  {"player_speed_max", 1.05},
                  {"stamina_inc_max", 45.0},
                  {"player_decay", 0.4},
                  {"inertia_moment", 5.0},
                  {"dash_power_rate", 0.006},
                  {"player_size", 0.3},
                  {"kickable_margin", 0.7},
                  {"kick_rand", 0.1},
                  {"extra_stamina", 50.0},
                  {"effort_max", 1.0},
                  {"effort_min", 0.6},
                  {"kick_power_rate", 0.027},
                  {"foul_detect_probability", 0.5},
                  {"catchable_area_l_stretch", 1.0}};
  EXPECT_EQ(ToText(built), text);
}

TEST(ServerMessages, ServerParamValueKinds) {
  ParamMessage m;
  m.group = ParamGroup::kServer;
  m.params = {{"audio_cut_dist", 50.0},
              {"auto_mode", false},
              {"coach", true},
              {"landmark_file", std::string("~/.rcssserver-landmark.xml")},
              {"random_seed", -1},
              {"team_l_start", std::string("")},
              {"big", 1e6},
              {"tiny", 1e-5},
              {"neg", -0.0}};
  const std::string text = ToText(m);
  EXPECT_EQ(text,
            "(server_param (audio_cut_dist 50)(auto_mode 0)(coach 1)"
            "(landmark_file \"~/.rcssserver-landmark.xml\")(random_seed -1)(team_l_start \"\")"
            "(big 1e+06)(tiny 1e-05)(neg -0))");
  const ParamMessage back = RoundTripText<ParamMessage>(text);
  EXPECT_EQ(back.GetBool("coach"), true);
  EXPECT_EQ(back.GetBool("auto_mode"), false);
  EXPECT_EQ(std::get<std::string>(back.Find("landmark_file")->value), "~/.rcssserver-landmark.xml");
  EXPECT_EQ(back.GetDouble("big"), 1e6);
  EXPECT_FALSE(back.GetDouble("team_l_start").has_value());
  EXPECT_EQ(ToText(ParamMessage{ParamGroup::kPlayer, {}}), "(player_param )");
  RoundTripText<ParamMessage>("(player_param )");
}

TEST(ServerMessages, ConnectionReplies) {
  EXPECT_EQ(RoundTripText<InitReply>("(init l 1 before_kick_off)"),
            (InitReply{Side::kLeft, 1, PlayMode::kBeforeKickOff}));
  EXPECT_EQ(RoundTripText<InitReply>("(init r 11 play_on)"),
            (InitReply{Side::kRight, 11, PlayMode::kPlayOn}));
  EXPECT_EQ(RoundTripText<ReconnectReply>("(reconnect r kick_off_l)"),
            (ReconnectReply{Side::kRight, PlayMode::kKickOffL}));
  RoundTripText<TrainerInitReply>("(init ok)");
  RoundTripText<Think>("(think)");
  EXPECT_EQ(RoundTripText<ChangePlayerTypeNotice>("(change_player_type 3 7)"),
            (ChangePlayerTypeNotice{3, 7}));
  EXPECT_EQ(RoundTripText<ChangePlayerTypeNotice>("(change_player_type 3)"),
            (ChangePlayerTypeNotice{3, std::nullopt}));
  EXPECT_EQ(RoundTripText<ScoreReply>("(score 300 1 2)"), (ScoreReply{300, 1, 2}));
  EXPECT_EQ(RoundTripText<ClangReply>("(ok clang (ver 7 8))"), (ClangReply{7, 8}));
}

TEST(ServerMessages, Hearing) {
  Hear h = RoundTripText<Hear>("(hear 0 referee kick_off_l)");
  EXPECT_EQ(h.sender, Hear::Sender::kReferee);
  EXPECT_EQ(h.message, "kick_off_l");
  EXPECT_FALSE(h.quoted);
  h = RoundTripText<Hear>("(hear 18 referee goal_r_1)");
  EXPECT_EQ(h.time, 18);
  h = RoundTripText<Hear>("(hear 5 coach \"trial 3\")");
  EXPECT_EQ(h.sender, Hear::Sender::kCoach);
  EXPECT_EQ(h.message, "trial 3");
  EXPECT_TRUE(h.quoted);
  h = RoundTripText<Hear>("(hear 12 self \"pass\")");
  EXPECT_EQ(h.sender, Hear::Sender::kSelf);
  h = RoundTripText<Hear>("(hear 12 -45 our 7 \"go (left)\")");
  EXPECT_EQ(h.sender, Hear::Sender::kTeammate);
  EXPECT_EQ(h.direction, -45);
  EXPECT_EQ(h.unum, 7);
  EXPECT_EQ(h.message, "go (left)");
  h = RoundTripText<Hear>("(hear 12 30 opp \"x\")");
  EXPECT_EQ(h.sender, Hear::Sender::kOpponent);
  h = RoundTripText<Hear>("(hear 12 our 7)");
  EXPECT_EQ(h.sender, Hear::Sender::kTeammate);
  EXPECT_FALSE(h.message.has_value());
  h = RoundTripText<Hear>("(hear 12 opp)");
  EXPECT_EQ(h.sender, Hear::Sender::kOpponent);
  EXPECT_FALSE(h.direction.has_value());
  h = RoundTripText<Hear>("(hear 40 online_coach_left (info (6000 (true) (do our {1} (home)))))");
  EXPECT_EQ(h.sender, Hear::Sender::kOnlineCoachLeft);
  EXPECT_EQ(h.message, "(info (6000 (true) (do our {1} (home))))");

  TrainerHear t = RoundTripText<TrainerHear>("(hear referee 0 kick_off_l)");
  EXPECT_EQ(t.sender, TrainerHear::Sender::kReferee);
  EXPECT_EQ(t.message, "kick_off_l");
  t = RoundTripText<TrainerHear>("(hear 7 (p \"base\" 3 goalie) \"hi there\")");
  EXPECT_EQ(t.sender, TrainerHear::Sender::kPlayer);
  EXPECT_EQ(t.team, "base");
  EXPECT_EQ(t.unum, 3);
  EXPECT_TRUE(t.goalie);
  EXPECT_EQ(t.message, "hi there");
}

TEST(ServerMessages, OkErrorWarningAndTheNewlineQuirk) {
  using W = OkReply::What;
  for (const char* text :
       {"(ok start)", "(ok change_mode)", "(ok move)", "(ok say)", "(ok recover)\n", "(ok ear on)",
        "(ok ear off)", "(ok eye on)", "(ok eye off)", "(ok synch_see)", "(ok gaussian_see)",
        "(ok compression 5)"}) {
    RoundTripText<OkReply>(text);
  }
  EXPECT_EQ(ParseAs<OkReply>("(ok recover)\n").what, W::kRecover);
  EXPECT_EQ(ParseAs<OkReply>(std::string_view("(ok recover)\n\0", 14)).what, W::kRecover);
  EXPECT_EQ(ParseAs<OkReply>("(ok eye on)").on, true);
  EXPECT_EQ(ParseAs<OkReply>("(ok compression 5)").level, 5);

  TeamNamesReply tn = RoundTripText<TeamNamesReply>("(ok team_names (team l base) (team r HFO))\n");
  EXPECT_EQ(tn.left, "base");
  EXPECT_EQ(tn.right, "HFO");
  tn = RoundTripText<TeamNamesReply>("(ok team_names)\n");
  EXPECT_FALSE(tn.left || tn.right);
  tn = RoundTripText<TeamNamesReply>("(ok team_names (team r HFO))\n");
  EXPECT_EQ(tn.right, "HFO");

  EXPECT_EQ(RoundTripText<CheckBallReply>("(ok check_ball 42 out_of_field)"),
            (CheckBallReply{42, BallPosition::kOutOfField}));
  EXPECT_EQ(RoundTripText<ChangePlayerTypeReply>("(ok change_player_type base 2 0)"),
            (ChangePlayerTypeReply{"base", 2, 0}));
  EXPECT_EQ(RoundTripText<ErrorMessage>("(error illegal_command_form)").text,
            "illegal_command_form");
  EXPECT_EQ(RoundTripText<ErrorMessage>("(error no team with name xyz)").text,
            "no team with name xyz");
  EXPECT_EQ(RoundTripText<WarningMessage>("(warning message_not_null_terminated)").text,
            "message_not_null_terminated");
}

TEST(ServerMessages, TrainerLookAndSeeGlobal) {
  const std::string look =
      "(ok look 42 ((g r) 52.5 0) ((g l) -52.5 0) ((b) 10.5 -3 0.2 0) ((p \"HFO_defense\" 1 "
      "goalie) 50 0 0 0 180 0) ((p \"HFO_offense\" 7) 0.5 -0 0.01 0 -90 15 t))";
  const CoachVisual m = RoundTripText<CoachVisual>(look);
  EXPECT_TRUE(m.look);
  EXPECT_EQ(m.time, 42);
  EXPECT_EQ(m.ball_pos, Vec2(10.5, -3));
  ASSERT_EQ(m.num_players, 2);
  EXPECT_EQ(m.players[0].team, "HFO_defense");
  EXPECT_TRUE(m.players[0].goalie);
  EXPECT_EQ(m.players[0].body, 180);
  EXPECT_EQ(m.players[1].neck, 15);
  EXPECT_EQ(m.players[1].action, PlayerAction::kTackle);

  const std::string see =
      "(see_global 43 ((g r) 52.5 0) ((g l) -52.5 0) ((b) 0 0 0 0) ((p \"a\" 2) 1 2 3 4 5 6 f y) "
      "((p \"a\" 3) 1 2 3 4 5 6 -30 k r))";
  const CoachVisual g = RoundTripText<CoachVisual>(see);
  EXPECT_FALSE(g.look);
  EXPECT_EQ(g.players[0].action, PlayerAction::kFoulCharged);
  EXPECT_EQ(g.players[0].card, Card::kYellow);
  EXPECT_EQ(g.players[1].point_direction, -30);
  EXPECT_EQ(g.players[1].card, Card::kRed);

  // What rcssserver leaves out: look writes only "t"; see_global drops "f" when pointing.
  CoachVisual v;
  v.look = true;
  v.num_players = 1;
  v.players[0] = VisualPlayer{
      "a", 2, false, {1, 2}, {0, 0}, 10, 0, std::nullopt, PlayerAction::kKick, Card::kRed};
  EXPECT_EQ(ToText(v),
            "(ok look 0 ((g r) 52.5 0) ((g l) -52.5 0) ((b) 0 0 0 0) "
            "((p \"a\" 2) 1 2 0 0 10 0))");
  v.look = false;
  v.players[0].action = PlayerAction::kFoulCharged;
  v.players[0].point_direction = 5;
  EXPECT_EQ(ToText(v),
            "(see_global 0 ((g r) 52.5 0) ((g l) -52.5 0) ((b) 0 0 0 0) "
            "((p \"a\" 2) 1 2 0 0 10 0 5 r))");
}

// One value of every ServerMessage alternative (numbers chosen to survive 6 digits): each writes,
// parses back to the same value, and rewrites to the same bytes.
TEST(ServerMessages, EveryMessageRoundTripsFromValues) {
  SenseBody sb;
  sb.time = 77;
  sb.view_quality = ViewQuality::kLow;
  sb.view_width = ViewWidth::kNarrow;
  sb.stamina = 6543.5;
  sb.effort = 0.85;
  sb.capacity = 120000;
  sb.speed = 0.57;
  sb.speed_direction = -12;
  sb.head_angle = 45;
  sb.counts = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  sb.arm = {1, 2, 3.5, -90, 4};
  sb.focus_side = Side::kRight;
  sb.focus_unum = 9;
  sb.focus_count = 2;
  sb.tackle_expires = 3;
  sb.tackle_count = 5;
  sb.collision_player = true;
  sb.foul_charged = 1;
  sb.card = Card::kRed;
  sb.focus_point = FocusPoint{5.5, 12};

  Fullstate fs;
  fs.time = 5;
  fs.mode = PlayMode::kFreeKickL;
  fs.goalie_catch_ball = true;
  fs.num_players = 2;
  fs.players[0].unum = 1;
  fs.players[0].goalie = true;
  fs.players[0].arm = PointingArm{2.5, 0.25};
  fs.players[1].side = Side::kRight;
  fs.players[1].unum = 11;
  fs.players[1].card = Card::kYellow;

  CoachVisual cv;
  cv.time = 9;
  cv.num_players = 1;
  cv.players[0] = VisualPlayer{"base", 4,  true, {1.5, -2},           {0.1, 0},
                               -170,   30, -45,  PlayerAction::kKick, Card::kYellow};

  const ServerMessage all[] = {
      InitReply{Side::kRight, 3, PlayMode::kPlayOn},
      ReconnectReply{Side::kLeft, PlayMode::kKickInR},
      TrainerInitReply{},
      ParamMessage{ParamGroup::kPlayer, {{"player_types", 18}, {"seed", -1.5}, {"s", "x"}}},
      sb,
      fs,
      Think{},
      Hear{3, Hear::Sender::kTeammate, -45.0, 7, std::string("hi"), true},
      Hear{3, Hear::Sender::kOpponent, 30.0, 0, std::string("x y"), true},
      Hear{3, Hear::Sender::kTeammate, std::nullopt, 7, std::nullopt, false},
      Hear{3, Hear::Sender::kOpponent, std::nullopt, 0, std::nullopt, false},
      Hear{3, Hear::Sender::kSelf, std::nullopt, 0, std::string("me"), true},
      Hear{3, Hear::Sender::kReferee, std::nullopt, 0, std::string("play_on"), false},
      Hear{3, Hear::Sender::kCoach, std::nullopt, 0, std::string("go"), true},
      Hear{3, Hear::Sender::kOnlineCoachRight, std::nullopt, 0, std::string("c"), true},
      TrainerHear{4, TrainerHear::Sender::kReferee, "", 0, false, "goal_l_1", false},
      TrainerHear{4, TrainerHear::Sender::kPlayer, "base", 2, false, "hi", true},
      OkReply{OkReply::What::kEye, true, 0},
      OkReply{OkReply::What::kCompression, false, 7},
      ErrorMessage{"unknown_command"},
      WarningMessage{"compression_unsupported"},
      cv,
      CheckBallReply{10, BallPosition::kGoalL},
      TeamNamesReply{std::string("base"), std::nullopt},
      ChangePlayerTypeReply{"base", 3, 5},
      ChangePlayerTypeNotice{4, 2},
      ScoreReply{100, 0, 1},
      ClangReply{7, 9},
      OtherMessage{"see"},
  };
  for (const ServerMessage& m : all) {
    std::string text;
    Write(m, &text);
    auto back = ParseServerMessage(text);
    ASSERT_OK(back) << text << ": " << back.status().ToString();
    EXPECT_EQ(*back, m) << text;
    std::string again;
    Write(*back, &again);
    EXPECT_EQ(again, text);
  }
}

TEST(ServerMessages, OtherMessagesAreNamedNotDecoded) {
  EXPECT_EQ(ParseAs<OtherMessage>("(see 10 ((f c) 10.5 3) ((b) 5 0))").name, "see");
  EXPECT_EQ(ToText(OtherMessage{"see"}), "(see)");
}

TEST(ServerMessages, WholeVariantWrites) {
  const ServerMessage m = ParseOk(kFullstateV15);
  std::string text;
  Write(m, &text);
  EXPECT_EQ(text, kFullstateV15);
}

TEST(ServerMessages, Rejections) {
  const std::string bad[] = {
      "",
      "(sense_body)",
      "(sense_body 1 (view_mode high normal))",                        // missing items
      std::string(kSenseBodyV15.substr(0, kSenseBodyV15.size() - 1)),  // unbalanced
      "(sense_body 2 (view_mode high normal) (view_mode high normal))",
      "(sense_body 2 (bogus 1))",
      "(fullstate 2 (pmode kick_off_x))",
      "(fullstate 2)",
      "(fullstate 1 (pmode play_on) (vmode high normal) (count 0 0 0 0 0 0 0 0) (arm (movable 0) "
      "(expires 0) (target 0 0) (count 0)) (score 0 0) ((b) 0 0 0 nan))",
      "(fullstate 1 (pmode play_on) (vmode high normal) (count 0 0 0 0 0 0 0 0) (arm (movable 0) "
      "(expires 0) (target 0 0) (count 0)) (score 0 0) ((b) 0 0 0 0) ((p l 1 0) 1 2 3 4 5 6))",
      "(fullstate 1 (pmode play_on) (vmode high normal) (count 0 0 0 0 0 0 0 0) (arm (movable 0) "
      "(expires 0) (target 0 0) (count 0)) (score 0 0) ((b) 0 0 0 0) ((p l 1 0) 1 2 3 4 5 6 "
      "(stamina 1 1 1 1) k t))",
      "(init x 1 play_on)",
      "(init l one play_on)",
      "(init l 1 playing)",
      "(hear)",
      "(hear 5 nobody \"x\")",
      "(hear 5 self)",
      "(ok)",
      "(ok flying)",
      "(ok check_ball 3 in_orbit)",
      "(ok look 1 ((p \"a\" 1) 0 0 0 0 0 0))",  // no ball
      "(server_param (a))",
      "(server_param (a b))",
      "(server_param (a 99999999999))",
      "(think)(think)",
      "(think 1)",
      "(123)",
      std::string(70000, 'x'),
  };
  for (const std::string& text : bad) {
    Rejection why;
    auto r = ParseServerMessage(text, &why);
    EXPECT_FALSE(r.ok()) << text;
    EXPECT_FALSE(why.reason.empty()) << text;
  }
}

TEST(ServerMessages, TooManyPlayersIsAnError) {
  Fullstate m;
  m.num_players = kMaxPlayersOnField;
  std::string text = ToText(m);
  text.insert(text.size() - 1, " ((p l 1 0) 0 0 0 0 0 0 (stamina 1 1 1 1))");
  Rejection why;
  EXPECT_FALSE(ParseServerMessage(text, &why).ok());
  EXPECT_EQ(why.reason, "too many players");
}

}  // namespace
}  // namespace mimic::rcss

namespace mimic::rcss {
namespace {

TEST(ServerMessages, SeeWritesRcssserverLayout) {
  See m;
  m.time = 12;
  SeenObject flag;
  flag.name = "(f c)";
  flag.has_distance = true;
  flag.distance = 10.5;
  flag.direction = -3;
  flag.has_change = true;
  flag.distance_change = -0.0;
  flag.direction_change = 0.0;
  m.objects.push_back(flag);
  SeenObject close;
  close.name = "(F)";
  close.has_distance = true;
  close.distance = 2.2;
  close.direction = -117;
  m.objects.push_back(close);
  SeenObject mate;
  mate.player = true;
  mate.team = "A";
  mate.unum = 1;
  mate.goalie = true;
  mate.has_distance = true;
  mate.distance = 6;
  mate.has_change = true;
  mate.has_body = true;
  mate.body_direction = 180;
  mate.head_direction = 150;
  mate.action = PlayerAction::kKick;
  m.objects.push_back(mate);
  SeenObject far;
  far.player = true;
  far.team = "B";
  far.has_distance = true;
  far.distance = 30.1;
  far.direction = 7;
  far.point_direction = -45;
  far.action = PlayerAction::kTackle;
  m.objects.push_back(far);
  SeenObject unknown;
  unknown.player = true;
  unknown.direction = 40;  // low quality: no distance
  m.objects.push_back(unknown);
  SeenObject line;
  line.name = "(l b)";
  line.has_distance = true;
  line.distance = 53;
  line.direction = -40;
  m.objects.push_back(line);
  EXPECT_EQ(ToText(m),
            "(see 12 ((f c) 10.5 -3 -0 0) ((F) 2.2 -117) ((p \"A\" 1 goalie) 6 0 0 0 180 150 k) "
            "((p \"B\") 30.1 7 -45 t) ((p) 40) ((l b) 53 -40))");
  // mimic's clients read a see as a message they skip.
  EXPECT_EQ(ParseAs<OtherMessage>(ToText(m)).name, "see");
}

}  // namespace
}  // namespace mimic::rcss

namespace mimic::rcss {
namespace {

// Every see a real rcssserver 19.0.0 sent in the recorded captures (tests/data/rcss19/see/, all
// protocol versions 15-19) parses, and writes back to the very same text.
TEST(ServerMessages, SeeFromRcssserverParsesAndWritesBack) {
  int sees = 0, objects = 0, players = 0;
  for (const char* path :
       {"tests/data/rcss19/see/run1.capture", "tests/data/rcss19/see/run2.capture"}) {
    std::ifstream in(path);
    ASSERT_TRUE(in) << path << " (tests run from the repository root)";
    std::string line;
    SexpDocument scratch;
    while (std::getline(in, line)) {
      const size_t at = line.find("(see ");
      if (at == std::string::npos || line[0] != 'R') continue;
      const std::string text = line.substr(at);
      See see;
      ASSERT_OK(ParseSee(text, &scratch, &see)) << text;
      std::string back;
      Write(see, &back);
      EXPECT_EQ(back, text);
      ++sees;
      objects += static_cast<int>(see.objects.size());
      for (const SeenObject& o : see.objects) players += o.player;
    }
  }
  EXPECT_GT(sees, 400);
  EXPECT_GT(players, 100);
  EXPECT_GT(objects, 10 * sees);
}

TEST(ServerMessages, SeeFieldsAndRefusals) {
  SexpDocument scratch;
  See see;
  const std::string text =
      "(see 12 ((f c) 10.2 -3 0.2 0.1) ((b) 1.1 5 -0.44 12.3) ((p \"base_right\" 1 goalie) 8.2 -10 "
      "0.16 -1.5 170 -160 45 k) ((p \"base_right\") 30 4) ((p) 50.1 2) ((P) 2.1 170) ((B) 0.9 "
      "-170) "
      "((l r) 40.5 -80))";
  ASSERT_OK(ParseSee(text, &scratch, &see));
  EXPECT_EQ(see.time, 12);
  ASSERT_EQ(see.objects.size(), 8u);
  const SeenObject& keeper = see.objects[2];
  EXPECT_TRUE(keeper.player);
  EXPECT_EQ(keeper.team, "base_right");
  EXPECT_EQ(keeper.unum, 1);
  EXPECT_TRUE(keeper.goalie);
  EXPECT_DOUBLE_EQ(keeper.distance, 8.2);
  EXPECT_EQ(keeper.direction, -10);
  EXPECT_DOUBLE_EQ(keeper.distance_change, 0.16);
  EXPECT_DOUBLE_EQ(keeper.direction_change, -1.5);
  EXPECT_EQ(keeper.body_direction, 170);
  EXPECT_EQ(keeper.head_direction, -160);
  EXPECT_EQ(keeper.point_direction, 45);
  EXPECT_EQ(keeper.action, PlayerAction::kKick);
  EXPECT_EQ(see.objects[3].team, "base_right");
  EXPECT_EQ(see.objects[3].unum, 0);
  EXPECT_FALSE(see.objects[3].has_change);
  EXPECT_TRUE(see.objects[4].player);
  EXPECT_TRUE(see.objects[4].team.empty());
  EXPECT_EQ(see.objects[5].name, "(P)");
  EXPECT_FALSE(see.objects[5].player);
  EXPECT_EQ(see.objects[7].name, "(l r)");
  EXPECT_DOUBLE_EQ(see.objects[7].distance, 40.5);
  for (const char* bad :
       {"(see)", "(see x ((b) 1 2))", "(see 1 (b 1 2))", "(see 1 ((b)))", "(see 1 ((b) 1 2 x))",
        "(see 1 ((p \"a\" 0) 1 2))", "(see 1 ((p \"a\" 2 keeper) 1 2))", "(sense_body 1)",
        "(see 1 ((b) 1 2 3 4 5 6 7 8 9))", "(see 1 ((b) 1 2)"}) {
    EXPECT_FALSE(ParseSee(bad, &scratch, &see).ok()) << bad;
  }
}

}  // namespace
}  // namespace mimic::rcss
