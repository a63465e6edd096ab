#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Replaying one recording twice into a running viewer shows both, in order (issue 26
item 5): each replay has a run id of its own (`replay-RECORDED-XXXXXXXX`), so that
`corral view` follows the second one instead of taking it for the first.

Usage: replay_view_it.py CORRAL_BIN DOMAIN
Waits on events (the viewer's "following run" line, an exit) with bounded timeouts; reaps
every child.
"""
import os
import queue
import re
import subprocess
import sys
import tempfile
import threading

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from corral_it import claim_domain, fail, leftovers, run, shm_entries  # noqa: E402


def lines_of(proc):
    """A queue of proc's output lines, filled by a thread."""
    q = queue.Queue()

    def pump():
        for line in proc.stdout:
            q.put(line)
        q.put(None)

    threading.Thread(target=pump, daemon=True).start()
    return q


def followed(q, seen, timeout):
    """The run id of the viewer's next "following run" line (None: none within timeout)."""
    while True:
        try:
            line = q.get(timeout=timeout)
        except queue.Empty:
            return None
        if line is None:
            return None
        seen.append(line)
        m = re.search(r"following run (\S+)", line)
        if m:
            return m.group(1)


def main():
    corral, domain = sys.argv[1], claim_domain(int(sys.argv[2]))
    shm_before = shm_entries()
    with tempfile.TemporaryDirectory() as d:
        rec = os.path.join(d, "rec")
        rc, out = run([corral, "launch", "--clock", "lockstep", "--record", "--domain", str(domain), "--out", rec,
                       "-q"], 600)
        if rc != 0:
            fail("launch --record: exit %d\n%s" % (rc, out[-2000:]))
        view = subprocess.Popen([corral, "view", "--domain", str(domain), "--port", "0"], stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)
        seen, ids = [], []
        try:
            q = lines_of(view)
            for n in range(2):
                rc, out = run([corral, "replay", os.path.join(rec, "run.db"), "--rate", "20", "--domain",
                               str(domain)], 300)
                if rc != 0:
                    fail("replay %d: exit %d\n%s" % (n + 1, rc, out[-1500:]))
                rid = followed(q, seen, 30)
                if rid is None:
                    fail("the viewer did not follow replay %d (ids so far %s):\n%s" % (n + 1, ids, "".join(seen[-20:])))
                ids.append(rid)
        finally:
            view.terminate()
            try:
                view.wait(timeout=10)
            except subprocess.TimeoutExpired:
                view.kill()
                view.wait()
        if len(set(ids)) != 2 or not all(i.startswith("replay-") for i in ids):
            fail("the two replays' run ids: %s" % ids)
    if leftovers(domain):
        fail("processes left: %s" % leftovers(domain))
    left = shm_entries() - shm_before
    if left:
        fail("/dev/shm entries left: %s" % sorted(left))
    print("ok: one recording replayed twice into a running viewer: followed both, in order (%s)" % ", ".join(ids))


if __name__ == "__main__":
    main()
