// The sweep's runs: expansion, the manifest, local execution as child processes, job lists.
#include "apps/sweep_runs.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>

#include "apps/sweep_provenance.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace fieldslam::apps::sweep {

namespace {

namespace fs = std::filesystem;

std::string Relative(const std::string& path, const std::string& root) {
  if (root.empty()) return path;
  return fs::path(path).lexically_proximate(root).string();
}

// A string as a double-quoted YAML scalar (a path with '#', ': ' or spaces stays one string).
std::string YamlQuoted(const std::string& text) {
  std::string q = "\"";
  for (char c : text) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return q + "\"";
}

std::string Padded(std::size_t i, std::size_t count) {
  std::string n = std::to_string(i + 1);
  const std::size_t width = std::max<std::size_t>(2, std::to_string(count).size());
  return std::string(width - std::min(width, n.size()), '0') + n;
}

[[noreturn]] void IoError(const std::string& path, const std::string& what) {
  core::ErrorLocation at;
  at.file = path;
  throw core::Error(core::ErrorKind::kIo, at, what);
}

}  // namespace

SweepSetup Expand(const Plan& plan, const std::string& out) {
  SweepSetup s;
  s.plan = plan;
  s.out = fs::absolute(out).lexically_normal().string();
  std::map<std::string, std::size_t> simulation_of;  // dir -> index
  for (std::size_t v = 0; v < plan.variants.size(); ++v) {
    for (const PlanDataset& d : plan.datasets) {
      const bool repeated = !d.simulate.empty() && plan.repeats > 1;
      for (int seed = repeated ? 1 : 0; seed <= (repeated ? plan.repeats : 0); ++seed) {
        SweepRun run;
        run.variant = v;
        run.dataset = d.name;
        run.seed = seed;
        run.id = d.name + "-v" + Padded(v, plan.variants.size()) +
                 (repeated ? "-seed" + std::to_string(seed) : "");
        if (d.simulate.empty()) {
          run.dataset_dir = d.path;
        } else {
          const std::string name = d.name + (repeated ? "-seed" + std::to_string(seed) : "");
          run.dataset_dir = (fs::path(s.out) / "datasets" / name).string();
          if (!simulation_of.count(run.dataset_dir)) {
            SweepSimulation sim{run.dataset_dir, d.simulate, d.simulate_set};
            if (repeated) sim.overrides.push_back("sim.seed=" + std::to_string(seed));
            simulation_of[run.dataset_dir] = s.simulations.size();
            s.simulations.push_back(sim);
          }
        }
        run.overrides = ThreadOverrides(plan.threads);
        run.overrides.insert(run.overrides.end(), d.set.begin(), d.set.end());
        for (const auto& [key, value] : plan.variants[v].values)
          run.overrides.push_back(key + "=" + value);
        s.runs.push_back(run);
      }
    }
  }
  return s;
}

std::vector<std::string> RunArguments(const SweepSetup& s, const SweepRun& run,
                                      const std::string& root) {
  std::vector<std::string> a = {"run",
                                "--config",
                                Relative(s.plan.base_config, root),
                                "--dataset",
                                Relative(run.dataset_dir, root),
                                "--out",
                                Relative((fs::path(s.out) / "runs" / run.id).string(), root)};
  for (const PlanDataset& d : s.plan.datasets)
    if (d.name == run.dataset && !d.ground_truth.empty())
      a.insert(a.end(),
               {"--set", "dataset.ground_truth=" + YamlQuoted(Relative(d.ground_truth, root))});
  for (const std::string& o : run.overrides) a.insert(a.end(), {"--set", o});
  return a;
}

std::vector<std::string> SimulateArguments(const SweepSimulation& sim, const std::string& root) {
  std::vector<std::string> a = {"simulate", "--config", Relative(sim.config, root), "--out",
                                Relative(sim.dir, root)};
  for (const std::string& o : sim.overrides) a.insert(a.end(), {"--set", o});
  return a;
}

std::string SelfProgram() { return fs::read_symlink("/proc/self/exe").string(); }

bool IsComplete(const SweepSetup& s, const SweepRun& run) {
  return fs::is_regular_file(fs::path(s.out) / "runs" / run.id / "exit_status");
}

