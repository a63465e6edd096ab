#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""corral's performance benchmarks in one run: prints a table, and with --write puts it
into docs/BENCHMARKS.md (the section between the bench-perf markers; appended when absent).

Usage: /usr/bin/python3 deploy/bench-perf.py [--corral build/bin/corral] [--quick] [--write]
       /usr/bin/python3 deploy/bench-perf.py --realtime 64 --check   # the 64-hunter bound only

--check: exit 1 when a realtime run did not keep its tick (late + missing commands at 1 %
of those due or more, or a control-loop p99 above the tick) or did not capture. These are
timing figures, so they are measured here, on a machine with free cores, and not in the
test suite (whose scale_64_hunters_lockstep_equals_oracle runs the 67 processes in lockstep).
Every DDS domain used is claimed as the tests claim theirs (the lock file of
bus/domain_lock.h), so that nothing else on the host meets these runs.

1. oracle hunter-steps/s            corral bench-sim
2. lockstep ticks/s beside a raw    corral bench-lockstep (same run)
   Fast DDS ping-pong round trip
3. realtime control-loop latency    corral launch --clock realtime on generated scenarios
   p50/p99/max for 4, 16, 64        (dt 0.1 s: 10 Hz), --discovery-server auto --nice -20
   hunter processes; late/missing
   commands
4. time until every process is      the world's "every process is ready" line, from the
   matched vs number of processes,  launch; simple discovery and a discovery server
   simple and discovery server
5. resident memory per process      VmRSS of every process of the realtime runs, sampled
                                    while running, by role
