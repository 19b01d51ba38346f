// mimic-replay: delivers a recorded stream (mimic-actor --record) to mimic-learner with the
// actor's delivery and exits 0 once all of it is acknowledged (docs/SERVICE.md).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "actor/replay.h"
#include "common/core/command_line.h"
#include "common/core/logging.h"
#include "common/core/signals.h"
#include "common/transport/curve.h"

using namespace mimic;

int main(int argc, char** argv) {
  CLI::App app{"mimic-replay: sends a recorded stream to the learner"};
  actor::ReplayOptions o;
  uint64_t actor_id = 0;
  LogOptions log{"replay", "info", ""};
  std::string curve_key, learner_key;
  app.add_option("--file", o.file, "recorded stream (mimic-actor --record)")->required();
  app.add_option("--learner", o.learner, "learner ROUTER endpoint")->capture_default_str();
  auto* id = app.add_option("--actor-id", actor_id, "deliver under this actor id (default: as recorded)");
  app.add_option("--queue", o.queue, "unacknowledged batches held")->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--curve-key", curve_key, "CURVE: this sender's secret key file (mimic-keygen)");
  app.add_option("--learner-key", learner_key, "CURVE: the learner's public key file");
  app.add_option("--log-level", log.level, "trace|debug|info|warn|error")->capture_default_str();
  app.add_option("--log-file", log.file, "also append the log to this file");
  app.set_config("--config", "", "TOML/INI file with the same options");
  if (std::optional<int> code = ParseCommandLine(app, argc, argv)) return *code;

  if (Status st = SetupLogging(log); !st.ok()) {
    std::fprintf(stderr, "mimic-replay: %s\n", st.ToString().c_str());
    return 2;
  }
  if (*id) o.actor_id = actor_id;
  auto curve = transport::CurveClientOptions(curve_key, learner_key);
  if (!curve.ok()) {
    spdlog::error("event=bad_flag reason={}",
                  LogValue("--curve-key/--learner-key: " + curve.status().message()));
    return 2;
  }
  o.delivery.curve = *curve;
  o.delivery.wake_on_shutdown = true;
  InstallShutdownHandlers();

  transport::Context context;
  auto r = actor::Replay(context, o, ShutdownRequested);
  if (!r.ok()) {
    spdlog::error("event=exit status=failed reason={}", LogValue(r.status().ToString()));
    return ShutdownRequested() ? 0 : 1;
  }
  spdlog::info(
      "event=exit status={} batches={} transitions={} already_stored={} out_of_order={} "
      "bad_frames={} acked={} duplicates={} refused={} resent={}",
      r->complete ? "ok" : "stopped", r->batches, r->transitions, r->stored, r->out_of_order,
      r->bad_frames, r->delivery.acked, r->delivery.duplicates, r->delivery.refused,
      r->delivery.resent);
  return r->delivery.refused > 0 ? 1 : 0;
}
