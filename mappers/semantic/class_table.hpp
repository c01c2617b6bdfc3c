#pragma once
/// The class table of the semantic map: ids, names and display colours. The default is the
/// simulator's (ground_truth/classes.csv: 0 none ... 11 dry canal bed); a CSV `id,name[,r,g,b]`
/// replaces it (semantic.classes_file).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fieldslam::mappers::semantic {

/// One class.
struct SemanticClass {
  int id = 0;                                  ///< Id as written in label images.
  std::string name;                            ///< Name ("fuel").
  std::array<std::uint8_t, 3> color{0, 0, 0};  ///< Display colour (R, G, B).
};

/// Ids 0..n-1 (a table with gaps keeps unnamed ids as "class_<id>").
class ClassTable {
 public:
  /// The simulator's twelve classes with their display colours.
  static ClassTable Default();
  /// Reads `id,name[,r,g,b]` rows (header required). Throws core::Error kInput naming
  /// file:line for a bad row, a repeated id or an id outside 0..255.
  static ClassTable FromCsv(const std::string& path);

  int size() const { return static_cast<int>(classes_.size()); }
  const SemanticClass& at(int id) const { return classes_.at(static_cast<std::size_t>(id)); }
  /// Id of a class name, or nullopt.
  std::optional<int> Find(const std::string& name) const;
  /// Id of "none" (unlabeled pixels: sky, nothing), or nullopt when the table has none.
  std::optional<int> none() const { return Find("none"); }

 private:
  std::vector<SemanticClass> classes_;
};

}  // namespace fieldslam::mappers::semantic
