// What the program loads, and when: `surf4 --version` loads neither GLFW (nor X11), FreeType nor
// Embree; a render without overlays loads Embree for its boundary distance (core/boundary/
// detail/embree_api.h) but not FreeType, which a render with --colorbar loads (pipeline/detail/
// freetype_api.h); `surf4 view` loads the window module and GLFW (app/view/detail/
// window_module.h). The program's ELF needs none of them, and the window module holds no
// copy of surf4's libraries. Any of them missing is a usage error that names the file.
// The dynamic loader's own account (LD_DEBUG=files) says what a run opened.
#include <elf.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/cli_run.h"

#ifndef SURF4_VIEWER_WINDOW
#define SURF4_VIEWER_WINDOW 0
#endif

namespace {

namespace fs = std::filesystem;
using surf4::test::CliResult;
using surf4::test::run_cli;

// The libraries the loader opened during a run (LD_DEBUG=files on stderr: "file=NAME [0];  ...").
std::set<std::string> opened(const CliResult& r) {
  std::set<std::string> files;
  std::istringstream in(r.err);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t at = line.find("file=");
    if (at == std::string::npos) continue;
    const std::size_t end = line.find_first_of(" \t", at);
    files.insert(fs::path(line.substr(at + 5, end == std::string::npos ? std::string::npos : end - at - 5)).filename());
  }
  return files;
}

bool any_starts_with(const std::set<std::string>& files, const std::string& prefix) {
  for (const std::string& f : files)
    if (f.rfind(prefix, 0) == 0) return true;
  return false;
}

std::string listed(const std::set<std::string>& files) {
  std::string s;
  for (const std::string& f : files) s += f + " ";
  return s;
}

CliResult run_traced(const std::string& args, const std::string& env = "") {
  return run_cli(args, "env " + env + " LD_DEBUG=files");
}

// Checks that the trace is a trace at all (the loader honoured LD_DEBUG): oneTBB, which the
// program links, is in it.
void expect_traced(const std::set<std::string>& files) {
  ASSERT_TRUE(any_starts_with(files, "libtbb.so")) << "no LD_DEBUG trace of the loader: " << listed(files);
}

// An ELF file's DT_NEEDED entries and its defined dynamic symbols (name -> binding).
struct ElfDynamic {
  std::vector<std::string> needed;
  std::vector<std::pair<std::string, unsigned>> defined;
};

ElfDynamic read_elf(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ElfDynamic out;
  if (bytes.size() < sizeof(Elf64_Ehdr) || std::memcmp(bytes.data(), ELFMAG, SELFMAG) != 0 || bytes[EI_CLASS] != ELFCLASS64)
    return out;
  Elf64_Ehdr eh;
  std::memcpy(&eh, bytes.data(), sizeof eh);
  auto section = [&](std::size_t i) {
    Elf64_Shdr sh;
    std::memcpy(&sh, bytes.data() + eh.e_shoff + i * eh.e_shentsize, sizeof sh);
    return sh;
  };
  auto text = [&](const Elf64_Shdr& strtab, std::size_t off) { return std::string(bytes.data() + strtab.sh_offset + off); };
  for (std::size_t i = 0; i < eh.e_shnum; ++i) {
    const Elf64_Shdr sh = section(i);
    if (sh.sh_type == SHT_DYNAMIC) {
      const Elf64_Shdr strtab = section(sh.sh_link);
      for (std::size_t k = 0; k < sh.sh_size / sizeof(Elf64_Dyn); ++k) {
        Elf64_Dyn d;
        std::memcpy(&d, bytes.data() + sh.sh_offset + k * sizeof d, sizeof d);
        if (d.d_tag == DT_NEEDED) out.needed.push_back(text(strtab, d.d_un.d_val));
      }
    } else if (sh.sh_type == SHT_DYNSYM) {
      const Elf64_Shdr strtab = section(sh.sh_link);
      for (std::size_t k = 1; k < sh.sh_size / sizeof(Elf64_Sym); ++k) {
        Elf64_Sym s;
        std::memcpy(&s, bytes.data() + sh.sh_offset + k * sizeof s, sizeof s);
        if (s.st_shndx != SHN_UNDEF) out.defined.emplace_back(text(strtab, s.st_name), ELF64_ST_BIND(s.st_info));
      }
    }
  }
  return out;
}

