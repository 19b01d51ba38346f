#include "sim/server/udp_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <thread>

#include "common/core/logging.h"
#include "common/core/signals.h"

namespace mimic::server {
namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// "(bye)", allowing the NUL terminator and surrounding whitespace.
bool IsBye(std::string_view data) {
  const auto junk = [](char c) {
    return c == '\0' || c == ' ' || c == '\n' || c == '\r' || c == '\t';
  };
  while (!data.empty() && junk(data.front())) data.remove_prefix(1);
  while (!data.empty() && junk(data.back())) data.remove_suffix(1);
  return data == "(bye)";
}

bool SameAddress(const sockaddr_in& a, const sockaddr_in& b) {
  return a.sin_addr.s_addr == b.sin_addr.s_addr && a.sin_port == b.sin_port;
}

std::string AddressText(const sockaddr_in& a) {
  char ip[INET_ADDRSTRLEN] = "?";
  inet_ntop(AF_INET, &a.sin_addr, ip, sizeof ip);
  return std::string(ip) + ":" + std::to_string(ntohs(a.sin_port));
}

Result<int> BoundSocket(in_addr addr, int port) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return Status::IoError(std::string("socket: ") + std::strerror(errno));
  const int size = 1 << 20;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
  setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &size, sizeof size);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr = addr;
  sa.sin_port = htons(static_cast<uint16_t>(port));
  if (bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0) {
    const std::string err = std::strerror(errno);
    close(fd);
    return Status::Unavailable("bind to port " + std::to_string(port) + ": " + err);
  }
  return fd;
}

int LocalPort(int fd) {
  sockaddr_in sa{};
  socklen_t len = sizeof sa;
  getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len);
  return ntohs(sa.sin_port);
}

constexpr int kPlayerPort = -10;
constexpr int kCoachPort = -11;
constexpr int kTrainerSocket = -12;
constexpr int kOnlineCoachPort = -13;
constexpr int kOnlineCoachSocket0 = -20;  // the left coach's socket; the right's is -21
constexpr int kMonitorSocket0 = -1000;  // monitor i reads from source kMonitorSocket0 - i

// "(dispinit)" or "(dispinit version N)": the monitor protocol version (1 for the bare form);
// nullopt for anything else.
std::optional<double> DispinitVersion(std::string_view data) {
  while (!data.empty() && (data.back() == '\0' || data.back() == ' ' || data.back() == '\n')) {
    data.remove_suffix(1);
  }
  while (!data.empty() && data.front() == ' ') data.remove_prefix(1);
  if (data == "(dispinit)") return 1.0;
  constexpr std::string_view kPrefix = "(dispinit version ";
  if (data.rfind(kPrefix, 0) != 0 || data.back() != ')') return std::nullopt;
  const std::string number(data.substr(kPrefix.size(), data.size() - kPrefix.size() - 1));
  char* end = nullptr;
  const double v = std::strtod(number.c_str(), &end);
  if (number.empty() || *end != '\0') return std::nullopt;
  return v;
}

std::string_view Trimmed(std::string_view data) {
  while (!data.empty() && (data.back() == '\0' || data.back() == ' ' || data.back() == '\n')) {
    data.remove_suffix(1);
  }
  return data;
}

}  // namespace

UdpServer::UdpServer(const UdpServerOptions& options)
    : options_(options), match_(options.params, options.seed), buffer_(65536) {
  match_.visual().set_enabled(options.see);
}

UdpServer::~UdpServer() {
  CloseLogs();
  for (Monitor& m : monitors_) close(m.peer.fd);
  for (Peer& p : players_) {
    if (p.fd >= 0) close(p.fd);
  }
  if (trainer_.fd >= 0) close(trainer_.fd);
  if (player_fd_ >= 0) close(player_fd_);
  if (coach_fd_ >= 0) close(coach_fd_);
  if (olcoach_fd_ >= 0) close(olcoach_fd_);
  for (Peer& c : coaches_) {
    if (c.fd >= 0) close(c.fd);
  }
}

