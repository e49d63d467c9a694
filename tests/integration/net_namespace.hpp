/**
 * @file net_namespace.hpp
 * @brief A network namespace joined to the host by a veth pair (host side
 *        10.213.N.1/30, namespace side 10.213.N.2/30, N from the pid), for
 *        tests that cut a process off the network: `ip link set DEV down`
 *        on the host side leaves the namespace's side up, so its packets
 *        are dropped without an answer (no RST, no ICMP), as on a cut cable.
 *        Removed (namespace and pair) by the destructor, whatever happened.
 */
#pragma once

#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <filesystem>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tests/integration/child_process.hpp"

namespace strapgrav::testing {

/// See the file comment.
class NetNamespace {
 public:
  /// The `ip` tool (empty when not installed).
  static std::string ip_tool() {
    for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"})
      if (std::filesystem::exists(p)) return p;
    return {};
  }

  /// Creates the namespace and the pair; throws std::runtime_error naming the step that failed.
  NetNamespace() {
    const std::string id = std::to_string(::getpid());
    const std::string subnet = "10.213." + std::to_string(1 + ::getpid() % 250);
    name_ = "sgnf" + id;
    host_dev_ = "sgnfh" + id;  // at most 15 characters (IFNAMSIZ)
    ns_dev_ = "sgnfn" + id;
    host_ip_ = subnet + ".1";
    ns_ip_ = subnet + ".2";
    ip_ = ip_tool();
    // The host's namespace, joined again for the `ip` calls made from a thread inside (run_inside).
    host_ns_fd_ = ::open("/proc/self/ns/net", O_RDONLY | O_CLOEXEC);
    if (ip_.empty()) throw std::runtime_error("the ip tool (iproute2) is not installed");
    step({ip_, "netns", "add", name_}, "ip netns add (needs CAP_NET_ADMIN)");
    created_ = true;
    step({ip_, "link", "add", host_dev_, "type", "veth", "peer", "name", ns_dev_}, "ip link add … type veth");
    step({ip_, "link", "set", ns_dev_, "netns", name_}, "ip link set … netns");
    step({ip_, "addr", "add", host_ip_ + "/30", "dev", host_dev_}, "ip addr add (host side)");
    step({ip_, "link", "set", host_dev_, "up"}, "ip link set up (host side)");
    step(in_ns({ip_, "addr", "add", ns_ip_ + "/30", "dev", ns_dev_}), "ip addr add (namespace side)");
    step(in_ns({ip_, "link", "set", ns_dev_, "up"}), "ip link set up (namespace side)");
    step(in_ns({ip_, "link", "set", "lo", "up"}), "ip link set lo up (namespace)");
  }
  /// Deletes the pair (with its host side) and the namespace.
  ~NetNamespace() {
    if (created_) {
      run_to_exit({ip_, "link", "del", host_dev_});
      run_to_exit({ip_, "netns", "del", name_});
    }
    if (host_ns_fd_ >= 0) ::close(host_ns_fd_);
  }
  NetNamespace(const NetNamespace&) = delete;
  NetNamespace& operator=(const NetNamespace&) = delete;

  /// `argv` run inside the namespace (`ip netns exec NAME argv…`, which execs: same pid).
  [[nodiscard]] std::vector<std::string> in_ns(std::vector<std::string> argv) const {
    argv.insert(argv.begin(), {ip_, "netns", "exec", name_});
    return argv;
  }
  /// Takes the host side down: the namespace is cut off.
  void cut() const { on_host({ip_, "link", "set", host_dev_, "down"}, "ip link set down"); }
  /// Brings the host side back up.
  void restore() const { on_host({ip_, "link", "set", host_dev_, "up"}, "ip link set up"); }
  /**
   * Runs `fn` on a thread that joined the namespace (setns): the sockets it
   * opens (an HTTP client to a server listening on the namespace's
   * 127.0.0.1) are the namespace's. Unix sockets are reached from any
   * namespace, so the test's own database pool still works there.
   */
  void run_inside(const std::function<void()>& fn) const {
    const std::string path = "/var/run/netns/" + name_;
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw std::runtime_error("cannot open " + path);
    run_in(fd, fn);
    ::close(fd);
  }
  /// Address of the host side (where the database listens).
  [[nodiscard]] const std::string& host_ip() const noexcept { return host_ip_; }
  /// The /30 of the pair, for pg_hba.conf.
  [[nodiscard]] std::string subnet_cidr() const { return host_ip_.substr(0, host_ip_.rfind('.')) + ".0/30"; }

 private:
  std::string ip_, name_, host_dev_, ns_dev_, host_ip_, ns_ip_;
  bool created_ = false;

  int host_ns_fd_ = -1;

  static void step(const std::vector<std::string>& argv, const std::string& what) {
    if (run_to_exit(argv) != 0) throw std::runtime_error(what + " failed");
  }
  /// step() from the host's namespace, whichever namespace the calling thread is in.
  void on_host(const std::vector<std::string>& argv, const std::string& what) const {
    run_in(host_ns_fd_, [&] { step(argv, what); });
  }
  /// Runs `fn` on a new thread in the namespace `ns_fd`; its exception is rethrown here.
  static void run_in(int ns_fd, const std::function<void()>& fn) {
    std::exception_ptr error;
    std::thread t([&] {
      try {
        if (::setns(ns_fd, CLONE_NEWNET) != 0) throw std::runtime_error("setns failed");
        fn();
      } catch (...) {
        error = std::current_exception();
      }
    });
    t.join();
    if (error) std::rethrow_exception(error);
  }
};

}  // namespace strapgrav::testing