TEST(LibraryLoading, TheProgramNeedsNeitherGlfwNorFreetype) {
  const ElfDynamic elf = read_elf(SURF4_BINARY);
  ASSERT_FALSE(elf.needed.empty()) << SURF4_BINARY << ": no DT_NEEDED entries read";
  std::string all;
  for (const std::string& n : elf.needed) {
    all += n + " ";
    EXPECT_EQ(n.find("libglfw"), std::string::npos) << n;
    EXPECT_EQ(n.find("libX11"), std::string::npos) << n;
    EXPECT_EQ(n.find("libfreetype"), std::string::npos) << n;
    EXPECT_EQ(n.find("libimgui"), std::string::npos) << n;
    EXPECT_EQ(n.find("libembree"), std::string::npos) << n;
  }
  EXPECT_NE(all.find("libtbb"), std::string::npos) << all;
}

TEST(LibraryLoading, VersionLoadsNeitherGlfwNorFreetype) {
  const CliResult r = run_traced("--version");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto files = opened(r);
  expect_traced(files);
  EXPECT_FALSE(any_starts_with(files, "libglfw")) << listed(files);
  EXPECT_FALSE(any_starts_with(files, "libX11")) << listed(files);
  EXPECT_FALSE(any_starts_with(files, "libfreetype")) << listed(files);
  EXPECT_FALSE(any_starts_with(files, "surf4_window")) << listed(files);
  EXPECT_FALSE(any_starts_with(files, "libembree")) << listed(files);
}

TEST(LibraryLoading, SamplingLoadsNoEmbree) {
  const std::string dir = surf4::test::fresh_folder("loading", "sample");
  const CliResult r = run_traced("sample --preset a --depth 12 --refine 0 -o " + dir + "/a.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto files = opened(r);
  expect_traced(files);
  EXPECT_FALSE(any_starts_with(files, "libembree")) << listed(files);
}

TEST(LibraryLoading, ARenderWithoutOverlaysLoadsEmbreeButNeitherFreetypeNorGlfw) {
  const std::string dir = surf4::test::fresh_folder("loading", "plain");
  const CliResult r = run_traced("render --preset a --depth 16 --size 64x64 -o " + dir + "/a.png");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(fs::exists(dir + "/a.png"));
  const auto files = opened(r);
  expect_traced(files);
  EXPECT_FALSE(any_starts_with(files, "libglfw")) << listed(files);
  EXPECT_FALSE(any_starts_with(files, "libfreetype")) << listed(files);
  EXPECT_TRUE(any_starts_with(files, "libembree3.so.3")) << listed(files);
}

TEST(LibraryLoading, AnEmbreeThatCannotBeLoadedIsAUsageErrorNamingItAndWritesNothing) {
  const std::string dir = surf4::test::fresh_folder("loading", "noembree");
  const std::string missing = dir + "/nowhere/libembree3.so.3";
  const CliResult r = run_cli("render --preset a --depth 16 --size 64x64 -o " + dir + "/a.png", "env SURF4_EMBREE=" + missing);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("needs Embree, which cannot be loaded from '" + missing + "'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot open shared object file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/a.png"));
  // The box distance, or none, needs no Embree.
  const CliResult box =
      run_cli("render --preset a --depth 16 --size 64x64 --boundary-distance box -o " + dir + "/b.png", "env SURF4_EMBREE=" + missing);
  EXPECT_EQ(box.status, 0) << box.err;
}

TEST(LibraryLoading, ARenderWithAColorbarLoadsFreetypeButNotGlfw) {
  const std::string dir = surf4::test::fresh_folder("loading", "colorbar");
  const CliResult r = run_traced("render --preset a --depth 16 --size 64x64 --colorbar -o " + dir + "/a.png");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto files = opened(r);
  expect_traced(files);
  EXPECT_TRUE(any_starts_with(files, "libfreetype.so.6")) << listed(files);
  EXPECT_FALSE(any_starts_with(files, "libglfw")) << listed(files);
}

