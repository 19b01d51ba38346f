// mimic-server over real UDP sockets on loopback: a trainer and two players go through init,
// start, placement, synch cycles and a goal; hostile datagrams are refused without a stall; a
// server is reused by the next run's clients once the last ones said (bye) or went silent.
#include "sim/server/udp_server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <thread>

#include "common/storage/file_system.h"
#include "tests/testing/files.h"
#include "tests/testing/status.h"

namespace mimic::server {
namespace {

// A minimal rcssserver client: sends to the server's init port, then to the reply port.
class Client {
 public:
  explicit Client(int init_port) {
    fd_ = socket(AF_INET, SOCK_DGRAM, 0);
    server_.sin_family = AF_INET;
    server_.sin_port = htons(static_cast<uint16_t>(init_port));
    inet_pton(AF_INET, "127.0.0.1", &server_.sin_addr);
  }
  ~Client() { close(fd_); }
  void Send(const std::string& text, bool nul = true) {
    std::string d = text;
    if (nul) d.push_back('\0');
    sendto(fd_, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&server_), sizeof server_);
  }
  void SendRaw(const std::string& bytes) {
    sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&server_), sizeof server_);
  }
  // The next datagram (NULs stripped), or "" after a timeout. Follows the reply port.
  std::string Receive(int timeout_ms = 3000) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return "";
    char buf[65536];
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n <= 0) return "";
    server_ = from;  // all further commands go to the dedicated port
    std::string s(buf, static_cast<size_t>(n));
    while (!s.empty() && s.back() == '\0') s.pop_back();
    return s;
  }
  // Reads until a datagram starting with `prefix`; returns it (or "" on timeout).
  std::string ReceiveUntil(const std::string& prefix, int max_datagrams = 200) {
    for (int i = 0; i < max_datagrams; ++i) {
      std::string s = Receive();
      if (s.empty()) return "";
      if (s.rfind(prefix, 0) == 0) return s;
    }
    return "";
  }
  uint16_t reply_port() const { return ntohs(server_.sin_port); }

 private:
  int fd_;
  sockaddr_in server_{};
};

class UdpServerTest : public ::testing::Test {
 protected:
  void Start(soccer::ServerParams params, double client_timeout_s = 30.0) {
    params.port = 0;
    params.coach_port = 0;
    params.olcoach_port = 0;
    UdpServerOptions o;
    o.client_timeout_s = client_timeout_s;
    o.params = params;
    o.idle_before_kick_off = false;
    o.stats_interval_s = 0;
    auto s = UdpServer::Create(o);
    ASSERT_OK(s);
    server_ = std::move(*s);
    thread_ = std::thread([this] { server_->Run(); });
  }
  void TearDown() override {
    if (server_) server_->Stop();
    if (thread_.joinable()) thread_.join();
  }
  std::unique_ptr<UdpServer> server_;
  std::thread thread_;
};

