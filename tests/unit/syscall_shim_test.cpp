// SPDX-License-Identifier: Apache-2.0
// The gettid / SO_SNDTIMEO shim (tools/cli/syscall_shim.cpp) answers as the kernel does.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <thread>

namespace {

// glibc's gettid() enters the kernel itself, not through syscall(): the true answer.
long kernel_tid() {
  return ::gettid();
}

// The calls resolve to the shim in this executable, not to the C library (else every
// test below would pass against the kernel alone).
TEST(SyscallShim, IsInEffect) {
  for (const char* name : {"syscall", "setsockopt"}) {
    void* here = dlsym(RTLD_DEFAULT, name);
    void* libc = dlsym(RTLD_NEXT, name);
    ASSERT_NE(here, nullptr) << name;
    ASSERT_NE(libc, nullptr) << name;
    EXPECT_NE(here, libc) << name << " is the C library's";
    Dl_info info{};
    ASSERT_NE(dladdr(here, &info), 0);
    EXPECT_EQ(std::string(info.dli_fname).find("libc.so"), std::string::npos) << info.dli_fname;
  }
}

TEST(SyscallShim, GettidIsTheCallingThreadsOwn) {
  EXPECT_EQ(syscall(SYS_gettid), kernel_tid());
  EXPECT_EQ(syscall(SYS_gettid), kernel_tid());  // the kept answer
  long in_thread = 0, kernel_in_thread = 0;
  std::thread t([&] {
    in_thread = syscall(SYS_gettid);
    kernel_in_thread = kernel_tid();
  });
  t.join();
  EXPECT_EQ(in_thread, kernel_in_thread);
  EXPECT_NE(in_thread, kernel_tid());
}

TEST(SyscallShim, GettidInAForkedChildIsTheChilds) {
  (void)syscall(SYS_gettid);  // kept in the parent
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(syscall(SYS_gettid) == kernel_tid() && kernel_tid() == ::getpid() ? 0 : 1);
  int st = 0;
  ASSERT_EQ(::waitpid(child, &st, 0), child);
  EXPECT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 0);
}

TEST(SyscallShim, OtherCallsGoToTheKernel) {
  EXPECT_EQ(syscall(SYS_getpid), ::getpid());
  errno = 0;
  EXPECT_EQ(syscall(SYS_close, -1), -1);
  EXPECT_EQ(errno, EBADF);
  // Six arguments pass through (a futex wake of nobody wakes 0).
  int word = 0;
  EXPECT_EQ(syscall(SYS_futex, &word, 1 /* FUTEX_WAKE */, 1, nullptr, nullptr, 0), 0);
}

TEST(SyscallShim, SendTimeoutOutOfRangeIsEdomAsTheKernelSays) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  timeval bad{0, 1000000};
  errno = 0;
  EXPECT_EQ(::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &bad, sizeof bad), -1);
  EXPECT_EQ(errno, EDOM);
  // The kernel itself, through the raw system call, says the same.
  errno = 0;
  EXPECT_EQ(syscall(SYS_setsockopt, fd, SOL_SOCKET, SO_SNDTIMEO, &bad, sizeof bad), -1);
  EXPECT_EQ(errno, EDOM);
  timeval negative{0, -1};
  EXPECT_EQ(::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &negative, sizeof negative), -1);
  EXPECT_EQ(errno, EDOM);
  // A valid one is set.
  timeval good{0, 250000};
  EXPECT_EQ(::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &good, sizeof good), 0);
  timeval got{};
  socklen_t len = sizeof got;
  ASSERT_EQ(::getsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &got, &len), 0);
  EXPECT_EQ(got.tv_sec, 0);
  EXPECT_NEAR(got.tv_usec, 250000, 10000);  // the kernel keeps it in jiffies
  // Other options pass through.
  int one = 1;
  EXPECT_EQ(::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one), 0);
  ::close(fd);
}

}  // namespace
