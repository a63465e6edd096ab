#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Integration tests of recording, export, replay and plotting (docs/RECORDING.md).

Usage: record_it.py CORRAL_BIN TEST DOMAIN [ARGS...]
Like corral_it.py: each test on its own DDS domain, waiting on events with bounded
timeouts, reaping every child and checking /dev/shm is left clean.
"""
import csv
import json
import math
import os
import signal
import sqlite3
import struct
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from corral_it import claim_domain, fail, leftovers, outcome, run, shm_entries  # noqa: E402

# The query of docs/RECORDING.md, verbatim: each hunter's final distance to the target.
FINAL_DISTANCE_SQL = """
SELECT h.vid AS hunter,
       sqrt((h.x - t.x) * (h.x - t.x) + (h.y - t.y) * (h.y - t.y)) AS final_distance_m
FROM truth AS h JOIN truth AS t ON t.tick = h.tick AND t.vid = 0
WHERE h.tick = (SELECT max(tick) FROM truth) AND h.vid <> 0
ORDER BY h.vid
"""

PNG_SIG = b"\x89PNG\r\n\x1a\n"
RECORDING_MD = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "docs", "RECORDING.md")


def documented_query(comment):
    """The SQL statement that follows `-- COMMENT` in docs/RECORDING.md, as printed there
    (up to its semicolon): the test runs what a reader would type."""
    text = open(RECORDING_MD).read()
    at = text.index("-- " + comment)
    body = text[text.index("\n", at) + 1:]
    return body[:body.index(";") + 1]


def final_distances_from_csv(path):
    """Hunter id -> distance to the target at the last tick, from trajectory.csv, with the
    same floating-point operations as the SQL query."""
    rows = list(csv.DictReader(open(path, newline="")))
    last = max(int(r["tick"]) for r in rows)
    at = {int(r["id"]): (float(r["x"]), float(r["y"])) for r in rows if int(r["tick"]) == last}
    tx, ty = at[0]
    return {vid: math.sqrt((x - tx) * (x - tx) + (y - ty) * (y - ty)) for vid, (x, y) in at.items() if vid != 0}


def check_png(path, min_w=400, min_h=300):
    with open(path, "rb") as f:
        head = f.read(24)
    if len(head) < 24 or head[:8] != PNG_SIG or head[12:16] != b"IHDR":
        fail("%s: not a PNG" % path)
    w, h = struct.unpack(">II", head[16:24])
    if w < min_w or h < min_h:
        fail("%s: %dx%d, too small" % (path, w, h))
    if os.path.getsize(path) < 10000:
        fail("%s: %d bytes, too small to hold a figure" % (path, os.path.getsize(path)))
    return w, h


def check_plots(corral, run_path, out_dir):
    rc, out = run([corral, "plot", run_path, "--out", out_dir], 300)
    if rc != 0:
        fail("corral plot %s exited %d:\n%s" % (run_path, rc, out[-2000:]))
    for k in ("trajectories", "xy", "controls", "stages", "distances"):
        check_png(os.path.join(out_dir, k + ".png"))


def table_rows(db, sql):
    con = sqlite3.connect(db)
    try:
        return con.execute(sql).fetchall()
    finally:
        con.close()


def launch_recorded(corral, domain, d):
    """corral launch --record of the default scenario in lockstep into d/launch; returns
    the output folder and its run.db."""
    out = os.path.join(d, "launch")
    rc, log = run([corral, "launch", "--clock", "lockstep", "--record", "--domain", str(domain), "--out", out, "-q"], 600)
    if rc != 0:
        fail("launch --record exited %d:\n%s" % (rc, log[-3000:]))
    return out, os.path.join(out, "run.db")


def test_record_query(corral, domain):
    """launch --record (lockstep, default scenario): the documented SQL query gives each
    hunter's final distance equal to trajectory.csv's; export reproduces trajectory.csv
    byte for byte; the result table holds result.json; plot writes every figure from the
    recording and from a corral sim folder (with its decision.csv)."""
    before = shm_entries()
    with tempfile.TemporaryDirectory() as d:
        out, db = launch_recorded(corral, domain, d)
        if not os.path.exists(db):
            fail("no run.db in the launch output folder")
        if os.path.exists(db + "-wal") and os.path.getsize(db + "-wal") > 0:
            fail("the recorder did not close its database cleanly (a -wal file is left)")
        got = {vid: dist for vid, dist in table_rows(db, FINAL_DISTANCE_SQL)}
        want = final_distances_from_csv(os.path.join(out, "trajectory.csv"))
        if got != want:
            fail("final distances: SQL %s, trajectory.csv %s" % (got, want))
        exp = os.path.join(d, "csv")
        rc, log = run([corral, "export", db, "--out", exp], 120)
        if rc != 0:
            fail("export exited %d: %s" % (rc, log))
        a = open(os.path.join(out, "trajectory.csv"), "rb").read()
        b = open(os.path.join(exp, "trajectory.csv"), "rb").read()
        if a != b:
            fail("exported trajectory.csv differs from the world's (%d vs %d bytes)" % (len(b), len(a)))
        for t in ("truth", "observation", "command", "shared_state", "decision", "decision_hunter", "scenario",
                  "result", "status", "report", "control", "meta"):
            if not os.path.exists(os.path.join(exp, t + ".csv")):
                fail("export wrote no %s.csv" % t)
        o, r = outcome(out)
        # The stage-time query of docs/RECORDING.md gives result.json's stage_time (one
        # definition: ticks 0 .. k_end - 1, each dt to the stage that steered it).
        sql = documented_query("time in each stage (s)")
        by_stage = {stage: secs for stage, secs in table_rows(db, sql)}
        want = {k: v for k, v in o["stage_time"].items() if v}
        if set(by_stage) != set(want) or any(abs(by_stage[k] - want[k]) > 1e-9 for k in want):
            fail("the documented stage-time query gives %s, result.json %s" % (by_stage, o["stage_time"]))
        res = json.loads(table_rows(db, "SELECT json FROM result")[0][0])
        if {k: v for k, v in res.items() if k != "run"} != o:
            fail("the result table differs from result.json")
        cap, ticks = table_rows(db, "SELECT captured, ticks FROM result")[0]
        if cap != int(o["captured"]) or ticks != o["ticks"]:
            fail("result columns: captured %s ticks %s, result.json %s %s" % (cap, ticks, o["captured"], o["ticks"]))
        # Every topic is there in full: one observation and one command per vehicle and
        # tick before the last; one decision per tick (the decision process also decides
        # the last tick, whose output steers nothing).
        k_end = o["ticks"] - 1
        n_veh = len(json.load(open(os.path.join(out, "run.json")))["scenario"]["hunters"]) + 1
        for table, want_n in (("observation", k_end * n_veh), ("command", k_end * n_veh),
                              ("truth", (k_end + 1) * n_veh)):
            n = table_rows(db, "SELECT count(*) FROM %s" % table)[0][0]
            if n != want_n:
                fail("%s: %d rows, expected %d" % (table, n, want_n))
        # The decision of tick k_end (it steers nothing) races with the decision process's
        # exit on `finish`: ticks 0 .. k_end - 1 must all be there, k_end may be.
        dticks = [r[0] for r in table_rows(db, "SELECT tick FROM decision ORDER BY tick")]
        if dticks[:k_end] != list(range(k_end)) or len(dticks) not in (k_end, k_end + 1):
            fail("decision ticks: %d rows, %s .. %s; expected 0 .. %d" % (len(dticks), dticks[:1], dticks[-1:], k_end - 1))
        complete = table_rows(db, "SELECT value FROM meta WHERE key='complete'")[0][0]
        if complete != "1":
            fail("meta.complete = %s" % complete)
        check_plots(corral, db, os.path.join(d, "plots-db"))
        sim = os.path.join(d, "sim")
        rc, log = run([corral, "sim", "--out", sim], 300)
        if rc != 0:
            fail("corral sim exited %d" % rc)
        check_plots(corral, sim, os.path.join(d, "plots-sim"))
        # The oracle's decision.csv equals the recorded decision table (stage and strengths).
        exp_sim = os.path.join(d, "csv-sim")
        rc, log = run([corral, "export", sim, "--out", exp_sim], 120)
        if rc != 0:
            fail("export of a sim folder exited %d: %s" % (rc, log))
        if open(os.path.join(exp_sim, "trajectory.csv"), "rb").read() != open(os.path.join(sim, "trajectory.csv"), "rb").read():
            fail("export of a sim folder does not reproduce its trajectory.csv")
        cols = lambda p: [r[:6] for r in csv.reader(open(p, newline=""))]  # noqa: E731
        oracle_dec = cols(os.path.join(exp_sim, "decision.csv"))
        if len(oracle_dec) != k_end + 1 or oracle_dec != cols(os.path.join(exp, "decision.csv"))[:k_end + 1]:  # header + 0..k_end-1
            fail("the oracle's decision.csv differs from the recorded decision table")
    if leftovers(domain):
        fail("processes left: %s" % leftovers(domain))
    if shm_entries() - before:
        fail("/dev/shm entries left: %s" % (shm_entries() - before))
    print("ok: recorded %d truth rows; SQL final distances == trajectory.csv: %s" %
          ((k_end + 1) * n_veh, {k: round(v, 4) for k, v in got.items()}))


def wait_for(pred, timeout, what):
    until = time.monotonic() + timeout
    while time.monotonic() < until:
        v = pred()
        if v:
            return v
        time.sleep(0.05)
    fail("timed out after %d s waiting for %s" % (timeout, what))


def count_truth(db):
    try:
        con = sqlite3.connect("file:%s?mode=ro" % db, uri=True, timeout=1)
        try:
            return con.execute("SELECT count(*) FROM truth").fetchone()[0]
        finally:
            con.close()
    except sqlite3.Error:
        return 0


def test_record_sigkill(corral, domain):
    """SIGKILL of a standalone recorder mid-run (realtime): the database opens, passes
    integrity_check and holds every tick up to the last commit, from tick 0, no gaps."""
    before = shm_entries()
    with tempfile.TemporaryDirectory() as d:
        db = os.path.join(d, "cut.db")
        rec = subprocess.Popen([corral, "record", "--domain", str(domain), "--out", db], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
        launch = subprocess.Popen([corral, "launch", "--clock", "realtime", "--domain", str(domain), "--out",
                                   os.path.join(d, "run"), "-q"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  text=True)
        try:
            # Some 60 ticks (3 s of a realtime run) committed, then the kill.
            def enough():
                if launch.poll() is not None or rec.poll() is not None:
                    fail("a process ended before 60 ticks were recorded: launch %s, recorder %s\n%s\n%s" %
                         (launch.poll(), rec.poll(), launch.communicate()[0][-1500:] if launch.poll() is not None else "",
                          rec.communicate()[0][-1500:] if rec.poll() is not None else ""))
                n = count_truth(db)
                return n if n >= 60 * 5 else 0
            try:
                seen = wait_for(enough, 120, "60 recorded ticks")
            except SystemExit:
                rec.kill()
                launch.send_signal(signal.SIGINT)
                print("recorder output:\n%s" % rec.communicate()[0][-1500:])
                raise
            rec.send_signal(signal.SIGKILL)
            rec.wait(10)
            after = count_truth(db)
            con = sqlite3.connect(db)
            ok = con.execute("PRAGMA integrity_check").fetchone()[0]
            ticks = [r[0] for r in con.execute("SELECT DISTINCT tick FROM truth ORDER BY tick")]
            per_tick = con.execute("SELECT min(c), max(c) FROM (SELECT count(*) AS c FROM truth GROUP BY tick)").fetchone()
            scen = con.execute("SELECT count(*) FROM scenario").fetchone()[0]
            con.close()
            if ok != "ok":
                fail("integrity_check after SIGKILL: %s" % ok)
            if after < seen:
                fail("rows lost after SIGKILL: %d seen committed, %d after" % (seen, after))
            if ticks != list(range(len(ticks))) or per_tick != (5, 5) or scen != 1:
                fail("the truth table is not the run's prefix: ticks %s..%s (%d), rows per tick %s, scenario rows %d" %
                     (ticks[:1], ticks[-1:], len(ticks), per_tick, scen))
        finally:
            launch.send_signal(signal.SIGINT)
            try:
                launch.communicate(timeout=60)
            except subprocess.TimeoutExpired:
                launch.kill()
                launch.communicate()
            if rec.poll() is None:
                rec.kill()
            rec.communicate()
    if leftovers(domain):
        fail("processes left: %s" % leftovers(domain))
    if shm_entries() - before:
        fail("/dev/shm entries left: %s" % (shm_entries() - before))
    print("ok: SIGKILL after %d committed truth rows; the database opens with %d rows, ticks 0-%d, no gaps" %
          (seen, after, ticks[-1]))


def replay_and_record(corral, domain, db, db2):
    """Replays db onto the domain with a recorder writing db2; both must end with 0."""
    rec = subprocess.Popen([corral, "record", "--domain", str(domain), "--out", db2], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
    rc, log = run([corral, "replay", db, "--rate", "20", "--domain", str(domain)], 300)
    if rc != 0:
        rec.kill()
        rec.communicate()
        fail("replay of %s exited %d:\n%s" % (db, rc, log[-2000:]))
    try:
        rlog, _ = rec.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        rec.kill()
        rlog, _ = rec.communicate()
        fail("the recorder of the replay did not end:\n%s" % rlog[-2000:])
    if rec.returncode != 0:
        fail("the recorder of the replay exited %d:\n%s" % (rec.returncode, rlog[-2000:]))


def test_replay(corral, domain):
    """corral replay republishes a recording: a recorder on the replay's domain records
    the same ground truth, decisions and observations (the heading pair included), and the
    same result. A recording of schema 1 (no heading pair) replays with libm's cos and sin
    of each observed theta, which is what that version's hunters used."""
    before = shm_entries()
    with tempfile.TemporaryDirectory() as d:
        _, db = launch_recorded(corral, domain, d)
        db2 = os.path.join(d, "replayed.db")
        replay_and_record(corral, domain, db, db2)
        for sql in ("SELECT tick, t, vid, x, y, theta, v_r, v_l, u_x, u_y, stage FROM truth ORDER BY tick, vid",
                    "SELECT tick, stage, strength_search, strength_approach, strength_hunt FROM decision ORDER BY tick",
                    "SELECT tick, vid, distance, mu_s, mu_m, mu_l FROM decision_hunter ORDER BY tick, vid",
                    "SELECT tick, vid, x, y, theta, heading_c, heading_s, target_seen, target_x FROM observation "
                    "ORDER BY tick, vid",
                    "SELECT tick, vid, obstacle, cx, cy FROM observation_obstacle ORDER BY tick, vid, obstacle",
                    "SELECT tick, vid, v_r, v_l FROM command ORDER BY tick, vid",
                    "SELECT tick, vid, est_x, xhat_x FROM shared_state ORDER BY tick, vid",
                    "SELECT captured, ticks, json FROM result"):
            a, b = table_rows(db, sql), table_rows(db2, sql)
            if a != b:
                fail("replayed recording differs (%d vs %d rows) for: %s" % (len(a), len(b), sql))
        # The pair was recorded as the world carried it: not libm's of theta bit for bit on
        # every row, but within rounding of it.
        obs = table_rows(db, "SELECT theta, heading_c, heading_s FROM observation")
        if not obs or any(c is None or abs(c - math.cos(th)) > 1e-9 or abs(s - math.sin(th)) > 1e-9
                          for th, c, s in obs):
            fail("observation.heading_c / heading_s are not cos and sin of theta")
        # Schema 1: the same recording without the pair.
        db1 = os.path.join(d, "schema1.db")
        con = sqlite3.connect(db)
        try:
            con.execute("VACUUM INTO ?", (db1,))
        finally:
            con.close()
        con = sqlite3.connect(db1)
        try:
            con.execute("ALTER TABLE observation DROP COLUMN heading_c")
            con.execute("ALTER TABLE observation DROP COLUMN heading_s")
            con.execute("UPDATE meta SET value = '1' WHERE key = 'schema_version'")
            con.commit()
        finally:
            con.close()
        db3 = os.path.join(d, "replayed1.db")
        replay_and_record(corral, domain, db1, db3)
        obs3 = table_rows(db3, "SELECT theta, heading_c, heading_s FROM observation ORDER BY tick, vid")
        if len(obs3) != len(obs) or any(c != math.cos(th) or s != math.sin(th) for th, c, s in obs3):
            fail("a schema-1 replay does not send libm's cos and sin of theta (%d rows of %d)" % (len(obs3), len(obs)))
    if leftovers(domain):
        fail("processes left: %s" % leftovers(domain))
    if shm_entries() - before:
        fail("/dev/shm entries left: %s" % (shm_entries() - before))
    print("ok: the replay, recorded again, equals the recording (truth, decisions, observations with their heading "
          "pair, commands, result); a schema-1 recording replays with libm's pair of theta")