TEST_F(UdpServerTest, TrainerAndTwoPlayersPlayToAGoal) {
  soccer::ServerParams p;
  p.synch_mode = true;
  p.coach_w_referee = true;
  p.fullstate_l = p.fullstate_r = true;
  p.DisableNoise();
  Start(p);
  Client a(server_->player_port()), b(server_->player_port()), t(server_->coach_port());
  a.Send("(init A (version 15))");
  EXPECT_EQ(a.Receive(), "(init l 1 before_kick_off)");
  EXPECT_NE(a.reply_port(), server_->player_port()) << "replies come from a dedicated port";
  b.Send("(init B (version 15) (goalie))");
  EXPECT_EQ(b.Receive(), "(init r 1 before_kick_off)");
  t.Send("(init (version 15))");
  EXPECT_EQ(t.Receive(), "(init ok)");
  EXPECT_EQ(t.ReceiveUntil("(player_type (id 17)").empty(), false);
  t.Send("(eye on)");
  EXPECT_EQ(t.ReceiveUntil("(ok eye on)"), "(ok eye on)");

  // Kick off (the ball goes to the centre), then place A1 at (40, 0) with the ball 0.5 m ahead and
  // the goalie far away; then play on.
  t.Send("(start)");
  EXPECT_EQ(t.ReceiveUntil("(ok start)"), "(ok start)");
  t.Send("(move (player A 1) 40 0 0 0 0)");
  EXPECT_EQ(t.ReceiveUntil("(ok move)"), "(ok move)");
  t.Send("(move (player B 1) 50 20 180 0 0)");
  EXPECT_EQ(t.ReceiveUntil("(ok move)"), "(ok move)");
  t.Send("(move (ball) 40.5 0 0 0 0)");
  EXPECT_EQ(t.ReceiveUntil("(ok move)"), "(ok move)");
  t.Send("(change_mode play_on)");
  EXPECT_EQ(t.ReceiveUntil("(ok change_mode)"), "(ok change_mode)");

  // Synch cycles: everyone answers each (think); A1 kicks once; the ball rolls into the goal.
  bool goal = false;
  int kicks = 0;
  for (int cycle = 0; cycle < 40 && !goal; ++cycle) {
    const std::string fs = a.ReceiveUntil("(fullstate");
    ASSERT_FALSE(fs.empty()) << "no fullstate at cycle " << cycle;
    if (fs.find("(pmode goal_l)") != std::string::npos) goal = true;
    if (std::getenv("MIMIC_DEBUG")) std::printf("%s\n", fs.c_str());
    ASSERT_FALSE(a.ReceiveUntil("(think)").empty());
    a.Send(kicks++ == 0 ? "(kick 100 0)(done)" : "(done)");
    ASSERT_FALSE(b.ReceiveUntil("(think)").empty());
    b.Send("(done)");
    ASSERT_FALSE(t.ReceiveUntil("(think)").empty());
    t.Send("(done)");
  }
  EXPECT_TRUE(goal);
  t.Send("(check_ball)");
  EXPECT_EQ(t.ReceiveUntil("(ok check_ball").find("goal_r") != std::string::npos, true);
  server_->Stop();  // stats() belongs to the server's thread while it runs
  thread_.join();
  EXPECT_EQ(server_->stats().missed_cycles, 0u);
}

TEST_F(UdpServerTest, HostileDatagramsAreRefusedAndCounted) {
  soccer::ServerParams p;
  p.synch_mode = false;  // real time: the server steps on its own clock
  p.coach = true;
  Start(p);
  Client a(server_->player_port());
  a.Send("(init A (version 15))");
  ASSERT_EQ(a.Receive(), "(init l 1 before_kick_off)");
  a.ReceiveUntil("(player_type (id 17)");
  a.Send("\x01\x02garbage\xff");
  EXPECT_EQ(a.ReceiveUntil("(error"), "(error illegal_command_form)");
  a.Send(std::string(20000, '('));  // oversized: dropped (rcssserver 19 crashes on this)
  a.Send("(dash 100)", false);
  EXPECT_EQ(a.ReceiveUntil("(warning"), "(warning message_not_null_terminated)");
  // A stranger writing to A1's dedicated port is ignored.
  Client stranger(a.reply_port());
  stranger.Send("(dash 100)");
  // The server keeps stepping: sense_body times advance.
  const std::string s1 = a.ReceiveUntil("(sense_body");
  const std::string s2 = a.ReceiveUntil("(sense_body");
  EXPECT_FALSE(s1.empty());
  EXPECT_FALSE(s2.empty());
  // A trainer on a server with coach=true: accepted; a second one is refused.
  Client t(server_->coach_port()), t2(server_->coach_port());
  t.Send("(init (version 15))");
  EXPECT_EQ(t.Receive(), "(init ok)");
  t2.Send("(init (version 15))");
  EXPECT_EQ(t2.Receive(), "(error already_have_offline_coach)");
  // stats() belongs to the server's thread: stop it first. The stranger's datagram was next on
  // A1's port after A's, which were answered; the server has stepped and polled since.
  server_->Stop();
  thread_.join();
  EXPECT_GE(server_->stats().oversized_dropped, 1u);
  EXPECT_GE(server_->stats().foreign_dropped, 1u);
}

