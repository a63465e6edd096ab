// SPDX-License-Identifier: Apache-2.0
// corral record | replay | export | plot: keeping a run and looking at it afterwards
// (docs/RECORDING.md).
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>

#include "common.h"
#include "corral/bus/bus.h"
#include "corral/mcap/writer.h"
#include "corral/record/db.h"
#include "corral/record/mcap_export.h"
#include "corral/record/record.h"
#include "dds_options.h"

#ifndef CORRAL_SOURCE_DIR
#define CORRAL_SOURCE_DIR ""
#endif
#ifndef CORRAL_INSTALL_DATADIR
#define CORRAL_INSTALL_DATADIR ""
#endif

namespace corral::cli {

namespace fs = std::filesystem;

namespace {

template <class F>
int guarded(F f) {
  try {
    return f();
  } catch (const bus::BusError& e) {
    std::cerr << "corral: " << e.what() << "\n";
    return e.bad_input ? kBadInput : (g_stop.load() ? kInterrupted : kFault);
  } catch (const record::DbError& e) {
    std::cerr << "corral: " << e.what() << "\n";
    return kFault;
  }
}

}  // namespace

/// The plotting script: next to the binary's install (share/corral/plot), else the
/// source tree compiled in. Also used by other commands (batch and sweep figures).
std::string plot_script_path() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> candidates;
  if (!ec)
    candidates.push_back(exe.parent_path().parent_path() / "share/corral/plot/corral_plot.py");
  if (*CORRAL_INSTALL_DATADIR)
    candidates.push_back(fs::path(CORRAL_INSTALL_DATADIR) / "plot/corral_plot.py");
  if (*CORRAL_SOURCE_DIR)
    candidates.push_back(fs::path(CORRAL_SOURCE_DIR) / "tools/plot/corral_plot.py");
  for (const auto& c : candidates)
    if (fs::exists(c)) return c.string();
  return {};
}

