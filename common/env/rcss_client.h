// The rcssserver client: UDP connections of a player and of the trainer to any rcssserver 19
// compatible server (mimic-server or a real rcssserver) in synch mode. It does the init
// handshake, follows the dedicated reply port, parses sense_body / fullstate / see_global with
// the codec (and see, when asked: ConnectOptions::see), reads server_param into
// soccer::ServerParams (the announced values, C4), and sends commands followed by (done).
//
// Thread safety: none; one object per thread.
#pragma once

#include <netinet/in.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/status.h"
#include "common/rcss/codec.h"
#include "common/soccer/server_params.h"

namespace mimic::env {

// A UDP socket that talks to a server's well-known port and then to whatever port replied.
class UdpLink {
 public:
  UdpLink() = default;
  ~UdpLink();
  UdpLink(UdpLink&& o) noexcept;
  UdpLink& operator=(UdpLink&& o) noexcept;
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;

  static Result<UdpLink> Open(const std::string& host, int port);
  // Sends `text` with the NUL terminator rcssserver expects.
  Status Send(std::string_view text);
  // The next datagram without its NULs, or nullopt after `timeout_ms`. The view is valid until
  // the next call. Replies switch the destination to the replying (dedicated) port.
  Result<std::optional<std::string_view>> Receive(int timeout_ms);

 private:
  int fd_ = -1;
  sockaddr_in server_{};
  std::vector<char> buffer_;
};

struct ConnectOptions {
  std::string host = "127.0.0.1";
  int port = 6000;
  double version = 15.0;
  int timeout_ms = 5000;
  // Players: parse see messages, and ask for them as HFO's agents do (librcsc's View_Synch):
  // (synch_see), then a narrow view (60 degrees, a see every cycle right after the step).
  bool see = false;
};

// A player connection.
class RcssPlayer {
 public:
  static Result<RcssPlayer> Connect(const ConnectOptions& options, const std::string& team, bool goalie);

  soccer::Side side() const { return side_; }
  int unum() const { return unum_; }
  const soccer::ServerParams& server_params() const { return params_; }
  // Reads until (think); the last sense_body and fullstate of that cycle are then available.
  // With quiet_ms > 0 it goes on reading until nothing has come for quiet_ms, so a cycle still in
  // flight is not missed (used once after connecting, see RcssEnvironment::Connect).
  Status AwaitThink(int timeout_ms, int quiet_ms = 0);
  // Reads what is queued without waiting; true when it held a (think): the server moved on
  // without us (its synch timeout), and the cycle read is the one to answer.
  Result<bool> TakeQueued();
  const rcss::Fullstate& fullstate() const { return fullstate_; }
  const rcss::SenseBody& sense_body() const { return sense_body_; }
  bool has_fullstate() const { return has_fullstate_; }
  // The see that came since the last call (with ConnectOptions::see), else null; valid until
  // the next read.
  const rcss::See* TakeSee();
  // The play mode as the player last heard it (the init reply, the referee's words, fullstate).
  soccer::PlayMode play_mode() const { return play_mode_; }
  // Sends `commands` (possibly empty) and (done) in one datagram.
  Status SendAndDone(std::string_view commands);
  // Leaves the game: the server takes the player off the field.
  Status Bye() { return link_.Send("(bye)"); }
  // Error or warning replies seen since the last call (for logs and tests).
  std::vector<std::string> TakeErrors();
  // What the trainer said (its (say MSG), heard as (hear T coach "MSG")) since the last call, in
  // order: how a player learns of an HFO trainer's trials (hfo_messages.h).
  std::vector<std::string> TakeHeard();

 private:
  UdpLink link_;
  soccer::Side side_ = soccer::Side::kLeft;
  int unum_ = 0;
  soccer::ServerParams params_;
  rcss::Fullstate fullstate_;
  rcss::SenseBody sense_body_;
  bool has_fullstate_ = false;
  bool parse_see_ = false;
  std::string see_text_;  // the see's names are views into it
  rcss::SexpDocument see_scratch_;
  rcss::See see_;
  bool see_fresh_ = false;
  soccer::PlayMode play_mode_ = soccer::PlayMode::kBeforeKickOff;
  rcss::SexpDocument scratch_;
  rcss::ServerMessage message_;
  std::vector<std::string> errors_;
  std::vector<std::string> heard_;
  std::string send_buffer_;

  // Takes message_ (parsed from `datagram`) in; true when it is a (think).
  bool Absorb(std::string_view datagram);
};

// The trainer (offline coach) connection, eye on.
class RcssTrainer {
 public:
  // With `taken`, *taken says whether the server refused because another trainer holds its port
  // ((error already_have_offline_coach): an HFO launcher's trainer is running the trials).
  static Result<RcssTrainer> Connect(const ConnectOptions& options, bool* taken = nullptr);

  const soccer::ServerParams& server_params() const { return params_; }
  // Sends one command (rcssserver's trainer reads one command per datagram); its reply is read
  // with the cycle's messages and any error is kept for TakeErrors().
  Status Command(std::string_view command);
  Status Done() { return link_.Send("(done)"); }
  // Lets the trainer port go, so the server takes the next run's trainer (mimic-server; a real
  // rcssserver answers (error unknown_command) and keeps the port taken).
  Status Bye() { return link_.Send("(bye)"); }
  // Reads until (think); the cycle's see_global is then available. quiet_ms: see RcssPlayer.
  Status AwaitThink(int timeout_ms, int quiet_ms = 0);
  Result<bool> TakeQueued();  // see RcssPlayer
  const rcss::CoachVisual& see_global() const { return see_global_; }
  std::vector<std::string> TakeErrors();

 private:
  UdpLink link_;
  soccer::ServerParams params_;
  rcss::CoachVisual see_global_;
  rcss::SexpDocument scratch_;
  rcss::ServerMessage message_;
  std::vector<std::string> errors_;

  bool Absorb(std::string_view datagram);  // see RcssPlayer
};

// Reads a server_param message into `params` (unknown names are ignored: they only echo).
void ApplyServerParam(const rcss::ParamMessage& message, soccer::ServerParams* params);

}  // namespace mimic::env
