#include "common/transport/curve.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "tests/testing/files.h"
#include "tests/testing/status.h"

namespace mimic::transport {
namespace {

using namespace std::chrono_literals;
using test::TempDir;

#define SKIP_WITHOUT_CURVE() \
  if (!CurveAvailable()) GTEST_SKIP() << "libzmq without CURVE"

CurveKeyPair Keys() {
  auto k = GenerateCurveKeyPair();
  EXPECT_OK(k);
  return *k;
}

Socket Make(Context& ctx, SocketType type, const SocketOptions& options = {}) {
  auto s = Socket::Create(ctx, type, options);
  EXPECT_OK(s);
  return std::move(*s);
}

// A CURVE ROUTER on an ephemeral loopback port (inproc bypasses the security handshake).
struct Server {
  Socket socket;
  std::string endpoint;
};

Server StartServer(Context& ctx, const CurveKeyPair& keys) {
  SocketOptions o;
  o.curve.role = CurveOptions::Role::kServer;
  o.curve.secret_key = keys.secret_key;
  Server s{Make(ctx, SocketType::kRouter, o), ""};
  EXPECT_OK(s.socket.Bind("tcp://127.0.0.1:*"));
  s.endpoint = *s.socket.LastEndpoint();
  return s;
}

Socket Client(Context& ctx, const CurveKeyPair& client, const std::string& server_public) {
  SocketOptions o;
  o.curve.role = CurveOptions::Role::kClient;
  o.curve.secret_key = client.secret_key;
  o.curve.server_public_key = server_public;
  return Make(ctx, SocketType::kDealer, o);
}

// Whether a message sent by client reaches server within the timeout.
bool Delivered(Socket& client, Socket& server, std::chrono::milliseconds timeout) {
  auto sent = client.Send({"secret payload"});
  EXPECT_OK(sent);
  auto got = server.Recv(timeout);
  EXPECT_OK(got);
  return got.ok() && got->has_value() && (**got).frame(1) == "secret payload";
}

TEST(Curve, KeysAndTheirValidation) {
  SKIP_WITHOUT_CURVE();
  CurveKeyPair k = Keys();
  EXPECT_EQ(k.public_key.size(), 40u);
  EXPECT_EQ(k.secret_key.size(), 40u);
  EXPECT_EQ(*CurvePublicKey(k.secret_key), k.public_key);
  EXPECT_NE(Keys().public_key, k.public_key);
  EXPECT_EQ(ValidateCurveKey("short", "key").code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(ValidateCurveKey(std::string(40, '"'), "key").code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(CurvePublicKey("nope").status().code(), Status::Code::kInvalidArgument);
}

TEST(Curve, KeyFilesRoundTripAndSecretsArePrivate) {
  SKIP_WITHOUT_CURVE();
  TempDir dir;
  CurveKeyPair k = Keys();
  const std::string secret_path = dir.File("learner.key");
  ASSERT_OK(WriteCurveKeyFile(secret_path, k));
  struct stat st = {};
  ASSERT_EQ(stat(secret_path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  auto back = ReadCurveKeyFile(secret_path);
  ASSERT_OK(back);
  EXPECT_EQ(back->public_key, k.public_key);
  EXPECT_EQ(back->secret_key, k.secret_key);

  const std::string public_path = dir.File("learner.pub");
  ASSERT_OK(WriteCurveKeyFile(public_path, {k.public_key, ""}));
  back = ReadCurveKeyFile(public_path);
  ASSERT_OK(back);
  EXPECT_TRUE(back->secret_key.empty());

  test::WriteAll(public_path,
                 "public-key = " + Keys().public_key + "\nsecret-key = " + k.secret_key + "\n");
  EXPECT_NE(ReadCurveKeyFile(public_path).status().message().find("does not belong"),
            std::string::npos);
  test::WriteAll(public_path, "colour = blue\n");
  EXPECT_EQ(ReadCurveKeyFile(public_path).status().code(), Status::Code::kInvalidArgument);
}

TEST(Curve, EncryptedRoundTripWithTheRightServerKey) {
  SKIP_WITHOUT_CURVE();
  Context ctx;
  CurveKeyPair server_keys = Keys();
  Server server = StartServer(ctx, server_keys);
  Socket client = Client(ctx, Keys(), server_keys.public_key);
  ASSERT_OK(client.Connect(server.endpoint));
  EXPECT_TRUE(Delivered(client, server.socket, 3000ms));
}

TEST(Curve, AClientWithTheWrongServerKeyNeverGetsThrough) {
  SKIP_WITHOUT_CURVE();
  Context ctx;
  Server server = StartServer(ctx, Keys());
  Socket client = Client(ctx, Keys(), Keys().public_key);
  ASSERT_OK(client.Connect(server.endpoint));
  EXPECT_FALSE(Delivered(client, server.socket, 300ms));

  Socket plain = Make(ctx, SocketType::kDealer);
  ASSERT_OK(plain.Connect(server.endpoint));
  EXPECT_FALSE(Delivered(plain, server.socket, 300ms));
}

TEST(Curve, AuthenticatorAdmitsOnlyAllowedClients) {
  SKIP_WITHOUT_CURVE();
  Context ctx;
  CurveKeyPair server_keys = Keys();
  CurveKeyPair allowed = Keys();
  auto auth = CurveAuthenticator::Start(ctx, {allowed.public_key});
  ASSERT_OK(auth);
  {
    Server server = StartServer(ctx, server_keys);
    Socket stranger = Client(ctx, Keys(), server_keys.public_key);
    ASSERT_OK(stranger.Connect(server.endpoint));
    EXPECT_FALSE(Delivered(stranger, server.socket, 300ms));
    EXPECT_GE((*auth)->refused(), 1u);

    Socket friend_ = Client(ctx, allowed, server_keys.public_key);
    ASSERT_OK(friend_.Connect(server.endpoint));
    EXPECT_TRUE(Delivered(friend_, server.socket, 3000ms));
    EXPECT_GE((*auth)->accepted(), 1u);
  }
  EXPECT_EQ(CurveAuthenticator::Start(ctx, {}).status().code(), Status::Code::kUnavailable)
      << "one handler per context";
  auth->reset();
}

}  // namespace
}  // namespace mimic::transport