// One run's clients: a player of team A (goalie or not) and the trainer, connected.
struct RunClients {
  explicit RunClients(const UdpServer& server)
      : player(server.player_port()), goalie(server.player_port()), trainer(server.coach_port()) {}
  Client player, goalie, trainer;
};

// After a run's clients say (bye), the next run gets the same numbers, the goalie slot and the
// trainer port (rcssserver would answer already_have_offline_coach and hand out number 2), and
// the players that left are gone from fullstate.
TEST_F(UdpServerTest, ClientsThatSayByeFreeTheirSlotsForTheNextRun) {
  soccer::ServerParams p;
  p.synch_mode = false;  // real time: no (done) bookkeeping needed for this test
  p.coach = true;
  p.fullstate_l = true;
  Start(p);
  for (int run = 0; run < 2; ++run) {
    RunClients r(*server_);
    r.player.Send("(init A (version 15))");
    EXPECT_EQ(r.player.Receive(), "(init l 1 before_kick_off)") << "run " << run;
    r.goalie.Send("(init B (version 15) (goalie))");
    EXPECT_EQ(r.goalie.Receive(), "(init r 1 before_kick_off)") << "run " << run;
    r.trainer.Send("(init (version 15))");
    EXPECT_EQ(r.trainer.Receive(), "(init ok)") << "run " << run;
    r.goalie.Send("(bye)");
    // A's fullstate no longer lists B's goalie once it left.
    bool gone = false;
    for (int i = 0; i < 50 && !gone; ++i) {
      const std::string fs = r.player.ReceiveUntil("(fullstate");
      ASSERT_FALSE(fs.empty());
      gone = fs.find("(p r 1") == std::string::npos;
    }
    EXPECT_TRUE(gone) << "run " << run;
    r.player.Send("(bye)");
    r.trainer.Send("(bye)");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the server takes them in
  }
  server_->Stop();
  thread_.join();
  EXPECT_EQ(server_->stats().clients_left, 6u);
  EXPECT_EQ(server_->stats().clients_silent, 0u);
}

// A player and a trainer that fall silent are let go after the client timeout, so a synch-mode
// server stops waiting for them and takes new clients in their slots.
TEST_F(UdpServerTest, SilentClientsAreLetGoAfterTheClientTimeout) {
  soccer::ServerParams p;
  p.synch_mode = true;
  p.coach = true;
  Start(p, /*client_timeout_s=*/0.5);
  {
    RunClients r(*server_);
    r.player.Send("(init A (version 15))");
    EXPECT_EQ(r.player.Receive(), "(init l 1 before_kick_off)");
    r.trainer.Send("(init (version 15))");
    EXPECT_EQ(r.trainer.Receive(), "(init ok)");
  }  // both sockets closed without a word
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // two synch timeouts at most
  RunClients next(*server_);
  next.player.Send("(init A (version 15))");
  EXPECT_EQ(next.player.Receive(), "(init l 1 before_kick_off)");
  next.trainer.Send("(init (version 15))");
  EXPECT_EQ(next.trainer.Receive(), "(init ok)");
  server_->Stop();
  thread_.join();
  // The first two were let go (the new ones got their slots); the new ones may be too, when the
  // server's poll outlasts the 0.5 s timeout before it sees Stop() on a loaded machine.
  EXPECT_GE(server_->stats().clients_silent, 2u);
  EXPECT_LE(server_->stats().clients_silent, 4u);
}

}  // namespace
}  // namespace mimic::server

