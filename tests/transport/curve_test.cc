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

Server StartServer(Context& ctx, const CurveKeyPair& keys, const std::string& zap_domain = "") {
  SocketOptions o;
  o.curve.role = CurveOptions::Role::kServer;
  o.curve.secret_key = keys.secret_key;
  o.curve.zap_domain = zap_domain;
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

TEST(Curve, KeyFilesAreZeroMqCertificates) {
  SKIP_WITHOUT_CURVE();
  TempDir dir;
  CurveKeyPair k = Keys();
  ASSERT_OK(WriteCurveKeyFile(dir.File("a.key"), k));
  ASSERT_OK(WriteCurveKeyFile(dir.File("a.pub"), {k.public_key, ""}));
  // The ZPL layout czmq's zcert and pyzmq's zmq.auth read: a curve section, quoted keys.
  const std::string secret = test::ReadAll(dir.File("a.key"));
  EXPECT_NE(secret.find("\ncurve\n    public-key = \"" + k.public_key + "\"\n"), std::string::npos)
      << secret;
  EXPECT_NE(secret.find("    secret-key = \"" + k.secret_key + "\"\n"), std::string::npos);
  EXPECT_EQ(test::ReadAll(dir.File("a.pub")).find("secret-key"), std::string::npos);

  // A certificate as pyzmq writes it (metadata with an entry, single-quoted too) reads back.
  test::WriteAll(dir.File("py.key_secret"),
                 "#   ****  Generated by pyzmq  ****\n#   ZeroMQ CURVE **Secret** Certificate\n\n"
                 "metadata\n    name = \"actor-1\"\ncurve\n    public-key = \"" +
                     k.public_key + "\"\n    secret-key = '" + k.secret_key + "'\n");
  auto py = ReadCurveKeyFile(dir.File("py.key_secret"));
  ASSERT_OK(py);
  EXPECT_EQ(py->public_key, k.public_key);
  EXPECT_EQ(py->secret_key, k.secret_key);

  test::WriteAll(dir.File("bad.pub"),
                 "curve\n    public-key = \"" + k.public_key + "\"\n    colour = \"blue\"\n");
  EXPECT_NE(ReadCurveKeyFile(dir.File("bad.pub")).status().message().find("bad.pub:3"),
            std::string::npos);
  test::WriteAll(dir.File("short.pub"), "curve\n    public-key = \"abc\"\n");
  EXPECT_EQ(ReadCurveKeyFile(dir.File("short.pub")).status().code(),
            Status::Code::kInvalidArgument);
  test::WriteAll(dir.File("empty.pub"), "metadata\ncurve\n");
  EXPECT_EQ(ReadCurveKeyFile(dir.File("empty.pub")).status().code(),
            Status::Code::kInvalidArgument);
}

TEST(Curve, AllowListsComeFromKeyFilesAndFoldersOfPublicKeys) {
  SKIP_WITHOUT_CURVE();
  TempDir dir;
  CurveKeyPair a = Keys(), b = Keys(), c = Keys();
  ASSERT_EQ(mkdir(dir.File("actors").c_str(), 0700), 0);
  ASSERT_OK(WriteCurveKeyFile(dir.File("actors/b.pub"), {b.public_key, ""}));
  ASSERT_OK(WriteCurveKeyFile(dir.File("actors/a.pub"), {a.public_key, ""}));
  // An actor's secret key lying in the folder is not taken for an allowed key.
  ASSERT_OK(WriteCurveKeyFile(dir.File("actors/c.key"), c));
  ASSERT_OK(WriteCurveKeyFile(dir.File("single.pub"), {c.public_key, ""}));

  auto keys = ReadCurvePublicKeys({dir.File("actors"), dir.File("single.pub")});
  ASSERT_OK(keys);
  EXPECT_EQ(*keys, (std::vector<std::string>{a.public_key, b.public_key, c.public_key}))
      << "the folder's files in name order, then the file";
  keys = ReadCurvePublicKeys({dir.File("actors/a.pub"), dir.File("actors")});
  ASSERT_OK(keys);
  EXPECT_EQ(*keys, (std::vector<std::string>{a.public_key, b.public_key})) << "each key once";
  EXPECT_OK(ReadCurvePublicKeys({}));
  EXPECT_EQ(ReadCurvePublicKeys({dir.File("missing.pub")}).status().code(),
            Status::Code::kNotFound);
  ASSERT_EQ(mkdir(dir.File("none").c_str(), 0700), 0);
  EXPECT_EQ(ReadCurvePublicKeys({dir.File("none")}).status().code(), Status::Code::kInvalidArgument)
      << "an empty folder is a mistake, not an allow-list of nobody";
}

TEST(Curve, ClientOptionsNeedTheirOwnSecretAndTheServersPublicKey) {
  SKIP_WITHOUT_CURVE();
  TempDir dir;
  CurveKeyPair own = Keys(), server = Keys();
  ASSERT_OK(WriteCurveKeyFile(dir.File("own.key"), own));
  ASSERT_OK(WriteCurveKeyFile(dir.File("own.pub"), {own.public_key, ""}));
  ASSERT_OK(WriteCurveKeyFile(dir.File("server.pub"), {server.public_key, ""}));

  auto off = CurveClientOptions("", "");
  ASSERT_OK(off);
  EXPECT_EQ(off->role, CurveOptions::Role::kNone);
  auto on = CurveClientOptions(dir.File("own.key"), dir.File("server.pub"));
  ASSERT_OK(on);
  EXPECT_EQ(on->role, CurveOptions::Role::kClient);
  EXPECT_EQ(on->secret_key, own.secret_key);
  EXPECT_EQ(on->server_public_key, server.public_key);

  EXPECT_EQ(CurveClientOptions(dir.File("own.key"), "").status().code(),
            Status::Code::kInvalidArgument);
  EXPECT_EQ(CurveClientOptions("", dir.File("server.pub")).status().code(),
            Status::Code::kInvalidArgument);
  EXPECT_NE(CurveClientOptions(dir.File("own.pub"), dir.File("server.pub"))
                .status()
                .message()
                .find("no secret-key"),
            std::string::npos);
}

TEST(Curve, EachDomainAdmitsOnlyItsOwnClients) {
  SKIP_WITHOUT_CURVE();
  Context ctx;
  CurveKeyPair server_keys = Keys();
  CurveKeyPair actor = Keys(), evaluator = Keys();
  auto auth = CurveAuthenticator::StartPerDomain(
      ctx, {{"ingest", {actor.public_key}}, {"reports", {evaluator.public_key}}});
  ASSERT_OK(auth);
  {
    Server ingest = StartServer(ctx, server_keys, "ingest");
    Server reports = StartServer(ctx, server_keys, "reports");
    Server other = StartServer(ctx, server_keys, "other");

    Socket evaluator_on_ingest = Client(ctx, evaluator, server_keys.public_key);
    ASSERT_OK(evaluator_on_ingest.Connect(ingest.endpoint));
    EXPECT_FALSE(Delivered(evaluator_on_ingest, ingest.socket, 300ms));
    Socket actor_on_reports = Client(ctx, actor, server_keys.public_key);
    ASSERT_OK(actor_on_reports.Connect(reports.endpoint));
    EXPECT_FALSE(Delivered(actor_on_reports, reports.socket, 300ms));
    Socket actor_on_other = Client(ctx, actor, server_keys.public_key);
    ASSERT_OK(actor_on_other.Connect(other.endpoint));
    EXPECT_FALSE(Delivered(actor_on_other, other.socket, 300ms)) << "a domain without a list";
    EXPECT_GE((*auth)->refused(), 3u);
    EXPECT_EQ((*auth)->accepted(), 0u);

    Socket actor_on_ingest = Client(ctx, actor, server_keys.public_key);
    ASSERT_OK(actor_on_ingest.Connect(ingest.endpoint));
    EXPECT_TRUE(Delivered(actor_on_ingest, ingest.socket, 3000ms));
    Socket evaluator_on_reports = Client(ctx, evaluator, server_keys.public_key);
    ASSERT_OK(evaluator_on_reports.Connect(reports.endpoint));
    EXPECT_TRUE(Delivered(evaluator_on_reports, reports.socket, 3000ms));
    EXPECT_EQ((*auth)->accepted(), 2u);
  }
  auth->reset();
}

}  // namespace
}  // namespace mimic::transport
