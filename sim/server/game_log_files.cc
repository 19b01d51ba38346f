#include "sim/server/game_log_files.h"

#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace mimic::server {
namespace {

// Creates `dir` if needed and opens `dir/name` for writing (truncated).
Result<std::FILE*> OpenLog(const std::string& dir, const std::string& name, std::string* path) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::Unavailable("cannot create log folder '" + dir + "': " + ec.message());
  *path = (std::filesystem::path(dir) / name).string();
  std::FILE* f = std::fopen(path->c_str(), "wb");
  if (!f) return Status::Unavailable("cannot open log '" + *path + "': " + std::strerror(errno));
  return f;
}

}  // namespace

std::string FinalLogPath(const std::string& dir, const std::string& date_format, bool dated,
                         std::time_t start, const std::string& result, const char* suffix) {
  std::string name;
  if (dated) {
    char stamp[64];
    std::tm tm{};
    localtime_r(&start, &tm);
    const size_t n = std::strftime(stamp, sizeof stamp, date_format.c_str(), &tm);
    name.assign(stamp, n);
  }
  return (std::filesystem::path(dir) / (name + result + suffix)).string();
}

GameLogFiles::GameLogFiles(const soccer::LogSettings& settings)
    : settings_(settings),
      log_(settings.game_log_version, settings.record_messages),
      start_(std::time(nullptr)) {}

Result<std::unique_ptr<GameLogFiles>> GameLogFiles::Create(
    const soccer::LogSettings& settings, const soccer::ServerParams& params, uint64_t player_seed,
    const std::vector<soccer::PlayerType>& types) {
  std::unique_ptr<GameLogFiles> files(new GameLogFiles(settings));
  if (settings.game_log_compression > 0 || settings.text_log_compression > 0) {
    spdlog::warn("event=log_compression_ignored reason=\"mimic-server writes uncompressed logs\"");
  }
  if (settings.game_logging) {
    const std::string name =
        (settings.game_log_fixed ? settings.game_log_fixed_name : "incomplete") + ".rcg";
    auto f = OpenLog(settings.game_log_dir, name, &files->game_path_);
    if (!f.ok()) return f.status();
    files->game_ = *f;
    files->log_.Begin(params, player_seed, types);
  }
  if (settings.text_logging) {
    const std::string name =
        (settings.text_log_fixed ? settings.text_log_fixed_name : "incomplete") + ".rcl";
    auto f = OpenLog(settings.text_log_dir, name, &files->text_path_);
    if (!f.ok()) return f.status();
    files->text_ = *f;
  }
  files->Flush();
  if (files->game_ || files->text_) {
    spdlog::info("event=logs_open game_log={} text_log={} version={}", files->game_path_,
                 files->text_path_, settings.game_log_version);
  }
  return files;
}

GameLogFiles::~GameLogFiles() {
  if (game_) std::fclose(game_);
  if (text_) std::fclose(text_);
}

void GameLogFiles::Write(std::FILE*& file, const std::string& path, const std::string& text) {
  if (!file || text.empty()) return;
  if (std::fwrite(text.data(), 1, text.size(), file) != text.size() || std::fflush(file) != 0) {
    spdlog::error("event=log_write_failed path={} error=\"{}\" reason=\"logging stops here\"", path,
                  std::strerror(errno));
    std::fclose(file);
    file = nullptr;
  }
}

void GameLogFiles::Flush() {
  std::string game = log_.TakeGame();
  std::string text = log_.TakeText();
  Write(game_, game_path_, game);
  Write(text_, text_path_, text);
}

GameLogFiles::Paths GameLogFiles::Close(const sim::World& world, const protocol::TeamNames& teams) {
  Paths paths;
  if (closed_) return paths;
  closed_ = true;
  if (game_) log_.End(world, teams, start_);
  Flush();
  const std::string result = protocol::ResultName(world, teams);
  const auto finish = [&](std::FILE*& file, const std::string& path, bool fixed,
                          const std::string& dir, bool dated, const char* suffix) {
    if (!file) return std::string();
    std::fclose(file);
    file = nullptr;
    if (fixed) return path;
    const std::string final_path =
        FinalLogPath(dir, settings_.log_date_format, dated, start_, result, suffix);
    if (std::rename(path.c_str(), final_path.c_str()) != 0) {
      spdlog::error("event=log_rename_failed from={} to={} error=\"{}\"", path, final_path,
                    std::strerror(errno));
      return path;
    }
    return final_path;
  };
  paths.game = finish(game_, game_path_, settings_.game_log_fixed, settings_.game_log_dir,
                      settings_.game_log_dated, ".rcg");
  paths.text = finish(text_, text_path_, settings_.text_log_fixed, settings_.text_log_dir,
                      settings_.text_log_dated, ".rcl");
  if (!paths.game.empty() || !paths.text.empty()) {
    spdlog::info("event=logs_closed game_log={} text_log={}", paths.game, paths.text);
  }
  return paths;
}

}  // namespace mimic::server
