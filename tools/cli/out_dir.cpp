// SPDX-License-Identifier: Apache-2.0
// Output folders and data files of the `corral` commands: one rule for every command that
// writes a folder (prepare_out_dir), one lookup for installed files (share_file).
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "common.h"
#include "corral/sim/result.h"

#ifndef CORRAL_SOURCE_DIR
#define CORRAL_SOURCE_DIR ""
#endif
#ifndef CORRAL_BINARY_DIR
#define CORRAL_BINARY_DIR ""
#endif

namespace corral::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kMarker = ".corral";

/// Files that only a corral command writes: a folder holding one is a corral output even
/// without a marker (one written before markers existed).
constexpr const char* kCorralFiles[] = {
    "run.json",   "result.json",       "batch.json",       "sweep.json",
    "bench.json", "trajectory.csv",    "run.db",           "trajectories.png",
    "truth.csv",  "capture_times.png", "corral-plots.json"};

json read_marker(const fs::path& dir) {
  std::ifstream f(dir / kMarker);
  if (!f) return nullptr;
  json j = json::parse(f, nullptr, false);
  return j.is_object() ? j : json(nullptr);
}

bool is_corral_output(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir / kMarker, ec)) return true;
  for (const char* f : kCorralFiles)
    if (fs::exists(dir / f, ec)) return true;
  return false;
}

/// "a corral sim run of 'evasive'"-like words for the refusal.
std::string describe(const fs::path& dir) {
  const json m = read_marker(dir);
  if (m.is_object()) {
    std::string d = "the output of `corral " + m.value("tool", std::string("?")) + "`";
    const std::string src = m.value("source", std::string());
    if (!src.empty()) d += " of " + src;
    const std::string cmd = m.value("command", std::string());
    if (!cmd.empty()) d += " (" + cmd + ")";
    return d;
  }
  std::ifstream f(dir / "run.json");
  const json r = f ? json::parse(f, nullptr, false) : json(nullptr);
  if (r.is_object() && r.contains("scenario") && r["scenario"].is_object())
    return "a run of '" + r["scenario"].value("name", std::string("?")) + "'";
  return "another corral output";
}

void clear(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) fs::remove_all(e.path());
}

std::string fresh_default(const std::string& name) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  std::string safe;
  for (char c : name)
    safe +=
        (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  const std::string base = "runs/" + safe + "-" + stamp;
  fs::create_directories("runs");
  // create_directory is the claim: false when another command took the name first.
  for (int n = 1;; ++n) {
    const std::string dir = n == 1 ? base : base + "-" + std::to_string(n);
    if (fs::create_directory(dir)) return dir;
  }
}

}  // namespace

bool check_out_dir(const std::string& out, const std::string& tool, bool force,
                   const std::string& source) {
  if (out.empty()) return false;
  std::error_code ec;
  const fs::path p(out);
  if (fs::exists(p, ec) && !fs::is_directory(p, ec))
    throw BadInput(out + ": exists and is not a folder");
  if (!fs::exists(p, ec) || fs::is_empty(p, ec)) return false;
  const json m = read_marker(p);
  const bool same = !source.empty() && m.is_object() && m.value("tool", "") == tool &&
                    m.value("source", "") == source;
  if (!is_corral_output(p))
    throw BadInput(out +
                   ": not empty and not a corral output folder; refusing to write into it "
                   "(or to clear it, even with --force): give an empty or new --out");
  if (!same && !force)
    throw BadInput(out + ": holds " + describe(p) +
                   "; refusing to mix two runs in one folder: --force replaces it, or give "
                   "another --out");
  return true;
}

std::string prepare_out_dir(const std::string& out, const std::string& name,
                            const std::string& tool, bool force, const std::string& source) {
  std::string dir = out;
  if (out.empty()) {
    dir = fresh_default(name);
  } else {
    if (check_out_dir(out, tool, force, source)) clear(out);
    // A folder that cannot be made or written is bad input (exit 2), found before anything
    // starts (issue 16), not a fault of the run.
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) throw BadInput(out + ": cannot make the output folder: " + ec.message());
    if (::access(out.c_str(), W_OK | X_OK) != 0)
      throw BadInput(out + ": cannot write in the output folder: " + std::strerror(errno));
  }
  const json marker = {{"tool", tool}, {"source", source}, {"command", command_line()}};
  sim::write_atomic(fs::path(dir) / kMarker, marker.dump(2) + "\n");
  return dir;
}

std::string share_file(const std::string& installed, const std::string& source) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path inst = exe.parent_path().parent_path() / "share" / "corral" / installed;
  if (fs::exists(inst, ec)) return inst.lexically_normal().string();
  // The source tree only for a binary of the build tree: an installed copy must find its
  // own files, not a checkout that happens to be where it was built.
  const std::string bin = CORRAL_BINARY_DIR, src = CORRAL_SOURCE_DIR;
  if (!bin.empty() && !src.empty()) {
    const fs::path rel = exe.lexically_relative(fs::path(bin));
    if (!rel.empty() && *rel.begin() != ".." && fs::exists(fs::path(src) / source, ec))
      return (fs::path(src) / source).string();
  }
  return {};
}

std::string python3() {
  return ::access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
}

}  // namespace corral::cli
