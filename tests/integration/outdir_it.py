#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Output folders never lose the user's files or mix two commands (issue 26 items 1-2), and
a full disk never presents a partial file as whole (issue 25 item 4): docs/CLI.md "Output
folders", docs/FAULTS.md "A full disk".

Usage: outdir_it.py CORRAL_BIN TEST DOMAIN SOURCE_DIR
  force      --force removes only the files the folder's .corral marker lists: the user's
             files kept, symbolic links never followed, the input being read never removed
  lock       two commands on one --out at once, 20 times: one refused (exit 2), the other's
             folder whole
  full_disk  `corral launch --clock lockstep` onto a 120 KiB tmpfs: no partial file under a
             final name, no temporary file left, exit 3, the cause named (root only: else
             skipped, exit 77)
Waits on events (a file, an exit) with bounded timeouts; reaps every child.
"""
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from corral_it import claim_domain, fail, leftovers, run, shm_entries  # noqa: E402

SKIP = 77
HAVE_MPL = subprocess.run(["/usr/bin/python3", "-c", "import matplotlib"]).returncode == 0


def tree(d):
    """Every entry under d (relative paths; links not followed) with its bytes' digest."""
    out = {}
    for root, dirs, files in os.walk(d):
        for n in dirs + files:
            p = os.path.join(root, n)
            rel = os.path.relpath(p, d)
            if os.path.islink(p):
                out[rel] = "-> " + os.readlink(p)
            elif os.path.isfile(p):
                out[rel] = hashlib.sha256(open(p, "rb").read()).hexdigest()
            else:
                out[rel] = "dir"
    return out


def marker(d):
    return json.load(open(os.path.join(d, ".corral")))


def refused(cmd, want, what):
    rc, out = run(cmd, 300)
    if rc != 2 or not re.search(want, out):
        fail("%s: exit %d (want 2 and /%s/):\n%s" % (what, rc, want, out[-800:]))
    return out


def check_user_files(corral, src, d):
    """A folder holding a corral file name beside the user's: never cleared."""
    ev = os.path.join(src, "deploy/scenarios/evasive.yaml")
    proj = os.path.join(d, "proj")
    os.makedirs(os.path.join(proj, "src"))
    open(os.path.join(proj, "thesis.tex"), "w").write("x\n")
    open(os.path.join(proj, "src", "main.c"), "w").write("int main;\n")
    open(os.path.join(proj, "result.json"), "w").write("{}\n")
    before = tree(proj)
    refused([corral, "sim", "--out", proj, "--force"], r"without a \.corral marker.*even with --force",
            "sim --force into a folder holding result.json beside the user's files")
    if tree(proj) != before:
        fail("a refused --force changed the user's folder: %s" % sorted(tree(proj)))
    # A corral output the user added a file to: refused with the list, nothing removed.
    a = os.path.join(d, "a")
    rc, out = run([corral, "sim", ev, "--out", a], 300)
    if rc not in (0, 1):
        fail("sim evasive: exit %d\n%s" % (rc, out[-800:]))
    if set(marker(a)["files"]) < {"result.json", "run.json", "trajectory.csv", "decision.csv"}:
        fail("the marker does not list the run's files: %s" % marker(a))
    open(os.path.join(a, "notes.txt"), "w").write("mine\n")
    os.makedirs(os.path.join(a, "figs"))
    open(os.path.join(a, "figs", "f.png"), "w").write("png\n")
    before = tree(a)
    out = refused([corral, "sim", "--out", a, "--force"], r"not corral's: .*notes\.txt",
                  "sim --force into a corral folder holding the user's notes.txt")
    if "figs/f.png" not in out:
        fail("the refusal does not list figs/f.png: %s" % out[-500:])
    if tree(a) != before:
        fail("a refused --force changed the folder")
    os.remove(os.path.join(a, "notes.txt"))
    os.remove(os.path.join(a, "figs", "f.png"))
    os.rmdir(os.path.join(a, "figs"))
    rc, out = run([corral, "sim", "--out", a, "--force"], 300)
    if rc != 0 or json.load(open(os.path.join(a, "run.json")))["scenario"]["name"] != "paper-5.2":
        fail("sim --force over corral's files alone: exit %d\n%s" % (rc, out[-800:]))
    return a


