#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Does recording stall the control loop? `corral launch` of the default scenario with and
without --record, alternated in the same run, so that the machine's load hits both alike.

  /usr/bin/python3 bench/record_overhead.py build/bin/corral [PAIRS] [--realtime]

Lockstep: run.ticks_per_s of result.json (the recorder is one more process on the same
cores; nothing waits for it after tick 0). --realtime adds one pair of realtime runs and
compares run.loop_latency_ms (observation sent -> that tick's command back at the world).
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile


def launch(corral, record, clock, domain):
    with tempfile.TemporaryDirectory() as d:
        cmd = [corral, "launch", "--clock", clock, "--domain", str(domain), "--out", d, "-q"]
        if record:
            cmd.append("--record")
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, timeout=600)
        with open(os.path.join(d, "result.json")) as f:
            return json.load(f)["run"]


def main():
    corral = sys.argv[1]
    pairs = int(sys.argv[2]) if len(sys.argv) > 2 and sys.argv[2].isdigit() else 5
    domain = 200 + os.getpid() % 30
    plain, rec = [], []
    for _ in range(pairs):
        plain.append(launch(corral, False, "lockstep", domain)["ticks_per_s"])
        rec.append(launch(corral, True, "lockstep", domain)["ticks_per_s"])
    mp, mr = statistics.median(plain), statistics.median(rec)
    print("lockstep ticks/s, median of %d: without --record %.0f, with %.0f: ratio %.2f" % (pairs, mp, mr, mr / mp))
    print("  without: %s" % " ".join("%.0f" % x for x in plain))
    print("  with:    %s" % " ".join("%.0f" % x for x in rec))
    if "--realtime" in sys.argv:
        ra = launch(corral, False, "realtime", domain)
        rb = launch(corral, True, "realtime", domain)
        a, b = ra["loop_latency_ms"], rb["loop_latency_ms"]
        print("realtime loop latency ms (p50 / p99 / max): without %.2f / %.2f / %.2f, with %.2f / %.2f / %.2f" %
              (a["p50"], a["p99"], a["max"], b["p50"], b["p99"], b["max"]))
        print("realtime missing / late commands: without %d / %d, with %d / %d" %
              (ra["missing_commands"], ra["late_commands"], rb["missing_commands"], rb["late_commands"]))


if __name__ == "__main__":
    main()
