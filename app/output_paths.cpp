// check_paths: one key per file (its identity, or its canonical name when it does not exist
// yet), compared across every input and output.
#include "app/output_paths.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <filesystem>
#include <map>

#include "app/command.h"
#include "core/os/atomic_file.h"

namespace surf4::app {
namespace {

namespace fs = std::filesystem;

std::string key_of(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0)
    return "file " + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  std::error_code ec;
  // An output that does not exist yet is created where its symlink (if any) points.
  const fs::path p = fs::weakly_canonical(fs::absolute(resolve_output_target(path)), ec);
  return "name " + (ec ? path : p.string());
}

std::string quoted(const NamedPath& p) { return p.option + " '" + p.path + "'"; }

void check_writable_place(const NamedPath& out) {
  const std::string target = resolve_output_target(out.path);
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) throw UsageError(quoted(out) + ": is a folder; name a file");
    if (!S_ISREG(st.st_mode)) throw UsageError(quoted(out) + ": exists and is not a regular file");
  }
  const fs::path parent = fs::path(target).parent_path();
  const std::string folder = parent.empty() ? "." : parent.string();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    if (out.may_create_folders) return;
    throw UsageError(quoted(out) + ": folder '" + folder + "' does not exist");
  }
  // The temporary is created in the folder and renamed there (the file's own mode does not
  // matter): a folder we cannot write is refused now, not after the work.
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    throw UsageError(quoted(out) + ": cannot write in folder '" + folder + "': " + std::strerror(errno));
}

}  // namespace

void check_paths(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  std::map<std::string, const NamedPath*> seen;  // a sequence brings thousands of names
  for (const NamedPath& in : inputs)
    if (!in.path.empty()) seen.emplace(key_of(in.path), &in);
  for (const NamedPath& out : outputs) {
    if (out.path.empty()) continue;
    check_writable_place(out);
    const auto [it, fresh] = seen.emplace(key_of(out.path), &out);
    if (!fresh)
      throw UsageError(quoted(out) + " and " + quoted(*it->second) + " name the same file; give " + out.option +
                       " another name");
  }
}

}  // namespace surf4::app
