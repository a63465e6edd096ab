// SPDX-License-Identifier: Apache-2.0
/// @file syscall_shim.cpp
/// Two system calls that Debian's Fast DDS 2.9.1 makes per sample and whose answer corral
/// knows without entering the kernel (docs/BENCHMARKS.md, "What a tick costs"):
///
/// - `syscall(SYS_gettid)`: the library is built with assertions on (its PDP.cpp:1140
///   assertion is what aborts processes, docs/FAULTS.md), and the assertions of its
///   WriterProxy ask for the calling thread's id, about 230 times per lockstep tick of the
///   default scenario; each call costs about 1 us in this machine's virtualised kernel.
///   A thread's id never changes: it is asked once per thread and kept (reset in a forked
///   child, whose only thread is new; corral creates processes with fork() alone).
/// - `setsockopt(SO_SNDTIMEO)` with a timeval whose microseconds are out of range: the
///   library sets a send timeout before every datagram, mostly with such a value, which
///   the kernel refuses with EDOM; the same answer is given here without the call.
///
/// Both are defined in the corral executable, which comes first in symbol lookup, so the
/// shared libraries' calls land here; every other call goes on to the C library unchanged.
///
/// Safe only where it was checked (docs/BENCHMARKS.md): x86-64 Linux with glibc (syscall()'s
/// variadic arguments are passed on as six register-sized longs, as that ABI passes them),
/// Fast DDS 2.9 (checked when built and, by the library actually loaded, at the first call).
/// Off switches: CORRAL_SYSCALL_SHIM=0 in the environment (every call goes straight to the
/// C library), or -DCORRAL_SYSCALL_SHIM=OFF when configuring (not built in).
#include <features.h>  // defines __GLIBC__, which the check below needs before anything else

#if !(defined(__x86_64__) && defined(__linux__) && defined(__GLIBC__))
#error \
    "syscall_shim.cpp was checked on x86-64 Linux with glibc only: configure with -DCORRAL_SYSCALL_SHIM=OFF"
#endif

#include <dlfcn.h>
#include <errno.h>
#include <fastrtps/config.h>
#include <link.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/time.h>
#include <unistd.h>

#if FASTRTPS_VERSION_MAJOR != 2 || FASTRTPS_VERSION_MINOR != 9
#error "syscall_shim.cpp was checked with Fast DDS 2.9: configure with -DCORRAL_SYSCALL_SHIM=OFF"
#endif

namespace {

using SyscallFn = long (*)(long, ...);
using SetsockoptFn = int (*)(int, int, int, const void*, socklen_t);

SyscallFn next_syscall() {
  static const auto f = reinterpret_cast<SyscallFn>(dlsym(RTLD_NEXT, "syscall"));
  return f;
}

SetsockoptFn next_setsockopt() {
  static const auto f = reinterpret_cast<SetsockoptFn>(dlsym(RTLD_NEXT, "setsockopt"));
  return f;
}

/// The Fast DDS library in this process is 2.9 (or none is loaded: nothing to answer for).
bool loaded_fastdds_is_2_9() {
  bool other = false;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) {
        const char* name = info->dlpi_name;
        const char* lib = name ? strstr(name, "libfastrtps.so") : nullptr;
        if (lib && strncmp(lib, "libfastrtps.so.2.9", 18) != 0) *static_cast<bool*>(data) = true;
        return 0;
      },
      &other);
  return !other;
}

/// The shim answers: not switched off by CORRAL_SYSCALL_SHIM=0, and the right Fast DDS.
bool shim_on() {
  static const bool on = [] {
    const char* v = getenv("CORRAL_SYSCALL_SHIM");
    if (v && (strcmp(v, "0") == 0 || strcmp(v, "off") == 0)) return false;
    return loaded_fastdds_is_2_9();
  }();
  return on;
}

thread_local long t_tid = 0;

struct ForgetTidInChild {
  ForgetTidInChild() {
    pthread_atfork(nullptr, nullptr, [] { t_tid = 0; });
  }
} forget_tid_in_child;

}  // namespace

extern "C" long syscall(long number, ...) {
  if (number == SYS_gettid && shim_on()) {
    if (t_tid == 0) t_tid = next_syscall()(SYS_gettid);
    return t_tid;
  }
  // Every system call takes at most six register-sized arguments (the x86-64 Linux ABI):
  // pass six on, whatever this one uses.
  va_list ap;
  va_start(ap, number);
  long a[6];
  for (long& x : a) x = va_arg(ap, long);
  va_end(ap);
  return next_syscall()(number, a[0], a[1], a[2], a[3], a[4], a[5]);
}

extern "C" int setsockopt(int fd, int level, int name, const void* value, socklen_t len) {
  if (level == SOL_SOCKET && name == SO_SNDTIMEO && value && len >= sizeof(timeval) && shim_on()) {
    const auto* tv = static_cast<const timeval*>(value);
    if (tv->tv_usec < 0 || tv->tv_usec >= 1000000) {  // the kernel's sock_set_timeout check
      errno = EDOM;
      return -1;
    }
  }
  return next_setsockopt()(fd, level, name, value, len);
}
