#pragma once
/// The labels of `fieldslam eval report`'s estimates: `--label NAME` per estimate, in their
/// order, else a default that tells them apart.

#include <string>
#include <vector>

namespace fieldslam::eval {

/// One label per path: `given[k]` for the first given.size() paths, else the file's stem
/// ("est" for runs/a/est.tum); a default equal to another label takes parent folders until it
/// differs ("a/est" and "b/est"), and paths that never differ are numbered ("est (2)").
/// Throws core::Error kInvalidArgument for more labels than paths, an empty label or one given
/// twice.
std::vector<std::string> EstimateLabels(const std::vector<std::string>& paths,
                                        const std::vector<std::string>& given);

}  // namespace fieldslam::eval
