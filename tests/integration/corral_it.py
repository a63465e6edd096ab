#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Multi-process integration tests of corral (run by CTest, each on its own DDS domain).

Usage: corral_it.py CORRAL_BIN TEST DOMAIN [ARGS...]
Every test waits on events (a line of output, a process exit), never on a fixed sleep,
with bounded timeouts; every child is reaped and /dev/shm is checked to be left clean.
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

OUTCOME_SKIP = {"run"}


def shm_entries():
    try:
        return {n for n in os.listdir("/dev/shm") if n.startswith(("fastrtps_", "fast_datasharing", "sem.fastrtps_"))}
    except FileNotFoundError:
        return set()


def fail(msg):
    print("FAIL: " + msg, flush=True)
    sys.exit(1)


def run(cmd, timeout):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout)
    return p.returncode, p.stdout


def leftovers(domain):
    """corral processes of this test's domain still alive."""
    out = subprocess.run(["pgrep", "-af", "corral .*--domain %d( |$)" % domain], stdout=subprocess.PIPE, text=True).stdout
    return [l for l in out.splitlines() if "corral_it.py" not in l]


def outcome(path):
    with open(os.path.join(path, "result.json")) as f:
        r = json.load(f)
    return {k: v for k, v in r.items() if k not in OUTCOME_SKIP}, r


def test_equal(corral, domain, scenario, extra=()):
    """corral launch --clock lockstep equals corral sim: outcome keys and CSV bytes.
    `extra` (e.g. --strategy contract_net) is passed to both."""
    extra = list(extra)
    with tempfile.TemporaryDirectory() as d:
        a, b = os.path.join(d, "sim"), os.path.join(d, "launch")
        rc_sim, out_sim = run([corral, "sim", scenario, "--out", a] + extra, 300)
        rc_l, out_l = run([corral, "launch", scenario, "--clock", "lockstep", "--domain", str(domain), "--out", b, "-q"]
                          + extra, 600)
        if rc_l not in (0, 1):
            fail("launch exited %d:\n%s" % (rc_l, out_l[-3000:]))
        if rc_sim != rc_l:
            fail("exit status: sim %d, launch %d" % (rc_sim, rc_l))
        oa, _ = outcome(a)
        ob, rb = outcome(b)
        if oa != ob:
            diff = {k: (oa.get(k), ob.get(k)) for k in set(oa) | set(ob) if oa.get(k) != ob.get(k)}
            fail("outcomes differ: %s" % json.dumps(diff)[:2000])
        ca = open(os.path.join(a, "trajectory.csv"), "rb").read()
        cb = open(os.path.join(b, "trajectory.csv"), "rb").read()
        if ca != cb:
            la, lb = ca.splitlines(), cb.splitlines()
            first = next((i for i in range(min(len(la), len(lb))) if la[i] != lb[i]), min(len(la), len(lb)))
            fail("trajectory CSVs differ first at line %d:\n sim:    %s\n launch: %s" %
                 (first + 1, la[first] if first < len(la) else b"(end)", lb[first] if first < len(lb) else b"(end)"))
        if extra and ob.get("strategy") not in extra:
            fail("the run used strategy %s, not the one asked for (%s)" % (ob.get("strategy"), extra))
        print("ok: %s %s: %d ticks, captured=%s, CSV %d bytes identical, %.0f ticks/s" %
              (os.path.basename(scenario), " ".join(extra), ob["ticks"], ob["captured"], len(ca),
               rb["run"].get("ticks_per_s", 0)))


def test_realtime(corral, domain):
    """corral launch (realtime) captures the default with 0 collisions and reports latency."""
    with tempfile.TemporaryDirectory() as d:
        rc, out = run([corral, "launch", "--clock", "realtime", "--domain", str(domain), "--out", d, "-q"], 300)
        o, r = outcome(d)
        if rc != 0 or not o["captured"] or o["collisions"] != 0:
            fail("realtime run: exit %d, captured %s, collisions %s\n%s" % (rc, o["captured"], o["collisions"], out[-2000:]))
        lat = r["run"].get("loop_latency_ms")
        if not lat or "p50" not in lat or "p99" not in lat:
            fail("no loop latency p50/p99 under run: %s" % json.dumps(r["run"])[:1000])
        print("ok: captured at %.2f s; loop latency p50 %.3f ms, p99 %.3f ms; late %d, missing %d" %
              (o["capture_time"], lat["p50"], lat["p99"], r["run"]["late_commands"], r["run"]["missing_commands"]))


