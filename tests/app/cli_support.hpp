#pragma once

// Running the real executable from a test: its exit status, stdout and stderr.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace lincov_mc::app::testing {

struct RunResult {
  int status = -1;
  std::string out;
  std::string err;
};

inline std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

/// A fresh, empty scratch folder of this test process (its PID in the name: concurrent test runs
/// on one machine never share one).
inline std::filesystem::path Scratch(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("lincov_mc_cli_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// `s` shell-quoted ('…', an embedded ' escaped).
inline std::string Quoted(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Runs `lincov-mc ARGS` (ARGS already shell-quoted where needed) in the repository root, stdin
/// from /dev/null, stdout and stderr into DIR/stdout and DIR/stderr (DIR/TAG.stdout and
/// DIR/TAG.stderr with a TAG, for many runs in one folder).
inline RunResult RunCli(const std::string& args, const std::filesystem::path& dir,
                        const std::string& tag = "") {
  const std::filesystem::path out = dir / (tag.empty() ? "stdout" : tag + ".stdout");
  const std::filesystem::path err = dir / (tag.empty() ? "stderr" : tag + ".stderr");
  const std::string command = Quoted(LINCOV_MC_EXE) + " " + args + " >" + Quoted(out.string()) +
                              " 2>" + Quoted(err.string()) + " </dev/null";
  const int raw = std::system(command.c_str());
  RunResult r;
  if (raw != -1 && WIFEXITED(raw)) r.status = WEXITSTATUS(raw);
  r.out = ReadAll(out);
  r.err = ReadAll(err);
  return r;
}

/// Number of lines of `text` ('\n' characters).
inline std::size_t CountLines(const std::string& text) {
  std::size_t n = 0;
  for (const char c : text) n += c == '\n' ? 1 : 0;
  return n;
}

}  // namespace lincov_mc::app::testing