Result<std::unique_ptr<UdpServer>> UdpServer::Create(const UdpServerOptions& options) {
  std::unique_ptr<UdpServer> s(new UdpServer(options));
  MIMIC_RETURN_IF_ERROR(s->Open());
  auto settings = soccer::ReadLogSettings(options.params);
  if (!settings.ok()) return settings.status();
  auto logs = GameLogFiles::Create(*settings, options.params, s->match_.player_param_seed(),
                                   s->match_.player_types());
  if (!logs.ok()) return logs.status();
  s->logs_ = std::move(*logs);
  if (s->logs_->game_logging() || s->logs_->text_logging()) s->match_.AttachLog(s->logs_->log());
  return s;
}

Status UdpServer::Open() {
  if (inet_pton(AF_INET, options_.bind_address.c_str(), &bind_addr_) != 1) {
    return Status::InvalidArgument("bind address '" + options_.bind_address + "' is not an IPv4 address");
  }
  auto p = BoundSocket(bind_addr_, options_.params.port);
  if (!p.ok()) return p.status();
  player_fd_ = *p;
  auto c = BoundSocket(bind_addr_, options_.params.coach_port);
  if (!c.ok()) return c.status();
  coach_fd_ = *c;
  player_port_ = LocalPort(player_fd_);
  coach_port_ = LocalPort(coach_fd_);
  // The online coach port is not worth refusing to start for (rcssserver would): servers run
  // side by side for actors are started with their player and trainer ports only.
  auto o = BoundSocket(bind_addr_, options_.params.olcoach_port);
  if (o.ok()) {
    olcoach_fd_ = *o;
    olcoach_port_ = LocalPort(olcoach_fd_);
  } else {
    spdlog::warn("event=olcoach_port_unavailable port={} error={} reason=\"no online coaches\"",
                 options_.params.olcoach_port, LogValue(o.status().message()));
  }
  return Status::Ok();
}

Result<int> UdpServer::OpenDedicatedSocket() { return BoundSocket(bind_addr_, 0); }

void UdpServer::Stop() { stop_ = true; }

GameLogFiles::Paths UdpServer::CloseLogs() {
  if (!logs_) return {};
  match_.AttachLog(nullptr);
  return logs_->Close(match_.world(), match_.teams());
}

void UdpServer::ConnectMonitor(const sockaddr_in& from, std::string_view data) {
  const std::optional<double> version = DispinitVersion(data);
  if (!version || *version < 3.0 || *version >= 6.0) {
    // rcssserver also speaks the binary protocols 1-2 and JSON; mimic-server only 3-5.
    SendTo(player_fd_, from, "(error illegal_client_version)");
    spdlog::warn(
        "event=monitor_refused from={} reason=\"monitor protocol {} (mimic-server speaks 3-5)\"",
        AddressText(from), std::string(Trimmed(data)));
    return;
  }
  if (monitors_.size() >= kMaxMonitors) {
    SendTo(player_fd_, from, "(error no_more_monitor)");
    return;
  }
  auto fd = OpenDedicatedSocket();
  if (!fd.ok()) {
    SendTo(player_fd_, from, "(error connection_failed)");
    return;
  }
  Monitor m;
  m.peer = {*fd, from, true, Now()};
  m.version = static_cast<int>(*version);
  const soccer::ServerParams& params = match_.params();
  SendTo(m.peer.fd, from, rcss::ToText(protocol::ServerParamMessage(params, 999)));
  SendTo(m.peer.fd, from, rcss::ToText(match_.BuildPlayerParam()));
  for (int t = 0; t < 18; ++t) {
    SendTo(m.peer.fd, from, rcss::ToText(match_.BuildPlayerType(t, 999)));
  }
  monitors_.push_back(std::move(m));
  ++stats_.monitors;
  spdlog::info("event=monitor_connected version={} from={}", *version, AddressText(from));
}

void UdpServer::HandleMonitor(size_t index, const sockaddr_in& from, std::string_view data) {
  Monitor& m = monitors_[index];
  if (!SameAddress(m.peer.addr, from)) {
    ++stats_.foreign_dropped;
    LogDrop("foreign_to_monitor_port", from);
    return;
  }
  m.peer.last_heard = Now();
  const std::string_view command = Trimmed(data);
  if (command == "(dispbye)") {
    spdlog::info("event=monitor_left from={}", AddressText(m.peer.addr));
    close(m.peer.fd);
    monitors_.erase(monitors_.begin() + static_cast<std::ptrdiff_t>(index));
    return;
  }
  if (command == "(dispstart)") {
    out_.clear();
    match_.MonitorKickOff(&out_);
    Send(out_, nullptr, -1);
    return;
  }
  // (dispplayer), (dispdiscard), (dispfoul), (dispcard), (compression) and the coach commands
  // rcssserver takes from monitors are not implemented: answered as rcssserver answers a command
  // it cannot parse.
  spdlog::warn("event=monitor_command_unsupported command={}", LogValue(std::string(command)));
  SendTo(m.peer.fd, m.peer.addr,
         protocol::GameLog::MessageRecord(match_.world().time(), protocol::kMsgBoard,
                                          "(error illegal_command_form)"));
}

