// The house's dependency rule, enforced: every `#include` of a library folder and every
// `fieldslam::` link of a folder's CMakeLists.txt must be an edge the layering table of
// docs/ARCHITECTURE.md allows. Every target exports the project root, so the compiler alone
// would accept a forbidden include.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fieldslam {
namespace {

namespace fs = std::filesystem;

fs::path Root() { return fs::path(FIELDSLAM_TEST_SOURCE_DIR).parent_path(); }

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Trim(std::string s) {
  const auto b = s.find_first_not_of(" `\t");
  const auto e = s.find_last_not_of(" `\t");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

struct Layering {
  std::vector<std::pair<std::string, std::string>> folders;  ///< folder (with '/'), target.
  std::map<std::string, std::set<std::string>> allowed;      ///< target -> targets it may use.

  /// The target of a path relative to the root (the longest folder prefix), or "".
  std::string TargetOf(const std::string& path) const {
    std::string best, target;
    for (const auto& [folder, t] : folders) {
      if (path.rfind(folder, 0) == 0 && folder.size() > best.size()) {
        best = folder;
        target = t;
      }
    }
    return target;
  }
  bool Allows(const std::string& from, const std::string& to) const {
    return from == to || (allowed.count(from) && allowed.at(from).count(to));
  }
};

/// The table between the layering markers of docs/ARCHITECTURE.md.
Layering ReadLayering() {
  std::istringstream in(Read(Root() / "docs" / "ARCHITECTURE.md"));
  Layering l;
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    if (line.find("<!-- layering:begin -->") != std::string::npos) inside = true;
    if (line.find("<!-- layering:end -->") != std::string::npos) break;
    if (!inside || line.rfind("| ", 0) != 0 || line.find("---") != std::string::npos) continue;
    std::vector<std::string> cells;
    std::stringstream row(line.substr(1));
    for (std::string cell; std::getline(row, cell, '|');) cells.push_back(Trim(cell));
    if (cells.size() < 3 || cells[0] == "target") continue;
    l.folders.emplace_back(cells[1], cells[0]);
    std::stringstream deps(cells[2]);
    auto& mine = l.allowed[cells[0]];
    for (std::string d; std::getline(deps, d, ',');)
      if (!Trim(d).empty()) mine.insert(Trim(d));
  }
  return l;
}

/// Source and header files of the library folders, relative to the root.
std::vector<std::string> LibraryFiles(const Layering& l) {
  std::vector<std::string> out;
  for (const char* top :
       {"core", "io", "factors", "frontends", "backends", "mappers", "sim", "eval", "apps"}) {
    for (const auto& e : fs::recursive_directory_iterator(Root() / top)) {
      const std::string ext = e.path().extension().string();
      if (ext == ".cpp" || ext == ".hpp" || e.path().filename() == "CMakeLists.txt")
        out.push_back(fs::relative(e.path(), Root()).generic_string());
    }
  }
  (void)l;
  return out;
}

/// Targets named by a file: project headers it includes, or fieldslam:: targets it links.
std::vector<std::pair<std::string, std::string>> Uses(const Layering& l, const std::string& rel) {
  const std::string text = Read(Root() / rel);
  std::vector<std::pair<std::string, std::string>> out;  // (what, target)
  if (fs::path(rel).filename() == "CMakeLists.txt") {
    // Comments stripped; a name built from a variable (fieldslam::frontends_${child}) is not
    // a link this check can resolve.
    static const std::regex comment(R"(#[^\n]*)");
    static const std::regex link(R"(fieldslam::(\w+)(?![\w$<{]))");
    const std::string code = std::regex_replace(text, comment, "");
    for (std::sregex_iterator it(code.begin(), code.end(), link), end; it != end; ++it)
      out.emplace_back("fieldslam::" + (*it)[1].str(), (*it)[1].str());
    return out;
  }
  static const std::regex include(R"re(#include\s+"([^"]+)")re");
  for (std::sregex_iterator it(text.begin(), text.end(), include), end; it != end; ++it) {
    const std::string header = (*it)[1].str();
    if (!fs::exists(Root() / header)) continue;  // a header beside the file or a system one
    out.emplace_back(header, l.TargetOf(header));
  }
  return out;
}

TEST(Layering, TheTableNamesEveryTargetItAllows) {
  const Layering l = ReadLayering();
  ASSERT_GE(l.folders.size(), 10u) << "no layering table in docs/ARCHITECTURE.md";
  for (const auto& [target, deps] : l.allowed)
    for (const auto& d : deps) EXPECT_TRUE(l.allowed.count(d)) << target << " allows unknown " << d;
}

TEST(Layering, EveryIncludeAndLinkOfALibraryFolderIsAnAllowedEdge) {
  const Layering l = ReadLayering();
  std::vector<std::string> violations;
  std::size_t checked = 0;
  for (const auto& rel : LibraryFiles(l)) {
    const std::string from = l.TargetOf(rel);
    if (from.empty()) {
      violations.push_back(rel + ": its folder is in no row of the layering table");
      continue;
    }
    for (const auto& [what, to] : Uses(l, rel)) {
      ++checked;
      if (to.empty()) {
        violations.push_back(rel + " uses " + what + ", which belongs to no target");
      } else if (!l.Allows(from, to)) {
        violations.push_back(rel + " (" + from + ") uses " + what + " (" + to +
                             "): docs/ARCHITECTURE.md does not allow " + from + " -> " + to);
      }
    }
  }
  EXPECT_GT(checked, 500u) << "too few includes seen: is the tree where the test looks?";
  std::string all;
  for (const auto& v : violations) all += "\n  " + v;
  EXPECT_TRUE(violations.empty()) << violations.size() << " forbidden edges:" << all;
}

}  // namespace
}  // namespace fieldslam