TEST(LibraryLoading, AFreetypeThatCannotBeLoadedIsAUsageErrorNamingItAndWritesNothing) {
  const std::string dir = surf4::test::fresh_folder("loading", "nofreetype");
  const std::string missing = dir + "/nowhere/libfreetype.so.6";
  const CliResult r =
      run_cli("render --preset a --depth 16 --size 64x64 --colorbar -o " + dir + "/a.png", "env SURF4_FREETYPE=" + missing);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("FreeType, which cannot be loaded from '" + missing + "'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot open shared object file"), std::string::npos) << r.err;  // dlerror's text
  EXPECT_FALSE(fs::exists(dir + "/a.png"));
  // Without overlays nothing asks for FreeType, so the same setting is harmless.
  const CliResult plain = run_cli("render --preset a --depth 16 --size 64x64 -o " + dir + "/b.png", "env SURF4_FREETYPE=" + missing);
  EXPECT_EQ(plain.status, 0) << plain.err;
}

TEST(LibraryLoading, ViewLoadsTheWindowModuleAndGlfw) {
  if (!SURF4_VIEWER_WINDOW) GTEST_SKIP() << "surf4 was built without the viewer's window (GLFW, Dear ImGui)";
  // Without a display the module is loaded (every symbol resolved: RTLD_NOW) and says so.
  const CliResult r = run_traced("view --preset a --depth 16", "-u DISPLAY -u WAYLAND_DISPLAY");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("no display (set DISPLAY or use surf4 render)"), std::string::npos) << r.err;
  const auto files = opened(r);
  expect_traced(files);
  EXPECT_TRUE(any_starts_with(files, "surf4_window.so")) << listed(files);
  EXPECT_TRUE(any_starts_with(files, "libglfw.so")) << listed(files);
}

TEST(LibraryLoading, AWindowModuleThatCannotBeLoadedIsAUsageErrorNamingIt) {
  if (!SURF4_VIEWER_WINDOW) GTEST_SKIP() << "surf4 was built without the viewer's window (GLFW, Dear ImGui)";
  const std::string dir = surf4::test::fresh_folder("loading", "nomodule");
  const std::string missing = dir + "/nowhere/surf4_window.so";
  CliResult r = run_cli("view --preset a --depth 16", "env SURF4_WINDOW_MODULE=" + missing);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("cannot load the window module '" + missing + "'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot open shared object file"), std::string::npos) << r.err;
  // A file that is not a module of this build (the program itself is an ELF file without the
  // entry point; a text file is not an ELF file at all).
  {
    std::ofstream(dir + "/text.so") << "not a shared object\n";
  }
  r = run_cli("view --preset a --depth 16", "env SURF4_WINDOW_MODULE=" + dir + "/text.so");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("cannot load the window module '" + dir + "/text.so'"), std::string::npos) << r.err;
}

TEST(LibraryLoading, TheWindowModuleHoldsNoCopyOfSurf4sLibraries) {
  if (!SURF4_VIEWER_WINDOW) GTEST_SKIP() << "surf4 was built without the viewer's window (GLFW, Dear ImGui)";
  const fs::path module = fs::path(SURF4_BINARY).parent_path() / "surf4_window.so";
  ASSERT_TRUE(fs::exists(module)) << module;
  const ElfDynamic elf = read_elf(module);
  ASSERT_FALSE(elf.defined.empty()) << module;
  // Its only strong definition is the entry point; the rest are the weak copies of inline
  // functions and templates that every object file carries, which bind to the program's
  // definitions at load time. A linked-in static library of surf4's (the block store, the
  // evaluators, ...) would show up here as strong definitions.
  std::vector<std::string> strong;
  bool entry = false;
  for (const auto& [name, binding] : elf.defined) {
    if (name == "surf4_window_module") {
      entry = true;
      continue;
    }
    const bool linker_made = name == "_edata" || name == "_end" || name == "__bss_start";
    if (binding != STB_WEAK && binding != STB_GNU_UNIQUE && !linker_made) strong.push_back(name);
  }
  EXPECT_TRUE(entry) << module << " does not export surf4_window_module";
  EXPECT_TRUE(strong.empty()) << strong.size() << " strong definitions, the first " << strong.front();
  bool links_glfw = false;
  for (const std::string& n : elf.needed) links_glfw |= n.rfind("libglfw", 0) == 0;
  EXPECT_TRUE(links_glfw);
}

}  // namespace