namespace mimic::server {
namespace {

soccer::ServerParams LoggingParams(const std::string& dir) {
  soccer::ServerParams p;
  p.synch_mode = false;  // real time: the players need not answer (think)
  p.coach = true;
  for (const auto& [name, value] : {std::pair<const char*, std::string>{"game_logging", "true"},
                                    {"text_logging", "on"},
                                    {"game_log_dir", dir + "/games"},
                                    {"text_log_dir", dir + "/texts"},
                                    {"game_log_dated", "false"},
                                    {"text_log_dated", "false"}}) {
    EXPECT_OK(soccer::SetServerParam(p, name, value));
  }
  return p;
}

// With server::game_logging and text_logging on, the logs are written while the game runs as
// incomplete.rcg / incomplete.rcl and renamed by the result when the server stops, as
// rcssserver names them.
TEST_F(UdpServerTest, GameAndTextLogsAreWrittenAndRenamedByTheResult) {
  test::TempDir dir;
  Start(LoggingParams(dir.path()));
  EXPECT_OK(storage::FileSystem::Default()->FileExists(dir.File("games/incomplete.rcg")));
  Client a(server_->player_port()), t(server_->coach_port());
  a.Send("(init A (version 19))");
  EXPECT_EQ(a.Receive(), "(init l 1 before_kick_off)");
  t.Send("(init (version 15))");
  EXPECT_EQ(t.Receive(), "(init ok)");
  t.Send("(change_mode play_on)");
  EXPECT_EQ(t.ReceiveUntil("(ok change_mode)"), "(ok change_mode)");
  a.Send("(dash 50)(turn_neck 10)");
  ASSERT_FALSE(a.ReceiveUntil("(sense_body").empty());
  ASSERT_FALSE(a.ReceiveUntil("(sense_body").empty());
  server_->Stop();
  thread_.join();  // Run() closes the logs when it returns
  const std::string game = test::ReadAll(dir.File("games/A_0-vs-null.rcg"));
  const std::string text = test::ReadAll(dir.File("texts/A_0-vs-null.rcl"));
  EXPECT_EQ(game.rfind("ULG6\n(server_param ", 0), 0u);
  EXPECT_NE(game.find("\n(playmode "), std::string::npos);
  EXPECT_NE(game.find("\n(team "), std::string::npos);
  EXPECT_NE(game.find("\n(show "), std::string::npos);
  EXPECT_NE(game.find("(result "), std::string::npos) << "the closing result message";
  EXPECT_NE(text.find("\tRecv A_1: (dash 50)(turn_neck 10)\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\tRecv Coach: (change_mode play_on)\n"), std::string::npos);
  EXPECT_NE(text.find("\t(referee play_on)\n"), std::string::npos);
  EXPECT_NE(storage::FileSystem::Default()->FileExists(dir.File("games/incomplete.rcg")).code(),
            Status::Code::kOk);
}

TEST(UdpServerLogs, ALogFolderThatCannotBeMadeStopsTheStartWithItsName) {
  test::TempDir dir;
  test::WriteAll(dir.File("file"), "x");
  UdpServerOptions o;
  o.params = LoggingParams(dir.File("file"));  // a folder inside a regular file
  o.params.port = o.params.coach_port = o.params.olcoach_port = 0;
  auto s = UdpServer::Create(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find(dir.File("file") + "/games"), std::string::npos)
      << s.status().message();
}

TEST(UdpServerLogs, LogParametersAreCheckedWhenSet) {
  soccer::ServerParams p;
  EXPECT_FALSE(soccer::SetServerParam(p, "game_log_version", "3").ok()) << "mimic writes 5 and 6";
  EXPECT_FALSE(soccer::SetServerParam(p, "game_logging", "maybe").ok());
  EXPECT_FALSE(soccer::SetServerParam(p, "game_log_fixed_name", "a/b").ok());
  EXPECT_FALSE(soccer::SetServerParam(p, "game_log_compression", "12").ok());
  EXPECT_OK(soccer::SetServerParam(p, "game_logging", "on"));
  auto s = soccer::ReadLogSettings(p);
  ASSERT_OK(s);
  EXPECT_TRUE(s->game_logging);
  EXPECT_FALSE(s->text_logging) << "logging is off unless asked";
  // A switch goes on the wire as rcssserver sends it.
  EXPECT_EQ(p.echo_overrides.at("game_logging"), "1");
}

// A monitor says (dispinit version 5) to the player port and gets, from a port of its own, the
// parameters and then a show every step; protocols mimic does not speak are refused.
TEST_F(UdpServerTest, MonitorsGetParametersThenShows) {
  soccer::ServerParams p;
  p.synch_mode = false;
  p.coach = true;
  Start(p);
  Client old(server_->player_port());
  old.Send("(dispinit)");
  EXPECT_EQ(old.Receive(), "(error illegal_client_version)") << "the binary protocol 1";
  Client m(server_->player_port());
  m.Send("(dispinit version 5)");
  EXPECT_EQ(m.Receive().rfind("(server_param (audio_cut_dist 50)", 0), 0u);
  EXPECT_NE(m.reply_port(), server_->player_port()) << "replies come from a dedicated port";
  EXPECT_EQ(m.Receive().rfind("(player_param ", 0), 0u);
  EXPECT_FALSE(m.ReceiveUntil("(player_type (id 17)").empty());
  const std::string show = m.ReceiveUntil("(show ");
  EXPECT_EQ(show.rfind("(show 0 (pm 1) (tm null null 0 0) ((b) 0 0 0 0) ((l 1) 0 0 -3 -37 ", 0), 0u)
      << show;
  m.Send("(dispstart)");
  bool kicked_off = false;
  for (int i = 0; i < 50 && !kicked_off; ++i) {
    kicked_off = m.ReceiveUntil("(show ").find("(pm 4)") != std::string::npos;  // kick_off_l
  }
  EXPECT_TRUE(kicked_off);
  m.Send("(dispfoul 0 0 1)");
  EXPECT_FALSE(m.ReceiveUntil("(msg ").empty()) << "an unsupported command is answered";
  m.Send("(dispbye)");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  server_->Stop();
  thread_.join();
  EXPECT_EQ(server_->stats().monitors, 1u);
}

}  // namespace
}  // namespace mimic::server