def test_bad_input(corral, domain):
    """Bad input to record / export / replay / plot: exit 2, one clear line, nothing written."""
    with tempfile.TemporaryDirectory() as d:
        junk = os.path.join(d, "junk.db")
        open(junk, "w").write("not a database\n")
        cases = [
            ([corral, "export", os.path.join(d, "missing.db"), "--csv", os.path.join(d, "x")], "missing.db"),
            ([corral, "export", junk, "--csv", os.path.join(d, "y")], "junk.db"),
            ([corral, "export", d, "--csv", os.path.join(d, "z")], "trajectory.csv"),
            ([corral, "replay", junk, "--domain", str(domain)], "junk.db"),
            ([corral, "plot", junk, "--out", os.path.join(d, "p")], "junk.db"),
            ([corral, "record", "--domain", str(domain), "--out", junk], "already exists"),
        ]
        for cmd, word in cases:
            rc, out = run(cmd, 60)
            if rc != 2 or word not in out:
                fail("%s: exit %d (want 2), output %r (want it to name %r)" % (" ".join(cmd[1:]), rc, out[-500:], word))
        for p in ("x", "y", "z", "p"):
            if os.path.exists(os.path.join(d, p)) and os.listdir(os.path.join(d, p)):
                fail("bad input wrote %s" % p)
    print("ok: bad input to export / replay / plot / record exits 2 naming the file")


def main():
    if len(sys.argv) < 4:
        print(__doc__)
        return 2
    corral, test, domain = sys.argv[1], sys.argv[2], claim_domain(int(sys.argv[3]))
    fn = globals().get("test_" + test)
    if fn is None:
        print("unknown test %s" % test)
        return 2
    fn(corral, domain, *sys.argv[4:])
    return 0


if __name__ == "__main__":
    sys.exit(main())
