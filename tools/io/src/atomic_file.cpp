// SPDX-License-Identifier: Apache-2.0
#include "corral/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace corral::io {

namespace fs = std::filesystem;

OutputError::OutputError(std::string p, std::string c)
    : std::runtime_error("cannot write " + p + ": " + c), path(std::move(p)), cause(std::move(c)) {}

bool FdBuf::drain() {
  const char* p = pbase();
  while (p < pptr()) {
    const ssize_t n = ::write(fd_, p, static_cast<std::size_t>(pptr() - p));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (err_ == 0) err_ = n < 0 ? errno : ENOSPC;
      setp(buf_.data(), buf_.data() + buf_.size());  // what could not be written is dropped
      return false;
    }
    p += n;
  }
  setp(buf_.data(), buf_.data() + buf_.size());
  return true;
}

FdBuf::int_type FdBuf::overflow(int_type c) {
  if (!drain()) return traits_type::eof();
  if (!traits_type::eq_int_type(c, traits_type::eof())) {
    *pptr() = traits_type::to_char_type(c);
    pbump(1);
  }
  return traits_type::not_eof(c);
}

fs::path temp_name(const fs::path& path) {
  fs::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid());
  return tmp;
}

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)), tmp_(temp_name(path_)) {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw OutputError(path_.string(), std::strerror(errno));
  buf_ = std::make_unique<FdBuf>(fd_);
  os_ = std::make_unique<std::ostream>(buf_.get());
}

AtomicFile::~AtomicFile() {
  discard();
}

std::string AtomicFile::cause() const {
  const int e = err_ ? err_ : buf_->error();
  if (e) return std::strerror(e);
  return os_->good() ? "" : "write failed";
}

void AtomicFile::commit() {
  if (fd_ < 0) throw OutputError(path_.string(), "already closed");
  os_->flush();
  const int closed = ::close(fd_);
  if (closed != 0 && err_ == 0) err_ = errno;
  fd_ = -1;
  if (ok() && std::rename(tmp_.c_str(), path_.c_str()) != 0) err_ = errno;
  if (!ok()) {
    const std::string why = cause();
    discard();
    throw OutputError(path_.string(), why);
  }
  tmp_.clear();
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  tmp_.clear();
}

void write_atomic(const fs::path& path, const std::string& text) {
  AtomicFile f(path);
  f.stream().write(text.data(), static_cast<std::streamsize>(text.size()));
  f.commit();
}

}  // namespace corral::io
