// mimic-keygen: makes CURVE key pairs for the daemons (docs/SERVICE.md, section CURVE). For each
// NAME it writes DIR/NAME.key (the secret key, mode 0600: stays with the daemon it names) and
// DIR/NAME.pub (the public key: goes to the peers), as ZeroMQ certificates.
//   mimic-keygen --dir keys learner actors/actor-1 evaluators/evaluator-1
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "common/core/command_line.h"
#include "common/storage/file_system.h"
#include "common/transport/curve.h"

using namespace mimic;

namespace {

// NAME is a relative path inside --dir (a subfolder groups keys for an allow-list folder).
bool ValidName(const std::string& name) {
  if (name.empty() || name.front() == '/' || name.back() == '/') return false;
  size_t start = 0;
  while (start <= name.size()) {
    size_t end = name.find('/', start);
    if (end == std::string::npos) end = name.size();
    const std::string part = name.substr(start, end - start);
    if (part.empty() || part == "." || part == "..") return false;
    start = end + 1;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mimic-keygen: writes CURVE key pairs (NAME.key secret, NAME.pub public)"};
  std::string dir = ".";
  bool force = false;
  std::vector<std::string> names;
  app.add_option("--dir", dir, "folder the key files go to (created when missing)")
      ->capture_default_str();
  app.add_flag("--force", force,
               "replace key files that exist (peers holding the old key lose access)");
  app.add_option("names", names, "one key pair per NAME, e.g. learner actors/actor-1")->required();
  if (std::optional<int> code = ParseCommandLine(app, argc, argv)) return *code;

  if (!transport::CurveAvailable()) {
    std::fprintf(stderr, "mimic-keygen: this libzmq was built without CURVE\n");
    return 1;
  }
  storage::FileSystem* fs = storage::FileSystem::Default();
  for (const std::string& name : names) {
    if (!ValidName(name)) {
      std::fprintf(stderr, "mimic-keygen: '%s' is not a relative name inside --dir\n",
                   name.c_str());
      return 2;
    }
  }
  for (const std::string& name : names) {
    const std::string secret_path = dir + "/" + name + ".key";
    const std::string public_path = dir + "/" + name + ".pub";
    // A key replaced by accident locks out whoever holds the old one: never without --force.
    for (const std::string& path : {secret_path, public_path}) {
      if (!force && fs->FileExists(path).ok()) {
        std::fprintf(stderr, "mimic-keygen: %s exists (--force replaces it)\n", path.c_str());
        return 1;
      }
    }
    if (Status st = fs->CreateDirs(storage::DirName(secret_path)); !st.ok()) {
      std::fprintf(stderr, "mimic-keygen: %s\n", st.ToString().c_str());
      return 1;
    }
    auto keys = transport::GenerateCurveKeyPair();
    if (!keys.ok()) {
      std::fprintf(stderr, "mimic-keygen: %s\n", keys.status().ToString().c_str());
      return 1;
    }
    // The secret file first: a public key without its secret would be useless to hand out.
    for (const auto& [path, pair] :
         {std::pair{secret_path, *keys},
          std::pair{public_path, transport::CurveKeyPair{keys->public_key, ""}}}) {
      if (Status st = transport::WriteCurveKeyFile(path, pair, fs); !st.ok()) {
        std::fprintf(stderr, "mimic-keygen: %s: %s\n", path.c_str(), st.ToString().c_str());
        return 1;
      }
    }
    std::printf("event=keygen name=%s secret=%s public=%s public_key=%s\n", name.c_str(),
                secret_path.c_str(), public_path.c_str(), keys->public_key.c_str());
  }
  return 0;
}
