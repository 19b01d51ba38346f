#include "common/transport/curve.h"

#include <spdlog/spdlog.h>
#include <zmq.h>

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
  std::string text = "# mimic CURVE key (Z85)\npublic-key = " + keys.public_key + "\n";
  storage::AtomicFileOptions options;
  if (!keys.secret_key.empty()) {
    MIMIC_RETURN_IF_ERROR(ValidateCurveKey(keys.secret_key, "secret key"));
    text += "secret-key = " + keys.secret_key + "\n";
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
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    auto bad = [&](const std::string& why) {
      return Status::InvalidArgument(path + ":" + std::to_string(number) + ": " + why);
    };
    if (line.empty() || line[0] == '#') continue;
    size_t eq = line.find('=');
    if (eq == std::string::npos) return bad("expected name = value");
    auto trim = [](std::string s) {
      size_t b = s.find_first_not_of(" \t\r");
      size_t e = s.find_last_not_of(" \t\r");
      return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
    };
    std::string name = trim(line.substr(0, eq));
    std::string value = trim(line.substr(eq + 1));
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

// ---- CurveAuthenticator ----

CurveAuthenticator::CurveAuthenticator(Socket zap, Socket stop_receiver, Socket stop_sender,
                                       std::set<std::string> allowed)
    : zap_(std::move(zap)),
      stop_receiver_(std::move(stop_receiver)),
      stop_sender_(std::move(stop_sender)),
      allowed_(std::move(allowed)) {}

Result<std::unique_ptr<CurveAuthenticator>> CurveAuthenticator::Start(
    Context& context, const std::vector<std::string>& allowed_public_keys) {
  if (!CurveAvailable()) return NoCurve();
  std::set<std::string> allowed;
  for (const std::string& key : allowed_public_keys) {
    MIMIC_RETURN_IF_ERROR(ValidateCurveKey(key, "allowed client key"));
    allowed.insert(DecodeKey(key));
  }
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
  std::unique_ptr<CurveAuthenticator> auth(new CurveAuthenticator(
      std::move(*zap), std::move(*receiver), std::move(*sender), std::move(allowed)));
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
  bool ok = false;
  std::string user;
  std::string why = "malformed ZAP request";
  if (request.size() >= 7 && request.frame(0) == "1.0") {
    if (request.frame(5) != "CURVE") {
      why = "only CURVE clients are accepted";
    } else if (request.frame(6).size() != kBinaryKeyBytes ||
               allowed_.count(std::string(request.frame(6))) == 0) {
      why = "client key not allowed";
    } else {
      ok = true;
      user = EncodeKey(request.frame(6));
    }
  }
  if (ok) {
    accepted_.fetch_add(1);
  } else {
    refused_.fetch_add(1);
    spdlog::warn("event=curve_client_refused reason={}", LogValue(why));
  }
  return Message{"1.0", request_id, ok ? "200" : "400", ok ? "OK" : why, user, ""};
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
