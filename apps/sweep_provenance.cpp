#include "apps/sweep_provenance.hpp"

#include <openssl/evp.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <thread>

#include "apps/build_info.hpp"
#include "apps/sweep_runs.hpp"
#include "core/error.hpp"

namespace fieldslam::apps::sweep {

namespace fs = std::filesystem;

nlohmann::json BuildJson() {
  return {{"version", kFieldslamVersion}, {"git_commit", kFieldslamGitCommit}};
}

nlohmann::json MachineJson() {
  std::string model = "unknown";
  std::ifstream cpu("/proc/cpuinfo");
  for (std::string line; std::getline(cpu, line);) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    const auto start =
        colon == std::string::npos ? colon : line.find_first_not_of(" \t", colon + 1);
    if (start != std::string::npos) model = line.substr(start);
    break;
  }
  return {{"cores", std::thread::hardware_concurrency()}, {"model", model}};
}

std::string Sha256OfFile(const std::string& path) {
  core::ErrorLocation at;
  at.file = path;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::Error(core::ErrorKind::kNotFound, at, "cannot open the file to checksum");
  const std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(),
                                                                    EVP_MD_CTX_free);
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1)
    throw core::Error(core::ErrorKind::kIo, at, "SHA-256 unavailable");
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    if (in.gcount() > 0)
      EVP_DigestUpdate(ctx.get(), buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw core::Error(core::ErrorKind::kIo, at, "reading failed while checksumming");
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int size = 0;
  EVP_DigestFinal_ex(ctx.get(), digest, &size);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < size; ++i) {
    out += hex[digest[i] >> 4];
    out += hex[digest[i] & 15];
  }
  return out;
}

nlohmann::json InputProvenance(const SweepSetup& s) {
  std::set<std::string> files = {s.plan.file, s.plan.base_config};
  for (const PlanDataset& d : s.plan.datasets) {
    if (!d.simulate.empty()) files.insert(d.simulate);
    if (!d.ground_truth.empty()) files.insert(d.ground_truth);
    if (d.path.empty()) continue;
    for (const auto& e : fs::recursive_directory_iterator(
             d.path, fs::directory_options::follow_directory_symlink |
                         fs::directory_options::skip_permission_denied))
      if (e.is_regular_file()) files.insert(fs::absolute(e.path()).lexically_normal().string());
  }
  nlohmann::json out = nlohmann::json::object();
  for (const std::string& f : files)
    out[fs::absolute(f).lexically_normal().string()] = {{"bytes", fs::file_size(f)},
                                                        {"sha256", Sha256OfFile(f)}};
  return out;
}

}  // namespace fieldslam::apps::sweep
