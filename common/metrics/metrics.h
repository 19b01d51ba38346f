// Metrics: a daemon's counters served in Prometheus's text format over HTTP (--metrics
// HOST:PORT, path /metrics), with prometheus-cpp's exposer. The daemon keeps counting in its own
// structs, as it does for its key=value log lines, and copies them here every so often (Board::
// Set); a scrape reads the latest copy. So nothing on a hot path touches Prometheus, and a scrape
// never reads a struct another thread is writing.
//
// Names follow Prometheus's conventions: mimic_<daemon>_<what>[_total], counters end in _total.
//
// Thread safety: Set and the exposer's scrapes may run on any threads.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "common/core/status.h"

namespace prometheus {
class Exposer;
}

namespace mimic::metrics {

enum class Kind { kCounter, kGauge };

using Labels = std::vector<std::pair<std::string, std::string>>;

// The latest value of every sample, by family.
class Board {
 public:
  // Declares a family (once; later calls keep the first help and kind).
  void Define(const std::string& name, Kind kind, const std::string& help);
  // The sample's value now (a counter's total, a gauge's level). REQUIRES Define(name) first.
  void Set(const std::string& name, const Labels& labels, double value);
  void Set(const std::string& name, double value) { Set(name, {}, value); }
  // Prometheus's text format of everything set so far (what a scrape gets; for tests and logs).
  std::string Text() const;

  struct Family {
    Kind kind = Kind::kGauge;
    std::string help;
    std::map<Labels, double> samples;
  };
  std::map<std::string, Family> Snapshot() const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, Family> families_;
};

// An HTTP endpoint serving a Board.
class Server {
 public:
  // Binds address ("127.0.0.1:9100"; port 0 picks a free one) and serves board at /metrics.
  // kInvalidArgument for a malformed address, kUnavailable when it cannot be bound.
  static Result<std::unique_ptr<Server>> Start(const std::string& address,
                                               std::shared_ptr<Board> board);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const { return port_; }
  // "http://HOST:PORT/metrics"
  std::string url() const;

 private:
  Server() = default;
  std::string host_;
  int port_ = 0;
  std::shared_ptr<void> collectable_;  // what the exposer scrapes (holds the board)
  std::unique_ptr<prometheus::Exposer> exposer_;
};

// For a daemon's main: with an address, a fresh board served there (logged as event=metrics
// url=...), in *board and *server; without one, both stay null. The error names the address:
// kInvalidArgument when it is malformed (a bad flag), kUnavailable when it cannot be bound.
Status ServeIfAsked(const std::string& address, std::shared_ptr<Board>* board,
                    std::unique_ptr<Server>* server);

// Checks a --metrics value: "HOST:PORT" with an IPv4 address or "localhost" and a port in
// 0..65535. Empty is fine (off).
Status ValidateAddress(const std::string& address);

}  // namespace mimic::metrics