void UdpServer::ConnectOnlineCoach(const sockaddr_in& from, std::string_view data) {
  for (const Peer& c : coaches_) {
    if (c.connected && SameAddress(c.addr, from)) {
      SendTo(c.fd, from, "(error only_init_allowed_on_init_port)");
      return;
    }
  }
  auto fd = OpenDedicatedSocket();
  if (!fd.ok()) {
    spdlog::error("event=dedicated_socket_failed error={}", fd.status().ToString());
    return;
  }
  out_.clear();
  const auto side = match_.ConnectOnlineCoach(data, &out_);
  if (!side) {
    close(*fd);
    Send(out_, &from, olcoach_fd_);  // errors from the shared port, as rcssserver's
    return;
  }
  const int k = *side == soccer::Side::kLeft ? 0 : 1;
  coaches_[k] = {*fd, from, true, Now()};
  coach_done_[k] = false;
  spdlog::info("event=online_coach_connected side={} team={} from={}", k == 0 ? "l" : "r",
               match_.team_name(*side), AddressText(from));
  Send(out_, nullptr, -1);
}

void UdpServer::HandleOnlineCoach(int k, const sockaddr_in& from, std::string_view data) {
  Peer& c = coaches_[k];
  if (!SameAddress(c.addr, from)) {
    ++stats_.foreign_dropped;
    LogDrop("foreign_to_online_coach_port", from);
    return;
  }
  c.last_heard = Now();
  const soccer::Side side = k == 0 ? soccer::Side::kLeft : soccer::Side::kRight;
  if (IsBye(data)) {
    spdlog::info("event=online_coach_left side={} reason=bye", k == 0 ? "l" : "r");
    match_.DisconnectOnlineCoach(side);
    close(c.fd);
    c = Peer{};
    ++stats_.clients_left;
    return;
  }
  out_.clear();
  bool done = false;
  match_.HandleOnlineCoach(side, data, &out_, &done);
  coach_done_[k] = coach_done_[k] || done;
  Send(out_, nullptr, -1);
}

void UdpServer::AfterStep() {
  if (logs_) logs_->Flush();
  if (monitors_.empty()) return;
  const sim::World& world = match_.world();
  const protocol::TeamNames teams = match_.teams();
  // One show text per protocol version, shared by the monitors that speak it. The show carries
  // the play mode and the score: rcssserver 19 sends monitors no playmode or team records.
  std::array<std::string, 6> shows;
  for (Monitor& m : monitors_) {
    std::string& show = shows[static_cast<size_t>(m.version)];
    if (show.empty()) show = protocol::GameLog::MonitorShow(world, teams, m.version);
    SendTo(m.peer.fd, m.peer.addr, show);
  }
}

void UdpServer::LogDrop(const char* what, const sockaddr_in& from) {
  // Rate-limited: the first 20, then every 1000th.
  const uint64_t n = stats_.oversized_dropped + stats_.foreign_dropped;
  if (n <= 20 || n % 1000 == 0) {
    spdlog::warn("event=datagram_dropped reason={} from={} dropped_total={}", what, AddressText(from), n);
  }
}

