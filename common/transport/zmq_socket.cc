#include "common/transport/zmq_socket.h"

#include <cerrno>
#include <charconv>

#include "common/transport/curve.h"

namespace mimic::transport {
namespace {

Status ZmqError(std::string_view op, const zmq::error_t& e) {
  std::string m = std::string(op) + ": " + e.what();
  switch (e.num()) {
    case ETERM:
      return Status::Unavailable(m + " (context shut down)");
    case EHOSTUNREACH:
      return Status::Unavailable(m + " (no peer with that routing id)");
    case EADDRINUSE:
    case ECONNREFUSED:
    case ENOTSOCK:
      return Status::Unavailable(std::move(m));
    case EINVAL:
    case EPROTONOSUPPORT:
    case ENOCOMPATPROTO:
    case EADDRNOTAVAIL:
    case ENODEV:
    case EFAULT:
      return Status::InvalidArgument(std::move(m));
    default:
      return Status::IoError(std::move(m));
  }
}

zmq::socket_type ToZmq(SocketType type) {
  switch (type) {
    case SocketType::kDealer:
      return zmq::socket_type::dealer;
    case SocketType::kRouter:
      return zmq::socket_type::router;
    case SocketType::kPub:
      return zmq::socket_type::pub;
    case SocketType::kSub:
      return zmq::socket_type::sub;
    case SocketType::kPush:
      return zmq::socket_type::push;
    case SocketType::kPull:
      return zmq::socket_type::pull;
    case SocketType::kPair:
      return zmq::socket_type::pair;
    case SocketType::kReq:
      return zmq::socket_type::req;
    case SocketType::kRep:
      return zmq::socket_type::rep;
    case SocketType::kXpub:
      return zmq::socket_type::xpub;
  }
  return zmq::socket_type::pair;
}

bool AllDigits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

// A port: "*" (0) or 1..65535.
Result<int> ParsePort(std::string_view s, std::string_view spec) {
  if (s == "*") return 0;
  int port = 0;
  if (!AllDigits(s) || s.size() > 5 ||
      std::from_chars(s.data(), s.data() + s.size(), port).ec != std::errc() || port < 1 ||
      port > 65535) {
    return Status::InvalidArgument("endpoint '" + std::string(spec) + "': port '" + std::string(s) +
                                   "' is not 1..65535 or *");
  }
  return port;
}

// "host:port" or "[v6]:port".
Result<TcpAddress> ParseHostPort(std::string_view s, std::string_view spec) {
  TcpAddress a;
  std::string_view port;
  if (!s.empty() && s.front() == '[') {
    size_t close = s.find(']');
    if (close == std::string_view::npos || close + 1 >= s.size() || s[close + 1] != ':') {
      return Status::InvalidArgument("endpoint '" + std::string(spec) +
                                     "': expected [ipv6-address]:port");
    }
    a.host = std::string(s.substr(1, close - 1));
    port = s.substr(close + 2);
  } else {
    size_t colon = s.rfind(':');
    if (colon == std::string_view::npos) {
      return Status::InvalidArgument("endpoint '" + std::string(spec) + "': expected host:port");
    }
    a.host = std::string(s.substr(0, colon));
    port = s.substr(colon + 1);
    if (a.host.find(':') != std::string::npos) {
      return Status::InvalidArgument("endpoint '" + std::string(spec) +
                                     "': put an IPv6 address in brackets, [addr]:port");
    }
  }
  if (a.host.empty()) {
    return Status::InvalidArgument("endpoint '" + std::string(spec) + "': empty host");
  }
  auto p = ParsePort(port, spec);
  if (!p.ok()) return p.status();
  a.port = *p;
  return a;
}

std::string FormatTcp(std::string_view host, std::string_view port) {
  const bool v6 = host.find(':') != std::string_view::npos;
  std::string e = "tcp://";
  if (v6) e += '[';
  e += host;
  if (v6) e += ']';
  e += ':';
  e += port;
  return e;
}

Status SetCurve(zmq::socket_t& s, const CurveOptions& c) {
  if (c.role == CurveOptions::Role::kNone) return Status::Ok();
  if (!CurveAvailable()) {
    return Status::Unimplemented("CURVE requested but this libzmq was built without it");
  }
  auto pub = CurvePublicKey(c.secret_key);
  if (!pub.ok()) return pub.status();
  if (c.role == CurveOptions::Role::kServer) {
    s.set(zmq::sockopt::curve_server, true);
    if (!c.zap_domain.empty()) s.set(zmq::sockopt::zap_domain, c.zap_domain);
  } else {
    MIMIC_RETURN_IF_ERROR(ValidateCurveKey(c.server_public_key, "server public key"));
    s.set(zmq::sockopt::curve_serverkey, c.server_public_key);
  }
  s.set(zmq::sockopt::curve_publickey, *pub);
  s.set(zmq::sockopt::curve_secretkey, c.secret_key);
  return Status::Ok();
}

}  // namespace

std::string TcpEndpoint(std::string_view host, int port) {
  return FormatTcp(host, std::to_string(port));
}

Result<TcpAddress> ParseTcpEndpoint(std::string_view endpoint) {
  constexpr std::string_view kTcp = "tcp://";
  if (endpoint.substr(0, kTcp.size()) != kTcp) {
    return Status::InvalidArgument("endpoint '" + std::string(endpoint) + "' is not tcp://");
  }
  return ParseHostPort(endpoint.substr(kTcp.size()), endpoint);
}

bool IsLoopbackOnly(std::string_view endpoint) {
  if (endpoint.substr(0, 6) == "ipc://" || endpoint.substr(0, 9) == "inproc://") return true;
  auto a = ParseTcpEndpoint(endpoint);
  if (!a.ok()) return false;
  const std::string& h = a->host;
  if (h == "localhost" || h == "::1") return true;
  // 127.0.0.0/8: four dotted decimal parts, the first 127.
  if (h.rfind("127.", 0) != 0) return false;
  int parts = 2;  // "127" and the one after its dot
  for (size_t i = 4; i < h.size(); ++i) {
    if (h[i] == '.') {
      if (h[i - 1] == '.' || ++parts > 4) return false;
    } else if (h[i] < '0' || h[i] > '9') {
      return false;
    }
  }
  return parts == 4 && h.back() != '.';
}

Result<std::string> ResolveEndpoint(std::string_view spec, std::string_view default_host) {
  if (spec.empty()) return Status::InvalidArgument("empty endpoint");
  size_t scheme_end = spec.find("://");
  if (scheme_end != std::string_view::npos) {
    std::string_view scheme = spec.substr(0, scheme_end);
    std::string_view rest = spec.substr(scheme_end + 3);
    if (scheme == "tcp") {
      auto a = ParseHostPort(rest, spec);
      if (!a.ok()) return a.status();
      return std::string(spec);
    }
    if (scheme == "ipc" || scheme == "inproc") {
      if (rest.empty()) {
        return Status::InvalidArgument("endpoint '" + std::string(spec) + "': empty address");
      }
      return std::string(spec);
    }
    return Status::InvalidArgument("endpoint '" + std::string(spec) + "': unsupported transport '" +
                                   std::string(scheme) + "' (tcp, ipc or inproc)");
  }
  if (AllDigits(spec) || spec == "*") {
    auto p = ParsePort(spec, spec);
    if (!p.ok()) return p.status();
    return FormatTcp(default_host, spec);
  }
  auto a = ParseHostPort(spec, spec);
  if (!a.ok()) return a.status();
  return FormatTcp(a->host, spec.substr(spec.rfind(':') + 1));
}

const char* SocketTypeName(SocketType type) {
  switch (type) {
    case SocketType::kDealer:
      return "dealer";
    case SocketType::kRouter:
      return "router";
    case SocketType::kPub:
      return "pub";
    case SocketType::kSub:
      return "sub";
    case SocketType::kPush:
      return "push";
    case SocketType::kPull:
      return "pull";
    case SocketType::kPair:
      return "pair";
    case SocketType::kReq:
      return "req";
    case SocketType::kRep:
      return "rep";
    case SocketType::kXpub:
      return "xpub";
  }
  return "unknown";
}

// ---- Message ----

Message::Message(std::initializer_list<std::string_view> frames) {
  frames_.reserve(frames.size());
  for (std::string_view f : frames) Add(f);
}

size_t Message::total_bytes() const {
  size_t n = 0;
  for (const auto& f : frames_) n += f.size();
  return n;
}

void Message::Add(std::string_view bytes) {
  frames_.emplace_back(bytes.data(), bytes.size());
}

void Message::Add(std::string&& bytes) {
  if (bytes.empty()) {
    frames_.emplace_back();
    return;
  }
  auto* owned = new std::string(std::move(bytes));
  frames_.emplace_back(
      owned->data(), owned->size(),
      [](void*, void* hint) { delete static_cast<std::string*>(hint); }, owned);
}

// ---- Context ----

Context::Context(int io_threads) : context_(io_threads) {
  // zmq_ctx_term must never wait for unsent messages (linger is 0 on our sockets anyway).
  context_.set(zmq::ctxopt::blocky, false);
}

Context::~Context() = default;

void Context::Shutdown() {
  context_.shutdown();
}

// ---- Socket ----

Socket::Socket(zmq::socket_t socket, SocketType type, const SocketOptions& options)
    : socket_(std::move(socket)),
      type_(type),
      max_frame_bytes_(options.max_frame_bytes),
      max_frames_(options.max_frames) {}

Result<Socket> Socket::Create(Context& context, SocketType type, const SocketOptions& o) {
  try {
    zmq::socket_t s(context.context_, ToZmq(type));
    s.set(zmq::sockopt::linger, o.linger_ms);
    s.set(zmq::sockopt::sndhwm, o.send_hwm);
    s.set(zmq::sockopt::rcvhwm, o.recv_hwm);
    s.set(zmq::sockopt::maxmsgsize, o.max_frame_bytes);
    s.set(zmq::sockopt::reconnect_ivl, o.reconnect_interval_ms);
    s.set(zmq::sockopt::reconnect_ivl_max, o.reconnect_interval_max_ms);
    s.set(zmq::sockopt::immediate, o.immediate);
    if (o.heartbeat_interval_ms > 0) s.set(zmq::sockopt::heartbeat_ivl, o.heartbeat_interval_ms);
    if (o.heartbeat_timeout_ms > 0) {
      s.set(zmq::sockopt::heartbeat_timeout, o.heartbeat_timeout_ms);
    }
    if (o.heartbeat_ttl_ms > 0) s.set(zmq::sockopt::heartbeat_ttl, o.heartbeat_ttl_ms);
    if (type == SocketType::kRouter) {
      s.set(zmq::sockopt::router_mandatory, o.router_mandatory);
      s.set(zmq::sockopt::router_handover, o.router_handover);
    }
    if (!o.routing_id.empty()) s.set(zmq::sockopt::routing_id, o.routing_id);
    if (type == SocketType::kXpub) s.set(zmq::sockopt::xpub_verbose, 1);
    MIMIC_RETURN_IF_ERROR(SetCurve(s, o.curve));
    return Socket(std::move(s), type, o);
  } catch (const zmq::error_t& e) {
    return ZmqError(std::string("create ") + SocketTypeName(type) + " socket", e);
  }
}

Status Socket::Bind(const std::string& endpoint) {
  try {
    socket_.bind(endpoint);
    return Status::Ok();
  } catch (const zmq::error_t& e) {
    return ZmqError("bind " + endpoint, e);
  }
}

Status Socket::Connect(const std::string& endpoint) {
  try {
    socket_.connect(endpoint);
    return Status::Ok();
  } catch (const zmq::error_t& e) {
    return ZmqError("connect " + endpoint, e);
  }
}

Status Socket::Unbind(const std::string& endpoint) {
  try {
    socket_.unbind(endpoint);
    return Status::Ok();
  } catch (const zmq::error_t& e) {
    return ZmqError("unbind " + endpoint, e);
  }
}

Status Socket::Disconnect(const std::string& endpoint) {
  try {
    socket_.disconnect(endpoint);
    return Status::Ok();
  } catch (const zmq::error_t& e) {
    return ZmqError("disconnect " + endpoint, e);
  }
}

Result<std::string> Socket::LastEndpoint() const {
  try {
    return socket_.get(zmq::sockopt::last_endpoint);
  } catch (const zmq::error_t& e) {
    return ZmqError("get last endpoint", e);
  }
}

Status Socket::Subscribe(std::string_view prefix) {
  try {
    socket_.set(zmq::sockopt::subscribe, prefix);
    return Status::Ok();
  } catch (const zmq::error_t& e) {
    return ZmqError("subscribe", e);
  }
}

Status Socket::Unsubscribe(std::string_view prefix) {
  try {
    socket_.set(zmq::sockopt::unsubscribe, prefix);
    return Status::Ok();
  } catch (const zmq::error_t& e) {
    return ZmqError("unsubscribe", e);
  }
}

Result<bool> Socket::Send(Message& msg, Wait wait) {
  if (msg.empty()) return Status::InvalidArgument("send of a message without frames");
  const zmq::send_flags base =
      wait == Wait::kDontWait ? zmq::send_flags::dontwait : zmq::send_flags::none;
  const size_t n = msg.frames_.size();
  try {
    for (size_t i = 0; i < n; ++i) {
      const zmq::send_flags flags = i + 1 < n ? base | zmq::send_flags::sndmore : base;
      if (!socket_.send(msg.frames_[i], flags)) {
        // libzmq admits or refuses a multipart message at its first frame.
        assert(i == 0);
        return false;
      }
    }
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR) return false;
    return ZmqError(std::string("send on ") + SocketTypeName(type_), e);
  }
  msg.frames_.clear();
  return true;
}

