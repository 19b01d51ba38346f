// Load client for the server benchmark (issue 2, benchmark b): one player and one trainer with its
// eye on, each answering every (think) with (done) at once, over loopback, in one process.
// Works against mimic-server and a real rcssserver alike (it speaks only the protocol).
//   synch_client HOST PLAYER_PORT COACH_PORT SECONDS [PLAYERS [VERSION]]
//     ->  prints "cycles=N seconds=S cycles_per_s=R"
// PLAYERS players (1 to 22, default 1; 11 a side) of protocol VERSION (default 15; 18 and up get
// a see every other cycle in synch mode, 15 two in three).
#include <arpa/inet.h>
#include <poll.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

// Room for up to 8 datagrams of one socket, read with one recvmmsg.
struct Inbox {
  static constexpr int kSlots = 8;
  std::vector<char> data = std::vector<char>(kSlots * 65536);
  mmsghdr headers[kSlots]{};
  iovec iov[kSlots]{};
  sockaddr_in from[kSlots]{};
  const char* text(int d) const { return data.data() + d * 65536; }
};

struct Conn {
  int fd = -1;
  sockaddr_in to{};
  void Open(const char* host, int port) {
    fd = socket(AF_INET, SOCK_DGRAM, 0);
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<uint16_t>(port));
    inet_pton(AF_INET, host, &to.sin_addr);
  }
  void Send(const char* text) {
    sendto(fd, text, std::strlen(text) + 1, 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
  }
  // Receives one datagram into buf; follows the server's dedicated port. Returns its length.
  ssize_t Recv(char* buf, size_t n, int timeout_ms) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return -1;
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t got = recvfrom(fd, buf, n - 1, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (got > 0) {
      buf[got] = 0;
      to = from;
    }
    return got;
  }
  // Reads what is queued (up to Inbox::kSlots datagrams) without waiting; returns how many.
  int RecvMany(Inbox* in) {
    for (int d = 0; d < Inbox::kSlots; ++d) {
      in->iov[d] = {in->data.data() + d * 65536, 65535};
      in->headers[d].msg_hdr = msghdr{};
      in->headers[d].msg_hdr.msg_iov = &in->iov[d];
      in->headers[d].msg_hdr.msg_iovlen = 1;
      in->headers[d].msg_hdr.msg_name = &in->from[d];
      in->headers[d].msg_hdr.msg_namelen = sizeof in->from[d];
    }
    const int got = recvmmsg(fd, in->headers, Inbox::kSlots, MSG_DONTWAIT, nullptr);
    for (int d = 0; d < got; ++d) {
      in->data[d * 65536 + in->headers[d].msg_len] = 0;
      to = in->from[d];
    }
    return got < 0 ? 0 : got;
  }
  bool WaitFor(const char* prefix, int timeout_ms = 5000) {
    char buf[65536];
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < deadline) {
      if (Recv(buf, sizeof buf, 100) > 0 && std::strncmp(buf, prefix, std::strlen(prefix)) == 0) return true;
    }
    return false;
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5 || argc > 7) {
    std::fprintf(stderr,
                 "usage: synch_client HOST PLAYER_PORT COACH_PORT SECONDS [PLAYERS [VERSION]]\n");
    return 2;
  }
  const char* host = argv[1];
  const double seconds = std::atof(argv[4]);
  const int num_players = argc > 5 ? std::atoi(argv[5]) : 1;
  const int version = argc > 6 ? std::atoi(argv[6]) : 15;
  if (num_players < 1 || num_players > 22) {
    std::fprintf(stderr, "synch_client: PLAYERS must be 1 to 22\n");
    return 2;
  }
  std::vector<Conn> players(num_players);
  Conn trainer;
  for (int i = 0; i < num_players; ++i) {
    players[i].Open(host, std::atoi(argv[2]));
    const std::string init = std::string("(init ") + (i % 2 == 0 ? "Bench" : "Peer") +
                             " (version " + std::to_string(version) + "))";
    players[i].Send(init.c_str());
    if (!players[i].WaitFor("(init ")) {
      std::fprintf(stderr, "synch_client: no init reply from the server\n");
      return 1;
    }
  }
  trainer.Open(host, std::atoi(argv[3]));
  trainer.Send("(init (version 15))");
  if (!trainer.WaitFor("(init ok)")) {
    std::fprintf(stderr, "synch_client: no trainer init reply (is coach or coach_w_referee on?)\n");
    return 1;
  }
  trainer.Send("(eye on)");
  trainer.Send("(start)");
  trainer.Send("(change_mode play_on)");

  Inbox inbox;
  long cycles = 0;
  bool timing = false;
  std::chrono::steady_clock::time_point t0;
  // The trainer first, then the players; player 0 counts the cycles.
  std::vector<pollfd> fds;
  fds.push_back({trainer.fd, POLLIN, 0});
  for (const Conn& p : players) fds.push_back({p.fd, POLLIN, 0});
  const int n = static_cast<int>(fds.size());
  for (;;) {
    // Spin on non-blocking reads first (as the server does) before blocking in poll.
    int ready = 0;
    for (int spin = 0; spin < 2000 && ready == 0; ++spin) {
      ready = poll(fds.data(), n, 0);
      if (ready == 0) sched_yield();
    }
    if (ready == 0 && poll(fds.data(), n, 2000) <= 0) {
      std::fprintf(stderr, "synch_client: the server went silent\n");
      return 1;
    }
    for (int k = 0; k < n; ++k) {
      if (!(fds[k].revents & POLLIN)) continue;
      Conn& c = k == 0 ? trainer : players[k - 1];
      // All of this client's queued datagrams in one call (sense_body, fullstate, see, think):
      // with 22 players, a call per datagram made the client the bound of the benchmark.
      const int got = c.RecvMany(&inbox);
      for (int d = 0; d < got; ++d) {
        if (std::strncmp(inbox.text(d), "(think)", 7) != 0) continue;
        c.Send("(done)");
        if (k != 1) continue;
        // Count cycles from the first think after play_on; warm up for 0.5 s.
        ++cycles;
        if (!timing && cycles == 1) t0 = std::chrono::steady_clock::now();
        const double el =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!timing && el >= 0.5) {
          timing = true;
          cycles = 0;
          t0 = std::chrono::steady_clock::now();
        } else if (timing && el >= seconds) {
          std::printf("cycles=%ld seconds=%.2f cycles_per_s=%.0f\n", cycles, el, cycles / el);
          return 0;
        }
      }
    }
  }
}
