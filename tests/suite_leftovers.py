#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""No test of the suite leaves a process, a /dev/shm entry or a lock file behind (issue 16).

Usage: suite_leftovers.py start STAMP
       suite_leftovers.py check STAMP TAG

`start` (a CTest FIXTURES_SETUP) notes the time and what /dev/shm and the temporary
directory hold. `check` (its FIXTURES_CLEANUP, run after every test that requires the
fixture, also under ctest -j) fails naming
- every process whose environment holds CORRAL_SUITE=TAG (CTest gives it to every test of
  this build, and children inherit it, so an orphan re-parented to init is still found);
- every /dev/shm entry of Fast DDS (fastrtps_*, fast_datasharing*, sem.fastrtps_*) made
  since the start that no live process holds open or mapped;
- every corral-* entry of the temporary directory made since the start (the one shared
  domain lock file, corral-domains.lock, excepted: it is kept by design) that no live
  process holds open or has as its working directory.
The "no live process holds it" part keeps a run of another build on the same machine,
still going, from being counted; what a finished run of another build left since the
start would be named here too (it is a leftover all the same).
"""
import json
import os
import sys
import time

SHM = "/dev/shm"
SHM_PREFIXES = ("fastrtps_", "fast_datasharing", "sem.fastrtps_")
KEPT = {"corral-domains.lock"}
GRACE_S = 10.0  # processes that are exiting as the last test ends get this long


def tmp_dir():
    return os.environ.get("TMPDIR") or "/tmp"


def shm_names():
    try:
        return {n for n in os.listdir(SHM) if n.startswith(SHM_PREFIXES)}
    except FileNotFoundError:
        return set()


def tmp_names():
    try:
        return {n for n in os.listdir(tmp_dir()) if n.startswith("corral-") and n not in KEPT}
    except FileNotFoundError:
        return set()


def pids():
    return [int(p) for p in os.listdir("/proc") if p.isdigit() and int(p) != os.getpid()]


def tagged(tag):
    """(pid, command line) of every live process with CORRAL_SUITE=tag."""
    want = ("CORRAL_SUITE=" + tag).encode()
    found = []
    for pid in pids():
        try:
            with open("/proc/%d/environ" % pid, "rb") as f:
                env = f.read().split(b"\0")
            if want not in env:
                continue
            with open("/proc/%d/stat" % pid) as f:
                if f.read().rsplit(")", 1)[1].split()[0] == "Z":
                    continue  # a zombie holds nothing; its parent is what is left
            with open("/proc/%d/cmdline" % pid, "rb") as f:
                cmd = f.read().replace(b"\0", b" ").decode(errors="replace").strip()
            found.append((pid, cmd))
        except OSError:
            continue
    return found


def in_use():
    """Every path a live process holds open, has mapped or works in."""
    used = set()
    for pid in pids():
        base = "/proc/%d" % pid
        try:
            for fd in os.listdir(base + "/fd"):
                try:
                    used.add(os.readlink("%s/fd/%s" % (base, fd)))
                except OSError:
                    pass
            used.add(os.readlink(base + "/cwd"))
            with open(base + "/maps") as f:
                for line in f:
                    parts = line.split(None, 5)
                    if len(parts) == 6:
                        used.add(parts[5].strip().replace(" (deleted)", ""))
        except OSError:
            continue
    return used


def made_since(path, t0):
    try:
        st = os.lstat(path)
    except OSError:
        return False
    return max(st.st_mtime, st.st_ctime) >= t0 - 1.0


def start(stamp):
    with open(stamp, "w") as f:
        json.dump({"time": time.time(), "shm": sorted(shm_names()), "tmp": sorted(tmp_names())}, f)
    print("suite started: %d /dev/shm entries, %d corral-* entries in %s noted" %
          (len(shm_names()), len(tmp_names()), tmp_dir()))


def check(stamp, tag):
    try:
        with open(stamp) as f:
            s = json.load(f)
    except (OSError, ValueError):
        print("FAIL: no start stamp %s (the fixture's setup did not run)" % stamp)
        return 1
    t0 = s["time"]
    end = time.time() + GRACE_S
    procs = tagged(tag)
    while procs and time.time() < end:
        time.sleep(0.2)
        procs = tagged(tag)
    used = in_use()

    def leftover(folder, names, before):
        out = []
        for n in sorted(names - set(before)):
            p = os.path.join(folder, n)
            if made_since(p, t0) and p not in used and not any(u.startswith(p + "/") for u in used):
                out.append(p)
        return out

    shm = leftover(SHM, shm_names(), s["shm"])
    tmp = leftover(tmp_dir(), tmp_names(), s["tmp"])
    problems = ["process %d left running: %s" % p for p in procs]
    problems += ["/dev/shm entry left: %s" % p for p in shm]
    problems += ["temporary entry left: %s" % p for p in tmp]
    for line in problems:
        print("FAIL: " + line)
    if problems:
        return 1
    print("ok: no process, /dev/shm entry or corral-* temporary entry left by the suite "
          "(%.0f s since its start)" % (time.time() - t0))
    return 0


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "start":
        start(sys.argv[2])
        return 0
    if len(sys.argv) == 4 and sys.argv[1] == "check":
        return check(sys.argv[2], sys.argv[3])
    print(__doc__)
    return 2


if __name__ == "__main__":
    sys.exit(main())