namespace mimic::server {
namespace {

// An online coach connects on server::olcoach_port for a team that has players, gets its replies
// from a port of its own, and changes a player's type; the player hears of it.
TEST_F(UdpServerTest, AnOnlineCoachConnectsAndSubstitutes) {
  soccer::ServerParams p;
  p.synch_mode = false;
  p.coach = true;
  p.olcoach_port = 0;
  Start(p);
  Client a(server_->player_port()), coach(server_->olcoach_port());
  coach.Send("(init A (version 19))");
  EXPECT_EQ(coach.Receive(), "(error no_such_team)") << "no team A yet";
  a.Send("(init A (version 19))");
  EXPECT_EQ(a.Receive(), "(init l 1 before_kick_off)");
  Client coach2(server_->olcoach_port());
  coach2.Send("(init A Boss (version 19))");
  EXPECT_EQ(coach2.Receive(), "(init l ok)");
  EXPECT_NE(coach2.reply_port(), server_->olcoach_port());
  EXPECT_FALSE(coach2.ReceiveUntil("(player_type (id 17)").empty());
  coach2.Send("(change_player_type 1 4)");
  EXPECT_EQ(coach2.ReceiveUntil("(ok change_player_type"), "(ok change_player_type 1 4)");
  EXPECT_EQ(a.ReceiveUntil("(change_player_type"), "(change_player_type 1 4)");
  coach2.Send("(bye)");
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  server_->Stop();
  thread_.join();
  EXPECT_EQ(server_->match().world().player(0).type, 4);
}

}  // namespace
}  // namespace mimic::server
