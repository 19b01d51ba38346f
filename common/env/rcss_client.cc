#include "common/env/rcss_client.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace mimic::env {
namespace {

using Clock = std::chrono::steady_clock;

int RemainingMs(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return left > 0 ? static_cast<int>(left) : 0;
}

std::string ValueText(const rcss::ParamValue& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::string>) {
          return x;
        } else if constexpr (std::is_same_v<T, bool>) {
          return x ? "1" : "0";
        } else if constexpr (std::is_same_v<T, double>) {
          std::string s;
          rcss::AppendDoubleShortest(x, &s);
          return s;
        } else {
          return std::to_string(x);
        }
      },
      v);
}

bool IsErrorOrWarning(const rcss::ServerMessage& m) {
  return std::holds_alternative<rcss::ErrorMessage>(m) || std::holds_alternative<rcss::WarningMessage>(m);
}

std::string ErrorText(const rcss::ServerMessage& m) {
  if (const auto* e = std::get_if<rcss::ErrorMessage>(&m)) return "(error " + e->text + ")";
  if (const auto* w = std::get_if<rcss::WarningMessage>(&m)) return "(warning " + w->text + ")";
  return "";
}

}  // namespace

// ---- UdpLink ---------------------------------------------------------------------------------

UdpLink::~UdpLink() {
  if (fd_ >= 0) close(fd_);
}

UdpLink::UdpLink(UdpLink&& o) noexcept : fd_(o.fd_), server_(o.server_), buffer_(std::move(o.buffer_)) {
  o.fd_ = -1;
}

UdpLink& UdpLink::operator=(UdpLink&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) close(fd_);
    fd_ = o.fd_;
    server_ = o.server_;
    buffer_ = std::move(o.buffer_);
    o.fd_ = -1;
  }
  return *this;
}

Result<UdpLink> UdpLink::Open(const std::string& host, int port) {
  UdpLink link;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || !res) {
    return Status::InvalidArgument("cannot resolve host '" + host + "'");
  }
  link.server_ = *reinterpret_cast<sockaddr_in*>(res->ai_addr);
  freeaddrinfo(res);
  link.server_.sin_port = htons(static_cast<uint16_t>(port));
  link.fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (link.fd_ < 0) return Status::IoError(std::string("socket: ") + std::strerror(errno));
  const int size = 1 << 20;
  setsockopt(link.fd_, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
  link.buffer_.resize(65536);
  return link;
}

Status UdpLink::Send(std::string_view text) {
  std::string d(text);
  d.push_back('\0');
  if (sendto(fd_, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&server_), sizeof server_) < 0) {
    return Status::Unavailable(std::string("send: ") + std::strerror(errno));
  }
  return Status::Ok();
}

