// SPDX-License-Identifier: Apache-2.0
/// @file atomic_file.h
/// Every output file of corral appears under its final name only when complete (issue 25):
/// it is written under a temporary name beside it (PATH.tmp.PID), renamed to PATH by
/// commit(), and removed on every other way out (an error, an exception, a return). A
/// failed write (a full disk) is kept with its cause (strerror) for the message.
#pragma once

#include <filesystem>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <vector>

namespace corral::io {

/// A file that could not be written: `what()` is "cannot write PATH: CAUSE", `path` the
/// final name, `cause` strerror's words ("No space left on device").
struct OutputError : std::runtime_error {
  OutputError(std::string path, std::string cause);
  std::string path, cause;
};

/// A stream buffer over a file descriptor that keeps the errno of its first failure.
class FdBuf : public std::streambuf {
 public:
  explicit FdBuf(int fd) : fd_(fd), buf_(1 << 16) { setp(buf_.data(), buf_.data() + buf_.size()); }
  int error() const { return err_; }
  /// Writes out what is buffered; false (error() set) when it could not.
  bool drain();

 protected:
  int_type overflow(int_type c) override;
  int sync() override { return drain() ? 0 : -1; }

 private:
  int fd_;
  int err_ = 0;
  std::vector<char> buf_;
};

/// One output file, written through a temporary name.
class AtomicFile {
 public:
  /// Opens PATH.tmp.PID for writing. @throws OutputError when it cannot be created.
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();  ///< not committed: the temporary file is removed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return *os_; }
  /// No write has failed so far (the stream's buffer is flushed by the caller's pace).
  bool ok() const { return err_ == 0 && buf_->error() == 0 && os_->good(); }
  /// The cause of the first failure ("" while ok()).
  std::string cause() const;
  const std::filesystem::path& path() const { return path_; }
  /// Flushes, closes and renames into place. @throws OutputError (the temporary removed).
  void commit();
  /// Gives it up: the temporary file removed, nothing under the final name.
  void discard() noexcept;

 private:
  std::filesystem::path path_, tmp_;
  int fd_ = -1;
  int err_ = 0;
  std::unique_ptr<FdBuf> buf_;
  std::unique_ptr<std::ostream> os_;
};

/// Writes `text` to `path` through AtomicFile. @throws OutputError.
void write_atomic(const std::filesystem::path& path, const std::string& text);

/// The temporary name AtomicFile uses for PATH in this process.
std::filesystem::path temp_name(const std::filesystem::path& path);

}  // namespace corral::io