Result<bool> Socket::Send(std::initializer_list<std::string_view> frames, Wait wait) {
  Message msg(frames);
  return Send(msg, wait);
}

Result<std::optional<Message>> Socket::Recv(Wait wait) {
  Message msg;
  size_t frames = 0;
  std::string refused;  // why the message is dropped, once known
  try {
    zmq::message_t part;
    const zmq::recv_flags flags =
        wait == Wait::kDontWait ? zmq::recv_flags::dontwait : zmq::recv_flags::none;
    if (!socket_.recv(part, flags)) return std::optional<Message>();
    while (true) {
      ++frames;
      const bool more = part.more();
      if (refused.empty() && static_cast<int64_t>(part.size()) > max_frame_bytes_) {
        refused = "frame " + std::to_string(frames - 1) + " of " + std::to_string(part.size()) +
                  " bytes exceeds the limit of " + std::to_string(max_frame_bytes_);
      }
      if (refused.empty() && frames > max_frames_) {
        refused = "message has more than " + std::to_string(max_frames_) + " frames";
      }
      if (refused.empty()) msg.frames_.push_back(std::move(part));
      if (!more) break;
      // The remaining frames of a message arrive with its first, so this never blocks.
      part = zmq::message_t();
      [[maybe_unused]] auto got = socket_.recv(part, zmq::recv_flags::none);
    }
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR && frames == 0) return std::optional<Message>();
    return ZmqError(std::string("receive on ") + SocketTypeName(type_), e);
  }
  if (!refused.empty()) {
    return Status::InvalidArgument(std::string("refused message on ") + SocketTypeName(type_) +
                                   " socket: " + refused);
  }
  return std::optional<Message>(std::move(msg));
}

Result<std::optional<Message>> Socket::Recv(std::chrono::milliseconds timeout) {
  zmq_pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
  try {
    zmq::poll(&item, 1, timeout);
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR) return std::optional<Message>();
    return ZmqError("poll", e);
  }
  if (!(item.revents & ZMQ_POLLIN)) return std::optional<Message>();
  return Recv(Wait::kDontWait);
}

// ---- Poller ----

size_t Poller::Add(Socket& socket, short events) {
  items_.push_back(zmq_pollitem_t{socket.socket_.handle(), 0, events, 0});
  return items_.size() - 1;
}

size_t Poller::AddFd(int fd, short events) {
  items_.push_back(zmq_pollitem_t{nullptr, fd, events, 0});
  return items_.size() - 1;
}

Result<int> Poller::Wait(std::chrono::milliseconds timeout) {
  try {
    return zmq::poll(items_.data(), items_.size(), timeout);
  } catch (const zmq::error_t& e) {
    for (auto& item : items_) item.revents = 0;
    if (e.num() == EINTR) return 0;
    return ZmqError("poll", e);
  }
}

}  // namespace mimic::transport
