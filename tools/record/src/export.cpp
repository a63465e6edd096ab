// SPDX-License-Identifier: Apache-2.0
// `corral export`: a recording's tables as CSV; an output folder loaded into the same
// tables first.
#include <unistd.h>

#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "corral/bus/bus.h"
#include "corral/io/atomic_file.h"
#include "corral/record/db.h"
#include "corral/record/record.h"
#include "corral/world/trajectory.h"

namespace corral::record {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw std::runtime_error(p.string() + ": cannot read");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

json read_json(const fs::path& p) {
  const auto j = json::parse(slurp(p), nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw std::runtime_error(p.string() + ": not a JSON object");
  return j;
}

void append_csv_field(std::string& out, const std::string& v) {
  if (v.find_first_of(",\"\n\r") == std::string::npos) {
    out += v;
    return;
  }
  out += '"';
  for (char c : v) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

/// Writes `text` to `path` through a temporary name (no half-written file).
void write_atomic(const fs::path& path, const std::string& text) {
  io::write_atomic(path, text);
}

/// One CSV field per column, numbers in shortest round-trip form (as trajectory.csv).
void append_value(std::string& out, const Stmt& q, int c) {
  switch (q.type(c)) {
    case SQLITE_NULL: break;
    case SQLITE_INTEGER: {
      char tmp[24];
      auto r = std::to_chars(tmp, tmp + sizeof tmp, q.col_i(c));
      out.append(tmp, r.ptr);
      break;
    }
    case SQLITE_FLOAT: world::append_number(out, q.col_d(c)); break;
    default: append_csv_field(out, q.col_t(c));
  }
}

std::string table_csv(Db& db, const std::string& sql) {
  Stmt q = db.prepare(sql);
  std::string out;
  const int n = q.columns();
  for (int c = 0; c < n; ++c) {
    if (c) out += ',';
    out += q.name(c);
  }
  out += '\n';
  while (q.row()) {
    for (int c = 0; c < n; ++c) {
      if (c) out += ',';
      append_value(out, q, c);
    }
    out += '\n';
  }
  return out;
}

/// Splits one CSV line without quoting (trajectory.csv has none).
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::size_t a = 0;
  for (;;) {
    const std::size_t b = line.find(',', a);
    f.push_back(line.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return f;
}

double to_double(const std::string& s, const std::string& where) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size())
    throw std::runtime_error(where + ": not a number: '" + s + "'");
  return v;
}

}  // namespace

void import_folder(const std::string& folder, const std::string& db_path) {
  const fs::path dir(folder);
  const fs::path traj = dir / "trajectory.csv";
  for (const char* f : {"trajectory.csv", "result.json", "run.json"})
    if (!fs::exists(dir / f))
      throw std::runtime_error(folder + ": no " + f +
                               " (not a corral sim or launch output folder)");
  const json run = read_json(dir / "run.json");
  const json res = read_json(dir / "result.json");
  if (!run.contains("scenario") || !run["scenario"].is_object())
    throw std::runtime_error((dir / "run.json").string() + ": no scenario object");
  const json& sj = run["scenario"];
  Db db(db_path);
  db.create_schema();
  db.begin();
  db.set_meta("schema_version", std::to_string(kSchemaVersion));
  db.set_meta("imported_from", folder);
  db.set_meta("corral_version", run.value("corral_version", std::string("?")));
  db.set_meta("complete", "1");
  {
    Stmt q = db.insert(*find_table("scenario"));
    const std::string clock =
        run.contains("clock") ? run["clock"].get<std::string>() : std::string("oracle");
    q.t(folder)
        .t(sj.value("name", std::string("?")))
        .t(run.value("scenario_file", std::string("?")))
        .null();
    q.t(clock).null().null().d(sj.value("dt", 0.0)).null().t(sj.dump()).null().exec();
  }
  {
    std::ifstream f(traj, std::ios::binary);
    std::string line;
    std::getline(f, line);
    if (line != world::TrajectoryWriter::header())
      throw std::runtime_error(traj.string() + ":1: unexpected header '" + line + "'");
    Stmt q = db.insert(*find_table("truth"));
    long n = 1;
    while (std::getline(f, line)) {
      ++n;
      if (line.empty()) continue;
      const auto v = split(line);
      const std::string where = traj.string() + ":" + std::to_string(n);
      if (v.size() != 11) throw std::runtime_error(where + ": expected 11 fields");
      q.i(std::stoll(v[0])).d(to_double(v[1], where)).i(std::stoll(v[2]));
      q.d(to_double(v[3], where)).d(to_double(v[4], where)).d(to_double(v[5], where)).null();
      for (int c = 6; c < 10; ++c) {
        if (v[c].empty())
          q.null();
        else
          q.d(to_double(v[c], where));
      }
      if (v[10].empty())
        q.null();
      else
        q.t(v[10]);
      q.null().null().exec();
    }
  }
  {
    Stmt q = db.insert(*find_table("result"));
    auto num = [&](const char* k) -> std::optional<double> {
      if (res.contains(k) && res[k].is_number()) return res[k].get<double>();
      return std::nullopt;
    };
    q.i(res.value("captured", false) ? 1 : 0).opt(num("capture_time"));
    if (auto c = num("cycles"))
      q.i(static_cast<std::int64_t>(*c));
    else
      q.null();
    q.i(res.value("ticks", 0))
        .i(res.value("collisions", 0))
        .opt(num("min_clearance"))
        .opt(num("control_effort"));
    q.i(res.value("interrupted", false) ? 1 : 0).t(res.dump()).null().exec();
    Stmt e = db.insert(*find_table("run_end"));
    e.i(res.value("ticks", 1) - 1)
        .i(res.value("captured", false) ? 1 : 0)
        .i(res.value("interrupted", false) ? 1 : 0)
        .null()
        .exec();
  }
  // A sim folder may also hold decision.csv (tick,stage,strength_search,...): the decision
  // layer's output per tick.
  if (fs::exists(dir / "decision.csv")) {
    std::ifstream f(dir / "decision.csv", std::ios::binary);
    std::string line;
    std::getline(f, line);
    Stmt q = db.insert(*find_table("decision"));
    long n = 1;
    while (std::getline(f, line)) {
      ++n;
      if (line.empty()) continue;
      const auto v = split(line);
      const std::string where = (dir / "decision.csv").string() + ":" + std::to_string(n);
      if (v.size() < 6) throw std::runtime_error(where + ": expected 6 fields");
      q.i(std::stoll(v[0]))
          .d(to_double(v[1], where))
          .t(v[2])
          .d(to_double(v[3], where))
          .d(to_double(v[4], where))
          .d(to_double(v[5], where))
          .null()
          .null()
          .exec();
    }
  }
  db.commit();
}

namespace {

/// A temporary database for an imported folder, removed however the export ends.
struct TempDb {
  fs::path path;
  ~TempDb() {
    std::error_code ec;
    if (!path.empty()) fs::remove(path, ec);
  }
};

bool has_rows(Db& db, const std::string& table) {
  Stmt q = db.prepare("SELECT 1 FROM " + table + " LIMIT 1");
  return q.row();
}

}  // namespace

std::vector<std::string> export_csv(const std::string& run,
                                    const std::function<std::string()>& out_dir) {
  std::unique_ptr<Db> db;
  // A folder is imported into a temporary database (not in the output folder: nothing is
  // written there before RUN has been read in full).
  TempDb tmp;
  if (fs::is_directory(run)) {
    for (const char* f : {"trajectory.csv", "result.json", "run.json"})
      if (!fs::exists(fs::path(run) / f))
        throw std::runtime_error(run + ": no " + f + " (not a corral sim or launch output folder)");
    tmp.path = fs::temp_directory_path() /
               ("corral-import-" + std::to_string(::getpid()) + "-" +
                std::to_string(reinterpret_cast<std::uintptr_t>(&tmp)) + ".db");
    fs::remove(tmp.path);
    import_folder(run, tmp.path.string());
    db = std::make_unique<Db>(tmp.path.string());
  } else {
    if (!fs::exists(run)) throw std::runtime_error(run + ": no such file or folder");
    db = std::make_unique<Db>(run, true);
    if (!db->has_table("truth") || !db->has_table("scenario"))
      throw std::runtime_error(run + ": not a corral recording (no truth / scenario table)");
  }
  // Only the tables with rows: a header-only CSV says nothing but "not recorded here".
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& t : schema()) {
    if (!db->has_table(t.name) || !has_rows(*db, t.name)) continue;
    files.emplace_back(std::string(t.name) + ".csv",
                       table_csv(*db, std::string("SELECT * FROM ") + t.name + " ORDER BY rowid"));
  }
  files.emplace_back("trajectory.csv",
                     table_csv(*db,
                               "SELECT tick, t, vid AS id, x, y, theta, v_r, v_l, u_x, u_y, "
                               "coalesce(stage, '') AS stage "
                               "FROM truth ORDER BY tick, rowid"));
  db.reset();
  const fs::path dir = out_dir();
  std::vector<std::string> names;
  for (const auto& [name, text] : files) {
    write_atomic(dir / name, text);
    names.push_back(name);
  }
  return names;
}

std::vector<std::string> export_csv(const std::string& run, const std::string& dir) {
  return export_csv(run, [&] {
    fs::create_directories(dir);
    return dir;
  });
}

}  // namespace corral::record
