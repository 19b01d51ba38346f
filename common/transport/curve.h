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
#include <map>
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

// Key files are ZeroMQ's certificates (ZPL text, as czmq's zcert and pyzmq's zmq.auth write
// them): a "curve" section with `public-key = "<z85>"` and, in a secret file, `secret-key =
// "<z85>"`; the "metadata" section and '#' comments are ignored. Files holding only the two
// `name = <z85>` lines (no sections, no quotes) read too. Written atomically; a file with a secret
// key gets mode 0600.
Status WriteCurveKeyFile(const std::string& path, const CurveKeyPair& keys,
                         storage::FileSystem* fs = storage::FileSystem::Default());
// Reads a key file. kInvalidArgument for a malformed file or a public key that does not belong to
// the secret key.
Result<CurveKeyPair> ReadCurveKeyFile(const std::string& path,
                                      storage::FileSystem* fs = storage::FileSystem::Default());
// The public keys of an allow-list as a daemon's flags give it: each path is a key file, or a
// directory whose every "*.pub" file is one (other files there are left alone). kInvalidArgument
// for a malformed file, kNotFound for a path that is not there, and an empty directory is an
// error too (a typo would otherwise admit nobody without saying so). A key found twice is listed
// once.
Result<std::vector<std::string>> ReadCurvePublicKeys(
    const std::vector<std::string>& paths,
    storage::FileSystem* fs = storage::FileSystem::Default());

// A client socket's CURVE options from its own key file (secret) and the server's public key
// file. Both empty: CURVE off (Role::kNone). kInvalidArgument when only one is given or a file
// does not hold what it must.
Result<CurveOptions> CurveClientOptions(const std::string& key_file,
                                        const std::string& server_key_file,
                                        storage::FileSystem* fs = storage::FileSystem::Default());

// Which clients a CURVE server socket admits: those whose public key is listed under the
// socket's ZAP domain (CurveOptions::zap_domain).
struct CurveAllowList {
  std::string domain;
  std::vector<std::string> public_keys;  // Z85
};

// Answers libzmq's ZAP requests (inproc://zeromq.zap.01) on a Context from its own thread: CURVE
// clients whose public key is allowed complete the handshake, every other client is refused (and
// logged: event=curve_client_refused domain=.. address=.. client_key=.. reason=.., the first ten
// and then every 1000th). A client without CURVE, or with the wrong server key, fails the
// handshake before any ZAP request and never reaches the socket either.
// Thread safety: the counters may be read from any thread.
class CurveAuthenticator {
 public:
  // Starts the handler. Start it before the server socket accepts connections. kUnavailable when
  // another handler is already bound on context.
  // This form admits the keys on every socket of the context, whatever its domain.
  static Result<std::unique_ptr<CurveAuthenticator>> Start(
      Context& context, const std::vector<std::string>& allowed_public_keys);
  // This one admits each list's keys only on the sockets of its domain; a domain without a list
  // admits nobody.
  static Result<std::unique_ptr<CurveAuthenticator>> StartPerDomain(
      Context& context, const std::vector<CurveAllowList>& allow_lists);
  // Stops the thread. REQUIRES the Context is still alive.
  ~CurveAuthenticator();
  CurveAuthenticator(const CurveAuthenticator&) = delete;
  CurveAuthenticator& operator=(const CurveAuthenticator&) = delete;

  uint64_t accepted() const { return accepted_.load(); }
  uint64_t refused() const { return refused_.load(); }

 private:
  // 32-byte binary keys: admitted on every domain, and per domain.
  using KeySet = std::set<std::string>;
  CurveAuthenticator(Socket zap, Socket stop_receiver, Socket stop_sender, KeySet everywhere,
                     std::map<std::string, KeySet> by_domain);
  static Result<std::unique_ptr<CurveAuthenticator>> Launch(
      Context& context, KeySet everywhere, std::map<std::string, KeySet> by_domain);
  void Run();
  // The six-frame ZAP reply to request.
  Message Answer(const Message& request);

  Socket zap_;
  Socket stop_receiver_;           // used by the thread
  Socket stop_sender_;             // used by the destructor
  const KeySet everywhere_;
  const std::map<std::string, KeySet> by_domain_;
  std::atomic<uint64_t> accepted_{0};
  std::atomic<uint64_t> refused_{0};
  std::thread thread_;
};

}  // namespace mimic::transport
