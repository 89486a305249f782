// What the tests of the riskspace program share: running it (RISKSPACE_CLI, set per test target) and
// reading what it wrote (files, JSON, sweep.csv), in a temporary folder of their own.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace riskspace::test {

namespace fs = std::filesystem;

struct CliRun {
  int status = -1;
  std::string out;  ///< stdout and stderr together
};

/// Runs a shell command line, capturing its output.
inline CliRun shell(const std::string& command) {
  CliRun r;
  const std::string cmd = command + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

#ifdef RISKSPACE_CLI
/// Runs the riskspace program with these arguments.
inline CliRun run(const std::string& args) { return shell(std::string(RISKSPACE_CLI) + " " + args); }
#endif

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(slurp(p)); }

/// A CSV file as columns of text (double quotes group a field; a trailing comma is an empty field): for
/// sweep.csv. A run folder's files are read with riskspace::readRunFolder.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  /// The column's index, -1 when there is none.
  int col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
  double num(size_t row, const std::string& name) const {
    const int c = col(name);
    if (c < 0) {
      ADD_FAILURE() << "no column " << name;
      return 0.0;
    }
    return std::stod(rows[row][static_cast<size_t>(c)]);
  }
};

inline std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

inline Csv readCsv(const fs::path& p) {
  Csv c;
  std::ifstream in(p);
  std::string line;
  if (std::getline(in, line)) c.header = splitCsvLine(line);
  while (std::getline(in, line))
    if (!line.empty()) c.rows.push_back(splitCsvLine(line));
  return c;
}

/// A fresh folder under the system's temporary directory, removed with the object.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() / ("riskspace_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  std::string str(const std::string& sub) const { return (path_ / sub).string(); }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

}  // namespace riskspace::test