def check_links(corral, d, a):
    """Symbolic links in a corral folder (or as the folder): never followed, never cleared."""
    outside = os.path.join(d, "outside")
    os.makedirs(os.path.join(outside, "data"))
    open(os.path.join(outside, "keep.txt"), "w").write("keep\n")
    open(os.path.join(outside, "data", "result.json"), "w").write("{}\n")
    want_outside = tree(outside)
    # A listed file replaced by a link to the user's file.
    os.remove(os.path.join(a, "trajectory.csv"))
    os.symlink(os.path.join(outside, "keep.txt"), os.path.join(a, "trajectory.csv"))
    os.symlink(os.path.join(outside, "data"), os.path.join(a, "data"))
    before = tree(a)
    refused([corral, "sim", "--out", a, "--force"], r"trajectory\.csv \(a symbolic link\)",
            "sim --force into a folder holding links")
    if tree(a) != before or tree(outside) != want_outside:
        fail("a link was followed or removed: %s / %s" % (sorted(tree(a)), sorted(tree(outside))))
    # The folder itself a link to a corral folder.
    b = os.path.join(d, "b")
    run([corral, "sim", "--out", b], 300)
    link = os.path.join(d, "link")
    os.symlink(b, link)
    want_b = tree(b)
    refused([corral, "sim", "--out", link, "--force"], r"symbolic link", "sim --force --out LINK")
    if tree(b) != want_b:
        fail("--out LINK changed the folder it points to")


def check_input(corral, domain, d):
    """export and plot of OUT/run.db into OUT --force: the recording they read is kept."""
    rec = os.path.join(d, "rec")
    rc, out = run([corral, "launch", "--clock", "lockstep", "--record", "--domain", str(domain), "--out", rec,
                   "-q"], 600)
    if rc != 0:
        fail("launch --record: exit %d\n%s" % (rc, out[-2000:]))
    db = os.path.join(rec, "run.db")
    # The folder read as RUN is the --out: refused, nothing changed.
    before = tree(rec)
    refused([corral, "export", rec, "--out", rec, "--force"], r"holds the input being read",
            "export OUT --out OUT --force")
    if tree(rec) != before:
        fail("a refused export changed its input folder")
    digest = hashlib.sha256(open(db, "rb").read()).hexdigest()
    rc, out = run([corral, "export", db, "--out", rec, "--force"], 300)
    if rc != 0 or not os.path.exists(db) or hashlib.sha256(open(db, "rb").read()).hexdigest() != digest:
        fail("export OUT/run.db --out OUT --force: exit %d, run.db %s\n%s"
             % (rc, "changed" if os.path.exists(db) else "removed", out[-800:]))
    if "run.db" not in marker(rec)["files"] or not os.path.exists(os.path.join(rec, "truth.csv")):
        fail("after export into its own folder: marker %s, files %s" % (marker(rec), sorted(os.listdir(rec))))
    if HAVE_MPL:
        rc, out = run([corral, "plot", db, "--out", rec, "--force", "--kind", "xy"], 300)
        if rc != 0 or hashlib.sha256(open(db, "rb").read()).hexdigest() != digest:
            fail("plot OUT/run.db --out OUT --force: exit %d\n%s" % (rc, out[-800:]))


def test_force(corral, domain, src):
    with tempfile.TemporaryDirectory() as d:
        a = check_user_files(corral, src, d)
        check_links(corral, d, a)
        check_input(corral, domain, d)
    print("ok: --force removes only the marker's files: the user's files and folders kept (listed in the "
          "refusal), links never followed, the input run.db of export and plot kept, OUT as RUN refused")


def whole(x):
    """The folder is one command's output, whole: its files and its marker agree."""
    names = sorted(n for n in os.listdir(x) if n != ".corral")
    m = marker(x)
    run_json = json.load(open(os.path.join(x, "run.json")))
    name = run_json["scenario"]["name"]
    if "batch.json" in names:
        if names != ["batch.json", "run.json"]:
            return "a batch beside other files: %s" % names
        return None if m["command"].find("--trials") >= 0 else "a batch under the marker of %s" % m["command"]
    if names != ["decision.csv", "result.json", "run.json", "trajectory.csv"]:
        return "files %s" % names
    res = json.load(open(os.path.join(x, "result.json")))
    rows = sum(1 for _ in open(os.path.join(x, "trajectory.csv"))) - 1
    per_tick = len(run_json["scenario"]["hunters"]) + 1
    if res["scenario"] != name or rows != res["ticks"] * per_tick:
        return "result.json of %s (%d ticks) beside run.json of %s, trajectory of %d rows" % (
            res["scenario"], res["ticks"], name, rows)
    return None


