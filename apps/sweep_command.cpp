// `fieldslam sweep`: a plan's runs over its datasets on the local cores, or as job lists for
// GNU parallel and Slurm; `fieldslam sweep collect DIR`: the table of runs made anywhere.
#include <filesystem>
#include <memory>
#include <thread>

#include "apps/commands.hpp"
#include "apps/sweep_plan.hpp"
#include "apps/sweep_provenance.hpp"
#include "apps/sweep_results.hpp"
#include "apps/sweep_runs.hpp"
#include "core/error.hpp"
#include "io/file_bytes.hpp"

namespace fieldslam::apps {

namespace {

namespace fs = std::filesystem;

struct SweepArgs {
  std::string plan, out, emit, root, program = "fieldslam", collect;
  int jobs = 0;
  bool resume = false;
};

// --resume continues the same sweep only: the folder's manifest must list the same runs (their
// arguments: the program's path may differ, a job list's or a moved build's).
void CheckSameSweep(const sweep::SweepSetup& s, const nlohmann::json& inputs) {
  const fs::path manifest = fs::path(s.out) / "sweep.json";
  core::ErrorLocation at;
  at.file = manifest.string();
  if (!fs::is_regular_file(manifest))
    throw core::Error(core::ErrorKind::kNotFound, at,
                      "--resume: no sweep was started in this folder (no sweep.json)");
  const auto old = nlohmann::json::parse(io::ReadFileBytes(manifest.string()), nullptr, false);
  nlohmann::json before = nlohmann::json::array(), now = nlohmann::json::array();
  if (old.is_object() && old.contains("runs") && old["runs"].is_array())
    for (const auto& r : old["runs"])
      before.push_back(r.is_object() && r.contains("arguments") ? r["arguments"] : nullptr);
  for (const sweep::SweepRun& r : s.runs) now.push_back(sweep::RunArguments(s, r, ""));
  if (before != now)
    throw core::Error(core::ErrorKind::kConfig, at,
                      "--resume: the sweep in this folder was started with other runs (" +
                          std::to_string(before.size()) + " then, " + std::to_string(now.size()) +
                          " now, or other arguments); resume it with the plan it was started "
                          "with, or use a new --out");
  // The kept runs read the inputs as they were: a changed file would mix two experiments.
  if (old.contains("inputs") && old["inputs"].is_object() && old["inputs"] != inputs) {
    std::string changed;
    for (const auto& [file, info] : inputs.items())
      if (!old["inputs"].contains(file) || old["inputs"][file] != info) changed = file;
    for (const auto& [file, info] : old["inputs"].items())
      if (!inputs.contains(file)) changed = file;
    throw core::Error(core::ErrorKind::kConfig, at,
                      "--resume: an input changed since the sweep started (" + changed +
                          "); start it again in a new --out");
  }
}

void Tables(const std::string& dir, Console& console) {
  nlohmann::json manifest;
  const std::vector<sweep::RunRow> rows = sweep::Collect(dir, &manifest);
  int ok = 0, failed = 0, missing = 0;
  for (const sweep::RunRow& r : rows) {
    ok += r.status == "ok";
    failed += r.status == "failed";
    missing += r.status == "missing";
  }
  const auto files = sweep::WriteTables(dir, rows, manifest);
  console.Out(std::to_string(rows.size()) + " runs: " + std::to_string(ok) + " ok, " +
              std::to_string(failed) + " failed, " + std::to_string(missing) +
              " without a result; wrote " + files[0] + ", " + files[1] + ", " + files[2]);
  if (failed > 0)
    console.logger()->Warn(std::to_string(failed) +
                           " runs failed: their error is in the table's error column and "
                           "their runs/ID/stdout.txt");
  if (missing > 0)
    console.logger()->Warn(
        std::to_string(missing) +
        " runs have no complete result yet (fieldslam sweep --resume runs them)");
}

void RunSweep(const SweepArgs& a, Console& console) {
  const sweep::Plan plan = sweep::ReadPlan(a.plan);  // every check before any run
  const sweep::SweepSetup setup = sweep::Expand(plan, a.out);
  const std::string self = sweep::SelfProgram();
  const nlohmann::json inputs = sweep::InputProvenance(setup);
  if (a.resume) {
    CheckSameSweep(setup, inputs);
  } else if (fs::exists(fs::path(setup.out) / "sweep.json")) {
    // Its runs would stand beside the new ones' until replaced: never mix two sweeps.
    core::ErrorLocation at;
    at.file = (fs::path(setup.out) / "sweep.json").string();
    throw core::Error(core::ErrorKind::kConfig, at,
                      "the folder already holds a sweep: continue it with --resume, or give "
                      "another --out");
  }
  fs::create_directories(setup.out);
  sweep::WriteManifest(setup, a.emit.empty() ? self : a.program, inputs);
  console.Out(
      "sweep " + a.plan + ": " + std::to_string(setup.runs.size()) + " runs (" +
      std::to_string(plan.variants.size()) + " variants over " +
      std::to_string(plan.datasets.size()) + " datasets" +
      (plan.repeats > 1 ? ", the simulated ones " + std::to_string(plan.repeats) + " times" : "") +
      ")" +
      (setup.simulations.empty()
           ? ""
           : ", " + std::to_string(setup.simulations.size()) + " simulated datasets"));
  if (!a.emit.empty()) {
    const std::string root =
        fs::absolute(a.root.empty() ? "." : a.root).lexically_normal().string();
    const auto files = sweep::EmitJobs(setup, a.emit, root, a.program);
    std::string list;
    for (const auto& f : files) list += " " + f;
    console.Out("wrote" + list + " (paths relative to " + root + ")");
    if (a.emit == "parallel")
      console.Out("from " + root + ": parallel < " + files[0] + " && parallel < " + files[1] +
                  ", then fieldslam sweep collect " + setup.out);
    else
      console.Out("from " + root + ": bash " + files[0] + " && sbatch " + files[2] +
                  ", then fieldslam sweep collect " + setup.out);
    return;
  }
  // By default as many runs as their threads fill the cores.
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1, cores / std::max(1, plan.threads));
  const sweep::ExecutionSummary e = sweep::Execute(
      setup, self, jobs, a.resume, [&console](const std::string& line) { console.Out(line); });
  console.Out(std::to_string(e.ran) + " runs made, " + std::to_string(e.skipped) +
              " complete ones kept, " + std::to_string(e.simulated) + " datasets simulated (" +
              std::to_string(jobs) + " at once)");
  Tables(setup.out, console);
}

}  // namespace

