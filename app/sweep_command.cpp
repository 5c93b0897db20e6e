// `hrisim sweep` (docs/SWEEP.md): a sweep file's runs on a pool of worker processes (each this
// command with --worker, running the indices it is handed one after another without restarting);
// the Slurm array is sweep_slurm.cpp's.
#include "sweep_command.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <sys/stat.h>
#include <sys/statfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "arguments.h"
#include "hrisim/hri/reports/figures.h"
#include "hrisim/hri/reports/recorder.h"
#include "hrisim/hri/reports/sweep_results.h"
#include "hrisim/hri/scenarios/sweep.h"
#include "sweep_command.h"
#include "sweep_internal.h"

namespace hrisim::app::sweep_internal {

namespace fs = std::filesystem;

// Runs whose scenarios are all validated before a sweep starts; beyond, the first and last runs
// and each worker checks its own.
constexpr long kValidateAll = 5000;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

std::string Duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600) {
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  }
  return buf;
}

std::string SelfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("hrisim") : p.string();
}

void WriteFileAtomically(const std::string& path, const std::string& text) {
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(temp, std::ios::binary);
    out << text;
    out.close();
    if (!out) {
      std::remove(temp.c_str());
      throw hri::OutputError(path + ": cannot write");
    }
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    std::remove(temp.c_str());
    throw hri::OutputError(path + ": cannot write (" + std::strerror(errno) + ")");
  }
}

// The worker pool's progress line: a bar with the ETA on a terminal, a plain line otherwise.
class Progress {
 public:
  Progress(long total, long already) : total_(total), done_(already), first_(already) {}
  void Update(long done, long not_ok) {
    done_ = done;
    const double elapsed = Seconds(start_);
    const long fresh = done_ - first_;
    const double eta =
        fresh > 0 ? elapsed / fresh * static_cast<double>(total_ - done_) : std::nan("");
    const double fraction = total_ > 0 ? static_cast<double>(done_) / total_ : 1.0;
    if (tty_) {
      const int width = 30;
      const int filled = static_cast<int>(fraction * width);
      std::fprintf(stderr, "\r[%.*s%*s] %ld/%ld runs %3.0f %%  ETA %s  %ld not ok ", filled,
                   "##############################", width - filled, "", done_, total_,
                   100.0 * fraction, Duration(eta).c_str(), not_ok);
      std::fflush(stderr);
    } else if (done_ == total_ || Seconds(last_line_) >= 10.0) {
      last_line_ = Clock::now();
      std::fprintf(stderr, "hrisim sweep: %ld of %ld runs (%.0f %%), %ld not ok, ETA %s\n", done_,
                   total_, 100.0 * fraction, not_ok, Duration(eta).c_str());
    }
  }
  void End() {
    if (tty_) std::fprintf(stderr, "\n");
  }

 private:
  long total_, done_, first_;
  bool tty_ = isatty(STDERR_FILENO) != 0;
  Clock::time_point start_ = Clock::now(), last_line_ = Clock::now();
};

struct Worker {
  pid_t pid = -1;
  int to = -1, from = -1;
  long current = -1;
  Clock::time_point since;
  std::string buffer;
};

// Starts `hrisim sweep FILE --out DIR --worker`; its stdin takes indices, its stdout answers them.
Worker StartWorker(const std::string& file, const std::string& dir, const sigset_t& blocked) {
  int in[2], out[2];
  if (pipe2(in, O_CLOEXEC) != 0 || pipe2(out, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("cannot make a pipe: ") + std::strerror(errno));
  }
  const std::string exe = SelfExe();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("cannot fork: ") + std::strerror(errno));
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // a worker never outlives its sweep
    sigprocmask(SIG_UNBLOCK, &blocked, nullptr);
    std::signal(SIGPIPE, SIG_DFL);
    dup2(in[0], STDIN_FILENO);
    dup2(out[1], STDOUT_FILENO);
    const char* argv[] = {exe.c_str(), "sweep",    file.c_str(), "--out",
                          dir.c_str(), "--worker", nullptr};
    execv(exe.c_str(), const_cast<char* const*>(argv));
    _exit(127);
  }
  close(in[0]);
  close(out[1]);
  Worker w;
  w.pid = pid;
  w.to = in[1];
  w.from = out[0];
  return w;
}

