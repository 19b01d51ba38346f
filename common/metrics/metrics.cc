#include "common/metrics/metrics.h"

#include <arpa/inet.h>
#include <prometheus/collectable.h>
#include <prometheus/exposer.h>
#include <prometheus/metric_family.h>
#include <prometheus/text_serializer.h>
#include <spdlog/spdlog.h>

#include <charconv>
#include <exception>

namespace mimic::metrics {
namespace {

std::vector<prometheus::MetricFamily> ToFamilies(const std::map<std::string, Board::Family>& all) {
  std::vector<prometheus::MetricFamily> out;
  out.reserve(all.size());
  for (const auto& [name, f] : all) {
    prometheus::MetricFamily family;
    family.name = name;
    family.help = f.help;
    family.type =
        f.kind == Kind::kCounter ? prometheus::MetricType::Counter : prometheus::MetricType::Gauge;
    for (const auto& [labels, value] : f.samples) {
      prometheus::ClientMetric m;
      for (const auto& [k, v] : labels) m.label.push_back({k, v});
      if (f.kind == Kind::kCounter) {
        m.counter.value = value;
      } else {
        m.gauge.value = value;
      }
      family.metric.push_back(std::move(m));
    }
    out.push_back(std::move(family));
  }
  return out;
}

// What the exposer calls at each scrape.
class BoardCollectable : public prometheus::Collectable {
 public:
  explicit BoardCollectable(std::shared_ptr<Board> board) : board_(std::move(board)) {}
  std::vector<prometheus::MetricFamily> Collect() const override {
    return ToFamilies(board_->Snapshot());
  }

 private:
  std::shared_ptr<Board> board_;
};

// Splits "host:port"; false when it is not that shape.
bool SplitAddress(const std::string& address, std::string* host, int* port) {
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == address.size()) return false;
  *host = address.substr(0, colon);
  const char* first = address.data() + colon + 1;
  const char* last = address.data() + address.size();
  auto [end, ec] = std::from_chars(first, last, *port);
  return ec == std::errc() && end == last && *port >= 0 && *port <= 65535;
}

}  // namespace

void Board::Define(const std::string& name, Kind kind, const std::string& help) {
  std::lock_guard lock(mu_);
  auto [it, fresh] = families_.try_emplace(name);
  if (fresh) {
    it->second.kind = kind;
    it->second.help = help;
  }
}

void Board::Set(const std::string& name, const Labels& labels, double value) {
  std::lock_guard lock(mu_);
  auto it = families_.find(name);
  if (it == families_.end()) return;  // undeclared: a programming error, but not worth a crash
  it->second.samples[labels] = value;
}

std::map<std::string, Board::Family> Board::Snapshot() const {
  std::lock_guard lock(mu_);
  return families_;
}

std::string Board::Text() const {
  return prometheus::TextSerializer().Serialize(ToFamilies(Snapshot()));
}

Status ValidateAddress(const std::string& address) {
  if (address.empty()) return Status::Ok();
  std::string host;
  int port = 0;
  if (!SplitAddress(address, &host, &port)) {
    return Status::InvalidArgument("--metrics '" + address +
                                   "': expected HOST:PORT, e.g. 127.0.0.1:9100");
  }
  in_addr ignored{};
  if (host != "localhost" && inet_pton(AF_INET, host.c_str(), &ignored) != 1) {
    return Status::InvalidArgument("--metrics '" + address + "': '" + host +
                                   "' is not an IPv4 address (0.0.0.0 serves every interface)");
  }
  return Status::Ok();
}

Result<std::unique_ptr<Server>> Server::Start(const std::string& address,
                                              std::shared_ptr<Board> board) {
  MIMIC_RETURN_IF_ERROR(ValidateAddress(address));
  if (address.empty()) return Status::InvalidArgument("--metrics: no address given");
  std::unique_ptr<Server> s(new Server());
  int port = 0;
  SplitAddress(address, &s->host_, &port);
  auto collectable = std::make_shared<BoardCollectable>(std::move(board));
  try {
    // One serving thread: a scrape copies a few dozen numbers.
    s->exposer_ = std::make_unique<prometheus::Exposer>(address, 1);
  } catch (const std::exception& e) {
    return Status::Unavailable("--metrics " + address + ": cannot listen there (" + e.what() + ")");
  }
  s->exposer_->RegisterCollectable(collectable);
  s->collectable_ = collectable;
  const std::vector<int> ports = s->exposer_->GetListeningPorts();
  s->port_ = ports.empty() ? port : ports.front();
  return s;
}

Server::~Server() = default;

Status ServeIfAsked(const std::string& address, std::shared_ptr<Board>* board,
                    std::unique_ptr<Server>* server) {
  board->reset();
  server->reset();
  if (address.empty()) return Status::Ok();
  auto b = std::make_shared<Board>();
  auto s = Server::Start(address, b);
  if (!s.ok()) return s.status();
  spdlog::info("event=metrics url={}", (*s)->url());
  *board = std::move(b);
  *server = std::move(*s);
  return Status::Ok();
}

std::string Server::url() const {
  return "http://" + host_ + ":" + std::to_string(port_) + "/metrics";
}

}  // namespace mimic::metrics