def test_lock(corral, domain, src):
    ev = os.path.join(src, "deploy/scenarios/evasive.yaml")
    in_use = 0
    with tempfile.TemporaryDirectory() as d:
        for i in range(20):
            x = os.path.join(d, "x%d" % i)
            # Odd tries: both at once (the race); even ones: the second while the
            # first (a batch) holds the folder.
            first = [corral, "sim", "--out", x] + (["--trials", "40"] if i % 2 == 0 else [])
            a = subprocess.Popen(first, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            try:
                if i % 2 == 0:
                    end = time.time() + 60
                    while not os.path.exists(os.path.join(x, ".corral")) and a.poll() is None:
                        if time.time() > end:
                            fail("the first command never marked its folder")
                        time.sleep(0.005)
                b = subprocess.run([corral, "sim", ev, "--out", x], stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT, text=True, timeout=120)
                a_running = a.poll() is None
                out_a, _ = a.communicate(timeout=300)
            finally:
                if a.poll() is None:
                    a.kill()
                    a.wait()
            codes = sorted([a.returncode, b.returncode])
            if codes[1] != 2 or codes[0] == 2 or codes[0] not in (0, 1):
                fail("try %d: exits %d and %d (want one refused, 2):\n%s\n%s"
                     % (i, a.returncode, b.returncode, out_a[-600:], b.stdout[-600:]))
            loser = b.stdout if b.returncode == 2 else out_a
            if "in use by pid" in loser:
                in_use += 1
                if not re.search(r"in use by pid \d+ \(.*corral.* sim .*--out %s" % re.escape(x), loser):
                    fail("try %d: the refusal does not name the other command: %s" % (i, loser[-400:]))
            elif a_running and b.returncode == 2:
                fail("try %d: refused while the first held the folder, but not as in use: %s" % (i, loser[-400:]))
            elif "holds" not in loser:
                fail("try %d: refused for another reason: %s" % (i, loser[-400:]))
            why = whole(x)
            if why:
                fail("try %d: the folder is not one command's output: %s" % (i, why))
    print("ok: two commands on one --out, 20 times: one refused each time (%d as in use, naming the other's pid "
          "and command; the rest as holding the other's run), the other's folder whole" % in_use)


def mounted(d, size):
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=%s" % size, "tmpfs", d], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    return r.returncode == 0, r.stdout.strip()


def test_full_disk(corral, domain, src):
    shm_before = shm_entries()
    with tempfile.TemporaryDirectory() as d:
        mnt = os.path.join(d, "small")
        os.makedirs(mnt)
        ok, why = mounted(mnt, "120k")
        if not ok:
            print("SKIP: cannot mount a 120 KiB tmpfs (root and mount(8) needed): %s" % why)
            sys.exit(SKIP)
        try:
            out_dir = os.path.join(mnt, "run")
            rc, out = run([corral, "launch", "--clock", "lockstep", "--domain", str(domain), "--out", out_dir, "-q"],
                          600)
            found = tree(mnt) if os.path.isdir(mnt) else {}
            if rc != 3 or "No space left on device" not in out:
                fail("launch onto a full disk: exit %d (want 3 and the cause):\n%s" % (rc, out[-2000:]))
            temps = [n for n in found if re.search(r"\.(tmp|part)(\.\d+)?$", n) or ".tmp." in n]
            if temps:
                fail("temporary files left: %s" % temps)
            sizes = {n: os.path.getsize(os.path.join(mnt, n)) for n in found if found[n] != "dir"}
            partial = []
            for n in sizes:
                p = os.path.join(mnt, n)
                if n.endswith(".json") and os.path.basename(n) != ".corral":
                    try:
                        json.load(open(p))
                    except ValueError:
                        partial.append(n)
            traj = os.path.join(out_dir, "trajectory.csv")
            if os.path.exists(traj):
                partial.append("run/trajectory.csv (%d bytes: the whole run does not fit)" % sizes["run/trajectory.csv"])
            if partial:
                fail("partial files under their final names: %s" % partial)
            res = os.path.join(out_dir, "result.json")
            note = "result.json not written (no room)"
            if os.path.exists(res):
                r = json.load(open(res))
                missing = r.get("run", {}).get("missing_outputs")
                if not missing or "trajectory.csv" not in " ".join(missing):
                    fail("result.json does not list the missing outputs: %s" % r.get("run", {}))
                note = "result.json lists missing %s" % missing
        finally:
            subprocess.run(["umount", mnt])
    if leftovers(domain):
        fail("processes left: %s" % leftovers(domain))
    left = shm_entries() - shm_before
    if left:
        fail("/dev/shm entries left: %s" % sorted(left))
    print("ok: lockstep launch onto a 120 KiB tmpfs: exit 3 with 'No space left on device', no partial file under "
          "a final name, no temporary file left; files: %s; %s" % (sorted(sizes), note))


def main():
    corral, test = sys.argv[1], sys.argv[2]
    domain = claim_domain(int(sys.argv[3]))
    {"force": test_force, "lock": test_lock, "full_disk": test_full_disk}[test](corral, domain, sys.argv[4])


if __name__ == "__main__":
    main()