def in_neighbours(scenario_json):
    """Hunter id -> set of senders, from the resolved scenario in run.json."""
    topo = scenario_json["topology"]
    ids = [h["id"] for h in scenario_json["hunters"]]
    edges = set()
    for a, b in topo["links"]:
        edges.add((a, b))
        edges.add((b, a))
    for e in topo.get("edges", []):
        edges.add((e["from"], e["to"]))
    return {i: {f for (f, t) in edges if t == i} for i in ids}


def test_chain(corral, domain, scenario):
    """A directed chain: from DDS-level counters, no hunter received a non-neighbour's sample."""
    with tempfile.TemporaryDirectory() as d:
        rc, out = run([corral, "launch", scenario, "--clock", "lockstep", "--domain", str(domain), "--out", d, "-q"], 300)
        if rc not in (0, 1):
            fail("launch exited %d:\n%s" % (rc, out[-2000:]))
        _, r = outcome(d)
        with open(os.path.join(d, "run.json")) as f:
            scen = json.load(f)["scenario"]
        want = in_neighbours(scen)
        procs = r["run"]["processes"]
        for h, senders in want.items():
            rep = procs.get("vehicle-%d" % h)
            if rep is None:
                fail("no report from vehicle %d" % h)
            got = {int(k) for k, n in rep["received_from"].items() if n > 0}
            readers = set(rep["readers"])
            if got - senders:
                fail("hunter %d received samples from non-neighbours %s" % (h, sorted(got - senders)))
            if readers != senders:
                fail("hunter %d has readers on %s, in-neighbours are %s" % (h, sorted(readers), sorted(senders)))
            if senders and got != senders:
                fail("hunter %d received nothing from in-neighbours %s" % (h, sorted(senders - got)))
            print("ok: hunter %d: in-neighbours %s, samples taken from %s" %
                  (h, sorted(senders), {k: v for k, v in rep["received_from"].items()}))


