// CURVE security for mimic's sockets (SocketOptions::curve): keys, key files, and an authenticator
// that restricts a CURVE server to known clients.
//
// Without an authenticator a CURVE server encrypts every connection and proves its identity to
// clients that know its public key, but accepts any client. With a CurveAuthenticator running on
// the server's Context, only clients whose public key is on its list complete the handshake.
//
// Keys are Z85 text, 40 characters (32 bytes). Everything here returns kUnimplemented when libzmq
// was built without CURVE (CurveAvailable() is false).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "common/core/status.h"
#include "common/storage/file_system.h"
#include "common/transport/zmq_socket.h"

namespace mimic::transport {

// zmq_has("curve").
bool CurveAvailable();

struct CurveKeyPair {
  std::string public_key;  // Z85
  std::string secret_key;  // Z85; empty in a public key file
};

// A fresh long-term key pair.
Result<CurveKeyPair> GenerateCurveKeyPair();
// The public key of a Z85 secret key.
Result<std::string> CurvePublicKey(std::string_view secret_key);
// kInvalidArgument unless key is 40 characters of valid Z85; what names the key in the message.
Status ValidateCurveKey(std::string_view key, std::string_view what);

// Key files are text: "public-key = <z85>" and, for a secret file, "secret-key = <z85>"; lines
// starting with '#' are comments. Written atomically; a file with a secret key gets mode 0600.
Status WriteCurveKeyFile(const std::string& path, const CurveKeyPair& keys,
                         storage::FileSystem* fs = storage::FileSystem::Default());
// Reads a key file. kInvalidArgument for a malformed file or a public key that does not belong to
// the secret key.
Result<CurveKeyPair> ReadCurveKeyFile(const std::string& path,
                                      storage::FileSystem* fs = storage::FileSystem::Default());

// Answers libzmq's ZAP requests (inproc://zeromq.zap.01) on a Context from its own thread: CURVE
// clients whose public key is allowed complete the handshake, every other client is refused.
// Thread safety: the counters may be read from any thread.
class CurveAuthenticator {
 public:
  // Starts the handler. Start it before the server socket accepts connections. kUnavailable when
  // another handler is already bound on context.
  static Result<std::unique_ptr<CurveAuthenticator>> Start(
      Context& context, const std::vector<std::string>& allowed_public_keys);
  // Stops the thread. REQUIRES the Context is still alive.
  ~CurveAuthenticator();
  CurveAuthenticator(const CurveAuthenticator&) = delete;
  CurveAuthenticator& operator=(const CurveAuthenticator&) = delete;

  uint64_t accepted() const { return accepted_.load(); }
  uint64_t refused() const { return refused_.load(); }

 private:
  CurveAuthenticator(Socket zap, Socket stop_receiver, Socket stop_sender,
                     std::set<std::string> allowed);
  void Run();
  // The six-frame ZAP reply to request.
  Message Answer(const Message& request);

  Socket zap_;
  Socket stop_receiver_;           // used by the thread
  Socket stop_sender_;             // used by the destructor
  std::set<std::string> allowed_;  // 32-byte binary keys
  std::atomic<uint64_t> accepted_{0};
  std::atomic<uint64_t> refused_{0};
  std::thread thread_;
};

}  // namespace mimic::transport
