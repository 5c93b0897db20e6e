// Two hosts (domain 63): the session (`hrisim demo`) and a client (`hrisim push`) in two network
// namespaces joined by a veth pair, each with a Cyclone config for its veth interface. Skipped
// when network namespaces cannot be created here (no CAP_SYS_ADMIN / CAP_NET_ADMIN).
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "net_test_util.h"
#include "process_util.h"

namespace hrisim::net::test {
namespace {

constexpr int kDomain = 63;

int Shell(const std::string& command) {
  const int status = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string IpTool() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (std::filesystem::exists(p)) return p;
  }
  return "";
}

// Two namespaces and a veth pair between them; deleted (with the pair) on destruction.
struct TwoHosts {
  std::string ip = IpTool();
  std::string tag = std::to_string(getpid() % 100000);
  std::string ns_a = "hrisim_a" + tag, ns_b = "hrisim_b" + tag;
  std::string veth_a = "hva" + tag, veth_b = "hvb" + tag;
  std::string addr_a = "10.213.63.1", addr_b = "10.213.63.2";
  std::filesystem::path dir = std::filesystem::temp_directory_path() / ("hrisim_two_hosts_" + tag);
  bool ok = false;
  std::string error;

  TwoHosts() {
    if (ip.empty()) {
      error = "no ip tool";
      return;
    }
    if (Shell(ip + " netns add " + ns_a) != 0) {
      error = "'ip netns add' is not permitted here";
      return;
    }
    const std::vector<std::string> steps = {
        ip + " netns add " + ns_b,
        ip + " link add " + veth_a + " type veth peer name " + veth_b,
        ip + " link set " + veth_a + " netns " + ns_a,
        ip + " link set " + veth_b + " netns " + ns_b,
        ip + " -n " + ns_a + " addr add " + addr_a + "/24 dev " + veth_a,
        ip + " -n " + ns_b + " addr add " + addr_b + "/24 dev " + veth_b,
        ip + " -n " + ns_a + " link set " + veth_a + " up",
        ip + " -n " + ns_b + " link set " + veth_b + " up",
        ip + " -n " + ns_a + " link set lo up",
        ip + " -n " + ns_b + " link set lo up",
    };
    for (const std::string& step : steps) {
      if (Shell(step) != 0) {
        error = "failed: " + step;
        return;
      }
    }
    std::filesystem::create_directories(dir);
    WriteConfig(dir / "a.xml", veth_a, addr_b);
    WriteConfig(dir / "b.xml", veth_b, addr_a);
    ok = true;
  }
  ~TwoHosts() {
    if (ip.empty()) return;
    Shell(ip + " netns delete " + ns_a);
    Shell(ip + " netns delete " + ns_b);  // deleting a namespace deletes its end of the veth
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  static void WriteConfig(const std::filesystem::path& path, const std::string& interface,
                          const std::string& peer) {
    std::ofstream(path)
        << "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain Id=\"any\">"
        << "<General><Interfaces><NetworkInterface name=\""
        << interface << "\"/></Interfaces></General><Discovery><Peers><Peer address=\"" << peer
        << "\"/></Peers><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>"
        << "</Discovery></Domain></CycloneDDS>\n";
  }
  std::vector<std::string> In(const std::string& ns, const std::string& config,
                              std::vector<std::string> command) const {
    std::vector<std::string> argv = {
        ip, "netns",        "exec",
        ns, "/usr/bin/env", "CYCLONEDDS_URI=file://" + (dir / config).string()};
    argv.insert(argv.end(), command.begin(), command.end());
    return argv;
  }
};

TEST(DdsTwoHostsTest, DiscoveryAndPushAcrossAVethLink) {
  TwoHosts hosts;
  if (!hosts.ok) GTEST_SKIP() << "two network namespaces unavailable: " << hosts.error;
  const std::string domain = std::to_string(kDomain);
  Child demo(hosts.In(hosts.ns_a, "a.xml",
                      {HRISIM_BINARY, "demo", std::string(HRISIM_NET_TEST_DIR) + "/push_test.yaml",
                       "--domain", domain, "--no-render"}));
  ASSERT_TRUE(demo.WaitOutput("Ctrl-C stops it", 20.0)) << demo.Output();
  Child push(hosts.In(hosts.ns_b, "b.xml",
                      {HRISIM_BINARY, "push", "--link", "link_4", "--force", "0", "5", "0",
                       "--duration", "0.5", "--domain", domain, "--timeout", "15"}));
  const int push_code = push.Wait(30.0);
  EXPECT_EQ(push_code, 0) << push.Output();
  std::printf("client in %s: %s", hosts.ns_b.c_str(), push.Output().c_str());
  kill(demo.pid(), SIGTERM);
  EXPECT_EQ(demo.Wait(10.0), 0) << demo.Output();
  EXPECT_NE(demo.Output().find("applied 1"), std::string::npos) << demo.Output();
  std::printf("session in %s: %s", hosts.ns_a.c_str(), demo.Output().c_str());
}

}  // namespace
}  // namespace hrisim::net::test
