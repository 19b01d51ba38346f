// UdpServer: mimic-server's transport. It owns the sockets (player port, trainer port and one
// dedicated reply socket per client, as rcssserver has) and the clock, and runs Match in synch
// mode (step as soon as every player and an eye-on trainer sent (done), 1.25 s timeout) or in real
// time (a step every simulator_step ms, commands acting on receipt).
//
// Hostile input never stops it: oversized datagrams, datagrams from unknown addresses to a
// client's dedicated port and unparsable commands are answered with rcssserver's error or dropped,
// counted and logged (rate-limited).
#pragma once

#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/uio.h>

#include <array>
#include <atomic>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/status.h"
#include "sim/protocol/match.h"
#include "sim/server/game_log_files.h"

namespace mimic::server {

struct UdpServerOptions {
  soccer::ServerParams params;  // port, coach_port, synch_mode, ...
  std::string bind_address = "127.0.0.1";
  uint64_t seed = 1;               // the simulator's generator
  size_t max_datagram_bytes = 8192;  // rcssserver's buffer (it crashes beyond; mimic refuses)
  double synch_timeout_s = 1.25;   // synch mode: how long to wait for every (done)
  bool idle_before_kick_off = true;  // synch mode: 50 ms per cycle until the first kick-off
  double stats_interval_s = 10.0;  // a counters log line every so often (0: never)
  // Synch mode: poll the sockets without sleeping for up to this long before blocking. A
  // sleep/wake pair costs tens of microseconds in a VM; spinning briefly keeps the (think) ->
  // (done) round trip short. 0 disables.
  int spin_us = 200;
  // A client (player or trainer) that has sent nothing for this long is let go: a player leaves
  // the field and frees its number, the trainer its port (event=client_silent). rcssserver
  // keeps silent clients forever; then a crashed client stalls a synch-mode server for good.
  // 0: never.
  double client_timeout_s = 30.0;
  // Players get rcssserver's see messages. false (--no-see, a mimic extension) sends none: a
  // training back end whose clients play on fullstate saves building and sending them.
  bool see = true;
};

struct UdpServerStats {
  uint64_t cycles = 0;
  uint64_t datagrams_in = 0;
  uint64_t datagrams_out = 0;
  uint64_t oversized_dropped = 0;
  uint64_t foreign_dropped = 0;   // to a dedicated port from another address
  uint64_t send_errors = 0;
  uint64_t missed_cycles = 0;     // synch timeouts
  uint64_t clients_left = 0;      // (bye) from a player or the trainer
  uint64_t clients_silent = 0;    // let go after client_timeout_s without a datagram
  uint64_t monitors = 0;          // monitors that connected ((dispinit version 3..5))
};

class UdpServer {
 public:
  // Binds the player and trainer ports. Port 0 picks free ports (tests); see player_port().
  static Result<std::unique_ptr<UdpServer>> Create(const UdpServerOptions& options);
  ~UdpServer();
  UdpServer(const UdpServer&) = delete;
  UdpServer& operator=(const UdpServer&) = delete;

  int player_port() const { return player_port_; }
  int coach_port() const { return coach_port_; }
  int olcoach_port() const { return olcoach_port_; }  // 0 when it could not be bound

  // Runs until Stop() or ShutdownRequested() (SIGINT/SIGTERM). Thread safety: Stop() may be
  // called from another thread; everything else from the running thread.
  Status Run();
  void Stop();
  // Runs at most `cycles` simulation steps (benchmarks and tests), then returns.
  Status RunCycles(uint64_t cycles);

  const UdpServerStats& stats() const { return stats_; }
  const protocol::Match& match() const { return match_; }
  // Closes the game and text logs (renamed by the result, as rcssserver at its end); Run() does
  // it when it returns. Returns their final paths.
  GameLogFiles::Paths CloseLogs();

 private:
  struct Peer {
    int fd = -1;          // the dedicated socket replies come from
    sockaddr_in addr{};   // where the client is
    bool connected = false;
    double last_heard = 0.0;  // Now() of its last datagram
  };

  explicit UdpServer(const UdpServerOptions& options);
  Status Open();
  Status Loop(uint64_t max_cycles);
  // Waits up to timeout_ms (0: not at all) for any socket to be readable, then reads one
  // datagram from each readable socket; returns how many it handled. One poll covers every
  // socket: a read per socket per spin cost 22 system calls with 22 players.
  int Drain(int timeout_ms);
  void HandleDatagram(int fd_index, const sockaddr_in& from, std::string_view data);
  void Send(const std::vector<protocol::Outgoing>& out, const sockaddr_in* new_client,
            int new_client_fd);
  // Sends one datagram now.
  void SendTo(int fd, const sockaddr_in& to, std::string_view text);
  // Queues a datagram (the text must live until Flush); Flush sends what is queued.
  void Queue(int fd, const sockaddr_in& to, std::string_view text);
  void Flush();
  Result<int> OpenDedicatedSocket();
  bool AllDone() const;
  void MaybeLogStats();
  void SynchCycle();
  void LogDrop(const char* what, const sockaddr_in& from);
  // Lets the player (or, for kTrainerSlot, the trainer) go: closes its socket, frees its slot.
  void Release(int slot, const char* reason);
  // Releases every client silent for client_timeout_s.
  void ReleaseSilentClients();
  static constexpr int kTrainerSlot = -1;
  // Monitors (rcssmonitor, soccerwindow2): (dispinit version N) on the player port; each gets a
  // dedicated socket, the parameters, then a show every step. Protocol 3-5 only (text).
  struct Monitor {
    Peer peer;
    int version = 5;
  };
  static constexpr size_t kMaxMonitors = 8;
  void ConnectMonitor(const sockaddr_in& from, std::string_view data);
  void ConnectOnlineCoach(const sockaddr_in& from, std::string_view data);
  void HandleOnlineCoach(int side_index, const sockaddr_in& from, std::string_view data);
  void HandleMonitor(size_t index, const sockaddr_in& from, std::string_view data);
  // After a step: the logs flushed, every monitor's show.
  void AfterStep();

  UdpServerOptions options_;
  protocol::Match match_;
  int player_fd_ = -1;
  int coach_fd_ = -1;
  int olcoach_fd_ = -1;
  int olcoach_port_ = 0;
  std::array<Peer, 2> coaches_{};  // the online coaches, left and right
  std::array<bool, 2> coach_done_{};
  int player_port_ = 0;
  int coach_port_ = 0;
  in_addr bind_addr_{};
  std::array<Peer, sim::kMaxPlayers> players_{};
  Peer trainer_;
  std::array<bool, sim::kMaxPlayers> done_{};
  bool trainer_done_ = false;
  std::vector<protocol::Outgoing> out_;
  std::vector<char> buffer_;
  struct QueuedDatagram {
    int fd;
    sockaddr_in to;
    std::string_view text;
  };
  std::vector<QueuedDatagram> outbox_;
  std::vector<size_t> order_;
  std::vector<iovec> iovecs_;
  std::vector<mmsghdr> headers_;
  std::atomic<bool> stop_{false};
  UdpServerStats stats_;
  double last_stats_time_ = 0.0;
  uint64_t dropped_logged_ = 0;
  bool kicked_off_ = false;
  std::unique_ptr<GameLogFiles> logs_;
  std::vector<Monitor> monitors_;
};

}  // namespace mimic::server
