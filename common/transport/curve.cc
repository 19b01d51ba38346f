#include "common/transport/curve.h"

#include <spdlog/spdlog.h>
#include <zmq.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "common/core/logging.h"
#include "common/storage/atomic_file.h"

namespace mimic::transport {
namespace {

constexpr size_t kZ85KeyChars = 40;
constexpr size_t kBinaryKeyBytes = 32;

Status NoCurve() {
  return Status::Unimplemented("this libzmq was built without CURVE (zmq_has(\"curve\") is 0)");
}

// The 32-byte binary form of a Z85 key, or "" when it is not one.
std::string DecodeKey(std::string_view z85) {
  if (z85.size() != kZ85KeyChars) return "";
  std::string text(z85);
  std::string binary(kBinaryKeyBytes, '\0');
  if (zmq_z85_decode(reinterpret_cast<uint8_t*>(binary.data()), text.c_str()) == nullptr) {
    return "";
  }
  return binary;
}

std::string EncodeKey(std::string_view binary) {
  char z85[kZ85KeyChars + 1] = {};
  zmq_z85_encode(z85, reinterpret_cast<const uint8_t*>(binary.data()), binary.size());
  return z85;
}

}  // namespace

bool CurveAvailable() {
  return zmq_has("curve") != 0;
}

Result<CurveKeyPair> GenerateCurveKeyPair() {
  if (!CurveAvailable()) return NoCurve();
  char pub[kZ85KeyChars + 1] = {};
  char sec[kZ85KeyChars + 1] = {};
  if (zmq_curve_keypair(pub, sec) != 0) {
    return Status::IoError(std::string("zmq_curve_keypair: ") + zmq_strerror(zmq_errno()));
  }
  return CurveKeyPair{pub, sec};
}

Status ValidateCurveKey(std::string_view key, std::string_view what) {
  if (key.size() != kZ85KeyChars) {
    return Status::InvalidArgument(std::string(what) + " has " + std::to_string(key.size()) +
                                   " characters, a Z85 CURVE key has 40");
  }
  if (DecodeKey(key).empty()) {
    return Status::InvalidArgument(std::string(what) + " is not valid Z85");
  }
  return Status::Ok();
}

Result<std::string> CurvePublicKey(std::string_view secret_key) {
  if (!CurveAvailable()) return NoCurve();
  MIMIC_RETURN_IF_ERROR(ValidateCurveKey(secret_key, "secret key"));
  std::string secret(secret_key);
  char pub[kZ85KeyChars + 1] = {};
  if (zmq_curve_public(pub, secret.c_str()) != 0) {
    return Status::InvalidArgument(std::string("zmq_curve_public: ") + zmq_strerror(zmq_errno()));
  }
  return std::string(pub);
}

Status WriteCurveKeyFile(const std::string& path, const CurveKeyPair& keys,
                         storage::FileSystem* fs) {
  MIMIC_RETURN_IF_ERROR(ValidateCurveKey(keys.public_key, "public key"));
  const bool secret = !keys.secret_key.empty();
  if (secret) MIMIC_RETURN_IF_ERROR(ValidateCurveKey(keys.secret_key, "secret key"));
  // Z85 has no '"', so the keys quote as they are.
  std::string text =
      secret ? "#   ZeroMQ CURVE **Secret** Certificate (mimic)\n"
               "#   Keep it on the machine of the daemon it names, readable by that daemon only.\n"
             : "#   ZeroMQ CURVE Public Certificate (mimic)\n"
               "#   Give it to the daemons that must recognise this one; check that it arrived\n"
               "#   unchanged.\n";
  text += "\nmetadata\ncurve\n    public-key = \"" + keys.public_key + "\"\n";
  storage::AtomicFileOptions options;
  if (secret) {
    text += "    secret-key = \"" + keys.secret_key + "\"\n";
    options.permissions = 0600;
  }
  return storage::ReplaceFileAtomically(path, text, options, fs);
}

Result<CurveKeyPair> ReadCurveKeyFile(const std::string& path, storage::FileSystem* fs) {
  auto text = storage::ReadFileToString(fs, path);
  if (!text.ok()) return text.status();
  CurveKeyPair keys;
  std::istringstream in(*text);
  std::string line;
  std::string section;  // the top-level ZPL section the line is in; "" before any
  int number = 0;
  auto trim = [](const std::string& s) {
    size_t b = s.find_first_not_of(" \t\r");
    size_t e = s.find_last_not_of(" \t\r");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  while (std::getline(in, line)) {
    ++number;
    auto bad = [&](const std::string& why) {
      return Status::InvalidArgument(path + ":" + std::to_string(number) + ": " + why);
    };
    const std::string content = trim(line);
    if (content.empty() || content[0] == '#') continue;
    const bool indented = line[0] == ' ' || line[0] == '\t';
    size_t eq = content.find('=');
    if (eq == std::string::npos) {
      // A section name; only top-level ones matter (metadata, curve).
      if (!indented) section = content;
      continue;
    }
    if (indented && section != "curve") continue;  // metadata and anything else: not ours
    std::string name = trim(content.substr(0, eq));
    std::string value = trim(content.substr(eq + 1));
    if (value.size() >= 2 && (value.front() == '"' || value.front() == '\'') &&
        value.back() == value.front()) {
      value = value.substr(1, value.size() - 2);
    }
    if (name == "public-key") {
      keys.public_key = value;
    } else if (name == "secret-key") {
      keys.secret_key = value;
    } else {
      return bad("unknown name '" + name + "'");
    }
    Status s = ValidateCurveKey(value, name);
    if (!s.ok()) return bad(s.message());
  }
  if (keys.public_key.empty()) return Status::InvalidArgument(path + ": no public-key line");
  if (!keys.secret_key.empty()) {
    auto derived = CurvePublicKey(keys.secret_key);
    if (!derived.ok()) return derived.status();
    if (*derived != keys.public_key) {
      return Status::InvalidArgument(path + ": public-key does not belong to secret-key");
    }
  }
  return keys;
}

Result<std::vector<std::string>> ReadCurvePublicKeys(const std::vector<std::string>& paths,
                                                     storage::FileSystem* fs) {
  std::vector<std::string> keys;
  auto add = [&](const std::string& file) -> Status {
    auto k = ReadCurveKeyFile(file, fs);
    if (!k.ok()) return k.status();
    // A key listed twice (a file and its folder) counts once.
    if (std::find(keys.begin(), keys.end(), k->public_key) == keys.end()) {
      keys.push_back(k->public_key);
    }
    return Status::Ok();
  };
  for (const std::string& path : paths) {
    std::error_code ec;
    if (!std::filesystem::is_directory(path, ec)) {
      MIMIC_RETURN_IF_ERROR(add(path));
      continue;
    }
    // Sorted, so the keys (and any error) come in the same order on every start.
    std::vector<std::string> files;
    for (const auto& entry : std::filesystem::directory_iterator(path, ec)) {
      if (entry.path().extension() == ".pub" && entry.is_regular_file(ec)) {
        files.push_back(entry.path().string());
      }
    }
    if (ec) return Status::IoError("cannot list " + path + ": " + ec.message());
    if (files.empty()) return Status::InvalidArgument(path + " holds no *.pub key file");
    std::sort(files.begin(), files.end());
    for (const std::string& file : files) MIMIC_RETURN_IF_ERROR(add(file));
  }
  return keys;
}

Result<CurveOptions> CurveClientOptions(const std::string& key_file,
                                        const std::string& server_key_file,
                                        storage::FileSystem* fs) {
  CurveOptions options;
  if (key_file.empty() && server_key_file.empty()) return options;
  if (key_file.empty() || server_key_file.empty()) {
    return Status::InvalidArgument(
        "a CURVE client needs both its own key file and the server's public key file");
  }
  auto own = ReadCurveKeyFile(key_file, fs);
  if (!own.ok()) return own.status();
  if (own->secret_key.empty()) {
    return Status::InvalidArgument(key_file +
                                   " holds no secret-key (give the .key file, not .pub)");
  }
  auto server = ReadCurveKeyFile(server_key_file, fs);
  if (!server.ok()) return server.status();
  options.role = CurveOptions::Role::kClient;
  options.secret_key = own->secret_key;
  options.server_public_key = server->public_key;
  return options;
}

// ---- CurveAuthenticator ----

CurveAuthenticator::CurveAuthenticator(Socket zap, Socket stop_receiver, Socket stop_sender,
                                       KeySet everywhere, std::map<std::string, KeySet> by_domain)
    : zap_(std::move(zap)),
      stop_receiver_(std::move(stop_receiver)),
      stop_sender_(std::move(stop_sender)),
      everywhere_(std::move(everywhere)),
      by_domain_(std::move(by_domain)) {}

Result<std::unique_ptr<CurveAuthenticator>> CurveAuthenticator::Start(
    Context& context, const std::vector<std::string>& allowed_public_keys) {
  if (!CurveAvailable()) return NoCurve();
  KeySet everywhere;
  for (const std::string& key : allowed_public_keys) {
    MIMIC_RETURN_IF_ERROR(ValidateCurveKey(key, "allowed client key"));
    everywhere.insert(DecodeKey(key));
  }
  return Launch(context, std::move(everywhere), {});
}

Result<std::unique_ptr<CurveAuthenticator>> CurveAuthenticator::StartPerDomain(
    Context& context, const std::vector<CurveAllowList>& allow_lists) {
  if (!CurveAvailable()) return NoCurve();
  std::map<std::string, KeySet> by_domain;
  for (const CurveAllowList& list : allow_lists) {
    KeySet& keys = by_domain[list.domain];
    for (const std::string& key : list.public_keys) {
      MIMIC_RETURN_IF_ERROR(ValidateCurveKey(key, "allowed client key of " + list.domain));
      keys.insert(DecodeKey(key));
    }
  }
  return Launch(context, {}, std::move(by_domain));
}

Result<std::unique_ptr<CurveAuthenticator>> CurveAuthenticator::Launch(
    Context& context, KeySet everywhere, std::map<std::string, KeySet> by_domain) {
  SocketOptions options;
  options.max_frames = 16;
  auto zap = Socket::Create(context, SocketType::kRep, options);
  if (!zap.ok()) return zap.status();
  MIMIC_RETURN_IF_ERROR(zap->Bind("inproc://zeromq.zap.01"));
  // A private wake-up pair: the name only has to be unique within the context.
  const std::string stop_endpoint =
      "inproc://mimic-zap-stop-" + std::to_string(reinterpret_cast<uintptr_t>(&context));
  auto receiver = Socket::Create(context, SocketType::kPair);
  if (!receiver.ok()) return receiver.status();
  MIMIC_RETURN_IF_ERROR(receiver->Bind(stop_endpoint));
  auto sender = Socket::Create(context, SocketType::kPair);
  if (!sender.ok()) return sender.status();
  MIMIC_RETURN_IF_ERROR(sender->Connect(stop_endpoint));
  std::unique_ptr<CurveAuthenticator> auth(
      new CurveAuthenticator(std::move(*zap), std::move(*receiver), std::move(*sender),
                             std::move(everywhere), std::move(by_domain)));
  auth->thread_ = std::thread([a = auth.get()] { a->Run(); });
  return auth;
}

CurveAuthenticator::~CurveAuthenticator() {
  if (thread_.joinable()) {
    auto sent = stop_sender_.Send({"stop"}, Wait::kBlock);
    if (!sent.ok() || !*sent) spdlog::error("event=zap_stop_failed");
    thread_.join();
  }
}

Message CurveAuthenticator::Answer(const Message& request) {
  // ZAP 1.0 (RFC 27): version, request id, domain, address, routing id, mechanism, credentials.
  std::string_view request_id = request.size() > 1 ? request.frame(1) : "";
  std::string_view domain = request.size() > 2 ? request.frame(2) : "";
  std::string_view address = request.size() > 3 ? request.frame(3) : "";
  bool ok = false;
  std::string client_key;
  std::string why = "malformed ZAP request";
  if (request.size() >= 7 && request.frame(0) == "1.0") {
    const std::string key(request.frame(6));
    if (key.size() == kBinaryKeyBytes) client_key = EncodeKey(key);
    const auto list = by_domain_.find(std::string(domain));
    if (request.frame(5) != "CURVE") {
      why = "only CURVE clients are accepted";
    } else if (key.size() != kBinaryKeyBytes) {
      why = "malformed client key";
    } else if (everywhere_.count(key) > 0 ||
               (list != by_domain_.end() && list->second.count(key) > 0)) {
      ok = true;
    } else {
      why = everywhere_.empty() && list == by_domain_.end() ? "no client is allowed on this socket"
                                                            : "client key not allowed";
    }
  }
  if (ok) {
    accepted_.fetch_add(1);
    spdlog::debug("event=curve_client_accepted domain={} address={} client_key={}",
                  LogValue(std::string(domain)), LogValue(std::string(address)),
                  LogValue(client_key));
  } else {
    const uint64_t refused = refused_.fetch_add(1) + 1;
    // A client retries its handshake; its refusals would otherwise fill the log.
    if (refused <= 10 || refused % 1000 == 0) {
      spdlog::warn(
          "event=curve_client_refused domain={} address={} client_key={} reason={} "
          "refused={}",
          LogValue(std::string(domain)), LogValue(std::string(address)),
          LogValue(client_key.empty() ? "none" : client_key), LogValue(why), refused);
    }
  }
  // The user id (the client's key) becomes the connection's User-Id property.
  return Message{"1.0", request_id, ok ? "200" : "400", ok ? "OK" : why, ok ? client_key : "", ""};
}

void CurveAuthenticator::Run() {
  Poller poller;
  const size_t zap = poller.Add(zap_);
  const size_t stop = poller.Add(stop_receiver_);
  while (true) {
    auto ready = poller.Wait(std::chrono::milliseconds(-1));
    if (!ready.ok()) return;  // context shut down
    if (poller.Ready(stop)) return;
    if (!poller.Ready(zap)) continue;
    auto request = zap_.Recv(Wait::kDontWait);
    if (!request.ok()) {
      // REP must still answer to stay in step; an unreadable request gets a refusal.
      Message refusal{"1.0", "", "400", "malformed ZAP request", "", ""};
      [[maybe_unused]] auto sent = zap_.Send(refusal, Wait::kBlock);
      refused_.fetch_add(1);
      continue;
    }
    if (!request->has_value()) continue;
    Message reply = Answer(**request);
    [[maybe_unused]] auto sent = zap_.Send(reply, Wait::kBlock);
  }
}

}  // namespace mimic::transport