def test_age(corral, domain, scenario):
    """Delivered sample age equals the edge delay in ticks, before and after an edge event."""
    with tempfile.TemporaryDirectory() as d:
        rc, out = run([corral, "launch", scenario, "--clock", "lockstep", "--domain", str(domain), "--out", d, "-q"], 300)
        if rc not in (0, 1):
            fail("launch exited %d:\n%s" % (rc, out[-2000:]))
        _, r = outcome(d)
        with open(os.path.join(d, "run.json")) as f:
            scen = json.load(f)["scenario"]
        dt = scen["dt"]
        event = scen["events"][0]
        k0 = int(-(-round(event["at"] / dt * 1e9) // 10**9))  # ceil(at / dt)
        before = max(1, round(scen["topology"]["delay"] / dt))
        after = max(1, round(event["edge"]["delay"] / dt))
        ages = r["run"]["processes"]["vehicle-2"]["sample_age_ticks"]["1"]
        ages = {int(a): n for a, n in ages.items()}
        if set(ages) != {before, after}:
            fail("ages seen on 1 -> 2: %s, expected only %d (before tick %d) and %d (after)" % (ages, before, k0, after))
        # Every sample sent before k0 (ticks 0..k0-1) is delivered at the old age.
        if ages[before] != k0:
            fail("%d samples at age %d, expected %d (sent at ticks 0..%d)" % (ages[before], before, k0, k0 - 1))
        other = r["run"]["processes"]["vehicle-2"]["sample_age_ticks"]["3"]
        if {int(a) for a in other} != {before}:
            fail("edge 3 -> 2 ages %s, expected only %d" % (other, before))
        print("ok: edge 1 -> 2 ages %s (event at tick %d); edge 3 -> 2 ages %s" % (ages, k0, other))


def test_sigkill(corral, domain):
    """SIGKILL of one hunter mid-run: the launcher names it within 2 s, exits 3, no orphans."""
    shm0 = shm_entries()
    with tempfile.TemporaryDirectory() as d:
        p = subprocess.Popen([corral, "launch", "--clock", "realtime", "--domain", str(domain), "--out", d],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        started = False
        deadline = time.time() + 120
        lines = []
        while time.time() < deadline:
            line = p.stdout.readline()
            if not line:
                break
            lines.append(line)
            if "started at tick 0" in line:
                started = True
                break
        if not started:
            p.kill()
            p.wait()
            fail("the run never started:\n" + "".join(lines[-30:]))
        pid = int(subprocess.run(["pgrep", "-f", "corral vehicle --id 3 --domain %d( |$)" % domain],
                                 stdout=subprocess.PIPE, text=True).stdout.split()[0])
        t0 = time.time()
        os.kill(pid, signal.SIGKILL)
        reported = None
        for line in p.stdout:
            lines.append(line)
            if reported is None and "vehicle 3" in line and "signal 9" in line:
                reported = time.time() - t0
        rc = p.wait(timeout=60)
        if reported is None:
            fail("the launcher did not name the dead hunter:\n" + "".join(lines[-30:]))
        if reported > 2.0:
            fail("reported after %.2f s (limit 2 s)" % reported)
        if rc != 3:
            fail("launcher exit status %d, expected 3" % rc)
        left = leftovers(domain)
        if left:
            fail("processes left behind: %s" % left)
        new_shm = shm_entries() - shm0
        if new_shm:
            fail("/dev/shm left with %s" % sorted(new_shm))
        print("ok: vehicle 3 (pid %d) SIGKILLed; reported after %.3f s; exit 3; no orphan, /dev/shm clean" % (pid, reported))


def test_capture(corral, domain, scenario):
    """A shipped scenario captures with 0 collisions on its own seed (exit 0)."""
    with tempfile.TemporaryDirectory() as d:
        rc, out = run([corral, "sim", scenario, "--out", d, "--json"], 300)
        o, _ = outcome(d)
        if rc != 0 or not o["captured"] or o["collisions"] != 0:
            fail("%s: exit %d, captured %s, collisions %s" % (scenario, rc, o["captured"], o["collisions"]))
        last = json.loads(out.strip().splitlines()[-1])
        if {k: v for k, v in last.items() if k != "run"} != o:
            fail("--json's last line differs from result.json")
        print("ok: %s captured at %.2f s, 0 collisions" % (os.path.basename(scenario), o["capture_time"]))


def test_determinism(corral, domain, scenario):
    """Same scenario and seed: same outcome and byte-identical CSV; a batch is the same with -j 1 and -j 2."""
    with tempfile.TemporaryDirectory() as d:
        outs = []
        for n in range(2):
            path = os.path.join(d, "run%d" % n)
            run([corral, "sim", scenario, "--out", path], 300)
            outs.append((outcome(path)[0], open(os.path.join(path, "trajectory.csv"), "rb").read()))
        if outs[0] != outs[1]:
            fail("two runs of the same scenario and seed differ")
        batches = []
        for j in ("1", "2"):
            path = os.path.join(d, "batch-j" + j)
            rc, out = run([corral, "sim", scenario, "--trials", "24", "-j", j, "--out", path], 600)
            if rc != 0:
                fail("batch -j %s exited %d" % (j, rc))
            with open(os.path.join(path, "batch.json")) as f:
                b = json.load(f)
            batches.append(([{k: v for k, v in t.items() if k != "run"} for t in b["trials"]], b["summary"]))
        if batches[0] != batches[1]:
            fail("the batch differs between -j 1 and -j 2")
        rc, _ = run([corral, "sim", scenario, "--trial", "5", "--out", os.path.join(d, "t5")], 300)
        alone = outcome(os.path.join(d, "t5"))[0]
        in_batch = {k: v for k, v in batches[0][0][5].items() if k != "trial"}
        if rc not in (0, 1) or alone != in_batch:
            fail("--trial 5 alone differs from trial 5 of the batch")
        print("ok: identical reruns (CSV %d bytes); batch of 24 equal with -j 1 and -j 2; --trial 5 equals the batch's" %
              len(outs[0][1]))


def test_generate(corral, domain, sizes):
    """corral scenario generate: for each N, the file loads strictly (corral check), the
    same options give the same bytes, and the oracle captures without collision."""
    with tempfile.TemporaryDirectory() as d:
        for n in sizes:
            path = os.path.join(d, "gen-%s.yaml" % n)
            args = [corral, "scenario", "generate", "--hunters", n, "--obstacles", "3", "--seed", "7"]
            rc, out = run(args + ["--out", path], 60)
            if rc != 0:
                fail("generate --hunters %s exited %d: %s" % (n, rc, out[-1000:]))
            rc2, again = run(args, 60)
            if rc2 != 0 or again != open(path).read():
                fail("generate --hunters %s: not the same text twice" % n)
            rc, out = run([corral, "check", path], 60)
            if rc != 0:
                fail("corral check rejects the generated %s-hunter scenario: %s" % (n, out[-1000:]))
            out_dir = os.path.join(d, "run-%s" % n)
            rc, out = run([corral, "sim", path, "--out", out_dir, "--no-csv"], 300)
            o, _ = outcome(out_dir)
            if rc != 0 or not o["captured"] or o["collisions"] != 0:
                fail("generated %s hunters: exit %d, captured %s, collisions %s" % (n, rc, o["captured"], o["collisions"]))
            print("ok: %s hunters: checked, captured at %.2f s, 0 collisions" % (n, o["capture_time"]))


def test_scale(corral, domain, hunters):
    """N hunter processes (a generated scenario, dt 0.1 s: 10 Hz control) capture in
    realtime through corral launch, with under 1 % of the commands late or missing."""
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "scale.yaml")
        rc, out = run([corral, "scenario", "generate", "--hunters", hunters, "--obstacles", "4", "--seed", "1",
                       "--dt", "0.1", "--out", path], 60)
        if rc != 0:
            fail("generate exited %d: %s" % (rc, out[-1000:]))
        out_dir = os.path.join(d, "run")
        rc, out = run([corral, "launch", path, "--clock", "realtime", "--domain", str(domain), "--out", out_dir, "-q",
                       "--discovery-server", "auto", "--nice", "-20", "--startup-timeout", "240"], 500)
        if rc not in (0, 1):
            fail("launch exited %d:\n%s" % (rc, out[-3000:]))
        o, r = outcome(out_dir)
        ru = r["run"]
        commands = o["ticks"] * (int(hunters) + 1)
        bad = ru["late_commands"] + ru["missing_commands"]
        lat = ru.get("loop_latency_ms", {})
        if not o["captured"] or o["collisions"] != 0:
            fail("%s hunters: captured %s, collisions %s" % (hunters, o["captured"], o["collisions"]))
        if bad >= 0.01 * commands:
            fail("%s hunters: %d late + %d missing of %d commands (>= 1 %%); by tick %s; latency %s" %
                 (hunters, ru["late_commands"], ru["missing_commands"], commands,
                  json.dumps(ru.get("missing_commands_by_tick", {}))[:500], lat))
        print("ok: %s hunter processes captured at %.2f s in realtime; %d late, %d missing of %d commands; "
              "loop latency p50 %.1f ms, p99 %.1f ms, max %.1f ms" %
              (hunters, o["capture_time"], ru["late_commands"], ru["missing_commands"], commands,
               lat.get("p50", 0), lat.get("p99", 0), lat.get("max", 0)))


def test_bad_input(corral, domain, bad_dir):
    """Every bad scenario: exit 2, one FILE:LINE:COLUMN line, and nothing written."""
    files = sorted(f for f in os.listdir(bad_dir) if f.endswith(".yaml"))
    with tempfile.TemporaryDirectory() as d:
        for f in files:
            out_dir = os.path.join(d, f)
            rc, out = run([corral, "sim", os.path.join(bad_dir, f), "--out", out_dir], 60)
            if rc != 2:
                fail("%s: exit %d, expected 2" % (f, rc))
            if os.path.exists(out_dir):
                fail("%s: the output folder was created" % f)
            line = out.strip().splitlines()[-1]
            if ":" not in line or f not in line and "rules" not in line:
                fail("%s: message does not name the file: %s" % (f, line))
    print("ok: %d bad scenarios: exit 2, nothing written" % len(files))


def main():
    corral, test, domain = sys.argv[1], sys.argv[2], int(sys.argv[3])
    args = sys.argv[4:]
    shm0 = shm_entries()
    try:
        {"equal": lambda: test_equal(corral, domain, args[0], args[1:]),
         "generate": lambda: test_generate(corral, domain, args),
         "scale": lambda: test_scale(corral, domain, args[0]),
         "realtime": lambda: test_realtime(corral, domain),
         "chain": lambda: test_chain(corral, domain, args[0]),
         "age": lambda: test_age(corral, domain, args[0]),
         "sigkill": lambda: test_sigkill(corral, domain),
         "capture": lambda: test_capture(corral, domain, args[0]),
         "determinism": lambda: test_determinism(corral, domain, args[0]),
         "bad_input": lambda: test_bad_input(corral, domain, args[0])}[test]()
    finally:
        left = leftovers(domain)
        for l in left:
            try:
                os.kill(int(l.split()[0]), signal.SIGKILL)
            except (ProcessLookupError, ValueError):
                pass
    if leftovers(domain):
        fail("processes left behind")
    new_shm = shm_entries() - shm0
    if new_shm:
        fail("/dev/shm left with %s" % sorted(new_shm))


if __name__ == "__main__":
    main()
