// `hrisim sweep --slurm` and `--collect` (docs/SWEEP.md): one Slurm job array whose tasks each
// check their build and assets against the submitter's and run their share of the runs into
// DIR/runs/, and the gathering of its results.
#include <sys/stat.h>
#include <sys/statfs.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "hrisim/hri/reports/figures.h"
#include "hrisim/hri/reports/recorder.h"
#include "hrisim/hri/reports/sweep_results.h"
#include "sweep_internal.h"

namespace hrisim::app::sweep_internal {

namespace fs = std::filesystem;

// Runs a command and returns its standard output (nothing when it fails).
std::optional<std::string> Capture(const std::string& command) {
  std::FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return std::nullopt;
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
  if (pclose(pipe) != 0) return std::nullopt;
  return out;
}

// Whether DIR can be the folder of an array whose tasks may run on other nodes: a local
// temporary folder is refused, a local file system warned about.
bool CheckSharedDir(const std::string& dir, bool allow_local) {
  const std::string absolute = fs::absolute(dir).lexically_normal().string();
  for (const char* local : {"/tmp", "/var/tmp", "/dev/shm", "/run"}) {
    const std::string prefix = local;
    if (absolute == prefix || absolute.rfind(prefix + "/", 0) == 0) {
      if (allow_local) {
        std::cerr << "hrisim sweep: warning: --out " << absolute << " is a node's local folder ("
                  << prefix << "): only tasks on this node can write into it\n";
        return true;
      }
      std::cerr << "hrisim sweep: --out: " << absolute << " is a node's local folder (" << prefix
                << "); the array's tasks on other nodes cannot write into it: give a folder on a "
                   "shared file system (NFS, Lustre, GPFS, BeeGFS), or --allow-local-dir when "
                   "every task runs on this node\n";
      return false;
    }
  }
  fs::path existing = absolute;  // DIR may not exist yet: its nearest existing parent
  std::error_code ec;
  while (!fs::exists(existing, ec) && existing.has_parent_path() &&
         existing != existing.parent_path()) {
    existing = existing.parent_path();
  }
  struct statfs info {};
  if (statfs(existing.c_str(), &info) == 0) {
    const long type = static_cast<long>(info.f_type);
    // Network and cluster file systems: NFS, SMB/CIFS, SMB2, Lustre, GPFS, BeeGFS, CephFS, FUSE.
    const long shared[] = {0x6969,     0xFF534D42, static_cast<long>(0xFE534D42),
                           0x0BD00BD0, 0x47504653, 0x19830326,
                           0x00C36400, 0x65735546};
    const bool is_shared =
        std::find(std::begin(shared), std::end(shared), type) != std::end(shared);
    if (type == 0x01021994 && !allow_local) {  // tmpfs
      std::cerr << "hrisim sweep: --out: " << absolute
                << " is on tmpfs, a node's memory; give a folder on a shared file system, or "
                   "--allow-local-dir when every task runs on this node\n";
      return false;
    }
    if (!is_shared) {
      std::cerr << "hrisim sweep: warning: --out " << absolute
                << " is not on a network file system as far as this node can tell; every node "
                   "that runs a task must see it at this path\n";
    }
  }
  return true;
}

// "0-9" or "1,4-6,9" for the task indices.
std::string ArrayList(const std::vector<long>& tasks) {
  std::string out;
  for (std::size_t i = 0; i < tasks.size();) {
    std::size_t j = i;
    while (j + 1 < tasks.size() && tasks[j + 1] == tasks[j] + 1) ++j;
    out += (out.empty() ? "" : ",") + std::to_string(tasks[i]);
    if (j > i) out += "-" + std::to_string(tasks[j]);
    i = j + 1;
  }
  return out;
}

int SubmitSlurm(const hri::Sweep& sweep, const SweepOptions& options, const std::string& dir) {
  if (!Capture("command -v sbatch")) {
    std::cerr << "hrisim sweep: --slurm: sbatch is not on PATH (is this a Slurm login node?)\n";
    return 2;
  }
  if (!CheckSharedDir(dir, options.allow_local_dir)) return 2;
  nlohmann::json manifest;
  if (const int code = PrepareDir(sweep, options.file, dir, options.resume, manifest)) return code;
  const long n = sweep.run_count();
  const long per_task = manifest.contains("runs_per_task")
                            ? manifest["runs_per_task"].get<long>()
                            : (options.tasks_per_job > 0
                                   ? options.tasks_per_job
                                   : std::max<long>(1, (n + kMaxArrayTasks - 1) / kMaxArrayTasks));
  if (options.resume && options.tasks_per_job > 0 && options.tasks_per_job != per_task) {
    std::cerr << "hrisim sweep: --tasks-per-job: this sweep was submitted with " << per_task
              << " runs per task\n";
    return 2;
  }
  manifest["runs_per_task"] = per_task;
  const long tasks = (n + per_task - 1) / per_task;
  std::vector<long> needed;
  for (long t = 0; t < tasks; ++t) {
    if (!Pending(dir, t * per_task, std::min(n, (t + 1) * per_task)).empty()) needed.push_back(t);
  }
  if (needed.empty()) {
    std::printf("hrisim sweep: every run has a result; hrisim sweep --collect %s\n", dir.c_str());
    return 0;
  }
  const fs::path slurm_dir = fs::absolute(fs::path(dir) / "slurm");
  std::error_code ec;
  fs::create_directories(slurm_dir, ec);
  std::ostringstream script;
  script << "#!/bin/bash\n"
         << "# One task of a hrisim sweep: its share of the runs into "
         << fs::absolute(dir).string() << "/runs/\n"
         << "#SBATCH --job-name=hrisim-sweep\n"
         << "#SBATCH --output=" << (slurm_dir / "task-%A_%a.out").string() << "\n"
         << "#SBATCH --cpus-per-task=1\n";
  if (!options.partition.empty()) script << "#SBATCH --partition=" << options.partition << "\n";
  if (!options.time.empty()) script << "#SBATCH --time=" << options.time << "\n";
  script << "export HRISIM_ASSETS_DIR=" << hri::ShellQuote(hri::AssetsDir()) << "\n"
         << "exec " << hri::ShellQuote(SelfExe()) << " sweep --task "
         << hri::ShellQuote(fs::absolute(dir).lexically_normal().string())
         << " --task-index \"$SLURM_ARRAY_TASK_ID\"\n";
  const std::string script_path = (slurm_dir / "job.sh").string();
  try {
    WriteFileAtomically(script_path, script.str());
    WriteFileAtomically((fs::path(dir) / kManifest).string(), manifest.dump(2) + "\n");
  } catch (const hri::OutputError& e) {
    std::cerr << "hrisim sweep: " << e.what() << "\n";
    return 2;
  }
  std::string array = ArrayList(needed);
  if (options.max_parallel > 0) array += "%" + std::to_string(options.max_parallel);
  const std::string command =
      "sbatch --parsable --array=" + array + " " + hri::ShellQuote(script_path);
  const std::optional<std::string> answer = Capture(command + " 2>&1");
  if (!answer) {
    std::cerr << "hrisim sweep: --slurm: sbatch refused the array (" << command << ")\n";
    if (const auto why = Capture(command + " 2>&1 || true")) std::cerr << *why;
    return 2;
  }
  const std::string job = answer->substr(0, answer->find_first_of(";\n"));
  std::ofstream(slurm_dir / "job_ids", std::ios::app) << job << "\n";
  std::printf(
      "hrisim sweep: submitted array %s: %zu tasks of up to %ld runs (%ld runs in all); "
      "hrisim sweep --collect %s --wait\n",
      job.c_str(), needed.size(), per_task, n, dir.c_str());
  return 0;
}

// One array task: checks its build and assets against the submitter's, then runs its share.
int RunTask(const SweepOptions& options) {
  const std::string dir = options.task;
  const std::string who = "hrisim sweep: task " + std::to_string(options.task_index) + ": ";
  const std::optional<nlohmann::json> manifest = ReadManifest(dir);
  if (!manifest) {
    std::cerr << who << "no " << kManifest << " in " << dir
              << " (is it on a shared file system?)\n";
    return 3;
  }
  const std::string version = manifest->value("hrisim_version", "");
  if (version != HRISIM_VERSION) {
    std::cerr << who << "this node runs hrisim " << HRISIM_VERSION << ", the sweep was submitted "
              << "with hrisim " << version << "; every node must run the same build\n";
    return 3;
  }
  if (manifest->contains("hrisim_executable_hash")) {
    const std::string build = ExecutableHash();
    if ((*manifest)["hrisim_executable_hash"] != build) {
      std::cerr << who << "this node's hrisim (" << SelfExe() << ", hash " << build
                << ") is not the build the sweep was submitted with ("
                << manifest->value("hrisim_executable", "") << ", hash "
                << manifest->value("hrisim_executable_hash", "")
                << "); every node must run the same build\n";
      return 3;
    }
  }
  const std::string assets = hri::AssetsHash();
  if (manifest->value("assets_hash", "") != assets) {
    std::cerr << who << "the assets in " << hri::AssetsDir() << " (hash " << assets
              << ") differ from the submitter's (" << manifest->value("assets_hash", "") << " in "
              << manifest->value("assets_dir", "") << "); every node must see the same "
              << "assets\n";
    return 3;
  }
  hri::Sweep sweep;
  const std::string file = manifest->value("sweep_file", "");
  try {
    sweep = hri::LoadSweepFile(file);
  } catch (const hri::ScenarioError& e) {
    std::cerr << who << file << ": " << e.what() << "\n";
    return 3;
  }
  if (hri::SweepHash(sweep) != manifest->value("sweep_hash", "")) {
    std::cerr << who << file << " or its base scenario changed since the sweep was submitted\n";
    return 3;
  }
  const long per_task = manifest->value("runs_per_task", 1L);
  const long n = sweep.run_count();
  const long first = options.task_index * per_task, end = std::min(n, first + per_task);
  if (options.task_index < 0 || first >= n) {
    std::cerr << who << "no such task; the sweep has " << (n + per_task - 1) / per_task
              << " tasks\n";
    return 2;
  }
  const char* cpus = std::getenv("SLURM_CPUS_PER_TASK");
  const int jobs = cpus ? std::max(1, std::atoi(cpus)) : 1;
  const std::deque<long> pending = Pending(dir, first, end);
  const double timeout = options.timeout > 0.0 ? options.timeout : sweep.timeout;
  const PoolOutcome outcome = RunPool(sweep, file, dir, pending, jobs, timeout, end - first,
                                      end - first - static_cast<long>(pending.size()));
  std::printf("%sruns %ld to %ld: %ld run\n", who.c_str(), first, end - 1, outcome.finished);
  return outcome.interrupted ? 1 : 0;
}

int Collect(const SweepOptions& options) {
  const std::string dir = options.collect;
  const std::optional<nlohmann::json> manifest = ReadManifest(dir);
  if (!manifest) {
    std::cerr << "hrisim sweep: --collect: " << dir << " holds no sweep (no " << kManifest << ")\n";
    return 2;
  }
  hri::Sweep sweep;
  const std::string file = manifest->value("sweep_file", "");
  try {
    sweep = hri::LoadSweepFile(file);
  } catch (const hri::ScenarioError& e) {
    std::cerr << "hrisim sweep: --collect: " << file << ": " << e.what() << "\n";
    return 2;
  }
  if (hri::SweepHash(sweep) != manifest->value("sweep_hash", "")) {
    std::cerr << "hrisim sweep: --collect: " << file
              << " or its base scenario changed since the sweep was submitted\n";
    return 2;
  }
  std::vector<std::string> jobs;
  {
    std::ifstream in(fs::path(dir) / "slurm" / "job_ids");
    for (std::string line; std::getline(in, line);) {
      if (!line.empty()) jobs.push_back(line);
    }
  }
  const long n = sweep.run_count();
  if (options.wait && !jobs.empty()) {
    const bool tty = isatty(STDERR_FILENO) != 0;
    auto last_line = Clock::now() - std::chrono::hours(1);
    for (;;) {
      long queued = 0;
      bool known = true;
      for (const std::string& job : jobs) {
        const std::optional<std::string> q =
            Capture("squeue -h -r -j " + hri::ShellQuote(job) + " -o %T 2>/dev/null");
        if (!q) {
          known = false;
          continue;
        }
        queued += std::count(q->begin(), q->end(), '\n');
      }
      long with = n - static_cast<long>(Pending(dir, 0, n).size());
      if (tty) {
        std::fprintf(stderr,
                     "\rhrisim sweep: %ld of %ld runs have a result; %ld tasks queued "
                     "or running   ",
                     with, n, queued);
      } else if (Seconds(last_line) >= 10.0) {
        last_line = Clock::now();
        std::fprintf(stderr,
                     "hrisim sweep: %ld of %ld runs have a result; %ld tasks queued or "
                     "running\n",
                     with, n, queued);
      }
      if (queued == 0 && known) break;
      if (queued == 0 && !known) break;  // squeue no longer knows the jobs: they ended
      std::this_thread::sleep_for(std::chrono::seconds(2));
    }
    if (tty) std::fprintf(stderr, "\n");
    for (const std::string& job : jobs) {
      const std::optional<std::string> states =
          Capture("sacct -n -X -P -j " + hri::ShellQuote(job) + " -o JobID,State 2>/dev/null");
      if (!states) continue;
      std::istringstream lines(*states);
      for (std::string line; std::getline(lines, line);) {
        if (line.find("COMPLETED") == std::string::npos && !line.empty()) {
          std::fprintf(stderr, "hrisim sweep: task %s\n", line.c_str());
        }
      }
    }
  }
  // What the tasks said when they failed (a task on another build, a missing folder).
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(dir) / "slurm", ec)) {
    if (entry.path().filename().string().rfind("task-", 0) != 0) continue;
    std::ifstream in(entry.path());
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("hrisim sweep: task ", 0) == 0 && line.find(": runs ") == std::string::npos) {
        std::fprintf(stderr, "%s (%s)\n", line.c_str(), entry.path().filename().c_str());
      }
    }
  }
  return Finish(sweep, dir, !options.no_figures, 0.0);
}

}  // namespace hrisim::app::sweep_internal
