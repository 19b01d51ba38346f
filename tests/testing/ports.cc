#include "tests/testing/ports.h"

#include "common/transport/zmq_socket.h"
#include "tests/testing/status.h"

namespace mimic::test {

int FreeTcpPort() {
  transport::Context context;
  auto socket = transport::Socket::Create(context, transport::SocketType::kRouter);
  EXPECT_OK(socket);
  if (!socket.ok()) return 0;
  EXPECT_OK(socket->Bind("tcp://127.0.0.1:*"));
  auto endpoint = socket->LastEndpoint();
  EXPECT_OK(endpoint);
  if (!endpoint.ok()) return 0;
  auto address = transport::ParseTcpEndpoint(*endpoint);
  EXPECT_OK(address);
  return address.ok() ? address->port : 0;
}

}  // namespace mimic::test