void UdpServer::HandleDatagram(int source, const sockaddr_in& from, std::string_view data) {
  ++stats_.datagrams_in;
  if (data.size() > options_.max_datagram_bytes) {
    ++stats_.oversized_dropped;
    LogDrop("oversized", from);
    return;
  }
  out_.clear();
  if (source == kOnlineCoachPort) {
    ConnectOnlineCoach(from, data);
    return;
  }
  if (source == kOnlineCoachSocket0 || source == kOnlineCoachSocket0 - 1) {
    HandleOnlineCoach(kOnlineCoachSocket0 - source, from, data);
    return;
  }
  if (source <= kMonitorSocket0) {
    HandleMonitor(static_cast<size_t>(kMonitorSocket0 - source), from, data);
    return;
  }
  if (source == kPlayerPort && data.rfind("(dispinit", 0) == 0) {
    ConnectMonitor(from, data);
    return;
  }
  if (source == kPlayerPort) {
    for (int i = 0; i < sim::kMaxPlayers; ++i) {
      if (players_[i].connected && SameAddress(players_[i].addr, from)) {
        SendTo(players_[i].fd, from, "(error only_init_allowed_on_init_port)");
        return;
      }
    }
    const auto id = match_.ConnectPlayer(data, &out_);
    if (!id) {
      Send(out_, &from, player_fd_);  // init errors come from the shared port, as rcssserver's
      return;
    }
    auto fd = OpenDedicatedSocket();
    if (!fd.ok()) {
      spdlog::error("event=dedicated_socket_failed error={}", fd.status().ToString());
      match_.DisconnectPlayer(*id);
      return;
    }
    if (players_[*id].fd >= 0) close(players_[*id].fd);  // a reconnect
    players_[*id] = {*fd, from, true, Now()};
    const sim::Player& p = match_.world().player(*id);
    spdlog::info("event=player_connected side={} unum={} goalie={} version={} from={}",
                 p.side == soccer::Side::kLeft ? "l" : "r", p.unum, p.goalie, match_.version(*id),
                 AddressText(from));
    Send(out_, nullptr, -1);
    return;
  }
  if (source == kCoachPort) {
    if (trainer_.connected) {
      SendTo(SameAddress(trainer_.addr, from) ? trainer_.fd : coach_fd_, from,
             SameAddress(trainer_.addr, from) ? "(error only_init_allowed_on_init_port)"
                                              : "(error already_have_offline_coach)");
      return;
    }
    // The replies of the first datagram come from the trainer's dedicated port.
    auto fd = OpenDedicatedSocket();
    if (!fd.ok()) {
      spdlog::error("event=dedicated_socket_failed error={}", fd.status().ToString());
      return;
    }
    if (!match_.ConnectTrainer(data, &out_)) {
      close(*fd);
      Send(out_, &from, coach_fd_);
      return;
    }
    trainer_ = {*fd, from, true, Now()};
    spdlog::info("event=trainer_connected from={}", AddressText(from));
    Send(out_, &from, trainer_.fd);
    return;
  }
  if (source == kTrainerSocket) {
    if (!SameAddress(trainer_.addr, from)) {
      ++stats_.foreign_dropped;
      LogDrop("foreign_to_trainer_port", from);
      return;
    }
    trainer_.last_heard = Now();
    if (IsBye(data)) {
      ++stats_.clients_left;
      Release(kTrainerSlot, "bye");
      return;
    }
    bool done = false;
    match_.HandleTrainer(data, &out_, &done);
    trainer_done_ |= done;
    Send(out_, nullptr, -1);
    return;
  }
  Peer& peer = players_[source];
  if (!SameAddress(peer.addr, from)) {
    ++stats_.foreign_dropped;
    LogDrop("foreign_to_player_port", from);
    return;
  }
  peer.last_heard = Now();
  bool done = false, bye = false;
  match_.HandlePlayer(source, data, &out_, &done, &bye);
  done_[source] = done_[source] || done;
  Send(out_, nullptr, -1);
  if (bye) {
    ++stats_.clients_left;
    Release(source, "bye");  // the match has taken it off the field already
  }
}

void UdpServer::Release(int slot, const char* reason) {
  Peer& peer = slot == kTrainerSlot ? trainer_ : players_[slot];
  if (!peer.connected) return;
  const double silent_s = Now() - peer.last_heard;
  if (slot == kTrainerSlot) {
    match_.DisconnectTrainer();
    trainer_done_ = false;
    spdlog::info("event=trainer_left reason={} silent_s={:.1f} from={}", reason, silent_s,
                 AddressText(peer.addr));
  } else {
    if (match_.world().player(slot).enabled) match_.RemovePlayer(slot);
    done_[slot] = false;
    spdlog::info("event=player_left id={} reason={} silent_s={:.1f} from={}", slot, reason,
                 silent_s, AddressText(peer.addr));
  }
  if (peer.fd >= 0) close(peer.fd);
  peer = Peer{};
}