void StopWorker(Worker& w, bool kill_it) {
  if (w.pid < 0) return;
  if (w.to >= 0) close(w.to);
  if (kill_it) kill(w.pid, SIGKILL);
  int status = 0;
  waitpid(w.pid, &status, 0);
  if (w.from >= 0) close(w.from);
  w = Worker();
}

std::string DescribeExit(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "its worker died of signal " + std::to_string(sig) + " (" + strsignal(sig) + ")";
  }
  if (WIFEXITED(status)) {
    return "its worker exited with status " + std::to_string(WEXITSTATUS(status));
  }
  return "its worker ended";
}

// Runs `pending` on `jobs` workers; each result lands in DIR/runs/ (a crash or a timeout written
// here). Ctrl-C (SIGINT) or SIGTERM stops the workers and returns.
PoolOutcome RunPool(const hri::Sweep& sweep, const std::string& file, const std::string& dir,
                    std::deque<long> pending, int jobs, double timeout, long total, long already) {
  PoolOutcome outcome;
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  sigprocmask(SIG_BLOCK, &stop, nullptr);
  const int signal_fd = signalfd(-1, &stop, SFD_CLOEXEC);
  std::signal(SIGPIPE, SIG_IGN);
  Progress progress(total, already);
  long done = already, not_ok = 0;
  std::vector<Worker> workers(static_cast<std::size_t>(
      std::max<long>(1, std::min<long>(jobs, static_cast<long>(pending.size())))));
  const auto record = [&](long index, const std::string& status, const std::string& message,
                          double wall) {
    hri::SweepRunResult r;
    r.index = index;
    r.status = status;
    r.message = message;
    r.figures.assign(sweep.collect.size(), std::nan(""));
    r.wall = wall;
    hri::WriteSweepRunResult(dir, sweep, r);
    ++done;
    ++not_ok;
    ++outcome.finished;
  };
  progress.Update(done, not_ok);
  while (!outcome.interrupted) {
    bool busy = false;
    for (Worker& w : workers) {
      if (w.current < 0 && !pending.empty()) {
        if (w.pid < 0) w = StartWorker(file, dir, stop);
        w.current = pending.front();
        pending.pop_front();
        w.since = Clock::now();
        const std::string line = std::to_string(w.current) + "\n";
        if (write(w.to, line.data(), line.size()) != static_cast<ssize_t>(line.size())) {
          // The worker is gone: its end of the pipe shows it below.
        }
      }
      if (w.current < 0 && pending.empty() && w.pid >= 0) StopWorker(w, false);
      busy = busy || w.current >= 0;
    }
    if (!busy) break;
    std::vector<pollfd> fds{{signal_fd, POLLIN, 0}};
    for (const Worker& w : workers) fds.push_back({w.pid >= 0 ? w.from : -1, POLLIN, 0});
    double wait = 0.5;
    for (const Worker& w : workers) {
      if (w.current >= 0) wait = std::min(wait, std::max(0.0, timeout - Seconds(w.since)));
    }
    poll(fds.data(), fds.size(), static_cast<int>(wait * 1000.0) + 1);
    if (fds[0].revents & POLLIN) {
      outcome.interrupted = true;
      break;
    }
    for (std::size_t k = 0; k < workers.size(); ++k) {
      Worker& w = workers[k];
      if (w.pid < 0) continue;
      if (fds[k + 1].revents & (POLLIN | POLLHUP | POLLERR)) {
        char buf[256];
        const ssize_t n = read(w.from, buf, sizeof buf);
        if (n > 0) {
          w.buffer.append(buf, static_cast<std::size_t>(n));
          for (std::size_t nl = w.buffer.find('\n'); nl != std::string::npos;
               nl = w.buffer.find('\n')) {
            const std::string line = w.buffer.substr(0, nl);
            w.buffer.erase(0, nl + 1);
            if (w.current >= 0 && line == std::to_string(w.current)) {
              const std::optional<hri::SweepRunResult> r =
                  hri::ReadSweepRunResult(dir, sweep, w.current);
              if (!r || r->status != "ok") ++not_ok;
              w.current = -1;
              ++done;
              ++outcome.finished;
            }
          }
        } else if (n == 0 || (n < 0 && errno != EINTR && errno != EAGAIN)) {
          // The worker died (a crash, or killed from outside): its run is a row that says so.
          const long index = w.current;
          const double wall = Seconds(w.since);
          close(w.to);
          int status = 0;
          waitpid(w.pid, &status, 0);
          close(w.from);
          w = Worker();
          if (index >= 0) record(index, "crashed", DescribeExit(status), wall);
        }
      }
      if (w.current >= 0 && Seconds(w.since) > timeout) {
        const long index = w.current;
        const double wall = Seconds(w.since);
        StopWorker(w, true);
        char message[96];
        std::snprintf(message, sizeof message, "stopped after the timeout of %g s", timeout);
        record(index, "timeout", message, wall);
      }
    }
    progress.Update(done, not_ok);
  }
  for (Worker& w : workers) StopWorker(w, true);
  progress.End();
  close(signal_fd);
  sigprocmask(SIG_UNBLOCK, &stop, nullptr);
  return outcome;
}

