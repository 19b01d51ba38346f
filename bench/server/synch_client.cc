// Load client for the server benchmark (issue 2, benchmark b): one player and one trainer with its
// eye on, each answering every (think) with (done) at once, over loopback, in one process.
// Works against mimic-server and a real rcssserver alike (it speaks only the protocol).
//   synch_client HOST PLAYER_PORT COACH_PORT SECONDS  ->  prints "cycles=N seconds=S cycles_per_s=R"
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

namespace {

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
  if (argc != 5) {
    std::fprintf(stderr, "usage: synch_client HOST PLAYER_PORT COACH_PORT SECONDS\n");
    return 2;
  }
  const char* host = argv[1];
  const double seconds = std::atof(argv[4]);
  Conn player, trainer;
  player.Open(host, std::atoi(argv[2]));
  trainer.Open(host, std::atoi(argv[3]));
  player.Send("(init Bench (version 15))");
  if (!player.WaitFor("(init ")) {
    std::fprintf(stderr, "synch_client: no init reply from the server\n");
    return 1;
  }
  trainer.Send("(init (version 15))");
  if (!trainer.WaitFor("(init ok)")) {
    std::fprintf(stderr, "synch_client: no trainer init reply (is coach or coach_w_referee on?)\n");
    return 1;
  }
  trainer.Send("(eye on)");
  trainer.Send("(start)");
  trainer.Send("(change_mode play_on)");

  char buf[65536];
  long cycles = 0;
  bool timing = false;
  std::chrono::steady_clock::time_point t0;
  pollfd fds[2] = {{player.fd, POLLIN, 0}, {trainer.fd, POLLIN, 0}};
  for (;;) {
    // Spin on non-blocking reads first (as the server does) before blocking in poll.
    int ready = 0;
    for (int spin = 0; spin < 2000 && ready == 0; ++spin) {
      ready = poll(fds, 2, 0);
      if (ready == 0) sched_yield();
    }
    if (ready == 0 && poll(fds, 2, 2000) <= 0) {
      std::fprintf(stderr, "synch_client: the server went silent\n");
      return 1;
    }
    for (int k = 0; k < 2; ++k) {
      if (!(fds[k].revents & POLLIN)) continue;
      Conn& c = k == 0 ? player : trainer;
      if (c.Recv(buf, sizeof buf, 0) <= 0) continue;
      if (std::strncmp(buf, "(think)", 7) != 0) continue;
      c.Send("(done)");
      if (k != 0) continue;
      // Count cycles from the first think after play_on; warm up for 0.5 s.
      ++cycles;
      if (!timing && cycles == 1) t0 = std::chrono::steady_clock::now();
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