namespace {

constexpr const char* kSimulationComplete = ".sweep_complete";

// What made a simulated dataset: its arguments and the sim config's SHA-256, kept in its
// .sweep_complete; a dataset made otherwise is made again.
std::string SimulationStamp(const SweepSimulation& sim) {
  std::string stamp = Sha256OfFile(sim.config) + "\n";
  for (const std::string& a : SimulateArguments(sim, "")) stamp += a + "\n";
  return stamp;
}

bool SimulationDone(const SweepSimulation& sim) {
  const fs::path marker = fs::path(sim.dir) / kSimulationComplete;
  if (!fs::is_regular_file(marker)) return false;
  std::ifstream in(marker);
  const std::string stamp((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return stamp == SimulationStamp(sim);
}

// One child process: `program args`, its console into `console`.
pid_t Spawn(const std::string& program, const std::vector<std::string>& args,
            const std::string& console) {
  std::vector<std::string> all = {program};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  // The running binary itself, whatever happens to its path during the sweep (a rebuild).
  const std::string exec_path = program == SelfProgram() ? "/proc/self/exe" : program;
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) IoError(console, "cannot start a process");
  if (pid == 0) {
    // A killed sweep takes its runs along: no orphan finishes a run it would redo.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(125);
    const int fd = open(console.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) _exit(126);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
    execv(exec_path.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

int ExitCodeOf(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 255;
}

}  // namespace

namespace {

// Runs `tasks` with `jobs` processes at once; `start` spawns one (or returns -1 when it settled
// it without a process), `done` takes its exit code.
template <class Start, class Done>
void RunPool(std::size_t tasks, int jobs, const Start& start, const Done& done,
             const std::string& where) {
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  while (next < tasks || !running.empty()) {
    while (next < tasks && static_cast<int>(running.size()) < jobs) {
      const pid_t pid = start(next);
      if (pid > 0) running[pid] = next;
      ++next;
    }
    if (running.empty()) continue;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) IoError(where, "lost track of the sweep's processes");
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const std::size_t task = it->second;
    running.erase(it);
    done(task, ExitCodeOf(status));
  }
}

}  // namespace

ExecutionSummary Execute(const SweepSetup& s, const std::string& program, int jobs, bool resume,
                         const ProgressFn& progress) {
  ExecutionSummary summary;
  fs::create_directories(fs::path(s.out) / "runs");
  fs::create_directories(fs::path(s.out) / "datasets");
  // The simulated datasets first (a complete one is kept: the same config gives the same bytes).
  std::vector<std::size_t> sims;
  for (std::size_t i = 0; i < s.simulations.size(); ++i)
    if (!SimulationDone(s.simulations[i])) sims.push_back(i);
  std::map<std::string, bool> simulation_failed;
  RunPool(
      sims.size(), jobs,
      [&](std::size_t k) {
        const SweepSimulation& sim = s.simulations[sims[k]];
        fs::remove_all(sim.dir);  // an interrupted simulation is written again
        progress("simulating " + sim.dir);
        return Spawn(program, SimulateArguments(sim, ""), sim.dir + ".log");
      },
      [&](std::size_t k, int code) {
        const SweepSimulation& sim = s.simulations[sims[k]];
        if (code == 0) {
          core::WriteFileAtomically((fs::path(sim.dir) / kSimulationComplete).string(),
                                    SimulationStamp(sim));
          ++summary.simulated;
          return;
        }
        simulation_failed[sim.dir] = true;
        progress("simulation " + sim.dir + " failed (exit " + std::to_string(code) + "; " +
                 sim.dir + ".log)");
      },
      s.out);
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < s.runs.size(); ++i) {
    if (resume && IsComplete(s, s.runs[i])) {
      ++summary.skipped;
      continue;
    }
    todo.push_back(i);
  }
  const auto record = [&](const SweepRun& run, int code) {
    const fs::path dir = fs::path(s.out) / "runs" / run.id;
    core::WriteFileAtomically((dir / "exit_status").string(), std::to_string(code) + "\n");
    ++summary.ran;
    if (code != 0) ++summary.failed;
    progress("run " + run.id +
             (code == 0 ? " done" : " failed (exit " + std::to_string(code) + ")"));
  };
  RunPool(
      todo.size(), jobs,
      [&](std::size_t k) -> pid_t {
        const SweepRun& run = s.runs[todo[k]];
        const fs::path dir = fs::path(s.out) / "runs" / run.id;
        fs::remove_all(dir);  // nothing of an earlier, interrupted attempt stays
        fs::create_directories(dir);
        if (simulation_failed.count(run.dataset_dir)) {
          // No exit_status: the run stays to be made, by --resume once the dataset is.
          core::WriteFileAtomically((dir / "stdout.txt").string(),
                                    "error: the simulation of " + run.dataset_dir + " failed\n");
          ++summary.failed;
          progress("run " + run.id + " not made: its dataset's simulation failed");
          return -1;
        }
        return Spawn(program, RunArguments(s, run, ""), (dir / "stdout.txt").string());
      },
      [&](std::size_t k, int code) { record(s.runs[todo[k]], code); }, s.out);
  return summary;
}

namespace {

std::string Quote(const std::string& a) {
  if (!a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                        "0123456789_./=:,+-@") == std::string::npos)
    return a;
  std::string q = "'";
  for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string Line(const std::string& program, const std::vector<std::string>& args) {
  std::string line = Quote(program);
  for (const std::string& a : args) line += " " + Quote(a);
  return line;
}

}  // namespace

std::string RunCommand(const SweepSetup& s, const SweepRun& run, const std::string& program,
                       const std::string& root) {
  return Line(program, RunArguments(s, run, root));
}

std::vector<std::string> EmitJobs(const SweepSetup& s, const std::string& kind,
                                  const std::string& root, const std::string& program) {
  const fs::path out(s.out);
  std::string prepare, jobs;
  for (const SweepSimulation& sim : s.simulations) {
    const std::string dir = Quote(Relative(sim.dir, root));
    prepare += "rm -rf " + dir + " && mkdir -p " +
               Quote(Relative(fs::path(sim.dir).parent_path().string(), root)) + " && " +
               Line(program, SimulateArguments(sim, root)) + " > " + dir + ".log 2>&1 && touch " +
               dir + "/" + kSimulationComplete + "\n";
  }
  for (const SweepRun& run : s.runs) {
    const std::string dir = Quote(Relative((out / "runs" / run.id).string(), root));
    jobs += "rm -rf " + dir + " && mkdir -p " + dir + " && " + RunCommand(s, run, program, root) +
            " > " + dir + "/stdout.txt 2>&1; echo $? > " + dir + "/exit_status.tmp && mv " + dir +
            "/exit_status.tmp " + dir + "/exit_status\n";
  }
  std::vector<std::string> written;
  const auto write = [&](const std::string& name, const std::string& text) {
    const std::string path = (out / name).string();
    core::WriteFileAtomically(path, text);
    written.push_back(path);
  };
  write("prepare.txt", prepare);
  write("jobs.txt", jobs);
  if (kind == "slurm") {
    const std::string list = Quote(Relative((out / "jobs.txt").string(), root));
    const std::string prep = Quote(Relative((out / "prepare.txt").string(), root));
    write("jobs.slurm",
          "#!/bin/bash\n"
          "# fieldslam sweep: one array task per line of jobs.txt. From the root the paths are\n"
          "# relative to (" +
              root +
              "), after the simulations of prepare.txt:\n"
              "#   bash " +
              prep + " && sbatch " + Quote(Relative((out / "jobs.slurm").string(), root)) +
              "\n"
              "#SBATCH --job-name=fieldslam-sweep\n"
              "#SBATCH --array=1-" +
              std::to_string(s.runs.size()) +
              "\n"
              "#SBATCH --cpus-per-task=" +
              std::to_string(std::max(1, s.plan.threads)) +
              "\n"
              "#SBATCH --output=" +
              Relative((out / "slurm-%A_%a.out").string(), root) +
              "\n"
              "set -u\n"
              "line=$(sed -n \"${SLURM_ARRAY_TASK_ID}p\" " +
              list +
              ")\n"
              "[ -n \"$line\" ] || { echo \"no line ${SLURM_ARRAY_TASK_ID} in " +
              list +
              "\" >&2; exit 2; }\n"
              "bash -c \"$line\"\n");
  }
  return written;
}

void WriteManifest(const SweepSetup& s, const std::string& program, const nlohmann::json& inputs) {
  nlohmann::json runs = nlohmann::json::array();
  for (const SweepRun& r : s.runs) {
    nlohmann::json values = nlohmann::json::object();
    for (const auto& [key, value] : s.plan.variants[r.variant].values) values[key] = value;
    runs.push_back({{"id", r.id},
                    {"variant", r.variant + 1},
                    {"values", values},
                    {"dataset", r.dataset},
                    {"seed", r.seed},
                    {"dataset_dir", r.dataset_dir},
                    {"arguments", RunArguments(s, r, "")},
                    {"command", RunCommand(s, r, program, "")}});
  }
  nlohmann::json j;
  j["plan"] = s.plan.file;
  j["base_config"] = s.plan.base_config;
  j["varied_keys"] = s.plan.varied_keys;
  j["repeats"] = s.plan.repeats;
  j["threads_per_run"] = s.plan.threads;
  j["runs"] = runs;
  j["inputs"] = inputs;
  j["machine"] = MachineJson();
  j["fieldslam"] = BuildJson();
  core::WriteFileAtomically((fs::path(s.out) / "sweep.json").string(), j.dump(2) + "\n");
}

}  // namespace fieldslam::apps::sweep
