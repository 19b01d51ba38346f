// mimic-server: an rcssserver 19 compatible soccer server over mimic's simulator core.
// It takes rcssserver's own argument style, so scripts written for rcssserver run it unchanged:
//   mimic-server server::port=6000 server::synch_mode=true server::fullstate_l=true ...
// plus --help, --bind, --config FILE (lines "server::name = value"), --log-level, --log-file.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "common/core/logging.h"
#include "common/core/signals.h"
#include "sim/server/udp_server.h"

namespace {

using namespace mimic;

constexpr const char* kUsage = R"(usage: mimic-server [options] [server::NAME=VALUE ...]

An rcssserver 19 compatible RoboCup 2D soccer server (players and monitors on server::port, the
trainer on server::coach_port, online coaches on server::olcoach_port, one dedicated reply port
per client; synch or real-time mode).

Parameters, as rcssserver takes them (a leading '-' or '--' is allowed; "NAME VALUE" also works):
  server::NAME=VALUE     any rcssserver 19 server parameter, e.g. server::port=6000
                         server::synch_mode=true server::fullstate_l=true server::coach=true
                         server::player_rand=0 server::ball_rand=0 server::kick_rand=0
                         server::random_seed=N (the simulator's seed; -1, the default, means 1)
  player::NAME=VALUE     any rcssserver 19 player parameter: the heterogeneous types, drawn as
                         rcssserver draws them (player::random_seed=N gives its very types),
                         player::allow_mult_default_type, pt_max, subs_max
Logs and monitors, as rcssserver 19 (but logging is off unless asked):
  server::game_logging=true server::game_log_dir=DIR    a .rcg game log (versions 5, 6)
  server::text_logging=true server::text_log_dir=DIR    a .rcl text log
  (written as incomplete.rcg/.rcl, renamed at the end to DATE-LEFT_n-vs-RIGHT_m.rcg; see
  game_log_fixed, game_log_dated, log_date_format, record_messages)
  A monitor (rcssmonitor, soccerwindow2) connects to server::port with (dispinit version 3..5).
  Online coaches connect to server::olcoach_port (6002), one per team.
Options:
  --bind ADDRESS         IPv4 address to bind (default 127.0.0.1)
  --config FILE          read "server::NAME = VALUE" lines (# starts a comment)
  --max-datagram BYTES   largest datagram accepted (default 8192, as rcssserver's buffer)
  --spin-us N            synch mode: poll without sleeping for up to N us before blocking
                         (default 200; 0 always blocks, kinder to a busy machine)
  --client-timeout S     let a player or the trainer go after S seconds without a datagram:
                         a player leaves the field and frees its number (default 30; 0 never,
                         as rcssserver). A player's or the trainer's (bye) frees it at once
  --no-see               send no see messages (a mimic extension: rcssserver always sends
                         them; for clients that play on fullstate, it saves their cost)
  --log-level LEVEL      trace|debug|info|warn|error (default info)
  --log-file FILE        also append the log to FILE
  --version              print the version and exit
  -h, --help             this text
)";

struct Settings {
  server::UdpServerOptions options;
  std::string log_level = "info";
  std::string log_file;
};

// Applies one "server::name=value" or "player::name=value" setting.
Status ApplySetting(Settings& s, std::string_view key, std::string_view value) {
  while (!key.empty() && key.front() == '-') key.remove_prefix(1);
  if (key.rfind("server::", 0) == 0) {
    key.remove_prefix(8);
    return soccer::SetServerParam(s.options.params, key, value);
  }
  if (key.rfind("player::", 0) == 0) {
    key.remove_prefix(8);
    return soccer::SetPlayerParam(s.options.params.player, key, value);
  }
  return Status::InvalidArgument("unknown parameter '" + std::string(key) +
                                 "' (expected server::NAME=VALUE or player::NAME=VALUE)");
}

Status ReadConfig(Settings& s, const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::NotFound("cannot read config file '" + path + "'");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    const size_t eq = line.find_first_of("=:", line.find("::") == std::string::npos ? 0 : line.find("::") + 2);
    auto trim = [](std::string t) {
      const size_t a = t.find_first_not_of(" \t\r");
      const size_t b = t.find_last_not_of(" \t\r");
      return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
    };
    if (trim(line).empty()) continue;
    if (eq == std::string::npos) {
      return Status::InvalidArgument(path + ":" + std::to_string(n) + ": expected NAME = VALUE");
    }
    std::string key = trim(line.substr(0, eq));
    if (key.find("::") == std::string::npos) key = "server::" + key;
    std::string value = trim(line.substr(eq + 1));
    if (value.size() >= 2 && value.front() == '"' && value.back() == '"') value = value.substr(1, value.size() - 2);
    if (Status st = ApplySetting(s, key, value); !st.ok()) {
      return Status::InvalidArgument(path + ":" + std::to_string(n) + ": " + st.message());
    }
  }
  return Status::Ok();
}

Result<Settings> ParseArgs(int argc, char** argv) {
  Settings s;
  std::vector<std::string> args(argv + 1, argv + argc);
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto next = [&](const char* what) -> Result<std::string> {
      if (i + 1 >= args.size()) return Status::InvalidArgument(std::string(what) + " needs a value");
      return args[++i];
    };
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (a == "--no-see") {
      s.options.see = false;
    } else if (a == "--version") {
      std::printf("mimic %s\n", MIMIC_VERSION);
      std::exit(0);
    } else if (a == "--bind" || a == "--config" || a == "--log-level" || a == "--log-file" ||
               a == "--max-datagram" || a == "--spin-us" || a == "--client-timeout") {
      auto v = next(a.c_str());
      if (!v.ok()) return v.status();
      if (a == "--bind") s.options.bind_address = *v;
      if (a == "--log-level") s.log_level = *v;
      if (a == "--log-file") s.log_file = *v;
      if (a == "--config") {
        if (Status st = ReadConfig(s, *v); !st.ok()) return st;
      }
      if (a == "--spin-us") {
        char* end = nullptr;
        const long n = std::strtol(v->c_str(), &end, 10);
        if (*end != '\0' || n < 0 || n > 1000000) {
          return Status::InvalidArgument("--spin-us: '" + *v + "' is not a number of microseconds in 0..1000000");
        }
        s.options.spin_us = static_cast<int>(n);
      }
      if (a == "--client-timeout") {
        char* end = nullptr;
        const double t = std::strtod(v->c_str(), &end);
        if (v->empty() || *end != '\0' || !(t >= 0 && t <= 86400)) {
          return Status::InvalidArgument("--client-timeout: '" + *v +
                                         "' is not a number of seconds in 0..86400");
        }
        s.options.client_timeout_s = t;
      }
      if (a == "--max-datagram") {
        char* end = nullptr;
        const long n = std::strtol(v->c_str(), &end, 10);
        if (*end != '\0' || n < 64 || n > 65507) {
          return Status::InvalidArgument("--max-datagram: '" + *v + "' is not a size in 64..65507");
        }
        s.options.max_datagram_bytes = static_cast<size_t>(n);
      }
    } else if (a.find("::") != std::string::npos) {
      const size_t eq = a.find('=');
      Status st;
      if (eq != std::string::npos) {
        st = ApplySetting(s, std::string_view(a).substr(0, eq), std::string_view(a).substr(eq + 1));
      } else {
        auto v = next(a.c_str());
        if (!v.ok()) return v.status();
        st = ApplySetting(s, a, *v);
      }
      if (!st.ok()) return st;
    } else {
      return Status::InvalidArgument("unknown argument '" + a + "' (see --help)");
    }
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  auto settings = ParseArgs(argc, argv);
  if (!settings.ok()) {
    std::fprintf(stderr, "mimic-server: %s\n", settings.status().message().c_str());
    return 2;
  }
  if (Status st = SetupLogging({"mimic-server", settings->log_level, settings->log_file}); !st.ok()) {
    std::fprintf(stderr, "mimic-server: %s\n", st.message().c_str());
    return 2;
  }
  InstallShutdownHandlers();
  server::UdpServerOptions& options = settings->options;
  options.seed = options.params.random_seed < 0 ? 1 : static_cast<uint64_t>(options.params.random_seed);
  auto srv = server::UdpServer::Create(options);
  if (!srv.ok()) {
    spdlog::error("event=start_failed error={}", LogValue(srv.status().ToString()));
    return 1;
  }
  const soccer::ServerParams& p = options.params;
  spdlog::info(
      "event=start bind={} port={} coach_port={} synch_mode={} fullstate_l={} fullstate_r={} "
      "coach={} "
      "coach_w_referee={} player_rand={} ball_rand={} kick_rand={} seed={} client_timeout_s={} "
      "see={}",
      options.bind_address, (*srv)->player_port(), (*srv)->coach_port(), p.synch_mode,
      p.fullstate_l, p.fullstate_r, p.coach, p.coach_w_referee, p.player_rand, p.ball_rand,
      p.kick_rand, options.seed, options.client_timeout_s, options.see);
  const Status st = (*srv)->Run();
  const auto& s = (*srv)->stats();
  spdlog::info(
      "event=stop signal={} cycles={} datagrams_in={} datagrams_out={} rejected={} "
      "oversized_dropped={} "
      "foreign_dropped={} missed_cycles={} clients_left={} clients_silent={} monitors={}",
      ShutdownSignal(), s.cycles, s.datagrams_in, s.datagrams_out,
      (*srv)->match().counters().rejected_datagrams, s.oversized_dropped, s.foreign_dropped,
      s.missed_cycles, s.clients_left, s.clients_silent, s.monitors);
  return st.ok() ? 0 : 1;
}
