// Shared by the file-reading fuzz targets: the readers under test take a path, so each input
// is written to a file in a private directory (made once per process, removed at exit).
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

namespace surf4_fuzz {

// A bug, not a rejection: abort, so that libFuzzer reports it and saves the input.
[[noreturn]] inline void fail(const char* target, const char* what) {
  std::fprintf(stderr, "%s: %s\n", target, what);
  std::abort();
}

class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/surf4-fuzz-XXXXXX";
    if (!::mkdtemp(pattern.data())) fail("fuzz", "cannot create a temporary directory");
    dir_ = pattern;
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  // Only files this process named are removed, then the (now empty) directory.
  ~TempDir() {
    for (const std::string& f : files_) ::unlink(f.c_str());
    ::rmdir(dir_.c_str());
  }

  // Replaces the file `name` in the directory with `bytes`; returns its path.
  std::string write(const std::string& name, std::string_view bytes) {
    std::string path = dir_ + "/" + name;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) fail("fuzz", "cannot write a temporary file");
    if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size())
      fail("fuzz", "cannot write a temporary file");
    if (std::fclose(f) != 0) fail("fuzz", "cannot write a temporary file");
    remember(path);
    return path;
  }
  // A path in the directory for the code under test to create.
  std::string path(const std::string& name) {
    std::string p = dir_ + "/" + name;
    remember(p);
    return p;
  }

 private:
  void remember(const std::string& p) {
    for (const std::string& f : files_)
      if (f == p) return;
    files_.push_back(p);
  }
  std::string dir_;
  std::vector<std::string> files_;
};

}  // namespace surf4_fuzz
