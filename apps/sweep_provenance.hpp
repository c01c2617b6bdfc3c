#pragma once
/// Where a sweep's figures come from: the build (fieldslam's version and git commit), the
/// machine (cores, CPU model), and each input file's size and SHA-256 (the base config, the sim
/// configs, the ground truths, every file of the recorded datasets).

#include <nlohmann/json.hpp>
#include <string>

namespace fieldslam::apps::sweep {

struct SweepSetup;

/// {"version", "git_commit"} of this build ("unknown" outside a git checkout; "+dirty" when
/// built from uncommitted changes).
nlohmann::json BuildJson();
/// {"cores", "model"} of this machine.
nlohmann::json MachineJson();
/// Hex SHA-256 of a file's bytes; throws kNotFound / kIo.
std::string Sha256OfFile(const std::string& path);
/// Per input file (absolute path): {"bytes", "sha256"}.
nlohmann::json InputProvenance(const SweepSetup& s);

}  // namespace fieldslam::apps::sweep