void UdpServer::ReleaseSilentClients() {
  if (options_.client_timeout_s <= 0) return;
  const double now = Now();
  const auto silent = [&](const Peer& p) {
    return p.connected && now - p.last_heard >= options_.client_timeout_s;
  };
  for (int i = 0; i < sim::kMaxPlayers; ++i) {
    if (!silent(players_[i])) continue;
    ++stats_.clients_silent;
    spdlog::warn("event=client_silent kind=player id={} timeout_s={}", i,
                 options_.client_timeout_s);
    Release(i, "silent");
  }
  if (silent(trainer_)) {
    ++stats_.clients_silent;
    spdlog::warn("event=client_silent kind=trainer timeout_s={}", options_.client_timeout_s);
    Release(kTrainerSlot, "silent");
  }
  for (int k = 0; k < 2; ++k) {
    if (!silent(coaches_[k])) continue;
    ++stats_.clients_silent;
    spdlog::warn("event=client_silent kind=online_coach side={} timeout_s={}", k == 0 ? "l" : "r",
                 options_.client_timeout_s);
    match_.DisconnectOnlineCoach(k == 0 ? soccer::Side::kLeft : soccer::Side::kRight);
    close(coaches_[k].fd);
    coaches_[k] = Peer{};
  }
}

int UdpServer::Drain(int timeout_ms) {
  std::array<pollfd, sim::kMaxPlayers + kMaxMonitors + 8> fds;
  std::array<int, sim::kMaxPlayers + kMaxMonitors + 8> source;
  int n = 0;
  fds[n] = {player_fd_, POLLIN, 0};
  source[n++] = kPlayerPort;
  fds[n] = {coach_fd_, POLLIN, 0};
  source[n++] = kCoachPort;
  if (olcoach_fd_ >= 0) {
    fds[n] = {olcoach_fd_, POLLIN, 0};
    source[n++] = kOnlineCoachPort;
  }
  for (int k = 0; k < 2; ++k) {
    if (!coaches_[k].connected) continue;
    fds[n] = {coaches_[k].fd, POLLIN, 0};
    source[n++] = kOnlineCoachSocket0 - k;
  }
  if (trainer_.connected) {
    fds[n] = {trainer_.fd, POLLIN, 0};
    source[n++] = kTrainerSocket;
  }
  for (int i = 0; i < sim::kMaxPlayers; ++i) {
    if (players_[i].connected) {
      fds[n] = {players_[i].fd, POLLIN, 0};
      source[n++] = i;
    }
  }
  for (size_t i = 0; i < monitors_.size(); ++i) {
    fds[n] = {monitors_[i].peer.fd, POLLIN, 0};
    source[n++] = kMonitorSocket0 - static_cast<int>(i);
  }
  fds[n] = {ShutdownFd(), POLLIN, 0};
  source[n++] = -100;
  if (poll(fds.data(), static_cast<nfds_t>(n), timeout_ms) <= 0) return 0;
  int handled = 0;
  for (int k = 0; k < n; ++k) {
    if (!(fds[k].revents & POLLIN) || source[k] == -100) continue;
    // One datagram per readable socket per poll keeps the syscall count low; poll again for more.
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t got = recvfrom(fds[k].fd, buffer_.data(), buffer_.size(), MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr*>(&from), &len);
    if (got < 0) continue;
    if (got == 0) continue;  // an empty datagram: rcssserver ignores it
    ++handled;
    HandleDatagram(source[k], from, std::string_view(buffer_.data(), static_cast<size_t>(got)));
  }
  return handled;
}

bool UdpServer::AllDone() const {
  for (int i = 0; i < sim::kMaxPlayers; ++i) {
    if (players_[i].connected && !done_[i]) return false;
  }
  for (int k = 0; k < 2; ++k) {
    if (coaches_[k].connected && !coach_done_[k]) return false;
  }
  return !(trainer_.connected && match_.trainer_eye() && !trainer_done_);
}

