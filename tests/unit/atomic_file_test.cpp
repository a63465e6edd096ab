// SPDX-License-Identifier: Apache-2.0
// corral::io::AtomicFile (tools/io): an output appears under its name only when whole; a
// write that fails (here: the file size limit, as a full disk would) leaves nothing, no
// temporary file either, and names its cause.
#include "corral/io/atomic_file.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using corral::io::AtomicFile;
using corral::io::OutputError;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("corral-atomic-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::size_t entries(const fs::path& d) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(d), {}));
}

/// RLIMIT_FSIZE at `bytes` while it lives (SIGXFSZ ignored: write(2) says EFBIG).
struct SizeLimit {
  rlimit old{};
  explicit SizeLimit(rlim_t bytes) {
    ::signal(SIGXFSZ, SIG_IGN);
    ::getrlimit(RLIMIT_FSIZE, &old);
    rlimit l = old;
    l.rlim_cur = bytes;
    ::setrlimit(RLIMIT_FSIZE, &l);
  }
  ~SizeLimit() { ::setrlimit(RLIMIT_FSIZE, &old); }
};

}  // namespace

TEST(AtomicFile, AppearsOnlyWhenCommitted) {
  const fs::path d = fresh_dir("commit");
  {
    AtomicFile f(d / "out.csv");
    f.stream() << std::string(200000, 'x');
    EXPECT_FALSE(fs::exists(d / "out.csv"));  // not yet under its name
    EXPECT_TRUE(fs::exists(corral::io::temp_name(d / "out.csv")));
    f.commit();
  }
  EXPECT_EQ(read(d / "out.csv"), std::string(200000, 'x'));
  EXPECT_EQ(entries(d), 1u);
  fs::remove_all(d);
}

TEST(AtomicFile, NotCommittedLeavesNothing) {
  const fs::path d = fresh_dir("drop");
  {
    AtomicFile f(d / "out.csv");
    f.stream() << "partial";
  }  // an exception or a return on the way: destroyed without commit
  EXPECT_EQ(entries(d), 0u);
  fs::remove_all(d);
}

TEST(AtomicFile, FailedWriteNamesTheCauseAndLeavesNothing) {
  const fs::path d = fresh_dir("full");
  std::string cause;
  {
    SizeLimit limit(64 * 1024);
    AtomicFile f(d / "trajectory.csv");
    for (int i = 0; i < 10000 && f.ok(); ++i) f.stream() << std::string(100, 'y') << '\n';
    EXPECT_FALSE(f.ok());
    try {
      f.commit();
      ADD_FAILURE() << "commit of a file that could not be written succeeded";
    } catch (const OutputError& e) {
      cause = e.what();
    }
  }
  EXPECT_NE(cause.find("trajectory.csv"), std::string::npos) << cause;
  EXPECT_NE(cause.find("File too large"), std::string::npos) << cause;
  EXPECT_EQ(entries(d), 0u);  // neither the final name nor the temporary one
  fs::remove_all(d);
}

TEST(AtomicFile, WriteAtomicReplacesWhole) {
  const fs::path d = fresh_dir("replace");
  corral::io::write_atomic(d / "result.json", "{\"a\": 1}\n");
  {
    SizeLimit limit(4);
    EXPECT_THROW(corral::io::write_atomic(d / "result.json", "{\"a\": 2, \"b\": 3}\n"),
                 OutputError);
  }
  EXPECT_EQ(read(d / "result.json"), "{\"a\": 1}\n");  // the old one, whole
  EXPECT_EQ(entries(d), 1u);
  fs::remove_all(d);
}
