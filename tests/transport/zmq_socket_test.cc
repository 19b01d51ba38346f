#include "common/transport/zmq_socket.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <random>
#include <thread>

#include "common/core/signals.h"
#include "proto/codec.h"
#include "tests/testing/files.h"
#include "tests/testing/status.h"

namespace mimic::transport {
namespace {

using namespace std::chrono_literals;

Socket Make(Context& ctx, SocketType type, const SocketOptions& options = {}) {
  auto s = Socket::Create(ctx, type, options);
  EXPECT_OK(s);
  return std::move(*s);
}

// Receives with a generous timeout (the peer already sent: this only waits for delivery).
Message RecvOne(Socket& s) {
  auto got = s.Recv(2000ms);
  EXPECT_OK(got);
  if (!got.ok() || !got->has_value()) {
    ADD_FAILURE() << "no message within 2 s";
    return {};
  }
  return std::move(**got);
}

std::vector<std::string> Frames(const Message& m) {
  std::vector<std::string> out;
  for (size_t i = 0; i < m.size(); ++i) out.emplace_back(m.frame(i));
  return out;
}

TEST(Zmq, DealerRouterRoundTripWithRoutingId) {
  Context ctx;
  Socket router = Make(ctx, SocketType::kRouter);
  ASSERT_OK(router.Bind("inproc://dealer-router"));
  SocketOptions o;
  o.routing_id = "actor-7";
  Socket dealer = Make(ctx, SocketType::kDealer, o);
  ASSERT_OK(dealer.Connect("inproc://dealer-router"));

  auto sent = dealer.Send({"hello"});
  ASSERT_TRUE(sent.ok() && *sent);
  Message in = RecvOne(router);
  EXPECT_EQ(Frames(in), (std::vector<std::string>{"actor-7", "hello"}));

  ASSERT_TRUE(*router.Send({in.frame(0), "ack"}));
  EXPECT_EQ(Frames(RecvOne(dealer)), (std::vector<std::string>{"ack"}));
}

TEST(Zmq, PubSubDeliversOnlyTheSubscribedTopic) {
  Context ctx;
  Socket pub = Make(ctx, SocketType::kPub);
  ASSERT_OK(pub.Bind("inproc://snapshots"));
  Socket sub = Make(ctx, SocketType::kSub);
  ASSERT_OK(sub.Connect("inproc://snapshots"));
  ASSERT_OK(sub.Subscribe(kSnapshotTopic));
  // A subscription reaches the publisher asynchronously: publish until the first one arrives.
  std::optional<Message> first;
  for (int attempt = 0; attempt < 200 && !first; ++attempt) {
    ASSERT_OK(pub.Send({"other-topic", "x"}));
    ASSERT_OK(pub.Send({kSnapshotTopic, "v1"}));
    auto got = sub.Recv(10ms);
    ASSERT_OK(got);
    first = std::move(*got);
  }
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->frame(0), kSnapshotTopic);
  EXPECT_EQ(first->frame(1), "v1");
}

TEST(Zmq, PushPullCarriesMultipartMessagesWhole) {
  Context ctx;
  Socket pull = Make(ctx, SocketType::kPull);
  ASSERT_OK(pull.Bind("inproc://reports"));
  Socket push = Make(ctx, SocketType::kPush);
  ASSERT_OK(push.Connect("inproc://reports"));
  Message m{"a", "", "ccc"};
  std::string big(1 << 20, 'z');
  m.Add(std::move(big));  // sent without a copy
  EXPECT_EQ(m.total_bytes(), 4u + (1u << 20));
  ASSERT_TRUE(*push.Send(m, Wait::kBlock));
  EXPECT_TRUE(m.empty());
  Message in = RecvOne(pull);
  ASSERT_EQ(in.size(), 4u);
  EXPECT_EQ(in.frame(0), "a");
  EXPECT_EQ(in.frame(1), "");
  EXPECT_EQ(in.frame(2), "ccc");
  EXPECT_EQ(in.frame(3), std::string(1 << 20, 'z'));
}

TEST(Zmq, NothingThereIsAnEmptyOptionalNotAnError) {
  Context ctx;
  Socket pull = Make(ctx, SocketType::kPull);
  ASSERT_OK(pull.Bind("inproc://quiet"));
  auto got = pull.Recv(Wait::kDontWait);
  ASSERT_OK(got);
  EXPECT_FALSE(got->has_value());
  got = pull.Recv(5ms);
  ASSERT_OK(got);
  EXPECT_FALSE(got->has_value());

  // A DEALER with no connection cannot queue anything: the send would block.
  Socket lonely = Make(ctx, SocketType::kDealer);
  Message m{"x"};
  auto sent = lonely.Send(m);
  ASSERT_OK(sent);
  EXPECT_FALSE(*sent);
  EXPECT_EQ(m.size(), 1u) << "a refused message stays with the caller";
}

TEST(Zmq, HighWaterMarkMakesSendsWouldBlock) {
  Context ctx;
  SocketOptions small;
  small.send_hwm = 2;
  small.recv_hwm = 2;
  Socket pull = Make(ctx, SocketType::kPull, small);
  ASSERT_OK(pull.Bind("inproc://hwm"));
  Socket push = Make(ctx, SocketType::kPush, small);
  ASSERT_OK(push.Connect("inproc://hwm"));
  int queued = 0;
  while (queued < 1000) {
    auto sent = push.Send({"m"});
    ASSERT_OK(sent);
    if (!*sent) break;
    ++queued;
  }
  EXPECT_LT(queued, 1000);
  EXPECT_GE(queued, 2);
  // Draining makes room again (libzmq reopens the pipe once the reader passes its low-water mark).
  for (int i = 0; i < queued; ++i) ASSERT_EQ(RecvOne(pull).size(), 1u);
  bool resumed = false;
  for (int i = 0; i < 200 && !resumed; ++i) {
    resumed = *push.Send({"m"});
    if (!resumed) std::this_thread::sleep_for(1ms);
  }
  EXPECT_TRUE(resumed);
}

TEST(Zmq, RouterMandatoryReportsAnUnknownPeer) {
  Context ctx;
  Socket router = Make(ctx, SocketType::kRouter);
  ASSERT_OK(router.Bind("inproc://mandatory"));
  auto sent = router.Send({"nobody", "ack"});
  EXPECT_EQ(sent.status().code(), Status::Code::kUnavailable);
  EXPECT_NE(sent.status().message().find("routing id"), std::string::npos)
      << sent.status().ToString();
}

TEST(Zmq, OversizedFrameIsRefusedAndTheSocketStaysUsable) {
  Context ctx;
  SocketOptions limited;
  limited.max_frame_bytes = 1024;
  Socket pull = Make(ctx, SocketType::kPull, limited);
  ASSERT_OK(pull.Bind("inproc://big"));
  Socket push = Make(ctx, SocketType::kPush);
  ASSERT_OK(push.Connect("inproc://big"));
  ASSERT_TRUE(*push.Send({"small", std::string(2048, 'b')}, Wait::kBlock));
  ASSERT_TRUE(*push.Send({"after"}, Wait::kBlock));
  auto got = pull.Recv(2000ms);
  EXPECT_EQ(got.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(got.status().message().find("frame 1 of 2048 bytes exceeds the limit of 1024"),
            std::string::npos)
      << got.status().ToString();
  EXPECT_EQ(Frames(RecvOne(pull)), (std::vector<std::string>{"after"}));
}

TEST(Zmq, TooManyFramesAreRefused) {
  Context ctx;
  SocketOptions limited;
  limited.max_frames = 3;
  Socket pull = Make(ctx, SocketType::kPull, limited);
  ASSERT_OK(pull.Bind("inproc://frames"));
  Socket push = Make(ctx, SocketType::kPush);
  ASSERT_OK(push.Connect("inproc://frames"));
  ASSERT_TRUE(*push.Send({"1", "2", "3", "4", "5"}, Wait::kBlock));
  ASSERT_TRUE(*push.Send({"ok"}, Wait::kBlock));
  auto got = pull.Recv(2000ms);
  EXPECT_EQ(got.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(got.status().message().find("more than 3 frames"), std::string::npos);
  EXPECT_EQ(Frames(RecvOne(pull)), (std::vector<std::string>{"ok"}));
  Message empty;
  EXPECT_EQ(push.Send(empty).status().code(), Status::Code::kInvalidArgument);
}

TEST(Zmq, GarbageBytesFromAPeerAreAClearDecodeError) {
  Context ctx;
  Socket router = Make(ctx, SocketType::kRouter);
  ASSERT_OK(router.Bind("inproc://garbage"));
  Socket dealer = Make(ctx, SocketType::kDealer);
  ASSERT_OK(dealer.Connect("inproc://garbage"));
  std::mt19937 rng(7);
  std::string garbage(64, '\0');
  for (char& c : garbage) c = static_cast<char>(rng());
  garbage[0] = '\x0a';  // field 1 (hello), length-delimited,
  garbage[1] = '\x7f';  // claiming more bytes than follow
  ASSERT_TRUE(*dealer.Send({garbage}, Wait::kBlock));
  Message in = RecvOne(router);
  ASSERT_EQ(in.size(), 2u);
  auto decoded = proto::Decode<proto::ActorToLearner>(in.frame(1));
  EXPECT_EQ(decoded.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(decoded.status().message().find("ActorToLearner: not a valid protobuf (64 bytes)"),
            std::string::npos)
      << decoded.status().ToString();
}

TEST(Zmq, EncodedEnvelopesCrossTheWire) {
  Context ctx;
  Socket router = Make(ctx, SocketType::kRouter);
  ASSERT_OK(router.Bind("inproc://envelopes"));
  Socket dealer = Make(ctx, SocketType::kDealer);
  ASSERT_OK(dealer.Connect("inproc://envelopes"));
  proto::ActorToLearner out;
  *out.mutable_batch() = test::MakeBatch(4, 1, 100);
  std::string bytes;
  ASSERT_OK(proto::Encode(out, &bytes));
  Message m;
  m.Add(std::move(bytes));
  ASSERT_TRUE(*dealer.Send(m, Wait::kBlock));
  Message in = RecvOne(router);
  auto decoded = proto::Decode<proto::ActorToLearner>(in.frame(1));
  ASSERT_OK(decoded);
  EXPECT_EQ(decoded->batch().transitions_size(), 100);
}

// A peer that speaks garbage instead of ZMTP is dropped by libzmq; the ROUTER never sees it and
// keeps serving real peers.
TEST(Zmq, RawTcpGarbageDoesNotDisturbARouter) {
  Context ctx;
  Socket router = Make(ctx, SocketType::kRouter);
  ASSERT_OK(router.Bind("tcp://127.0.0.1:*"));
  auto endpoint = router.LastEndpoint();
  ASSERT_OK(endpoint);
  auto address = ParseTcpEndpoint(*endpoint);
  ASSERT_OK(address);
  ASSERT_GT(address->port, 0);

  int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in sa = {};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<uint16_t>(address->port));
  inet_pton(AF_INET, "127.0.0.1", &sa.sin_addr);
  ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa), 0);
  std::string junk(4096, '\xff');
  EXPECT_GT(write(fd, junk.data(), junk.size()), 0);

  Socket dealer = Make(ctx, SocketType::kDealer);
  ASSERT_OK(dealer.Connect(*endpoint));
  ASSERT_TRUE(*dealer.Send({"real"}, Wait::kBlock));
  Message in = RecvOne(router);
  ASSERT_EQ(in.size(), 2u);
  EXPECT_EQ(in.frame(1), "real");
  close(fd);
}

// Over tcp ZMQ_MAXMSGSIZE drops the sender before its frame is buffered.
TEST(Zmq, MaxMessageSizeOverTcpDropsTheOffendingPeer) {
  Context ctx;
  SocketOptions limited;
  limited.max_frame_bytes = 1000;
  Socket pull = Make(ctx, SocketType::kPull, limited);
  ASSERT_OK(pull.Bind("tcp://127.0.0.1:*"));
  const std::string endpoint = *pull.LastEndpoint();
  Socket big = Make(ctx, SocketType::kPush);
  ASSERT_OK(big.Connect(endpoint));
  ASSERT_TRUE(*big.Send({std::string(5000, 'x')}, Wait::kBlock));
  auto got = pull.Recv(300ms);
  ASSERT_OK(got);
  EXPECT_FALSE(got->has_value());
  Socket good = Make(ctx, SocketType::kPush);
  ASSERT_OK(good.Connect(endpoint));
  ASSERT_TRUE(*good.Send({"fine"}, Wait::kBlock));
  EXPECT_EQ(Frames(RecvOne(pull)), (std::vector<std::string>{"fine"}));
}

TEST(Zmq, PollerWaitsOnSocketsAndFileDescriptors) {
  Context ctx;
  Socket pull = Make(ctx, SocketType::kPull);
  ASSERT_OK(pull.Bind("inproc://poll"));
  Socket push = Make(ctx, SocketType::kPush);
  ASSERT_OK(push.Connect("inproc://poll"));
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);