/// Runs Debian's python3 on the plotting script with `args`; returns its exit status.
int run_plot_script(const std::vector<std::string>& args) {
  const std::string script = plot_script_path();
  if (script.empty()) {
    std::cerr << "corral: the plotting script (tools/plot/corral_plot.py) is not installed\n";
    return kFault;
  }
  const char* py = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> argv = {py, script};
  argv.insert(argv.end(), args.begin(), args.end());
  const pid_t pid = ::fork();
  if (pid < 0) return kFault;
  if (pid == 0) {
    std::vector<char*> av;
    for (auto& s : argv) av.push_back(const_cast<char*>(s.c_str()));
    av.push_back(nullptr);
    ::execvp(av[0], av.data());
    std::perror("corral: exec python3");
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return g_stop.load() ? kInterrupted : kFault;
}

namespace {

/// corral export --mcap: writes the file and says what it holds.
void export_mcap_file(const std::string& run, const std::string& out) {
  const auto r = record::export_mcap(run, out);
  std::printf("wrote %s: %lld ticks, %llu messages on %u channels, %llu bytes\n", out.c_str(),
              static_cast<long long>(r.ticks), static_cast<unsigned long long>(r.messages),
              r.channels, static_cast<unsigned long long>(r.bytes));
}

}  // namespace

void add_record(CLI::App& app) {
  {
    struct A {
      bus::BusOptions b;
      std::string out;
      int startup_s = 60;
      int commit_ms = 100;
      int nice = 0;
    };
    auto a = std::make_shared<A>();
    auto* cmd = app.add_subcommand(
        "record",
        "Record one run on a DDS domain into an SQLite database: waits for the world's\n"
        "scenario, subscribes to every topic (ground truth, observations, commands, shared\n"
        "states, the decision, control, status, reports and the result), commits what\n"
        "arrived every 100 ms, and ends once the world's result is in (or on Ctrl-C, keeping\n"
        "everything received). Query it with sqlite3 or pandas; schema: docs/RECORDING.md.\n"
        "`corral launch --record` runs this for you. Exit: 0, 2 bad input, 3 fault, 130 signal.");
    add_dds_options(cmd, a->b, {"observer", false, true});
    cmd->add_option("--out", a->out, "database file to create (default: runs/record-<time>.db)");
    cmd->add_option("--startup-timeout", a->startup_s, "seconds to wait for a world (default 60)")
        ->check(CLI::Range(1, 86400));
    cmd->add_option("--commit-ms", a->commit_ms, "milliseconds between commits (default 100)")
        ->check(CLI::Range(1, 60000));
    cmd->add_option("--nice", a->nice,
                    "raise the recorder's nice value by N, so that it yields the CPU to the run\n"
                    "(corral launch --record passes 10)")
        ->check(CLI::Range(0, 19));
    cmd->callback([a] {
      install_signal_handlers();
      record::RecordArgs r;
      r.nice = a->nice;
      r.bus = a->b;
      r.bus.name = "corral recorder";
      r.out = a->out;
      if (r.out.empty()) {
        char stamp[32];
        const std::time_t now = std::time(nullptr);
        std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
        fs::create_directories("runs");
        r.out = std::string("runs/record-") + stamp + ".db";
      }
      r.startup_timeout = std::chrono::seconds(a->startup_s);
      r.commit_period = std::chrono::milliseconds(a->commit_ms);
      r.progress = stderr_is_tty();
      r.stop = &g_stop;
      g_exit = guarded([&] { return record::run_record(r); });
    });
  }
  {
    struct A {
      bus::BusOptions b;
      std::string db;
      double rate = 1.0;
    };
    auto a = std::make_shared<A>();
    auto* cmd = app.add_subcommand(
        "replay",
        "Publish a recording on DDS again, on the run's topics with the same types, paced by\n"
        "the recorded sim time divided by --rate, so that `corral view` or any DDS tool can\n"
        "watch it. Progress on a terminal. Exit: 0, 2 bad input, 130 interrupted.");
    cmd->add_option("RUN.db", a->db, "a recording (corral record, corral launch --record)")
        ->required();
    cmd->add_option("--rate", a->rate,
                    "times the recorded sim time (default 1; 0: as fast as possible)")
        ->check(CLI::Range(0.0, 10000.0));
    add_dds_options(
        cmd, a->b,
        {"", false, true});  // no --security: a replay is a plain domain (docs/SECURITY.md)
    cmd->callback([a] {
      install_signal_handlers();
      record::ReplayArgs r;
      r.bus = a->b;
      r.bus.name = "corral replay";
      r.db = a->db;
      r.rate = a->rate;
      r.progress = stderr_is_tty();
      r.stop = &g_stop;
      g_exit = guarded([&] { return record::run_replay(r); });
    });
  }
  {
    struct A {
      std::string run;
      std::string csv;
      std::string mcap;
    };
    auto a = std::make_shared<A>();
    auto* cmd = app.add_subcommand(
        "export",
        "Write every table of a run as CSV into DIR (DIR/<table>.csv), and DIR/trajectory.csv\n"
        "from the ground truth, identical to the world's trajectory.csv. RUN is a recording\n"
        "(.db) or a `corral sim` / `corral launch` output folder (its trajectory.csv, run.json,\n"
        "result.json and, from corral sim, decision.csv, loaded into the same tables).");
    cmd->add_option("RUN", a->run, "a recording (.db) or an output folder")->required();
    cmd->add_option("--csv", a->csv, "output folder for the CSV files");
    cmd->add_option("--mcap", a->mcap,
                    "an MCAP file (Foxglove, Lichtblick, rosbag2) of a recording (.db): the\n"
                    "standard ROS 2 views of every tick, corral's truth and decision");
    cmd->callback([a] {
      if (!fs::exists(a->run)) throw BadInput(a->run + ": no such file or folder");
      if (a->csv.empty() && a->mcap.empty())
        throw BadInput("export: give --csv DIR or --mcap FILE");
      try {
        if (!a->csv.empty()) {
          const int n = record::export_csv(a->run, a->csv);
          std::printf("wrote %d CSV files into %s\n", n, a->csv.c_str());
        }
        if (!a->mcap.empty()) export_mcap_file(a->run, a->mcap);
        g_exit = kOk;
      } catch (const mcap::McapError& e) {
        std::cerr << "corral: " << e.what() << "\n";
        g_exit = kFault;
      } catch (const record::DbError& e) {
        throw BadInput(e.what());
      } catch (const fs::filesystem_error& e) {
        std::cerr << "corral: " << e.what() << "\n";
        g_exit = kFault;
      } catch (const std::runtime_error& e) {
        throw BadInput(e.what());
      }
    });
  }
  {
    struct A {
      std::string run;
      std::string out;
      std::vector<std::string> kinds;
    };
    auto a = std::make_shared<A>();
    auto* cmd = app.add_subcommand(
        "plot",
        "Write the paper's figures of a run as PNG files (matplotlib, Debian's python3):\n"
        "  trajectories.png  paths with obstacles (body, detection radius), start markers, the\n"
        "                    target's path and the final capture circle (paper Fig 6 / 11)\n"
        "  xy.png            x(t) and y(t) per hunter (Fig 7-8 / 12-13)\n"
        "  controls.png      u_x(t), u_y(t) per hunter (Fig 9-10 / 14-15)\n"
        "  stages.png        the stage timeline with the fuzzy strengths\n"
        "  distances.png     each hunter's distance to the target against time\n"
        "RUN is a recording (.db) or a corral sim / launch output folder. Exit 2: bad RUN.");
    cmd->add_option("RUN", a->run, "a recording (.db) or an output folder")->required();
    cmd->add_option("--out", a->out, "folder for the PNG files (default: RUN's folder, plots/)");
    cmd->add_option("--kind", a->kinds,
                    "only these figures: trajectories, xy, controls, stages, distances");
    cmd->callback([a] {
      if (!fs::exists(a->run)) throw BadInput(a->run + ": no such file or folder");
      std::string out = a->out;
      if (out.empty()) {
        const fs::path r(a->run);
        out = ((fs::is_directory(r) ? r : r.parent_path()) / "plots").string();
      }
      std::vector<std::string> args = {"run", a->run, "--out", out};
      for (const auto& k : a->kinds) args.insert(args.end(), {"--kind", k});
      g_exit = run_plot_script(args);
    });
  }
}

}  // namespace corral::cli
