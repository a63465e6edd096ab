#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""What recording costs a large lockstep run: ticks/s of `corral launch --clock lockstep`
of a generated N-hunter scenario without recording and with `--record --format F` for each
F asked for, alternated round by round (so that the shared machine's load hits every
variant alike), and the bytes each format takes per tick and hunter.

  /usr/bin/python3 bench/record_cost.py build/bin/corral [--hunters 64] [--rounds 5]
      [--formats mcap,sqlite] [--duration 20]

Prints the CPU model (lscpu), the load average, each run's ticks/s (result.json
run.ticks_per_s), the medians, the ratio of each format's median to the median without
recording, and the file sizes. Every launch uses a discovery server (`--discovery-server
auto`: simple discovery does not match 67 processes in time on 2 cores, docs/BENCHMARKS.md).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

FILES = {"mcap": ["run.mcap"], "sqlite": ["run.db"], "both": ["run.db", "run.mcap"]}


def cpu_model():
    try:
        out = subprocess.run(["lscpu"], stdout=subprocess.PIPE, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return "unknown (no lscpu)"
    fields = dict(line.split(":", 1) for line in out.splitlines() if ":" in line)
    model = fields.get("Model name", "unknown").strip()
    return "%s, %s CPUs" % (model, fields.get("CPU(s)", "?").strip())


def launch(corral, scenario, fmt, duration):
    """One lockstep run: (ticks/s, ticks, {file: bytes})."""
    with tempfile.TemporaryDirectory() as d:
        # capture.hold 60 s: the run lasts `duration` whatever the hunt does (a capture would
        # end it after a few seconds, too short to time).
        cmd = [corral, "launch", scenario, "--clock", "lockstep", "--discovery-server", "auto", "--out", d, "-q",
               "--set", "duration=%g" % duration, "--set", "capture.hold=60"]
        if fmt:
            cmd += ["--record", "--format", fmt]
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=1800)
        if p.returncode not in (0, 1):
            sys.exit("record_cost: %s exited %d:\n%s" % (" ".join(cmd), p.returncode, p.stdout[-3000:]))
        with open(os.path.join(d, "result.json")) as f:
            result = json.load(f)
        sizes = {f: os.path.getsize(os.path.join(d, f)) for f in FILES.get(fmt, [])}
        return result["run"]["ticks_per_s"], result["ticks"], sizes


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("corral")
    ap.add_argument("--hunters", type=int, default=64)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--formats", default="mcap,sqlite")
    ap.add_argument("--duration", type=float, default=20.0, help="the run's duration, s (dt 0.1 s)")
    a = ap.parse_args()
    formats = [f for f in a.formats.split(",") if f]
    with tempfile.TemporaryDirectory() as d:
        scenario = os.path.join(d, "gen-%d.yaml" % a.hunters)
        p = subprocess.run([a.corral, "scenario", "generate", "--hunters", str(a.hunters), "--obstacles", "4",
                            "--seed", "1", "--dt", "0.1", "--out", scenario], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
        if p.returncode != 0:
            sys.exit("record_cost: scenario generate failed: " + p.stdout)
        print("CPU: %s; load average at the start %.1f" % (cpu_model(), os.getloadavg()[0]))
        print("%d hunters, lockstep, %g s runs, %d rounds of: none, %s" % (a.hunters, a.duration, a.rounds,
                                                                          ", ".join(formats)), flush=True)
        variants = [""] + formats
        rate = {v: [] for v in variants}
        sizes = {v: [] for v in variants}
        ticks = None
        for r in range(a.rounds):
            order = variants if r % 2 == 0 else variants[::-1]
            for v in order:
                tps, ticks, sz = launch(a.corral, scenario, v, a.duration)
                rate[v].append(tps)
                sizes[v].append(sz)
                print("  round %d %-6s %7.1f ticks/s %s" % (r + 1, v or "none", tps,
                                                           " ".join("%s %d B" % kv for kv in sz.items())),
                      flush=True)
        print("load average at the end %.1f" % os.getloadavg()[0])
        base = statistics.median(rate[""])
        print("median ticks/s without recording: %.1f (%s)" % (base, " ".join("%.1f" % x for x in rate[""])))
        for v in formats:
            m = statistics.median(rate[v])
            print("median ticks/s with --record --format %s: %.1f (%s): ratio %.3f (%+.1f %%)" %
                  (v, m, " ".join("%.1f" % x for x in rate[v]), m / base, (m / base - 1) * 100))
            for f in FILES[v]:
                b = statistics.median(s[f] for s in sizes[v])
                # result.json's ticks: the states recorded (tick 0 .. the last tick).
                print("  %s: %d bytes, %.1f bytes per tick and hunter (%d ticks, %d hunters)" %
                      (f, b, b / (ticks * a.hunters), ticks, a.hunters))


if __name__ == "__main__":
    main()