Result<std::optional<std::string_view>> UdpLink::Receive(int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int r = poll(&p, 1, timeout_ms);
  if (r < 0 && errno != EINTR) return Status::IoError(std::string("poll: ") + std::strerror(errno));
  if (r <= 0) return std::optional<std::string_view>();
  sockaddr_in from{};
  socklen_t len = sizeof from;
  const ssize_t n = recvfrom(fd_, buffer_.data(), buffer_.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
  if (n < 0) return Status::Unavailable(std::string("receive: ") + std::strerror(errno));
  server_ = from;
  std::string_view s(buffer_.data(), static_cast<size_t>(n));
  while (!s.empty() && s.back() == '\0') s.remove_suffix(1);
  return std::optional<std::string_view>(s);
}

// ---- parameters ------------------------------------------------------------------------------

void ApplyServerParam(const rcss::ParamMessage& message, soccer::ServerParams* params) {
  for (const rcss::Param& p : message.params) {
    // Only the names mimic simulates matter to an agent; the rest are echoes.
    (void)soccer::SetServerParam(*params, p.name, ValueText(p.value));
  }
}

// ---- player ----------------------------------------------------------------------------------

Result<RcssPlayer> RcssPlayer::Connect(const ConnectOptions& options, const std::string& team, bool goalie) {
  auto link = UdpLink::Open(options.host, options.port);
  if (!link.ok()) return link.status();
  RcssPlayer p;
  p.link_ = std::move(*link);
  std::string init = "(init " + team + " (version " + std::to_string(static_cast<int>(options.version)) + ")";
  if (goalie) init += " (goalie)";
  init += ")";
  MIMIC_RETURN_IF_ERROR(p.link_.Send(init));
  const auto deadline = Clock::now() + std::chrono::milliseconds(options.timeout_ms);
  bool have_init = false, have_params = false;
  while (!(have_init && have_params)) {
    auto d = p.link_.Receive(RemainingMs(deadline));
    if (!d.ok()) return d.status();
    if (!d->has_value()) {
      return Status::Unavailable("no init reply from " + options.host + ":" + std::to_string(options.port) +
                                 " (is a server running there?)");
    }
    if (!rcss::ParseServerMessage(**d, &p.scratch_, &p.message_).ok()) continue;
    if (const auto* r = std::get_if<rcss::InitReply>(&p.message_)) {
      p.side_ = r->side;
      p.unum_ = r->unum;
      p.play_mode_ = r->mode;
      have_init = true;
    } else if (const auto* m = std::get_if<rcss::ParamMessage>(&p.message_)) {
      if (m->group == rcss::ParamGroup::kServer) {
        ApplyServerParam(*m, &p.params_);
        have_params = true;
      }
    } else if (IsErrorOrWarning(p.message_)) {
      return Status::FailedPrecondition("the server refused " + init + ": " + ErrorText(p.message_));
    }
  }
  if (options.see) {
    p.parse_see_ = true;
    MIMIC_RETURN_IF_ERROR(p.link_.Send("(synch_see)"));
    MIMIC_RETURN_IF_ERROR(p.link_.Send("(change_view narrow)"));
  }
  return p;
}

namespace {

// Reads one cycle's datagrams, handing each parsed message to `absorb` (true for a (think)): waits
// up to wait_ms for a (think), then takes what is queued or arrives within quiet_ms. After a
// (think) it does not wait for more: if the server timed out on us a newer cycle may be queued,
// and answering an old (think) would leave us a cycle behind for good. Returns whether a (think)
// came. Unparsable datagrams are skipped.
template <typename Absorb>
Result<bool> ReadCycle(UdpLink& link, rcss::SexpDocument& scratch, rcss::ServerMessage& message, int wait_ms,
                       int quiet_ms, Absorb absorb) {
  const auto deadline = Clock::now() + std::chrono::milliseconds(wait_ms);
  bool thought = false;
  for (;;) {
    auto d = link.Receive(thought ? quiet_ms : RemainingMs(deadline));
    if (!d.ok()) return d.status();
    if (!d->has_value()) return thought;
    if (!rcss::ParseServerMessage(**d, &scratch, &message).ok()) continue;
    thought |= absorb(**d);
  }
}

}  // namespace

Status RcssPlayer::AwaitThink(int timeout_ms, int quiet_ms) {
  auto thought = ReadCycle(link_, scratch_, message_, timeout_ms, quiet_ms,
                           [this](std::string_view d) { return Absorb(d); });
  if (!thought.ok()) return thought.status();
  if (!*thought) return Status::Unavailable("no (think) from the server within " + std::to_string(timeout_ms) + " ms");
  return Status::Ok();
}

Result<bool> RcssPlayer::TakeQueued() {
  return ReadCycle(link_, scratch_, message_, 0, 0,
                   [this](std::string_view d) { return Absorb(d); });
}

bool RcssPlayer::Absorb(std::string_view datagram) {
  if (std::holds_alternative<rcss::Think>(message_)) return true;
  if (auto* f = std::get_if<rcss::Fullstate>(&message_)) {
    fullstate_ = *f;
    has_fullstate_ = true;
    play_mode_ = f->mode;
  } else if (auto* s = std::get_if<rcss::SenseBody>(&message_)) {
    sense_body_ = *s;
  } else if (auto* o = std::get_if<rcss::OtherMessage>(&message_);
             o && parse_see_ && o->name == "see") {
    see_text_.assign(datagram);
    if (rcss::ParseSee(see_text_, &see_scratch_, &see_).ok()) {
      see_fresh_ = true;
    } else {
      errors_.push_back("(unparsable see)");
    }
  } else if (auto* h = std::get_if<rcss::Hear>(&message_)) {
    // The offline coach is "coach" in rcssserver 19; older servers called it "referee" (whose
    // play-mode words match no trainer message, so keeping them is harmless).
    const bool trainer =
        h->sender == rcss::Hear::Sender::kCoach || h->sender == rcss::Hear::Sender::kReferee;
    if (trainer && h->message) heard_.push_back(*h->message);
    if (h->sender == rcss::Hear::Sender::kReferee && h->message) {
      if (const auto mode = rcss::ParsePlayMode(*h->message)) play_mode_ = *mode;
    }
  } else if (IsErrorOrWarning(message_)) {
    errors_.push_back(ErrorText(message_));
  }
  return false;
}

const rcss::See* RcssPlayer::TakeSee() {
  if (!see_fresh_) return nullptr;
  see_fresh_ = false;
  return &see_;
}

std::vector<std::string> RcssPlayer::TakeHeard() {
  std::vector<std::string> out;
  out.swap(heard_);
  return out;
}

Status RcssPlayer::SendAndDone(std::string_view commands) {
  send_buffer_.assign(commands);
  send_buffer_ += "(done)";
  return link_.Send(send_buffer_);
}

std::vector<std::string> RcssPlayer::TakeErrors() {
  std::vector<std::string> out;
  out.swap(errors_);
  return out;
}

// ---- trainer ---------------------------------------------------------------------------------

Result<RcssTrainer> RcssTrainer::Connect(const ConnectOptions& options, bool* taken) {
  if (taken) *taken = false;
  auto link = UdpLink::Open(options.host, options.port);
  if (!link.ok()) return link.status();
  RcssTrainer t;
  t.link_ = std::move(*link);
  MIMIC_RETURN_IF_ERROR(t.link_.Send("(init (version " + std::to_string(static_cast<int>(options.version)) + "))"));
  const auto deadline = Clock::now() + std::chrono::milliseconds(options.timeout_ms);
  bool have_init = false, have_params = false;
  while (!(have_init && have_params)) {
    auto d = t.link_.Receive(RemainingMs(deadline));
    if (!d.ok()) return d.status();
    if (!d->has_value()) {
      return Status::Unavailable("no trainer init reply from " + options.host + ":" + std::to_string(options.port));
    }
    if (!rcss::ParseServerMessage(**d, &t.scratch_, &t.message_).ok()) continue;
    if (std::holds_alternative<rcss::TrainerInitReply>(t.message_)) {
      have_init = true;
    } else if (const auto* m = std::get_if<rcss::ParamMessage>(&t.message_)) {
      if (m->group == rcss::ParamGroup::kServer) {
        ApplyServerParam(*m, &t.params_);
        have_params = true;
      }
    } else if (IsErrorOrWarning(t.message_)) {
      const std::string error = ErrorText(t.message_);
      if (error == "(error already_have_offline_coach)") {
        if (taken) *taken = true;
        return Status::FailedPrecondition("another trainer holds " + options.host + ":" +
                                          std::to_string(options.port) + " " + error);
      }
      return Status::FailedPrecondition("the server refused the trainer: " + error +
                                        " (start it with server::coach=true)");
    }
  }
  MIMIC_RETURN_IF_ERROR(t.link_.Send("(eye on)"));
  return t;
}

Status RcssTrainer::Command(std::string_view command) { return link_.Send(command); }

Status RcssTrainer::AwaitThink(int timeout_ms, int quiet_ms) {
  auto thought = ReadCycle(link_, scratch_, message_, timeout_ms, quiet_ms,
                           [this](std::string_view d) { return Absorb(d); });
  if (!thought.ok()) return thought.status();
  if (!*thought) return Status::Unavailable("no (think) for the trainer within " + std::to_string(timeout_ms) + " ms");
  return Status::Ok();
}

Result<bool> RcssTrainer::TakeQueued() {
  return ReadCycle(link_, scratch_, message_, 0, 0,
                   [this](std::string_view d) { return Absorb(d); });
}

bool RcssTrainer::Absorb(std::string_view /*datagram*/) {
  if (std::holds_alternative<rcss::Think>(message_)) return true;
  if (auto* v = std::get_if<rcss::CoachVisual>(&message_)) {
    if (!v->look) see_global_ = *v;
  } else if (IsErrorOrWarning(message_)) {
    errors_.push_back(ErrorText(message_));
  }
  return false;
}

std::vector<std::string> RcssTrainer::TakeErrors() {
  std::vector<std::string> out;
  out.swap(errors_);
  return out;
}

}  // namespace mimic::env
