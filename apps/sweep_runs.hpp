#pragma once
/// The runs of a sweep: the plan expanded (variant x dataset x repeat), the sweep folder's
/// manifest (sweep.json), running them on the local cores, and the same runs as command lines
/// for GNU parallel or a Slurm array (docs/EXPERIMENTS.md).
///
/// The sweep folder:
///   sweep.json               the plan expanded: per run its id, variant, dataset, repeat and
///                            command line; the inputs' sizes and checksums; the machine
///   datasets/NAME[-seedK]/   the simulated datasets (with .sweep_complete once written)
///   runs/ID/                 `fieldslam run --out` of one run, plus stdout.txt (its console)
///                            and exit_status (written last, atomically: a run without it is
///                            not complete and is run again by --resume)
///   results.csv/.md/.html    the table (sweep_results.hpp)

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/sweep_plan.hpp"

namespace fieldslam::apps::sweep {

/// One run of the sweep.
struct SweepRun {
  std::string id;  ///< "NAME-v01" or "NAME-v01-seed2": its folder under runs/.
  std::size_t variant = 0;
  std::string dataset;                 ///< The plan dataset's name.
  int seed = 0;                        ///< sim.seed of a repeated simulated dataset, 0 otherwise.
  std::string dataset_dir;             ///< Absolute.
  std::vector<std::string> overrides;  ///< Every --set of the run, in order.
};

/// A simulated dataset to generate before the runs that read it.
struct SweepSimulation {
  std::string dir;                     ///< Absolute: datasets/NAME[-seedK].
  std::string config;                  ///< The sim config.
  std::vector<std::string> overrides;  ///< simulate_set, then sim.seed.
};

/// The expanded plan, rooted at the sweep folder `out` (absolute).
struct SweepSetup {
  Plan plan;
  std::string out;
  std::vector<SweepSimulation> simulations;
  std::vector<SweepRun> runs;
};

SweepSetup Expand(const Plan& plan, const std::string& out);

/// `fieldslam run` arguments of `run` (after the program name), with paths relative to
/// `root` (empty: absolute).
std::vector<std::string> RunArguments(const SweepSetup& s, const SweepRun& run,
                                      const std::string& root);
/// The run as one shell command line: `program` and RunArguments, quoted where needed.
std::string RunCommand(const SweepSetup& s, const SweepRun& run, const std::string& program,
                       const std::string& root);
/// `fieldslam simulate` arguments of `sim`.
std::vector<std::string> SimulateArguments(const SweepSimulation& sim, const std::string& root);

/// This fieldslam's path (/proc/self/exe resolved): what a local sweep runs.
std::string SelfProgram();

/// Writes sweep.json (atomically): the runs, their command lines, the inputs' provenance.
/// `inputs`: InputProvenance(s).
void WriteManifest(const SweepSetup& s, const std::string& program, const nlohmann::json& inputs);

/// True when runs/ID holds a complete result (its exit_status).
bool IsComplete(const SweepSetup& s, const SweepRun& run);

/// What running the sweep did.
struct ExecutionSummary {
  int simulated = 0;  ///< Datasets generated.
  int ran = 0;        ///< Runs executed.
  int skipped = 0;    ///< Complete runs left as they were (--resume).
  int failed = 0;     ///< Runs with a nonzero exit status.
};

/// Progress lines for the console (the library-free app layer prints them).
using ProgressFn = std::function<void(const std::string&)>;

/// Generates the missing simulated datasets, then runs every run (all, or with `resume` those
/// without a complete result, whose folders are cleared first) with `jobs` processes at once,
/// each `program run ...` with its console into stdout.txt. A failed run is recorded and the
/// others go on; a failed simulation fails the runs that read it.
ExecutionSummary Execute(const SweepSetup& s, const std::string& program, int jobs, bool resume,
                         const ProgressFn& progress);

/// Writes the runs as shell command lines relative to `root`: prepare.txt (the simulations)
/// and jobs.txt (one run per line) for `parallel`, and jobs.slurm (an array job over jobs.txt).
/// Returns the files written.
std::vector<std::string> EmitJobs(const SweepSetup& s, const std::string& kind,
                                  const std::string& root, const std::string& program);

}  // namespace fieldslam::apps::sweep