  Poller poller;
  const size_t s = poller.Add(pull);
  const size_t f = poller.AddFd(fds[0]);
  auto ready = poller.Wait(5ms);
  ASSERT_OK(ready);
  EXPECT_EQ(*ready, 0);

  ASSERT_EQ(write(fds[1], "!", 1), 1);
  ready = poller.Wait(1000ms);
  ASSERT_OK(ready);
  EXPECT_EQ(*ready, 1);
  EXPECT_TRUE(poller.Ready(f));
  EXPECT_FALSE(poller.Ready(s));

  ASSERT_TRUE(*push.Send({"m"}, Wait::kBlock));
  ready = poller.Wait(1000ms);
  ASSERT_OK(ready);
  EXPECT_TRUE(poller.Ready(s));
  close(fds[0]);
  close(fds[1]);
}

TEST(Zmq, ShutdownFdWakesAPoller) {
  Context ctx;
  Socket pull = Make(ctx, SocketType::kPull);
  ASSERT_OK(pull.Bind("inproc://daemon"));
  Poller poller;
  poller.Add(pull);
  const size_t shutdown = poller.AddFd(ShutdownFd());
  std::thread stopper([] {
    std::this_thread::sleep_for(20ms);
    RequestShutdown();
  });
  auto ready = poller.Wait(5000ms);
  stopper.join();
  ASSERT_OK(ready);
  EXPECT_TRUE(poller.Ready(shutdown));
  EXPECT_TRUE(ShutdownRequested());
}

