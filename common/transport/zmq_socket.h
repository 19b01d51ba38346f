// The one wrapper over cppzmq. cppzmq throws on real errors and returns an empty optional on
// EAGAIN; here every error becomes a mimic::Status at this boundary, "nothing there" stays an empty
// optional (or false for a send), and the socket options that matter for mimic get documented
// defaults. Nothing else in mimic includes <zmq.hpp>.
//
// Thread safety: a Context is thread-safe. A Socket, a Message and a Poller are used by one thread
// at a time (a socket may move to another thread between uses).
#pragma once

#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>
#include <zmq.hpp>

#include "common/core/status.h"

namespace mimic::transport {

// The PUB/SUB topic frame of WeightSnapshot messages (learner -> evaluators).
inline constexpr std::string_view kSnapshotTopic = "snapshot";

// ---- Endpoints ----

// Where daemons bind when a flag gives only a port: loopback, so nothing is exposed by accident.
inline constexpr std::string_view kDefaultBindHost = "127.0.0.1";

// "tcp://host:port" (IPv6 hosts get brackets).
std::string TcpEndpoint(std::string_view host, int port);

// Normalizes an endpoint as a user writes it in a flag or config:
//   "5555"                          -> "tcp://<default_host>:5555"
//   "learner.lan:5555", "[::1]:5555" -> "tcp://learner.lan:5555", "tcp://[::1]:5555"
//   "tcp://h:p", "ipc://path", "inproc://name" -> unchanged, after checking them
// The port is 1..65535, or "*" (any free port, for Bind; read it back with LastEndpoint).
// kInvalidArgument naming what is wrong.
Result<std::string> ResolveEndpoint(std::string_view spec,
                                    std::string_view default_host = kDefaultBindHost);

struct TcpAddress {
  std::string host;  // without brackets
  int port = 0;      // 0 for "*"
};
// Splits "tcp://host:port"; kInvalidArgument for anything else.
Result<TcpAddress> ParseTcpEndpoint(std::string_view endpoint);

// Whether only this machine can reach the endpoint: tcp on a loopback host (127.0.0.0/8, ::1,
// "localhost"), ipc and inproc. False for "*", 0.0.0.0, interface names and any other host, so a
// daemon that binds there without CURVE can say that the network can reach it.
bool IsLoopbackOnly(std::string_view endpoint);

// ---- CURVE (encryption and server authentication; client authentication with a
//      CurveAuthenticator in curve.h) ----

struct CurveOptions {
  enum class Role { kNone, kServer, kClient };
  Role role = Role::kNone;
  // This socket's long-term secret key, Z85 (40 characters); its public key is derived.
  std::string secret_key;
  // kClient: the server's public key, Z85. A client with the wrong one never connects.
  std::string server_public_key;
  // kServer: the ZAP domain (ZMQ_ZAP_DOMAIN) under which a CurveAuthenticator looks up the
  // clients this socket admits, so one process can admit different clients on each socket.
  std::string zap_domain;
};

// ---- Sockets ----

// kReq and kRep exist for the ZAP handler (curve.h); mimic's streams do not use them. kXpub is
// a PUB that also receives its subscribers' (un)subscriptions as messages (a first byte 1 or 0,
// then the topic), every one of them (ZMQ_XPUB_VERBOSE), so it can greet a late subscriber.
enum class SocketType { kDealer, kRouter, kPub, kSub, kPush, kPull, kPair, kReq, kRep, kXpub };
const char* SocketTypeName(SocketType type);

// Whether a send or receive may block.
enum class Wait { kDontWait, kBlock };

struct SocketOptions {
  // ZMQ_LINGER: pending outgoing messages are dropped when the socket closes, so shutting down
  // never hangs on an absent peer (acks and resends make delivery reliable, not lingering).
  int linger_ms = 0;
  // ZMQ_SNDHWM / ZMQ_RCVHWM: messages queued per peer before sends would block (or a PUB drops).
  int send_hwm = 1000;
  int recv_hwm = 1000;
  // Largest frame accepted. Over tcp ZMQ_MAXMSGSIZE drops a peer that sends a larger one before
  // it is buffered; Recv checks every frame too (inproc bypasses ZMQ_MAXMSGSIZE).
  int64_t max_frame_bytes = 64 << 20;
  // Recv refuses a message with more frames (mimic's messages have at most 3).
  size_t max_frames = 8;
  // ROUTER: a send to a routing id with no connected peer fails (kUnavailable) instead of being
  // dropped silently (ZMQ_ROUTER_MANDATORY).
  bool router_mandatory = true;
  // ROUTER: a new connection with a routing id already in use takes it over (an actor restarted
  // before its old connection timed out) instead of being refused (ZMQ_ROUTER_HANDOVER).
  bool router_handover = true;
  // ZMTP heartbeats (tcp): ping every interval, drop the connection after timeout without traffic;
  // ttl asks the peer to drop us after that long. 0 leaves a setting off.
  int heartbeat_interval_ms = 0;
  int heartbeat_timeout_ms = 0;
  int heartbeat_ttl_ms = 0;
  // Reconnection after a lost connection: the first wait, doubled up to the max.
  int reconnect_interval_ms = 100;
  int reconnect_interval_max_ms = 5000;
  // ZMQ_IMMEDIATE: queue messages only on completed connections, so with no learner reachable a
  // DEALER's send would block instead of filling a pipe nobody reads.
  bool immediate = false;
  // ZMQ_ROUTING_ID (DEALER): the identity a ROUTER sees; empty lets libzmq pick a random one.
  std::string routing_id;
  CurveOptions curve;
};

// A multipart message. Frames are zmq messages, so receiving and sending owned strings do not
// copy.
class Message {
 public:
  Message() = default;
  Message(std::initializer_list<std::string_view> frames);
  Message(Message&&) noexcept = default;
  Message& operator=(Message&&) noexcept = default;

