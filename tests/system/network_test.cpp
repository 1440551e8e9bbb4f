// The network rule: no packet of a run leaves through any interface but loopback, even
// when the machine has a routable interface and a default route.
//
// Inside the test's private network namespace a veth pair stands in for an external
// interface (mrtmp0, 10.203.0.1/24, default route) and a raw packet socket on its peer
// (mrtmp1) sees every frame sent out of it.
#include <arpa/inet.h>
#include <linux/if_ether.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "test_support.h"

namespace mrtmp::test {
namespace {

using namespace std::chrono_literals;

bool Sh(const std::string& command) { return std::system(command.c_str()) == 0; }

// Counts the frames arriving on an interface.
class Sniffer {
 public:
  explicit Sniffer(const std::string& interface) {
    fd_ = ::socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    if (fd_ < 0) return;
    sockaddr_ll addr{};
    addr.sll_family = AF_PACKET;
    addr.sll_protocol = htons(ETH_P_ALL);
    addr.sll_ifindex = static_cast<int>(::if_nametoindex(interface.c_str()));
    timeval tv{0, 100000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
      ::close(fd_);
      fd_ = -1;
      return;
    }
    thread_ = std::thread([this] { Loop(); });
  }
  ~Sniffer() {
    done_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  int frames() const { return frames_.load(); }
  void Reset() {
    std::lock_guard<std::mutex> lock(mutex_);
    frames_ = 0;
    seen_.clear();
  }
  std::string Seen() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string s;
    for (const auto& d : seen_) s += d + " ";
    return s;
  }

 private:
  void Loop() {
    unsigned char buf[2048];
    while (!done_) {
      const ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
      if (n < 14) continue;
      ++frames_;
      const int type = (buf[12] << 8) | buf[13];
      std::string what = "ethertype " + std::to_string(type);
      if (type == ETH_P_IP && n >= 34) {
        char dst[INET_ADDRSTRLEN];
        ::inet_ntop(AF_INET, buf + 30, dst, sizeof(dst));
        what = "IPv4 proto " + std::to_string(buf[23]) + " to " + dst;
      }
      std::lock_guard<std::mutex> lock(mutex_);
      seen_.insert(what);
    }
  }
  int fd_ = -1;
  std::atomic<bool> done_{false};
  std::atomic<int> frames_{0};
  mutable std::mutex mutex_;
  std::set<std::string> seen_;
  std::thread thread_;
};

// (/sys shows the host's interfaces in a namespace made by unshare: ask the kernel.)
std::string MacOf(const std::string& interface) {
  ifreq req{};
  std::snprintf(req.ifr_name, IFNAMSIZ, "%s", interface.c_str());
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  const bool ok = ::ioctl(s, SIOCGIFHWADDR, &req) == 0;
  ::close(s);
  if (!ok) return "";
  const auto* b = reinterpret_cast<const unsigned char*>(req.ifr_hwaddr.sa_data);
  char mac[18];
  std::snprintf(mac, sizeof(mac), "%02x:%02x:%02x:%02x:%02x:%02x", b[0], b[1], b[2], b[3], b[4],
                b[5]);
  return mac;
}

TEST(NetworkTest, ARunSendsNothingOutOfARoutableInterface) {
  // Only possible in the test's own namespace: refuse to touch a real one.
  std::ifstream routes("/proc/net/route");
  std::string header, line;
  std::getline(routes, header);
  ASSERT_FALSE(std::getline(routes, line)) << "not in a private network namespace: " << line;

  ASSERT_TRUE(Sh("ip link add mrtmp0 type veth peer name mrtmp1"));
  // No IPv6 on the pair: the kernel's own neighbour discovery would be noise.
  for (const char* dev : {"mrtmp0", "mrtmp1"}) {
    std::ofstream(std::string("/proc/sys/net/ipv6/conf/") + dev + "/disable_ipv6") << "1";
  }
  ASSERT_TRUE(
      Sh("ip addr add 10.203.0.1/24 dev mrtmp0 && ip link set mrtmp0 up && "
         "ip link set mrtmp1 up && ip route add default via 10.203.0.2 dev mrtmp0"));
  ASSERT_TRUE(Sh("ip neigh replace 10.203.0.2 lladdr " + MacOf("mrtmp1") + " dev mrtmp0"));
  Sniffer sniffer("mrtmp1");
  ASSERT_TRUE(sniffer.ok());
  std::this_thread::sleep_for(200ms);

  // The sniffer sees what does go out: one datagram to the "gateway".
  {
    const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(9);
    ::inet_pton(AF_INET, "10.203.0.2", &to.sin_addr);
    ASSERT_GT(::sendto(s, "x", 1, 0, reinterpret_cast<sockaddr*>(&to), sizeof(to)), 0);
    ::close(s);
  }
  const auto end = std::chrono::steady_clock::now() + 2s;
  while (sniffer.frames() == 0 && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(10ms);
  ASSERT_GT(sniffer.frames(), 0) << "the sniffer must see traffic on the interface";
  std::this_thread::sleep_for(200ms);
  sniffer.Reset();

  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  const Outcome out = RunCommand(Bin("mrtmp"), {"run", "--domain", std::to_string(domain.id()),
                                                "--objects", "8", "--run-dir", dir});
  ASSERT_EQ(out.status, 0) << out.output;
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(sniffer.frames(), 0) << "frames sent out of mrtmp0: " << sniffer.Seen();
  Sh("ip link del mrtmp0");
}

}  // namespace
}  // namespace mrtmp::test
