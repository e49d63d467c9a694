#include "server/service/process_runner.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>
#include <thread>

#include "db/catalog.hpp"
#include "db/uploads.hpp"
#include "server/service/job_config.hpp"

namespace strapgrav::server {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// The name of an input file by its first bytes: Waypoint IMR header, the binary IMU format, or text (CSV).
std::string extension_of(std::string_view head) {
  if (head.size() >= 7 && head.substr(0, 7) == "$IMURAW") return ".imr";
  for (char c : head) {
    auto ch = static_cast<unsigned char>(c);
    if (ch < 9 || (ch > 13 && ch < 32)) return ".bin";
  }
  return ".csv";
}

/// Writes the complete upload of `kind` to a file named after its content,
/// read from one snapshot (db::read_complete_upload: a file replaced while
/// it is fetched is still fetched whole).
fs::path fetch_input(db::Connection& c, std::int64_t flight, const std::string& kind,
                     const fs::path& dir) {
  constexpr std::size_t kHeadBytes = 8;  // enough for extension_of()
  std::string head;
  std::ofstream f;
  fs::path out;
  auto open_by_head = [&] {
    out = dir / (kind + extension_of(head));
    f.open(out, std::ios::binary);
    f.write(head.data(), static_cast<std::streamsize>(head.size()));
  };
  auto u = db::read_complete_upload(c, flight, kind, [&](std::string_view chunk) {
    if (!f.is_open()) {
      const std::size_t take = std::min(kHeadBytes - head.size(), chunk.size());
      head.append(chunk.substr(0, take));
      chunk.remove_prefix(take);
      if (head.size() < kHeadBytes) return;
      open_by_head();
    }
    f.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
  });
  if (!u) throw PermanentJobError("flight " + std::to_string(flight) + " has no complete " + kind + " upload");
  if (!f.is_open()) open_by_head();  // a file shorter than the head
  f.close();
  if (!f) throw std::runtime_error("cannot write " + out.string());
  return out;
}

std::string last_line_of(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last.empty() ? "no output" : last;
}

std::optional<std::string> read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Parses the child's `progress FRACTION[ STAGE]` lines (see server/cli/progress_bar.hpp).
class ProgressLines {
 public:
  /// Feeds bytes read from the pipe; calls `f(stage, fraction)` per complete line.
  template <class F>
  void feed(const char* data, std::size_t n, F&& f) {
    buf_.append(data, n);
    for (std::size_t nl; (nl = buf_.find('\n')) != std::string::npos; buf_.erase(0, nl + 1)) {
      const std::string line = buf_.substr(0, nl);
      if (line.rfind("progress ", 0) != 0) continue;
      char* end = nullptr;
      const double fraction = std::strtod(line.c_str() + 9, &end);
      if (end == line.c_str() + 9 || !std::isfinite(fraction)) continue;
      std::string stage = *end == ' ' ? std::string(end + 1) : std::string();
      f(stage, fraction);
    }
    if (buf_.size() > 4096) buf_.clear();  // not our protocol: drop it
  }

