// UdpServer's send path: datagrams queued and sent in bursts, one sendmmsg per socket; moved out
// of udp_server.cc as it was.
#include <sys/socket.h>
#include <sys/uio.h>

#include <algorithm>

#include "sim/server/udp_server.h"

namespace mimic::server {

void UdpServer::SendTo(int fd, const sockaddr_in& to, std::string_view text) {
  Queue(fd, to, text);
  Flush();
}

void UdpServer::Queue(int fd, const sockaddr_in& to, std::string_view text) {
  outbox_.push_back({fd, to, text});
}

void UdpServer::Flush() {
  // One sendmmsg per socket: a system call costs microseconds in a VM, and a synch cycle sends
  // 3 to 5 datagrams to each player. Each socket's datagrams keep the order they were queued in
  // (what a client sees is ordered per socket only).
  static constexpr char kNul = '\0';  // rcssserver terminates every message with a NUL
  const size_t n = outbox_.size();
  iovecs_.resize(2 * n);
  headers_.resize(n);
  order_.resize(n);
  for (size_t k = 0; k < n; ++k) order_[k] = k;
  std::stable_sort(order_.begin(), order_.end(),
                   [&](size_t a, size_t b) { return outbox_[a].fd < outbox_[b].fd; });
  for (size_t k = 0; k < n; ++k) {
    QueuedDatagram& d = outbox_[order_[k]];
    iovecs_[2 * k] = {const_cast<char*>(d.text.data()), d.text.size()};
    iovecs_[2 * k + 1] = {const_cast<char*>(&kNul), 1};
    msghdr& h = headers_[k].msg_hdr;
    h = msghdr{};
    h.msg_name = &d.to;
    h.msg_namelen = sizeof d.to;
    h.msg_iov = &iovecs_[2 * k];
    h.msg_iovlen = 2;
  }
  size_t k = 0;
  while (k < n) {
    const int fd = outbox_[order_[k]].fd;
    size_t end = k;
    while (end < n && outbox_[order_[end]].fd == fd) ++end;
    while (k < end) {
      const unsigned batch = static_cast<unsigned>(std::min<size_t>(end - k, UIO_MAXIOV));
      const int sent = sendmmsg(fd, &headers_[k], batch, MSG_DONTWAIT);
      if (sent <= 0) {  // the first datagram failed: count it, go on with the next
        ++stats_.send_errors;
        ++k;
      } else {
        stats_.datagrams_out += static_cast<uint64_t>(sent);
        k += static_cast<size_t>(sent);
      }
    }
  }
  outbox_.clear();
}

void UdpServer::Send(const std::vector<protocol::Outgoing>& out, const sockaddr_in* new_client,
                     int new_client_fd) {
  for (const protocol::Outgoing& o : out) {
    if (o.to == protocol::kNewClient) {
      if (new_client) Queue(new_client_fd, *new_client, o.text);
    } else if (o.to == protocol::kTrainer) {
      if (trainer_.connected) Queue(trainer_.fd, trainer_.addr, o.text);
    } else if (o.to == protocol::kOnlineCoachLeft || o.to == protocol::kOnlineCoachRight) {
      const Peer& c = coaches_[o.to == protocol::kOnlineCoachLeft ? 0 : 1];
      if (c.connected) {
        Queue(c.fd, c.addr, o.text);
      } else if (new_client) {
        Queue(new_client_fd, *new_client, o.text);  // the init reply of a coach being connected
      }
    } else if (o.to >= 0 && players_[o.to].connected) {
      Queue(players_[o.to].fd, players_[o.to].addr, o.text);
    }
  }
  Flush();
}

}  // namespace mimic::server