TEST(Zmq, ContextShutdownUnblocksABlockedReceive) {
  Context ctx;
  Socket pull = Make(ctx, SocketType::kPull);
  ASSERT_OK(pull.Bind("inproc://blocked"));
  Status status;
  std::thread receiver([&] {
    auto got = pull.Recv(Wait::kBlock);
    status = got.status();
  });
  std::this_thread::sleep_for(20ms);
  ctx.Shutdown();
  receiver.join();
  EXPECT_EQ(status.code(), Status::Code::kUnavailable);
  EXPECT_NE(status.message().find("context shut down"), std::string::npos) << status.ToString();
}

TEST(Zmq, OptionsAreAppliedAndBadOnesRefused) {
  Context ctx;
  SocketOptions o;
  o.heartbeat_interval_ms = 1000;
  o.heartbeat_timeout_ms = 3000;
  o.heartbeat_ttl_ms = 6000;
  o.reconnect_interval_ms = 50;
  o.reconnect_interval_max_ms = 2000;
  o.immediate = true;
  EXPECT_OK(Socket::Create(ctx, SocketType::kDealer, o));
  EXPECT_OK(Socket::Create(ctx, SocketType::kRouter, o));

  SocketOptions bad;
  bad.send_hwm = -1;
  auto s = Socket::Create(ctx, SocketType::kPush, bad);
  EXPECT_EQ(s.status().code(), Status::Code::kInvalidArgument) << s.status().ToString();

  Socket ok = Make(ctx, SocketType::kPull);
  EXPECT_EQ(ok.Bind("nonsense://x").code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(ok.Connect("tcp://127.0.0.1").code(), Status::Code::kInvalidArgument);
  Socket first = Make(ctx, SocketType::kPull);
  ASSERT_OK(first.Bind("inproc://taken"));
  EXPECT_FALSE(ok.Bind("inproc://taken").ok());
}

TEST(Zmq, ResolveEndpoint) {
  EXPECT_EQ(*ResolveEndpoint("5555"), "tcp://127.0.0.1:5555");
  EXPECT_EQ(*ResolveEndpoint("*"), "tcp://127.0.0.1:*");
  EXPECT_EQ(*ResolveEndpoint("6000", "0.0.0.0"), "tcp://0.0.0.0:6000");
  EXPECT_EQ(*ResolveEndpoint("learner.lan:5555"), "tcp://learner.lan:5555");
  EXPECT_EQ(*ResolveEndpoint("[::1]:5555"), "tcp://[::1]:5555");
  EXPECT_EQ(*ResolveEndpoint("tcp://10.0.0.2:7000"), "tcp://10.0.0.2:7000");
  EXPECT_EQ(*ResolveEndpoint("tcp://*:7000"), "tcp://*:7000");
  EXPECT_EQ(*ResolveEndpoint("ipc:///tmp/mimic.sock"), "ipc:///tmp/mimic.sock");
  EXPECT_EQ(*ResolveEndpoint("inproc://x"), "inproc://x");
  for (const char* bad : {"", "0", "65536", "host:", ":5555", "tcp://host", "tcp://h:12ab",
                          "udp://h:1", "::1:5555", "inproc://", "[::1]5555"}) {
    auto r = ResolveEndpoint(bad);
    EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument) << "'" << bad << "'";
  }
  EXPECT_EQ(TcpEndpoint("127.0.0.1", 80), "tcp://127.0.0.1:80");
  EXPECT_EQ(TcpEndpoint("::1", 80), "tcp://[::1]:80");
  auto a = ParseTcpEndpoint("tcp://[::1]:81");
  ASSERT_OK(a);
  EXPECT_EQ(a->host, "::1");
  EXPECT_EQ(a->port, 81);
}

TEST(Zmq, LoopbackOnlyEndpoints) {
  for (const char* local : {"tcp://127.0.0.1:5555", "tcp://127.1.2.3:*", "tcp://localhost:1",
                            "tcp://[::1]:5555", "ipc:///tmp/learner", "inproc://x"}) {
    EXPECT_TRUE(IsLoopbackOnly(local)) << local;
  }
  for (const char* exposed :
       {"tcp://0.0.0.0:5555", "tcp://*:5555", "tcp://10.0.0.7:5555", "tcp://learner.lan:5555",
        "tcp://eth0:5555", "tcp://[::]:5555", "tcp://127.0.0.1.evil.com:1", "tcp://127..0.1:1",
        "tcp://127.0.0.1.:1", "tcp://127.0.0:1", "tcp://1270.0.0.1:1", "5555", ""}) {
    EXPECT_FALSE(IsLoopbackOnly(exposed)) << exposed;
  }
}

}  // namespace
}  // namespace mimic::transport