 private:
  std::string buf_;
};

/// Runs argv with output to `log`; stops it when the job must stop; passes
/// the child's progress (fd 3, STRAPGRAV_PROGRESS_FD) to `on_progress`.
/// Returns the wait status.
int run_child(const std::vector<std::string>& argv, const fs::path& log, JobContext& ctx,
              const std::function<void(const std::string&, double)>& on_progress) {
  int pipefd[2];
  if (::pipe2(pipefd, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  ::fcntl(pipefd[0], F_SETFL, O_NONBLOCK);
  // Everything the child needs is built before fork (no allocation after it).
  std::vector<std::string> env_text;
  for (char** e = environ; *e != nullptr; ++e)
    if (std::strncmp(*e, "STRAPGRAV_PROGRESS_FD=", 22) != 0) env_text.emplace_back(*e);
  env_text.emplace_back("STRAPGRAV_PROGRESS_FD=3");
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::string log_path = log.string();

  pid_t parent = ::getpid();
  pid_t pid = ::fork();
  if (pid < 0) {
    ::close(pipefd[0]);
    ::close(pipefd[1]);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    if (pipefd[1] == 3)
      ::fcntl(3, F_SETFD, 0);  // keep it across exec
    else
      ::dup2(pipefd[1], 3);  // the copy does not close on exec
    ::execve(args[0], args.data(), envp.data());
    ::_exit(127);
  }
  ::close(pipefd[1]);
  ProgressLines lines;
  int status = 0;
  auto stop_at = std::chrono::steady_clock::time_point::max();
  bool pipe_open = true;
  for (;;) {
    pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (pipe_open) {
      char buf[1024];
      for (ssize_t n; (n = ::read(pipefd[0], buf, sizeof buf)) != 0;) {
        if (n < 0) {
          if (errno == EINTR) continue;
          if (errno != EAGAIN) pipe_open = false;
          break;
        }
        lines.feed(buf, static_cast<std::size_t>(n), on_progress);
      }
    }
    if (r == pid) {
      ::close(pipefd[0]);
      return status;
    }
    if (r < 0 && errno != EINTR) {
      ::close(pipefd[0]);
      throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    }
    if (ctx.stop_requested()) {
      auto now = std::chrono::steady_clock::now();
      if (stop_at == std::chrono::steady_clock::time_point::max()) {
        ::kill(-pid, SIGTERM);
        stop_at = now + std::chrono::seconds(1);
      } else if (now > stop_at) {
        ::kill(-pid, SIGKILL);
      }
    }
    if (pipe_open) {
      pollfd p{pipefd[0], POLLIN, 0};
      ::poll(&p, 1, 50);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
}

}  // namespace

JobRunner make_process_runner(ProcessRunnerOptions options) {
  if (options.executable.empty()) options.executable = fs::read_symlink("/proc/self/exe");
  return [options](JobContext& ctx) -> db::JobResults {
    const db::ClaimedJob& job = ctx.job();
    if (job.kind != "process") throw PermanentJobError("unknown job kind '" + job.kind + "'");
    if (!job.flight_id) throw PermanentJobError("processing job without a flight");
    const fs::path dir = ctx.work_dir();
    ctx.progress("fetching inputs", 0.01);
    std::vector<std::string> argv = {options.executable.string(), "process"};
    {
      auto c = ctx.pool().acquire(db::Pool::Use::Bulk);  // the inputs' chunks
      argv.push_back("--imu");
      argv.push_back(fetch_input(*c, *job.flight_id, "imu", dir).string());
      ctx.check_stop();
      argv.push_back("--gnss");
      argv.push_back(fetch_input(*c, *job.flight_id, "gnss", dir).string());
      std::ofstream(dir / "config.json") << effective_job_config(*c, job).dump(2);
      argv.push_back("--config");
      argv.push_back((dir / "config.json").string());
      if (job.calibration_id) {
        auto k = db::get_calibration(*c, *job.calibration_id);
        if (!k) throw PermanentJobError("calibration " + std::to_string(*job.calibration_id) + " was deleted");
        std::ofstream(dir / "calibration.json") << k->document_json;
        argv.push_back("--calibration");
        argv.push_back((dir / "calibration.json").string());
      }
    }
    ctx.check_stop();
    argv.push_back("--out");
    argv.push_back((dir / "out").string());
    argv.push_back("--report");  // report.html, served at GET /v1/flights/{fid}/report
    // The engine's progress (0…1 of the processing) maps onto 0.05…0.95 of
    // the job; its stage, when the child names one, follows: "processing: filter".
    ctx.progress("processing", 0.05);
    int status = run_child(argv, dir / "process.log", ctx, [&ctx](const std::string& stage, double f) {
      ctx.progress(stage.empty() ? "processing" : "processing: " + stage, 0.05 + 0.9 * std::clamp(f, 0.0, 1.0));
    });
    ctx.check_stop();
    if (WIFSIGNALED(status))
      throw std::runtime_error("strapgrav process died of signal " + std::to_string(WTERMSIG(status)) +
                               ": " + last_line_of(dir / "process.log"));
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw PermanentJobError("strapgrav process failed: " + last_line_of(dir / "process.log"));
    ctx.progress("storing", 0.95);
    db::JobResults r;
    r.gravity_csv = dir / "out" / "gravity.csv";
    if (!fs::exists(r.gravity_csv)) throw PermanentJobError("strapgrav process wrote no gravity.csv");
    r.closure_json = read_text(dir / "out" / "closure.json");
    r.lines_json = read_text(dir / "out" / "lines.json");
    r.product_json = read_text(dir / "out" / "product.json");
    r.report_html = read_text(dir / "out" / "report.html");
    for (const char* name : {"report.json", "report.txt", "report.md"})
      if (auto t = read_text(dir / "out" / name)) {
        r.report = *t;
        break;
      }
    return r;
  };
}

}  // namespace strapgrav::server