void AddSweepCommand(CLI::App& app, Console& console) {
  auto* cmd = app.add_subcommand(
      "sweep",
      "Run a plan's config variants over its datasets (in parallel on the local cores, or as "
      "GNU parallel / Slurm job lists) and write one results table (CSV, Markdown, HTML). "
      "Example: fieldslam sweep --plan configs/sweeps/lidar_voxel_window.yaml --out /tmp/sweep");
  auto a = std::make_shared<SweepArgs>();
  cmd->add_option(
      "--plan", a->plan,
      "The sweep plan (YAML: base_config, datasets, grid or variants, repeats, threads)");
  cmd->add_option("--out", a->out,
                  "The sweep folder (created): sweep.json, datasets/, runs/ID/, results.*");
  cmd->add_option("--jobs", a->jobs, "Runs at once (default: the core count)")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("--resume", a->resume,
                "Continue an interrupted sweep: run only the runs without a complete result");
  cmd->add_option("--emit-jobs", a->emit,
                  "Write the runs as job lists instead of running them: parallel (prepare.txt, "
                  "jobs.txt) or slurm (also jobs.slurm, an array job)")
      ->check(CLI::IsMember({"parallel", "slurm"}));
  cmd->add_option("--root", a->root,
                  "With --emit-jobs: the folder the job lines' paths are relative to (default: "
                  "the current one)");
  cmd->add_option(
      "--program", a->program,
      "With --emit-jobs: the fieldslam command the job lines call (default: fieldslam)");
  auto* collect = cmd->add_subcommand(
      "collect",
      "Build the results table of a sweep folder from the runs found in it (runs made "
      "by the job lists on any machine)");
  collect->add_option("dir", a->collect, "The sweep folder (with its sweep.json)")->required();
  collect->callback([a, &console] { Tables(a->collect, console); });
  cmd->callback([a, cmd, collect, &console] {
    if (collect->parsed()) return;
    if (a->plan.empty() || a->out.empty())
      throw CLI::ValidationError("fieldslam sweep needs --plan and --out (or: sweep collect DIR)");
    if (!a->emit.empty() && a->resume)
      throw CLI::ValidationError("--emit-jobs and --resume exclude each other");
    (void)cmd;
    RunSweep(*a, console);
  });
}

}  // namespace fieldslam::apps