  size_t size() const { return frames_.size(); }
  bool empty() const { return frames_.empty(); }
  // REQUIRES i < size(). Valid while this message lives and is not changed.
  std::string_view frame(size_t i) const {
    return {static_cast<const char*>(frames_[i].data()), frames_[i].size()};
  }
  size_t total_bytes() const;
  // Appends a copy of bytes.
  void Add(std::string_view bytes);
  // Appends bytes without copying them (zmq frees them once sent).
  void Add(std::string&& bytes);
  void Clear() { frames_.clear(); }

 private:
  friend class Socket;
  std::vector<zmq::message_t> frames_;
};

class Context {
 public:
  explicit Context(int io_threads = 1);
  // REQUIRES every Socket (and CurveAuthenticator) of this context is destroyed first: zmq waits
  // for them.
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // Makes every blocking call on this context's sockets return kUnavailable from now on.
  void Shutdown();

 private:
  friend class Socket;
  zmq::context_t context_;
};

class Socket {
 public:
  // kInvalidArgument for a bad option (e.g. a malformed CURVE key), kUnimplemented for CURVE
  // without libzmq support, kUnavailable after Context::Shutdown.
  static Result<Socket> Create(Context& context, SocketType type,
                               const SocketOptions& options = {});
  Socket(Socket&&) noexcept = default;
  Socket& operator=(Socket&&) noexcept = default;
  ~Socket() = default;  // closes; linger_ms applies

  // Endpoint forms as ResolveEndpoint returns them. kInvalidArgument for a malformed one,
  // kUnavailable when the address is in use.
  Status Bind(const std::string& endpoint);
  Status Connect(const std::string& endpoint);
  Status Unbind(const std::string& endpoint);
  Status Disconnect(const std::string& endpoint);
  // The endpoint last bound or connected, with the real port after binding "tcp://h:*".
  Result<std::string> LastEndpoint() const;
  // SUB: receive messages whose first frame starts with prefix ("" for all).
  Status Subscribe(std::string_view prefix);
  Status Unsubscribe(std::string_view prefix);

  // Sends every frame of msg as one message. true: queued (msg is left empty). false: it would
  // block (EAGAIN: the high-water mark is reached or no peer is connected) and msg is unchanged.
  // kUnavailable: a ROUTER with router_mandatory has no peer with the routing id in frame 0 (msg
  // unchanged), or the context was shut down. kInvalidArgument for an empty message.
  Result<bool> Send(Message& msg, Wait wait = Wait::kDontWait);
  // Send of copies of frames.
  Result<bool> Send(std::initializer_list<std::string_view> frames, Wait wait = Wait::kDontWait);

  // Receives one whole message. Empty optional: nothing there (EAGAIN) or a signal interrupted a
  // blocking receive (check ShutdownRequested()). kInvalidArgument when the message has more than
  // max_frames frames or a frame above max_frame_bytes: the whole message is consumed and dropped,
  // so the socket stays usable. kUnavailable after Context::Shutdown.
  Result<std::optional<Message>> Recv(Wait wait = Wait::kDontWait);
  // Waits up to timeout (negative: forever) for a message, then Recv.
  Result<std::optional<Message>> Recv(std::chrono::milliseconds timeout);

  SocketType type() const { return type_; }

 private:
  friend class Poller;
  Socket(zmq::socket_t socket, SocketType type, const SocketOptions& options);

  zmq::socket_t socket_;
  SocketType type_;
  int64_t max_frame_bytes_;
  size_t max_frames_;
};

// Waits on sockets and plain file descriptors (e.g. mimic::ShutdownFd(), so a daemon blocked in a
// poll wakes at once on SIGINT/SIGTERM).
class Poller {
 public:
  static constexpr short kIn = ZMQ_POLLIN;
  static constexpr short kOut = ZMQ_POLLOUT;

  // Adds an item and returns its index for Ready(). REQUIRES socket outlives its use here.
  size_t Add(Socket& socket, short events = kIn);
  size_t AddFd(int fd, short events = kIn);
  // Waits until an item is ready or timeout passes (negative: forever). Returns how many items are
  // ready: 0 on timeout or when a signal interrupted the wait. kUnavailable after
  // Context::Shutdown.
  Result<int> Wait(std::chrono::milliseconds timeout);
  // Whether item index had any of events after the last Wait.
  bool Ready(size_t index, short events = kIn) const { return items_[index].revents & events; }
  size_t size() const { return items_.size(); }

 private:
  std::vector<zmq_pollitem_t> items_;
};

}  // namespace mimic::transport