// The worker: reads run indices from stdin, runs each, writes its result, answers its index.
int RunWorker(const hri::Sweep& sweep, const std::string& dir) {
  std::string line;
  while (std::getline(std::cin, line)) {
    char* end = nullptr;
    const long index = std::strtol(line.c_str(), &end, 10);
    if (line.empty() || *end != '\0' || index < 0 || index >= sweep.run_count()) {
      std::cerr << "hrisim sweep --worker: not a run index: " << line << "\n";
      return 2;
    }
    const hri::SweepRunResult result = hri::RunSweepRun(sweep, index);
    try {
      hri::WriteSweepRunResult(dir, sweep, result);
    } catch (const hri::OutputError& e) {
      std::cerr << "hrisim sweep: " << e.what() << "\n";
      return 2;
    }
    std::cout << index << std::endl;
  }
  return 0;
}

std::vector<std::optional<hri::SweepRunResult>> ReadResults(const hri::Sweep& sweep,
                                                            const std::string& dir) {
  std::vector<std::optional<hri::SweepRunResult>> results(
      static_cast<std::size_t>(sweep.run_count()));
  for (long i = 0; i < sweep.run_count(); ++i) results[i] = hri::ReadSweepRunResult(dir, sweep, i);
  return results;
}

// Checks the runs' scenarios (all of them up to kValidateAll runs, on `jobs` threads); prints the
// refusal of the first run refused.
bool ValidateRuns(const hri::Sweep& sweep, const std::string& file, int jobs) {
  const long n = sweep.run_count();
  std::vector<long> runs;
  if (n <= kValidateAll) {
    for (long i = 0; i < n; ++i) runs.push_back(i);
  } else {
    runs = {0, n - 1};
  }
  std::vector<std::string> errors(runs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> refused{false};
  const auto check = [&] {
    for (std::size_t k = next++; k < runs.size() && !refused; k = next++) {
      try {
        hri::SweepRunScenario(sweep, runs[k]);
      } catch (const hri::ScenarioError& e) {
        errors[k] = e.what();
        refused = true;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < std::min<int>(jobs, static_cast<int>(runs.size())); ++t) {
    threads.emplace_back(check);
  }
  check();
  for (std::thread& t : threads) t.join();
  for (const std::string& error : errors) {
    if (error.empty()) continue;
    std::cerr << "hrisim sweep: " << file << ": " << error << "\n";
    return false;
  }
  return true;
}

// FNV-1a (64 bit, hex) of this executable: the build, beyond its version number.
std::string ExecutableHash() {
  std::ifstream in(SelfExe(), std::ios::binary);
  std::uint64_t h = 0xcbf29ce484222325ULL;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 0x100000001b3ULL;
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

nlohmann::json Manifest(const hri::Sweep& sweep, const std::string& file) {
  return {{"hrisim_version", HRISIM_VERSION},
          {"hrisim_executable", SelfExe()},
          {"hrisim_executable_hash", ExecutableHash()},
          {"sweep_file", fs::absolute(file).lexically_normal().string()},
          {"sweep_hash", hri::SweepHash(sweep)},
          {"assets_dir", hri::AssetsDir()},
          {"assets_hash", hri::AssetsHash()},
          {"runs", sweep.run_count()}};
}

std::optional<nlohmann::json> ReadManifest(const std::string& dir) {
  std::ifstream in(fs::path(dir) / kManifest);
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

// Makes DIR and its manifest, or checks that DIR holds this sweep when resuming; exit code or 0.
int PrepareDir(const hri::Sweep& sweep, const std::string& file, const std::string& dir,
               bool resume, nlohmann::json& manifest) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "runs", ec);
  if (ec) {
    std::cerr << "hrisim sweep: --out: cannot create " << dir << ": " << ec.message() << "\n";
    return 2;
  }
  const std::optional<nlohmann::json> existing = ReadManifest(dir);
  manifest = Manifest(sweep, file);
  if (existing) {
    if (!resume) {
      std::cerr << "hrisim sweep: --out: " << dir
                << " already holds a sweep; --resume finishes it, or choose another --out\n";
      return 2;
    }
    if (existing->value("sweep_hash", "") != manifest["sweep_hash"]) {
      std::cerr << "hrisim sweep: --resume: " << dir
                << " holds another sweep (its sweep file or base scenario differ)\n";
      return 2;
    }
    manifest = *existing;
    return 0;
  }
  if (resume) {
    std::cerr << "hrisim sweep: --resume: " << dir << " holds no sweep (no " << kManifest << ")\n";
    return 2;
  }
  try {
    WriteFileAtomically((fs::path(dir) / kManifest).string(), manifest.dump(2) + "\n");
  } catch (const hri::OutputError& e) {
    std::cerr << "hrisim sweep: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

// results.csv, summary.json and the figures; prints the summary line. Exit 0 when every run has a
// result that ran to its end.
int Finish(const hri::Sweep& sweep, const std::string& dir, bool figures, double wall) {
  const std::vector<std::optional<hri::SweepRunResult>> results = ReadResults(sweep, dir);
  long with = 0, passed = 0, not_ok = 0;
  for (const auto& r : results) {
    if (!r) continue;
    ++with;
    passed += r->passed;
    not_ok += r->status != "ok";
  }
  try {
    hri::WriteSweepResults(dir, sweep, results);
  } catch (const hri::OutputError& e) {
    std::cerr << "hrisim sweep: " << e.what() << "\n";
    return 2;
  }
  if (figures) {
    try {
      hri::DrawSweepFigures(dir, sweep, results);
    } catch (const hri::OutputError& e) {
      std::cerr << "hrisim sweep: " << e.what() << "\n";
      return 2;
    } catch (const std::runtime_error& e) {
      std::cerr << "hrisim sweep: figures not drawn: " << e.what() << "\n";
    }
  }
  const long n = sweep.run_count();
  std::printf("hrisim sweep: %ld of %ld runs have a result", with, n);
  if (wall > 0.0) std::printf(" (%.1f s)", wall);
  std::printf("; %ld passed, %ld failed, %ld did not run to their end; %s/results.csv\n", passed,
              with - passed, not_ok, dir.c_str());
  if (with < n) {
    std::printf("  %ld runs have no result: hrisim sweep %s --out %s --resume\n", n - with,
                sweep.source_path.c_str(), dir.c_str());
  }
  return with == n && not_ok == 0 ? 0 : 1;
}

std::deque<long> Pending(const std::string& dir, long first, long end) {
  std::deque<long> pending;
  std::error_code ec;
  for (long i = first; i < end; ++i) {
    if (!fs::exists(hri::SweepRunPath(dir, i), ec)) pending.push_back(i);
  }
  return pending;
}

int DefaultJobs() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

}  // namespace hrisim::app::sweep_internal

namespace hrisim::app {

using namespace sweep_internal;  // NOLINT: the pool, the manifest, the Slurm array

CLI::App* AddSweepCommand(CLI::App& app, SweepOptions& options) {
  CLI::App* cmd = app.add_subcommand(
      "sweep", "Run a sweep file's runs on every core or as a Slurm job array (docs/SWEEP.md)");
  cmd->add_option("file", options.file, "the sweep file (YAML)")->type_name("FILE");
  cmd->add_option("--out", options.out, "output folder (default runs/sweep-<timestamp>)")
      ->type_name("DIR");
  cmd->add_option("-j,--jobs", options.jobs, "worker processes, 1 to 256 (default: the cores)")
      ->type_name("N")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--show", options.show, "print run K's scenario (YAML) and exit")
      ->type_name("K")
      ->check(CLI::Range(0L, 100000000L));
  cmd->add_flag("--resume", options.resume, "run only the runs of --out DIR without a result");
  cmd->add_flag("--no-figures", options.no_figures, "skip the figures");
  cmd->add_option("--timeout", options.timeout,
                  "wall seconds a run may take, (0, 86400] (default the file's timeout, else 600)")
      ->type_name("S")
      ->check(CLI::Range(1e-3, 86400.0));
  cmd->add_flag("--slurm", options.slurm, "submit the runs as one Slurm job array (sbatch)");
  cmd->add_option("--partition", options.partition,
                  "Slurm partition (letters, digits, '_', '-', '.'; several joined by ',')")
      ->type_name("P")
      ->check(CLI::Validator(
          [](const std::string& p) {
            const bool ok =
                !p.empty() && p.size() <= 256 && std::all_of(p.begin(), p.end(), [](char c) {
                  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ||
                         c == '.' || c == ',';
                });
            return ok ? std::string()
                      : "'" + p + "' is not a partition name (letters, digits, _ - . and ,)";
          },
          "", "PARTITION"));
  cmd->add_option("--time", options.time,
                  "Slurm time limit of a task: MINUTES, MM:SS, HH:MM:SS, D-HH, D-HH:MM or "
                  "D-HH:MM:SS (sbatch --time)")
      ->type_name("T")
      ->check(CLI::Validator(
          [](const std::string& t) {
            const bool ok =
                !t.empty() && t.size() <= 32 && std::all_of(t.begin(), t.end(), [](char c) {
                  return (c >= '0' && c <= '9') || c == ':' || c == '-';
                });
            return ok ? std::string()
                      : "'" + t + "' is not a Slurm time (MINUTES, HH:MM:SS or D-HH:MM:SS)";
          },
          "", "TIME"));
  cmd->add_option("--max-parallel", options.max_parallel,
                  "array tasks running at once, 1 to 100000 (sbatch --array=...%K)")
      ->type_name("K")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--tasks-per-job", options.tasks_per_job,
                  "runs per array task, 1 to 1000000 (default: at most 1000 tasks)")
      ->type_name("M")
      ->check(CLI::Range(1L, 1000000L));
  cmd->add_flag("--allow-local-dir", options.allow_local_dir,
                "let --slurm write into a node's local folder (a single-node cluster)");
  cmd->add_option("--collect", options.collect,
                  "gather a submitted sweep's results in DIR (results.csv, summary, figures)")
      ->type_name("DIR");
  cmd->add_flag("--wait", options.wait, "with --collect: wait for the array to end first");
  cmd->add_flag("--worker", options.worker, "internal: run indices read from stdin")->group("");
  cmd->add_option("--task", options.task, "internal: the sweep folder of an array task")->group("");
  cmd->add_option("--task-index", options.task_index, "internal: the array task's index")
      ->group("");
  return cmd;
}

int RunSweepCommand(const SweepOptions& options) {
  if (!options.task.empty()) return RunTask(options);
  if (!options.collect.empty()) {
    if (!options.file.empty()) {
      std::cerr << "hrisim sweep: --collect DIR takes no sweep file (DIR names it)\n";
      return 2;
    }
    return Collect(options);
  }
  if (options.wait) {
    std::cerr << "hrisim sweep: --wait goes with --collect DIR\n";
    return 2;
  }
  if (options.file.empty()) {
    std::cerr << "hrisim sweep: a sweep file is required (or --collect DIR)\n";
    return 2;
  }
  if (!options.slurm &&
      (!options.partition.empty() || !options.time.empty() || options.max_parallel > 0 ||
       options.tasks_per_job > 0 || options.allow_local_dir)) {
    std::cerr << "hrisim sweep: --partition, --time, --max-parallel, --tasks-per-job and "
                 "--allow-local-dir go with --slurm\n";
    return 2;
  }
  hri::Sweep sweep;
  try {
    sweep = hri::LoadSweepFile(options.file);
  } catch (const hri::ScenarioError& e) {
    std::cerr << "hrisim sweep: " << options.file << ": " << e.what() << "\n";
    return 2;
  }
  if (options.worker) {
    if (options.out.empty()) return 2;
    return RunWorker(sweep, options.out);
  }
  if (options.show >= 0) {
    try {
      const std::string text = hri::SweepRunYaml(sweep, options.show);
      hri::SweepRunScenario(sweep, options.show);
      std::cout << text;
      return 0;
    } catch (const hri::ScenarioError& e) {
      std::cerr << "hrisim sweep: --show " << options.show << ": " << e.what() << "\n";
      return 2;
    }
  }
  const int jobs = options.jobs > 0 ? options.jobs : DefaultJobs();
  if (!ValidateRuns(sweep, options.file, jobs)) return 2;
  const std::string dir = options.out.empty() ? DefaultOutDir("sweep") : options.out;
  if (options.slurm) return SubmitSlurm(sweep, options, dir);
  nlohmann::json manifest;
  if (const int code = PrepareDir(sweep, options.file, dir, options.resume, manifest)) return code;
  const long n = sweep.run_count();
  const std::deque<long> pending = Pending(dir, 0, n);
  const double timeout = options.timeout > 0.0 ? options.timeout : sweep.timeout;
  const auto start = Clock::now();
  PoolOutcome outcome;
  try {
    outcome = RunPool(sweep, fs::absolute(options.file).string(), dir, pending, jobs, timeout, n,
                      n - static_cast<long>(pending.size()));
  } catch (const std::exception& e) {
    std::cerr << "hrisim sweep: " << e.what() << "\n";
    return 2;
  }
  const double wall = Seconds(start);
  if (outcome.interrupted) {
    const long left = static_cast<long>(Pending(dir, 0, n).size());
    std::fprintf(stderr,
                 "hrisim sweep: interrupted; %ld of %ld runs have a result: hrisim sweep %s --out "
                 "%s --resume\n",
                 n - left, n, options.file.c_str(), dir.c_str());
    return 130;
  }
  std::printf("hrisim sweep: %ld runs on %d workers in %.1f s (%.1f ms a run)\n",
              static_cast<long>(pending.size()),
              std::min<int>(jobs, std::max<int>(1, pending.size())), wall,
              pending.empty() ? 0.0 : 1e3 * wall / pending.size());
  return Finish(sweep, dir, !options.no_figures, wall);
}

}  // namespace hrisim::app
