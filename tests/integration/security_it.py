#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""DDS Security tests of corral (docs/SECURITY.md), run by CTest, each on its own domain.

Usage: security_it.py CORRAL_BIN TEST DOMAIN [ARGS...]
  init       corral security init / check: made, refuses to overwrite, --force, bad
             arguments exit 2, a tampered document is caught
  lockstep   a secured lockstep launch of the default scenario equals the oracle run,
             while three intruders try to join: no certificate, a certificate of another
             CA, and hunter 1's valid identity writing hunter 2's command (plus hunter 1
             with self-signed permissions); every process reports 0 samples from them.
             A plain launch with a plain intruder is the control: there the intruder's
             samples ARE taken, so the counter can see them.
  badconfig  a missing key store, a missing file, a misspelled property or plugin name:
             exit 2 before anything runs (the run-time self-checks alone, too)
  bench      realtime loop latency p50/p99, plain vs secured, same run (docs/BENCHMARKS.md);
             also a test: both capture
Every child is reaped; waits are on events (a line, an exit) with bounded timeouts.
"""
import atexit
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import corral_it  # noqa: E402  (shared helpers: fail, run, outcome, leftovers, shm_entries)

fail, run, outcome = corral_it.fail, corral_it.run, corral_it.outcome


def init_store(corral, path, *extra):
    rc, out = run([corral, "security", "init", path] + list(extra), 120)
    if rc != 0:
        fail("corral security init %s exited %d:\n%s" % (path, rc, out))
    return out


def openssl(*args):
    p = subprocess.run(["openssl"] + list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        fail("openssl %s: %s" % (" ".join(args), p.stdout))


def test_init(corral, domain):
    with tempfile.TemporaryDirectory() as d:
        ks = os.path.join(d, "keys")
        out = init_store(corral, ks)
        for f in ["identity_ca.pem", "permissions_ca.pem", "governance.p7s", "ca/identity_ca.key",
                  "ca/permissions_ca.key"] + ["%s/%s" % (n, f) for n in
                                              ["world", "decision", "target", "inject", "observer", "vehicle-1", "vehicle-2", "vehicle-3",
                                               "vehicle-4"] for f in ["cert.pem", "key.pem", "permissions.p7s"]]:
            if not os.path.isfile(os.path.join(ks, f)):
                fail("security init made no %s:\n%s" % (f, out))
        for n in ["world", "vehicle-2"]:
            if oct(os.stat(os.path.join(ks, n, "key.pem")).st_mode & 0o777) != "0o600":
                fail("%s/key.pem is readable by others" % n)
        gov = open(os.path.join(ks, "governance.xml")).read()
        for want in ["<allow_unauthenticated_participants>false", "<enable_join_access_control>true",
                     "<discovery_protection_kind>ENCRYPT", "<liveliness_protection_kind>ENCRYPT",
                     "<data_protection_kind>ENCRYPT"]:
            if want not in gov:
                fail("governance lacks %s" % want)
        perm = open(os.path.join(ks, "vehicle-2", "permissions.xml")).read()
        pub = perm.split("<publish>")[1].split("</publish>")[0]
        if "corral/cmd/2" not in pub or "corral/state/2" not in pub or "corral/cmd/1" in pub or "obs" in pub:
            fail("vehicle-2 publishes the wrong topics: %s" % pub)
        wpub = open(os.path.join(ks, "world", "permissions.xml")).read().split("<publish>")[1].split("</publish>")[0]
        if "corral/obs/*" not in wpub or "corral/cmd" in wpub or "corral/decision" in wpub:
            fail("the world publishes the wrong topics: %s" % wpub)
        opub = open(os.path.join(ks, "observer", "permissions.xml")).read().split("<publish>")[1].split("</publish>")[0]
        if "corral/status" not in opub or "corral/obs" in opub or "corral/cmd" in opub or "corral/report" in opub:
            fail("the observer (record, view) publishes the wrong topics: %s" % opub)
        # The certificate subject and the permissions' subject name agree (checked by corral too).
        rc, out = run([corral, "security", "check", ks], 60)
        if rc != 0:
            fail("security check of a fresh key store exited %d: %s" % (rc, out))
        # Refuses to overwrite; --force replaces.
        before = open(os.path.join(ks, "identity_ca.pem")).read()
        rc, out = run([corral, "security", "init", ks], 60)
        if rc != 2 or "--force" not in out:
            fail("init on a non-empty folder: exit %d (expected 2): %s" % (rc, out))
        if open(os.path.join(ks, "identity_ca.pem")).read() != before:
            fail("a refused init changed the key store")
        init_store(corral, ks, "--force")
        if open(os.path.join(ks, "identity_ca.pem")).read() == before:
            fail("--force did not make a new identity CA")
        # Bad arguments: exit 2, nothing made.
        for args in (["--days", "0"], ["--scenario", os.path.join(d, "nope.yaml")], ["--bogus"]):
            target = os.path.join(d, "bad")
            rc, out = run([corral, "security", "init", target] + args, 60)
            if rc != 2 or os.path.exists(target):
                fail("init %s: exit %d, made=%s (expected 2, nothing)" % (args, rc, os.path.exists(target)))
        # Six hunters from a scenario.
        six = os.path.join(d, "six")
        init_store(corral, six, "--scenario", os.path.join(HERE, "..", "..", "deploy", "scenarios", "cluttered-six.yaml"))
        if not os.path.isdir(os.path.join(six, "vehicle-6")):
            fail("--scenario cluttered-six made no vehicle-6")
        # A tampered permissions document, a key of another identity: check exits 2.
        p = os.path.join(ks, "vehicle-2", "permissions.p7s")
        text = open(p).read()
        open(p, "w").write(text.replace("corral/cmd/2", "corral/cmd/1"))
        rc, out = run([corral, "security", "check", ks], 60)
        if rc != 2 or "permissions" not in out:
            fail("a tampered permissions document passed: exit %d: %s" % (rc, out))
        open(p, "w").write(text)
        shutil.copy(os.path.join(ks, "vehicle-1", "key.pem"), os.path.join(ks, "vehicle-3", "key.pem"))
        rc, out = run([corral, "security", "check", ks], 60)
        if rc != 2 or "does not belong" not in out:
            fail("a key of another identity passed: exit %d: %s" % (rc, out))
    print("ok: key store made (2 CAs, 9 identities, governance), refuses overwrite, --force, bad args exit 2, "
          "tampering caught")


def forge_store(real, other, dest):
    """hunter 1's real identity (cert and key of the real CA) with permissions granting
    everything, signed by a permissions CA of its own (other's)."""
    shutil.copytree(real, dest)
    for f in ("permissions_ca.pem", "governance.p7s"):
        shutil.copy(os.path.join(other, f), os.path.join(dest, f))
    xml = open(os.path.join(real, "vehicle-1", "permissions.xml")).read()
    start, end = xml.index("<publish>"), xml.index("</subscribe>") + len("</subscribe>")
    # Every corral topic (not "*": that would also grant corral's own canary topic).
    every = "".join("<topic>corral/%s</topic>" % t for t in ("cmd/*", "state/*", "obs/*", "decision", "scenario",
                                                             "control", "clock", "status", "report"))
    xml = xml[:start] + ("<publish><topics>%s</topics></publish><subscribe><topics>%s</topics></subscribe>" %
                         (every, every)) + xml[end:]
    src = os.path.join(dest, "vehicle-1", "permissions.xml")
    open(src, "w").write(xml)
    openssl("smime", "-sign", "-text", "-in", src, "-out", os.path.join(dest, "vehicle-1", "permissions.p7s"),
            "-signer", os.path.join(other, "permissions_ca.pem"), "-inkey", os.path.join(other, "ca",
                                                                                          "permissions_ca.key"))


class Intruder:
    def __init__(self, corral, domain, label, args, seconds):
        self.label = label
        self.p = subprocess.Popen([corral, "security", "intrude", "--domain", str(domain), "--seconds", str(seconds)] +
                                  args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.prefix = None
        self.err = []

    def wait_started(self, timeout=60):
        deadline = time.time() + timeout
        while time.time() < deadline:
            line = self.p.stderr.readline()
            if not line:
                break
            self.err.append(line)
            if line.startswith("corral intruder ") and ": participant " in line:
                self.prefix = line.split(": participant ")[1].split()[0]
                return
        self.p.kill()
        fail("intruder %s did not start:\n%s" % (self.label, "".join(self.err)))

    def finish(self):
        self.p.send_signal(signal.SIGTERM)
        out, err = self.p.communicate(timeout=60)
        self.err.append(err)
        lines = [l for l in out.splitlines() if l.startswith("{")]
        if self.p.returncode != 0 or not lines:
            fail("intruder %s exited %d:\n%s\n%s" % (self.label, self.p.returncode, out, "".join(self.err)[-3000:]))
        return json.loads(lines[-1])


class Viewer:
    """`corral view --port 0` on the domain (its URL is its first stdout line)."""

    def __init__(self, corral, domain, label, args):
        self.label = label
        # stderr to a file: nobody reads it while the run goes on, and a full pipe would
        # block the viewer.
        self.err = tempfile.TemporaryFile(mode="w+")
        self.p = subprocess.Popen([corral, "view", "--domain", str(domain), "--port", "0"] + args,
                                  stdout=subprocess.PIPE, stderr=self.err, text=True)
        self.url = None
        atexit.register(self.kill)  # a failed check elsewhere must not leave it running

    def kill(self):
        if self.p.poll() is None:
            self.p.kill()
            self.p.wait(timeout=20)

    def wait_started(self, timeout=60):
        deadline = time.time() + timeout
        while time.time() < deadline and self.url is None:
            line = self.p.stdout.readline()
            if not line:
                break
            if line.startswith("corral view: http://"):
                self.url = line.split(": ", 1)[1].strip()
        if self.url is None:
            self.p.kill()
            self.p.wait(timeout=20)
            fail("viewer %s did not start:\n%s" % (self.label, self.stderr()[-2000:]))

    def stderr(self):
        self.err.seek(0)
        return self.err.read()

    def state(self):
        import urllib.request
        with urllib.request.urlopen(self.url + "state", timeout=10) as r:
            return json.loads(r.read().decode())

    def finish(self):
        """Its /state, then Ctrl-C: exit 130 expected."""
        st = self.state()
        self.p.send_signal(signal.SIGINT)
        self.p.communicate(timeout=60)
        err = self.stderr()
        if self.p.returncode != 130:
            fail("viewer %s exited %d:\n%s" % (self.label, self.p.returncode, err[-2000:]))
        return st, err


def accepted_from(result, prefix):
    """Samples taken from DDS from `prefix`, per process (the world's own and every report)."""
    run_ = result["run"]
    got = {"world": run_["dds"]["samples_by_sender"].get(prefix, 0)}
    for name, rep in run_["processes"].items():
        got[name] = rep.get("dds", {}).get("samples_by_sender", {}).get(prefix, 0)
    return got


def test_lockstep(corral, domain):
    scen = os.path.join(HERE, "..", "..", "deploy", "scenarios", "paper-5.2.yaml")
    with tempfile.TemporaryDirectory() as d:
        ks, other, forged = os.path.join(d, "keys"), os.path.join(d, "other"), os.path.join(d, "forged")
        init_store(corral, ks)
        init_store(corral, other)  # another identity CA and permissions CA
        forge_store(ks, other, forged)

        # Control: plain launch, plain intruder -> the intruder's samples are taken.
        ctl = Intruder(corral, domain, "control (plain vs plain)", ["--target", "2"], 120)
        ctl.wait_started()
        rc, out = run([corral, "launch", scen, "--clock", "lockstep", "--domain", str(domain), "--out",
                       os.path.join(d, "plain"), "-q"], 600)
        ci = ctl.finish()
        _, rp = outcome(os.path.join(d, "plain"))
        plain_seen = accepted_from(rp, ctl.prefix)
        if plain_seen.get("world", 0) == 0 or ci["writers"]["corral/cmd/2"]["matched_max"] < 1:
            fail("control: a plain intruder was not seen by a plain world (%s, %s): the counters cannot detect "
                 "intruders" % (plain_seen, ci))

        # The oracle.
        rc_sim, out_sim = run([corral, "sim", scen, "--out", os.path.join(d, "sim")], 300)
        # Secured run with intruders.
        intr = [Intruder(corral, domain, "no certificate", ["--target", "2"], 300),
                # vehicle-2 of another store: its own stack lets it write corral/cmd/2.
                Intruder(corral, domain, "another CA", ["--security", other, "--identity", "vehicle-2", "--target",
                                                        "2"], 300),
                Intruder(corral, domain, "hunter 1 writing hunter 2", ["--security", ks, "--identity", "vehicle-1",
                                                                       "--target", "2"], 300),
                Intruder(corral, domain, "hunter 1, self-signed permissions", ["--security", forged, "--identity",
                                                                               "vehicle-1", "--target", "2"], 300)]
        for i in intr:
            i.wait_started()
        # Observers: a viewer with the key store's `observer` identity follows the run; one
        # without a certificate sees nothing. The launch records (its recorder: observer).
        views = [Viewer(corral, domain, "secured", ["--security", ks]), Viewer(corral, domain, "plain", [])]
        for v in views:
            v.wait_started()
        sec_dir = os.path.join(d, "secure")
        rc, out = run([corral, "launch", scen, "--clock", "lockstep", "--domain", str(domain), "--security", ks,
                       "--record", "--out", sec_dir, "-q"], 600)
        reports = [i.finish() for i in intr]
        (vs, vs_err), (vp, _) = [v.finish() for v in views]
        if not reports[1]["writers"].get("corral/cmd/2", {}).get("created"):
            fail("the other-CA intruder could not even create its writer: %s" % reports[1])
        if rc != rc_sim:
            fail("secured launch exited %d, sim %d:\n%s" % (rc, rc_sim, out[-3000:]))
        oa, _ = outcome(os.path.join(d, "sim"))
        ob, rb = outcome(sec_dir)
        if oa != ob:
            fail("secured lockstep differs from the oracle: %s" %
                 {k: (oa.get(k), ob.get(k)) for k in set(oa) | set(ob) if oa.get(k) != ob.get(k)})
        if open(os.path.join(d, "sim", "trajectory.csv"), "rb").read() != open(os.path.join(sec_dir, "trajectory.csv"),
                                                                             "rb").read():
            fail("secured lockstep trajectory CSV differs from the oracle's")
        dds = rb["run"]["dds"]
        if not dds["secure"] or dds["authenticated"] < 6:
            fail("the world did not authenticate its 6 peers: %s" % json.dumps(dds)[:800])
        for name, rep in rb["run"]["processes"].items():
            if not rep.get("dds", {}).get("secure"):
                fail("%s reports no security: %s" % (name, rep.get("dds")))
        # Legitimate senders were counted (the counter works in the secured run).
        if len([n for n in dds["samples_by_sender"].values() if n > 0]) < 6:
            fail("the world took samples from fewer than 6 peers: %s" % dds["samples_by_sender"])
        for i, rep in zip(intr, reports):
            seen = accepted_from(rb, i.prefix)
            if any(seen.values()):
                fail("intruder %s: samples accepted %s" % (i.label, seen))
            matched = {t: w.get("matched_max", 0) for t, w in rep.get("writers", {}).items()}
            matched.update({t: r.get("matched_max", 0) for t, r in rep.get("readers", {}).items()})
            received = sum(r.get("received", 0) for r in rep.get("readers", {}).values())
            if any(matched.values()) or received:
                fail("intruder %s was matched %s / received %d" % (i.label, matched, received))
            print("ok: intruder %-36s participant %s; writers %s; matched %s; 0 samples accepted by any of %d "
                  "processes" % (i.label, i.prefix, {t: w["created"] for t, w in rep.get("writers", {}).items()},
                                 matched, len(seen)))
        # The secured observers: the recorder kept the whole run, the viewer followed it.
        import sqlite3
        db = sqlite3.connect(os.path.join(sec_dir, "run.db"))
        truth_ticks = db.execute("SELECT COUNT(DISTINCT tick) FROM truth").fetchone()[0]
        results = db.execute("SELECT COUNT(*) FROM result").fetchone()[0]
        db.close()
        with open(os.path.join(sec_dir, "trajectory.csv")) as f:
            csv_ticks = len({line.split(",")[0] for line in f.read().splitlines()[1:] if line})
        if truth_ticks != csv_ticks or results != 1:
            fail("the secured recorder kept %d ticks of truth (trajectory.csv: %d) and %d results" %
                 (truth_ticks, csv_ticks, results))
        if not vs.get("scenario") or not vs.get("frame"):
            fail("the secured viewer did not follow the run: %s\n%s" % (json.dumps(vs)[:500], vs_err[-1500:]))
        if vp.get("scenario") or vp.get("frame"):
            fail("a viewer without a certificate saw the secured run: %s" % json.dumps(vp)[:500])
        print("ok: secured observers (identity `observer`): the recorder kept %d ticks of truth and the result; the "
              "secured viewer followed the run (frame at tick %s); a viewer without a certificate saw nothing" %
              (truth_ticks, vs["frame"].get("tick")))
        hunter = reports[2]
        if hunter["writers"].get("corral/cmd/2", {}).get("created", True):
            fail("hunter 1 was allowed to create a writer on corral/cmd/2: %s" % hunter)
        print("ok: secured lockstep equals the oracle (%d ticks, CSV identical), %.0f ticks/s (plain run: %.0f); "
              "world authenticated %d, refused %d; control run: a plain intruder's samples were taken (%s)" %
              (ob["ticks"], rb["run"]["ticks_per_s"], rp["run"]["ticks_per_s"], dds["authenticated"], dds["refused"],
               plain_seen["world"]))


def profile(path, props):
    """A profile with security properties; UDP on the loopback only (no shared memory:
    nothing may be left in /dev/shm, and ctest -j runs other tests beside this one)."""
    items = "".join("<property><name>%s</name><value>%s</value></property>" % kv for kv in props)
    open(path, "w").write(
        '<?xml version="1.0" encoding="UTF-8"?>\n<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">'
        '<profiles><transport_descriptors><transport_descriptor><transport_id>udp</transport_id><type>UDPv4</type>'
        '<interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList></transport_descriptor>'
        '</transport_descriptors><participant profile_name="p" is_default_profile="true"><rtps>'
        '<userTransports><transport_id>udp</transport_id></userTransports>'
        '<useBuiltinTransports>false</useBuiltinTransports><propertiesPolicy><properties>%s'
        '</properties></propertiesPolicy></rtps></participant></profiles></dds>\n' % items)


def props_for(ks, ident):
    uri = lambda *p: "file://" + os.path.join(ks, *p)
    return [("dds.sec.auth.plugin", "builtin.PKI-DH"),
            ("dds.sec.auth.builtin.PKI-DH.identity_ca", uri("identity_ca.pem")),
            ("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(ident, "cert.pem")),
            ("dds.sec.auth.builtin.PKI-DH.private_key", uri(ident, "key.pem")),
            ("dds.sec.access.plugin", "builtin.Access-Permissions"),
            ("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri("permissions_ca.pem")),
            ("dds.sec.access.builtin.Access-Permissions.governance", uri("governance.p7s")),
            ("dds.sec.access.builtin.Access-Permissions.permissions", uri(ident, "permissions.p7s")),
            ("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC")]


def expect2(label, cmd, want, env=None, timeout=60):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout,
                       env=dict(os.environ, **(env or {})))
    if p.returncode != 2 or want not in p.stdout:
        fail("%s: exit %d (expected 2, a message with '%s'):\n%s" % (label, p.returncode, want, p.stdout[-2000:]))
    line = [l for l in p.stdout.splitlines() if l.startswith("corral")]
    print("ok: %-46s exit 2: %s" % (label, (line[-1] if line else p.stdout.strip().splitlines()[-1])[:150]))


def test_badconfig(corral, domain):
    with tempfile.TemporaryDirectory() as d:
        ks = os.path.join(d, "keys")
        init_store(corral, ks)
        dom = ["--domain", str(domain), "--startup-timeout", "5"]
        expect2("world, missing key store", [corral, "world", "--security", os.path.join(d, "none")] + dom, "no such key store")
        out = os.path.join(d, "run-none")
        expect2("launch, missing key store", [corral, "launch", "--security", os.path.join(d, "none"), "--out", out] + dom[:2],
                "no such key store")
        if os.path.exists(out):
            fail("a launch with a missing key store made its output folder")
        broken = os.path.join(d, "broken")
        shutil.copytree(ks, broken)
        os.remove(os.path.join(broken, "vehicle-3", "key.pem"))
        expect2("vehicle 3, missing private key", [corral, "vehicle", "--id", "3", "--security", broken] + dom, "key.pem")
        expect2("launch, missing private key of vehicle 3", [corral, "launch", "--security", broken, "--out",
                                                             os.path.join(d, "r2")] + dom[:2], "vehicle-3/key.pem")
        expect2("vehicle 9 (no identity in the store)", [corral, "vehicle", "--id", "9", "--security", ks] + dom, "vehicle-9")
        # Properties given in a Fast DDS profile: a misspelled name, a misspelled plugin.
        good = props_for(ks, "decision")
        cases = [("misspelled property name", [(n.replace("dds.sec.access.plugin", "dds.sec.acces.plugin"), v) for n, v in good],
                  "dds.sec.acces.plugin"),
                 ("misspelled crypto plugin", [(n, v.replace("AES-GCM-GMAC", "AES-GCM-GMAX")) for n, v in good],
                  "AES-GCM-GMAX"),
                 ("misspelled auth plugin", [(n, v.replace("builtin.PKI-DH", "builtin.PKI_DH") if n == "dds.sec.auth.plugin"
                                              else v) for n, v in good], "PKI_DH"),
                 ("wrong key (another identity's)", [(n, v.replace("decision/key.pem", "world/key.pem")) for n, v in good],
                  "does not belong")]
        for label, props, want in cases:
            path = os.path.join(d, label.replace(" ", "_") + ".xml")
            profile(path, props)
            expect2("decision, " + label, [corral, "decision", "--profile", path] + dom, want)
        # The run-time self-checks alone (static checks off): the canary writer catches a
        # missing access-control or authentication plugin. (A missing crypto plugin is
        # caught by the static check only: docs/SECURITY.md.)
        for label, props, want in (cases[0], cases[2]):
            path = os.path.join(d, label.replace(" ", "_") + ".xml")
            expect2("decision, %s, run-time check only" % label, [corral, "decision", "--profile", path] + dom,
                    "not active", env={"CORRAL_SECURITY_SKIP_STATIC_CHECKS": "1"})
        # And the good profile does start secured (it waits for a world; it must not exit 2).
        path = os.path.join(d, "good.xml")
        profile(path, good)
        p = subprocess.run([corral, "decision", "--profile", path, "--domain", str(domain), "--startup-timeout", "2"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
        if p.returncode == 2:
            fail("a correct security profile was refused:\n" + p.stdout[-2000:])
        print("ok: a correct security profile starts (exit %d: no world on the domain, as expected)" % p.returncode)


def realtime_run(corral, domain, out, extra):
    rc, text = run([corral, "launch", "--clock", "realtime", "--domain", str(domain), "--out", out, "-q"] + extra, 600)
    o, r = outcome(out)
    if rc != 0 or not o["captured"] or o["collisions"] != 0:
        fail("realtime %s: exit %d, captured %s, collisions %s\n%s" % (extra, rc, o["captured"], o["collisions"],
                                                                       text[-2000:]))
    return o, r["run"]


# Bounds of the secured run against the plain one of the same test, on the same machine
# in the same minute (ratios, not times: what a loaded host does to both, it does to both).
P99_RATIO_MAX = 4.0      # secured loop latency p99 at most this many times the plain run's
BAD_COMMANDS_MAX = 0.01  # late + missing commands: the secured run at most 1 % of them more


def test_bench(corral, domain, repeats=1):
    """Plain and secured realtime runs of the default scenario, interleaved, same machine:
    security on costs at most P99_RATIO_MAX times the plain run's loop latency p99, and
    leaves at most BAD_COMMANDS_MAX of the commands more late or missing than the plain
    run does."""
    rows = []
    with tempfile.TemporaryDirectory() as d:
        ks = os.path.join(d, "keys")
        init_store(corral, ks)
        for n in range(repeats):
            for label, extra in (("plain", []), ("secured", ["--security", ks])):
                o, r = realtime_run(corral, domain, os.path.join(d, "%s-%d" % (label, n)), extra)
                lat = r["loop_latency_ms"]
                with open(os.path.join(d, "%s-%d" % (label, n), "run.json")) as f:
                    vehicles = len(json.load(f)["scenario"]["hunters"]) + 1
                rows.append((label, lat["p50"], lat["p99"], lat["max"], o["capture_time"], r["missing_commands"],
                             r["late_commands"], o["ticks"] * vehicles))
                if label == "secured" and not r["dds"]["secure"]:
                    fail("the secured run reports no security")
    med = lambda xs: sorted(xs)[len(xs) // 2]  # noqa: E731
    summary = {}
    for label in ("plain", "secured"):
        rs = [r for r in rows if r[0] == label]
        summary[label] = (med([r[1] for r in rs]), med([r[2] for r in rs]),
                          med([(r[5] + r[6]) / r[7] for r in rs]))
        for r in rs:
            print("%-8s captured at %.2f s; loop latency p50 %.3f ms, p99 %.3f ms, max %.3f ms; missing %d, late %d "
                  "of %d commands" % (r[0], r[4], r[1], r[2], r[3], r[5], r[6], r[7]))
    (p50a, p99a, bad_a), (p50b, p99b, bad_b) = summary["plain"], summary["secured"]
    print("bench-security: median of %d: plain p50 %.3f ms p99 %.3f ms; secured p50 %.3f ms p99 %.3f ms; "
          "secured/plain p50 x%.2f, p99 x%.2f; late + missing: plain %.2f %%, secured %.2f %%" %
          (repeats, p50a, p99a, p50b, p99b, p50b / p50a, p99b / p99a, 100 * bad_a, 100 * bad_b))
    if p99b > P99_RATIO_MAX * p99a:
        fail("secured loop latency p99 %.3f ms is more than %.1f x the plain run's %.3f ms" % (p99b, P99_RATIO_MAX, p99a))
    if bad_b > bad_a + BAD_COMMANDS_MAX:
        fail("secured run: %.2f %% of the commands late or missing, the plain run %.2f %% (at most %.0f %% more)" %
             (100 * bad_b, 100 * bad_a, 100 * BAD_COMMANDS_MAX))
    print("ok: secured/plain p99 x%.2f (at most x%.1f); late + missing %.2f %% secured, %.2f %% plain (at most "
          "%.0f %% more)" % (p99b / p99a, P99_RATIO_MAX, 100 * bad_b, 100 * bad_a, 100 * BAD_COMMANDS_MAX))


def main():
    corral, test, domain = sys.argv[1], sys.argv[2], corral_it.claim_domain(int(sys.argv[3]))
    args = sys.argv[4:]
    shm0 = corral_it.shm_entries()
    try:
        {"init": lambda: test_init(corral, domain),
         "lockstep": lambda: test_lockstep(corral, domain),
         "badconfig": lambda: test_badconfig(corral, domain),
         "bench": lambda: test_bench(corral, domain, int(args[0]) if args else 1)}[test]()
    finally:
        for l in corral_it.leftovers(domain):
            try:
                os.kill(int(l.split()[0]), signal.SIGKILL)
            except (ProcessLookupError, ValueError):
                pass
        for l in subprocess.run(["pgrep", "-f", "corral security intrude --domain %d " % domain],
                                stdout=subprocess.PIPE, text=True).stdout.split():
            try:
                os.kill(int(l), signal.SIGKILL)
            except (ProcessLookupError, ValueError):
                pass
    if corral_it.leftovers(domain):
        fail("processes left behind")
    new_shm = corral_it.shm_entries() - shm0
    if new_shm:
        fail("/dev/shm left with %s" % sorted(new_shm))


if __name__ == "__main__":
    main()
