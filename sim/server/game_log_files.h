// GameLogFiles: where mimic-server's game log (.rcg) and text log (.rcl) go, named as rcssserver 19
// names them: written as "incomplete.rcg" / "incomplete.rcl" (or server::*_log_fixed_name with
// *_log_fixed) in server::game_log_dir / text_log_dir, flushed after every step, and renamed at
// the end to "<start time in log_date_format><L>_<score>-vs-<R>_<score>.rcg" (without the date
// when *_log_dated is off). The text comes from protocol::GameLog.
//
// A file that cannot be opened fails Create (the server does not start, as rcssserver); a write
// that fails later is logged once and logging stops, the game goes on.
#pragma once

#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "common/core/status.h"
#include "common/soccer/player_types.h"
#include "common/soccer/server_params.h"
#include "sim/protocol/game_log.h"

namespace mimic::server {

class GameLogFiles {
 public:
  // Opens the files `settings` asks for (none: a GameLogFiles that writes nothing) and writes
  // the game log's header.
  static Result<std::unique_ptr<GameLogFiles>> Create(const soccer::LogSettings& settings,
                                                      const soccer::ServerParams& params,
                                                      uint64_t player_seed,
                                                      const std::vector<soccer::PlayerType>& types);
  ~GameLogFiles();  // Close() if not closed

  protocol::GameLog* log() { return &log_; }
  bool game_logging() const { return game_ != nullptr; }
  bool text_logging() const { return text_ != nullptr; }
  // Writes what the log has gathered and flushes (after each step, as rcssserver).
  void Flush();
  // The closing records, the files closed and renamed by the result. Returns the final paths
  // ("" for a log that is off).
  struct Paths {
    std::string game;
    std::string text;
  };
  Paths Close(const sim::World& world, const protocol::TeamNames& teams);

 private:
  GameLogFiles(const soccer::LogSettings& settings);
  void Write(std::FILE*& file, const std::string& path, const std::string& text);

  soccer::LogSettings settings_;
  protocol::GameLog log_;
  std::time_t start_;
  std::FILE* game_ = nullptr;
  std::FILE* text_ = nullptr;
  std::string game_path_;
  std::string text_path_;
  bool closed_ = false;
};

// The final name of a log: "<date><result>.rcg" in `dir` (rcssserver's renameLogs).
std::string FinalLogPath(const std::string& dir, const std::string& date_format, bool dated,
                         std::time_t start, const std::string& result, const char* suffix);

}  // namespace mimic::server
