// The check every command makes of its file names before any work: no output may name the
// same file as an input or as another output (one of them would be lost or read half-written),
// and each output must be writable as a file where it is named.
#pragma once

#include <string>
#include <vector>

namespace surf4::app {

struct NamedPath {
  std::string option;  // as the user wrote it: "-o", "--points", ...
  std::string path;    // empty: not given, skipped
  bool may_create_folders = false;  // an output whose missing folders the command creates
};

// Files are compared by identity (st_dev, st_ino) where they exist, so that hard links,
// symlinks and different spellings of one file all collide, and by weakly-canonical path
// otherwise. Throws UsageError naming both options for a collision, and for an output whose
// folder does not exist or cannot be written, or that exists and is not a regular file.
void check_paths(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs);

}  // namespace surf4::app
