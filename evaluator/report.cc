#include "evaluator/report.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "common/storage/json_lines.h"
#include "proto/codec.h"

namespace mimic::evaluator {
namespace {

using nlohmann::json;

std::optional<EpochLosses> LossesOf(const proto::WeightSnapshot& s, bool heldout) {
  if (heldout ? !s.has_heldout() : !s.has_train()) return std::nullopt;
  const proto::TrainMetrics& m = heldout ? s.heldout() : s.train();
  return EpochLosses{m.softmax_loss(), m.euclidean_loss(), m.accuracy()};
}

json LossesJson(const std::optional<EpochLosses>& l) {
  if (!l) return nullptr;
  return json{{"softmax_loss", l->softmax_loss},
              {"euclidean_loss", l->euclidean_loss},
              {"accuracy", l->accuracy}};
}

std::optional<EpochLosses> LossesFromJson(const json& j) {
  if (j.is_null()) return std::nullopt;
  return EpochLosses{j.at("softmax_loss").get<double>(), j.at("euclidean_loss").get<double>(),
                     j.at("accuracy").get<double>()};
}

}  // namespace

EvalRecord RecordOf(const proto::WeightSnapshot& snapshot) {
  EvalRecord r;
  r.version = snapshot.version();
  r.samples_seen = snapshot.samples_seen();
  r.epoch = snapshot.epoch();
  r.final = snapshot.final();
  r.dagger_round = snapshot.dagger_round();
  r.train = LossesOf(snapshot, false);
  r.heldout = LossesOf(snapshot, true);
  return r;
}

std::string LogLine(const EvalRecord& r) {
  const EvalSummary& s = r.summary;
  return fmt::format(
      "event=eval version={} samples_seen={} epoch={} goal_pct={:.2f} captured={} "
      "out_of_bounds={} out_of_time={} mean_steps={:.2f} mean_goal_steps={:.2f} eval_s={:.3f} "
      "trials={} final={} dagger_round={} {} {}",
      r.version, r.samples_seen, r.epoch, s.goal_pct(), s.captured, s.out_of_bounds, s.out_of_time,
      s.mean_steps, s.mean_goal_steps, r.eval_s, s.trials, r.final, r.dagger_round,
      s.ActionMixLine(), s.PlayLine());
}

namespace {

constexpr const char* kActionKeys[] = {"dash", "turn", "tackle", "kick", "catch", "noop"};
constexpr const char* kParamSumKeys[] = {"dash_power_sum",   "dash_abs_dir_sum",
                                         "turn_abs_dir_sum", "tackle_abs_dir_sum",
                                         "kick_power_sum",   "kick_abs_dir_sum"};

// What the policy played: the count of each action and the sum of each parameter slot over the
// actions owning it (exact, so a record reads back bit for bit; the log line has the means).
json PlayJson(const EvalSummary& s) {
  json j = json::object();
  for (size_t a = 0; a < s.actions.size(); ++a) j[kActionKeys[a]] = s.actions[a];
  for (size_t k = 0; k < s.param_sums.size(); ++k) j[kParamSumKeys[k]] = s.param_sums[k];
  return j;
}

// The inverse of PlayJson (at() throws for a non-object); a record of an older version has no
// "play" and keeps zeros.
void PlayFromJson(const json& j, EvalSummary* s) {
  for (size_t a = 0; a < s->actions.size(); ++a) {
    s->actions[a] = j.at(kActionKeys[a]).get<int64_t>();
  }
  for (size_t k = 0; k < s->param_sums.size(); ++k) {
    s->param_sums[k] = j.at(kParamSumKeys[k]).get<double>();
  }
}

json RecordJson(const EvalRecord& r) {
  const EvalSummary& s = r.summary;
  return {{"version", r.version},
          {"samples_seen", r.samples_seen},
          {"epoch", r.epoch},
          {"final", r.final},
          {"dagger_round", r.dagger_round},
          {"trials", s.trials},
          {"goals", s.goals},
          {"goal_pct", s.goal_pct()},
          {"captured", s.captured},
          {"out_of_bounds", s.out_of_bounds},
          {"out_of_time", s.out_of_time},
          {"mean_steps", s.mean_steps},
          {"mean_goal_steps", s.mean_goal_steps},
          {"eval_s", r.eval_s},
          {"unix_ms", r.unix_ms},
          {"train", LossesJson(r.train)},
          {"heldout", LossesJson(r.heldout)},
          {"play", PlayJson(s)}};
}

// No exceptions escape: an object that lacks a field, or holds one of another type, is refused.
Result<EvalRecord> RecordFromJson(const json& j) {
  try {
    EvalRecord r;
    r.version = j.at("version").get<uint64_t>();
    r.samples_seen = j.at("samples_seen").get<uint64_t>();
    r.epoch = j.at("epoch").get<uint32_t>();
    r.final = j.at("final").get<bool>();
    r.dagger_round = j.value("dagger_round", 0u);  // absent in records of older versions
    r.summary.trials = j.at("trials").get<int>();
    r.summary.goals = j.at("goals").get<int>();
    r.summary.captured = j.at("captured").get<int>();
    r.summary.out_of_bounds = j.at("out_of_bounds").get<int>();
    r.summary.out_of_time = j.at("out_of_time").get<int>();
    r.summary.mean_steps = j.at("mean_steps").get<double>();
    r.summary.mean_goal_steps = j.at("mean_goal_steps").get<double>();
    r.eval_s = j.at("eval_s").get<double>();
    r.unix_ms = j.at("unix_ms").get<uint64_t>();
    r.train = LossesFromJson(j.at("train"));
    r.heldout = LossesFromJson(j.at("heldout"));
    if (const auto play = j.find("play"); play != j.end()) PlayFromJson(*play, &r.summary);
    return r;
  } catch (const json::exception& e) {
    return Status::InvalidArgument(std::string("evaluation record: ") + e.what());
  }
}

}  // namespace

std::string JsonLine(const EvalRecord& record) {
  return RecordJson(record).dump();
}

Result<EvalRecord> ParseJsonLine(std::string_view line) {
  const json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return Status::InvalidArgument("not a JSON object");
  return RecordFromJson(j);
}

Status AppendRecord(const std::string& path, const EvalRecord& record, storage::FileSystem* fs) {
  return storage::AppendJsonLine(path, RecordJson(record), fs);
}

Result<std::vector<EvalRecord>> LoadRecords(const std::string& path, int* bad_lines,
                                            storage::FileSystem* fs) {
  auto lines = storage::ReadJsonLines(path, fs);
  if (!lines.ok()) return lines.status();
  *bad_lines = lines->bad_lines;
  std::vector<EvalRecord> records;
  for (const storage::JsonLine& line : lines->lines) {
    auto r = RecordFromJson(line.value);
    if (r.ok()) {
      records.push_back(std::move(*r));
    } else {
      ++*bad_lines;
    }
  }
  return records;
}

proto::EvalReport ToEvalReport(const EvalRecord& r, proto::Task task,
                               const std::string& evaluator_id) {
  proto::EvalReport report;
  report.set_schema_version(proto::kSchemaVersion);
  report.set_snapshot_version(r.version);
  report.set_samples_seen(r.samples_seen);
  report.set_trials(static_cast<uint32_t>(r.summary.trials));
  report.set_goals(static_cast<uint32_t>(r.summary.goals));
  report.set_captured(static_cast<uint32_t>(r.summary.captured));
  report.set_out_of_bounds(static_cast<uint32_t>(r.summary.out_of_bounds));
  report.set_out_of_time(static_cast<uint32_t>(r.summary.out_of_time));
  report.set_mean_steps(r.summary.mean_steps);
  report.set_mean_goal_steps(r.summary.mean_goal_steps);
  report.set_eval_seconds(r.eval_s);
  report.set_evaluator_id(evaluator_id);
  report.set_task(task);
  report.set_epoch(r.epoch);
  report.set_dagger_round(r.dagger_round);
  return report;
}

}  // namespace mimic::evaluator