void UdpServer::SynchCycle() {
  const double cycle_start = Now();
  out_.clear();
  done_.fill(false);
  coach_done_.fill(false);
  trainer_done_ = false;
  match_.Step(&out_);
  ++stats_.cycles;
  AfterStep();
  // The step's replies, the cycle's messages and the thinks go out in one burst (Flush).
  match_.CycleMessages(&out_);
  // (think) to every connected player, then to the trainer if its eye is on.
  bool anyone = false;
  for (int i = 0; i < sim::kMaxPlayers; ++i) {
    if (!players_[i].connected) continue;
    out_.push_back({i, std::string(protocol::Match::kThink)});
    anyone = true;
  }
  if (trainer_.connected && match_.trainer_eye()) {
    out_.push_back({protocol::kTrainer, std::string(protocol::Match::kThink)});
    anyone = true;
  }
  for (int k = 0; k < 2; ++k) {  // rcssserver waits for the online coaches' (done) too
    if (!coaches_[k].connected) continue;
    out_.push_back({k == 0 ? protocol::kOnlineCoachLeft : protocol::kOnlineCoachRight,
                    std::string(protocol::Match::kThink)});
    anyone = true;
  }
  Send(out_, nullptr, -1);
  const bool idle = options_.idle_before_kick_off && match_.world().time() <= 0;
  // Nobody to wait for: pace at the simulator step so an empty server does not spin.
  const double min_cycle = idle ? 0.05 : (anyone ? 0.0 : options_.params.simulator_step / 1000.0);
  const double deadline = cycle_start + options_.synch_timeout_s;
  while (!stop_ && !ShutdownRequested()) {
    const double now = Now();
    if (now >= cycle_start + min_cycle && (AllDone() || !anyone)) break;
    if (now >= deadline) {
      ++stats_.missed_cycles;
      spdlog::warn("event=missed_cycle time={} missed_total={}", match_.world().time(), stats_.missed_cycles);
      break;
    }
    if (!AllDone() && options_.spin_us > 0) {
      // Spin briefly: the dones usually come within microseconds.
      const double spin_until = now + options_.spin_us * 1e-6;
      // Yield between polls: on a busy machine the client we wait for may need this core.
      while (!AllDone() && Now() < spin_until) {
        if (Drain(0) == 0) sched_yield();
      }
      if (AllDone()) continue;
    }
    const double wait_until = AllDone() ? cycle_start + min_cycle : deadline;
    Drain(std::max(0, static_cast<int>((wait_until - now) * 1000.0) + 1));
  }
}

void UdpServer::MaybeLogStats() {
  if (options_.stats_interval_s <= 0) return;
  const double now = Now();
  if (now - last_stats_time_ < options_.stats_interval_s) return;
  last_stats_time_ = now;
  spdlog::info(
      "event=stats time={} play_mode={} cycles={} datagrams_in={} datagrams_out={} rejected={} "
      "oversized_dropped={} foreign_dropped={} send_errors={} missed_cycles={} clients_left={} "
      "clients_silent={}",
      match_.world().time(), rcss::ToString(match_.world().play_mode()), stats_.cycles,
      stats_.datagrams_in, stats_.datagrams_out, match_.counters().rejected_datagrams,
      stats_.oversized_dropped, stats_.foreign_dropped, stats_.send_errors, stats_.missed_cycles,
      stats_.clients_left, stats_.clients_silent);
}

Status UdpServer::Loop(uint64_t max_cycles) {
  last_stats_time_ = Now();
  const double step = options_.params.simulator_step / 1000.0;
  double next_step = Now() + step;
  while (!stop_ && !ShutdownRequested() && stats_.cycles < max_cycles) {
    if (options_.params.synch_mode) {
      SynchCycle();
    } else {
      // Real time: commands act on receipt; a step every simulator_step.
      const double now = Now();
      if (now < next_step) {
        Drain(static_cast<int>((next_step - now) * 1000.0) + 1);
        continue;
      }
      next_step += step;
      if (next_step < now) next_step = now + step;  // fell behind: do not burst
      out_.clear();
      match_.Step(&out_);
      ++stats_.cycles;
      Send(out_, nullptr, -1);
      AfterStep();
      out_.clear();
      match_.CycleMessages(&out_);
      Send(out_, nullptr, -1);
    }
    ReleaseSilentClients();
    MaybeLogStats();
    if (match_.game_over()) {
      spdlog::info("event=game_over time={} reason=\"auto_mode: game_over_wait after time_over\"",
                   match_.world().time());
      break;
    }
  }
  return Status::Ok();
}

Status UdpServer::Run() {
  const Status st = Loop(UINT64_MAX);
  CloseLogs();
  return st;
}

Status UdpServer::RunCycles(uint64_t cycles) { return Loop(stats_.cycles + cycles); }

}  // namespace mimic::server