"""
import argparse
import datetime
import json
import os
import re
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BEGIN, END = "<!-- bench-perf begin -->", "<!-- bench-perf end -->"


def sh(cmd, timeout=900, env=None):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout, env=env)
    return p.returncode, p.stdout


_claims = {}


def claim(first):
    """The first domain id from `first` on whose byte of the domain lock file this process
    gets an exclusive lock (held until it exits), and the environment that tells the
    processes of the run it is theirs (as tests/integration/corral_it.py claim_domain)."""
    import fcntl
    path = os.path.join(os.environ.get("TMPDIR") or "/tmp", "corral-domains.lock")
    fd = _claims.setdefault("fd", os.open(path, os.O_CREAT | os.O_RDWR, 0o666))
    for d in range(first, 232):
        try:
            fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB, 1, d, os.SEEK_SET)
        except OSError:
            continue
        return d, dict(os.environ, CORRAL_DOMAIN_CLAIMED=str(d))
    sys.exit("bench-perf: no free DDS domain id from %d" % first)


def progress(msg):
    if sys.stderr.isatty():
        print("bench-perf: " + msg, file=sys.stderr, flush=True)


def generate(corral, n, d, duration=None):
    path = os.path.join(d, "gen-%d.yaml" % n)
    rc, out = sh([corral, "scenario", "generate", "--hunters", str(n), "--obstacles", "4", "--seed", "1",
                  "--dt", "0.1", "--out", path])
    if rc != 0:
        sys.exit("bench-perf: generate failed: " + out)
    return path


def rss_by_role(domain):
    """VmRSS (MiB) of every corral process on `domain`, keyed by role."""
    out = {}
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            cmd = open("/proc/%s/cmdline" % pid, "rb").read().split(b"\0")
            args = [a.decode() for a in cmd if a]
            if not args or "--domain" not in args or args[args.index("--domain") + 1] != str(domain):
                continue
            if len(args) < 2 or args[1] not in ("world", "decision", "target", "vehicle"):
                continue
            for line in open("/proc/%s/status" % pid):
                if line.startswith("VmRSS:"):
                    out.setdefault(args[1], []).append(int(line.split()[1]) / 1024.0)
        except (OSError, IndexError, ValueError):
            continue
    return out


def launch(corral, scenario, first_domain, out_dir, clock, extra, timeout, sample_rss=False):
    """Runs corral launch on a claimed domain from first_domain, timing the world's ready
    line; returns (rc, seconds to ready or None, rss, the domain)."""
    domain, env = claim(first_domain)
    # Not -q: the ready line is read from the echoed output.
    cmd = [corral, "launch", scenario, "--clock", clock, "--domain", str(domain), "--out", out_dir] + extra
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
    ready = [None]
    rss = {}

    def sampler():
        time.sleep(2.0)
        if p.poll() is None:
            rss.update(rss_by_role(domain))

    def reader():
        for line in p.stderr:
            if ready[0] is None and "every process is ready" in line:
                ready[0] = time.monotonic() - t0
                if sample_rss:
                    threading.Thread(target=sampler, daemon=True).start()

    t = threading.Thread(target=reader, daemon=True)
    t.start()
    try:
        rc = p.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.terminate()
        rc = p.wait(timeout=30)
    t.join(timeout=10)
    return rc, ready[0], rss, domain


def result(out_dir):
    try:
        with open(os.path.join(out_dir, "result.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--corral", default=os.path.join(ROOT, "build", "bin", "corral"))
    ap.add_argument("--quick", action="store_true", help="fewer sizes and repeats (a smoke run)")
    # Writing a tracked file is asked for, never a side effect of measuring.
    ap.add_argument("--write", action="store_true",
                    help="also write the table into docs/BENCHMARKS.md (default: print only)")
    ap.add_argument("--no-write", action="store_true", help=argparse.SUPPRESS)  # the old default's opt-out
    ap.add_argument("--domain", type=int, default=150,
                    help="first DDS domain id to claim (default 150; busy ones are passed by)")
    ap.add_argument("--realtime", metavar="N[,N...]",
                    help="only the realtime control-loop runs, with these numbers of hunters")
    ap.add_argument("--check", action="store_true",
                    help="exit 1 when a realtime run did not capture or did not keep its tick "
                         "(late + missing >= 1 %% of the commands due, or p99 above the tick)")
    a = ap.parse_args()
    corral = os.path.abspath(a.corral)
    if not os.access(corral, os.X_OK):
        print("bench-perf: %s is not an executable (build first)" % corral, file=sys.stderr)
        return 2
    dom = a.domain
    load0 = os.getloadavg()[0]
    if a.realtime:
        try:
            sizes = [int(x) for x in a.realtime.split(",")]
        except ValueError:
            print("bench-perf: --realtime %s: expected numbers of hunters, e.g. 64 or 4,16,64" % a.realtime,
                  file=sys.stderr)
            return 2
        realtime, _ = realtime_runs(corral, sizes, dom)
        L = realtime_table(realtime)
        print("\n".join(L))
        return check(realtime) if a.check else 0

    progress("oracle step rate (bench-sim)")
    rc, out = sh([corral, "bench-sim", "--seconds", "1" if a.quick else "3"])
    # Two measurements: the scenario as given, then its randomized trials.
    rates = [float(x) * 1e6 for x in re.findall(r"CPU time: +[0-9.]+ s +([0-9.]+) M hunter-steps/s", out)]
    oracle_given, oracle = (rates + [float("nan")] * 2)[:2]

    progress("lockstep ticks/s and ping-pong (bench-lockstep)")
    dom, env = claim(dom)
    rc, out = sh([corral, "bench-lockstep", "--repeats", "1" if a.quick else "3", "--domain", str(dom)], env=env)
    dom += 1
    m = re.search(r"round trip ([0-9.]+) us .*lockstep ([0-9.]+) ticks/s .*period ([0-9.]+) round trips", out)
    rtt, tps, ratio = (float(m.group(1)), float(m.group(2)), float(m.group(3))) if m else (float("nan"),) * 3
    mb = re.search(r"bare ([0-9]+)-responder loop ([0-9.]+) us = ([0-9.]+) round trips", out)
    bare_n, bare_us, bare_ratio = (int(mb.group(1)), float(mb.group(2)), float(mb.group(3))) if mb else (0, float("nan"), float("nan"))

    sizes = [4, 16] if a.quick else [4, 16, 64]
    realtime, rss_all = realtime_runs(corral, sizes, dom)
    dom += len(sizes)
    with tempfile.TemporaryDirectory() as d:
        match = []
        msizes = [4, 16] if a.quick else [4, 16, 32, 64]
        for n in msizes:
            path = generate(corral, n, d)
            for mode, extra in (("simple", []), ("discovery server", ["--discovery-server", "auto"])):
                progress("time to match, %d hunters, %s discovery" % (n, mode))
                od = os.path.join(d, "m-%d-%s" % (n, mode[0]))
                rc, ready, _, used = launch(corral, path, dom, od, "lockstep",
                                            ["--startup-timeout", "120", "--set", "duration=1"] + extra, 300)
                dom = used + 1
                match.append((n, n + 3, mode, ready, rc))

    # The table.
    load1 = os.getloadavg()[0]
    when = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    L = []
    L.append("Measured %s by `/usr/bin/python3 deploy/bench-perf.py` (%s, 2 cores, load average %.1f at the "
             "start, %.1f at the end: the machine is shared, so read ratios and orders of magnitude)." %
             (when, "quick" if a.quick else "full", load0, load1))
    L.append("")
    L.append("| benchmark | figure |")
    L.append("|---|---|")
    L.append("| oracle (`corral bench-sim`, paper-5.2 as given, one core) | %.2f M hunter-steps/s |" % (oracle_given / 1e6))
    L.append("| oracle (`corral bench-sim`, paper-5.2's randomized trials, one core) | %.2f M hunter-steps/s |" % (oracle / 1e6))
    L.append("| lockstep (`corral bench-lockstep`, paper-5.2, 7 processes) | %.0f ticks/s |" % tps)
    L.append("| raw Fast DDS ping-pong round trip, same run | %.1f us (a lockstep tick = %.2f round trips) |" % (rtt, ratio))
    L.append("| bare %d-responder lockstep loop, same run | %.1f us = %.2f round trips |" % (bare_n, bare_us, bare_ratio))
    L.append("")
    L += realtime_table(realtime)
    L.append("")
    L.append("Time from `corral launch` until the world has every process matched and ready (lockstep, "
             "generated scenarios):")
    L.append("")
    L.append("| hunters | processes | simple discovery | discovery server |")
    L.append("|---|---|---|---|")
    by = {}
    for n, procs, mode, ready, rc in match:
        by.setdefault((n, procs), {})[mode] = ("%.1f s" % ready) if ready is not None else "not within 120 s (exit %d)" % rc
    for (n, procs), v in sorted(by.items()):
        L.append("| %d | %d | %s | %s |" % (n, procs, v.get("simple", "-"), v.get("discovery server", "-")))
    L.append("")
    L.append("Resident memory (VmRSS, MiB) per process, sampled 2 s into each realtime run:")
    L.append("")
    L.append("| hunter processes | world | decision | target | vehicle (mean, max) |")
    L.append("|---|---|---|---|---|")
    for n in sizes:
        r = rss_all.get(n, {})

        def one(role):
            v = r.get(role)
            return "%.1f" % v[0] if v else "-"
        veh = r.get("vehicle")
        vs = "%.1f, %.1f" % (sum(veh) / len(veh), max(veh)) if veh else "-"
        L.append("| %d | %s | %s | %s | %s |" % (n, one("world"), one("decision"), one("target"), vs))
    text = "\n".join(L) + "\n"
    print(text)

    if a.write and not a.no_write:
        path = os.path.join(ROOT, "docs", "BENCHMARKS.md")
        doc = open(path).read() if os.path.exists(path) else "# Benchmarks\n"
        section = (BEGIN + "\n## Performance at scale (issue 6)\n\n```sh\n/usr/bin/python3 deploy/bench-perf.py --write"
                   "  # about 5 minutes; --quick for a smoke run; without --write: print only\n```\n\n" + text + END)
        if BEGIN in doc and END in doc:
            doc = doc[:doc.index(BEGIN)] + section + doc[doc.index(END) + len(END):]
        else:
            doc = doc.rstrip("\n") + "\n\n" + section + "\n"
        tmp = path + ".tmp"
        with open(tmp, "w") as f:
            f.write(doc)
        os.replace(tmp, path)
        print("bench-perf: wrote the table into %s" % path)
    return check(realtime) if a.check else 0


TICK_MS = 100.0  # the generated scenarios' dt 0.1 s


def realtime_runs(corral, sizes, first_domain):
    """One realtime launch per size; returns the rows of realtime_table and the RSS by size."""
    realtime, rss_all = [], {}
    dom = first_domain
    with tempfile.TemporaryDirectory() as d:
        for n in sizes:
            progress("realtime, %d hunter processes" % n)
            path = generate(corral, n, d)
            od = os.path.join(d, "rt-%d" % n)
            rc, ready, rss, used = launch(corral, path, dom, od, "realtime",
                                          ["--discovery-server", "auto", "--nice", "-20", "--startup-timeout", "240"],
                                          600, sample_rss=True)
            dom = used + 1
            r = result(od)
            if r:
                ru = r["run"]
                lat = ru.get("loop_latency_ms", {})
                commands = ru.get("commands_due") or r["ticks"] * (n + 1)
                realtime.append((n, n + 3, r["captured"], r.get("capture_time"), lat.get("p50"), lat.get("p99"),
                                 lat.get("max"), ru["late_commands"], ru["missing_commands"], commands))
            else:
                realtime.append((n, n + 3, None, None, None, None, None, None, None, None))
            rss_all[n] = rss
    return realtime, rss_all


def realtime_table(realtime):
    L = ["Realtime control loop (generated scenarios, dt 0.1 s = 10 Hz, `corral launch --clock realtime "
         "--discovery-server auto --nice -20`); latency = the world writes an observation until that tick's "
         "command is back at the world; kept = late + missing under 1 % of the commands due and p99 under "
         "the tick:", "",
         "| hunter processes | processes | captured | capture time | p50 | p99 | max | late + missing commands | kept |",
         "|---|---|---|---|---|---|---|---|---|"]
    for n, procs, cap, ct, p50, p99, mx, late, miss, cmds in realtime:
        if cap is None:
            L.append("| %d | %d | run failed | | | | | | no |" % (n, procs))
            continue
        L.append("| %d | %d | %s | %.2f s | %.1f ms | %.1f ms | %.1f ms | %d + %d of %d (%.2f %%) | %s |" %
                 (n, procs, "yes" if cap else "no", ct or 0, p50, p99, mx, late, miss, cmds,
                  100.0 * (late + miss) / cmds, "yes" if kept(late, miss, cmds, p99) else "NO"))
    return L


def kept(late, miss, cmds, p99):
    return 100 * (late + miss) < cmds and p99 is not None and p99 < TICK_MS


def check(realtime):
    """--check: 1 when a realtime run failed, did not capture or did not keep its tick."""
    bad = [r[0] for r in realtime if r[2] is None or not r[2] or not kept(r[7], r[8], r[9], r[5])]
    if bad:
        print("bench-perf: --check: the realtime run(s) of %s hunters did not capture or keep the tick"
              % ", ".join(map(str, bad)), file=sys.stderr)
        return 1
    print("bench-perf: --check: every realtime run captured and kept its tick", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
