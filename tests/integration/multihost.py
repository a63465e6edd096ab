#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Several hosts made of network namespaces: corral over real UDP between them.

Usage: multihost.py CORRAL_BIN MODE DOMAIN SOURCE_DIR
  MODE lockstep   multicast discovery (deploy/dds/udp-multicast.xml); lockstep run equals corral sim
       peers      unicast discovery from deploy/dds/initial-peers.xml (its peer list replaced by
                  the namespaces' addresses), no multicast route; equals corral sim
       ds         a real `fastdds discovery` server in its own namespace, every process with
                  --discovery-server, no multicast route; equals corral sim
       cut        realtime; one hunter's link is cut mid-run (ip link set ... down) and comes back

Each process (world, decision, target, each hunter; the discovery server) runs in its own
namespace with its own host name, on a veth pair to one bridge; only the world gets the
scenario file (the others take it from the world). Shared memory would cross namespaces and
fake the network, so the test checks that no corral process maps anything in /dev/shm.
Without the rights (not root, no `ip netns`) it exits 77, which CTest reports as skipped.
Namespaces, veths and the bridge are removed whatever happens (names unique per test run).
"""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from corral_it import claim_domain  # noqa: E402

SKIP = 77
OUTCOME_SKIP = {"run"}


def fail(msg):
    print("FAIL: " + msg, flush=True)
    sys.exit(1)


def sh(*cmd, check=True):
    p = subprocess.run(list(cmd), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if check and p.returncode != 0:
        raise RuntimeError("%s: %s" % (" ".join(cmd), p.stdout.strip()))
    return p


class Net:
    """A bridge and one namespace per host, each on a veth pair, 10.231.D.0/24."""

    def __init__(self, domain, multicast_route):
        self.tag = "%d%d" % (domain, os.getpid() % 1000)
        self.bridge = "cmb" + self.tag
        self.subnet = "10.231.%d" % domain
        self.multicast_route = multicast_route
        self.hosts = {}  # name -> (netns, host-side veth, address)
        self.up = False

    def create(self):
        sh("ip", "link", "add", self.bridge, "type", "bridge")
        self.up = True
        sh("ip", "link", "set", self.bridge, "up")

    def add_host(self, name):
        i = len(self.hosts) + 1
        ns = "corral-mh%s-%s" % (self.tag, name)
        veth, peer = "cmv%s%d" % (self.tag, i), "cmp%s%d" % (self.tag, i)
        addr = "%s.%d" % (self.subnet, i)
        self.hosts[name] = (ns, veth, addr)
        sh("ip", "netns", "add", ns)
        sh("ip", "link", "add", veth, "type", "veth", "peer", "name", peer)
        sh("ip", "link", "set", peer, "netns", ns)
        sh("ip", "link", "set", veth, "master", self.bridge)
        sh("ip", "link", "set", veth, "up")
        sh("ip", "-n", ns, "link", "set", "lo", "up")
        sh("ip", "-n", ns, "link", "set", peer, "name", "eth0")
        sh("ip", "-n", ns, "addr", "add", addr + "/24", "dev", "eth0")
        sh("ip", "-n", ns, "link", "set", "eth0", "up")
        if self.multicast_route:
            sh("ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", "eth0")
        return addr

    def link(self, name, up):
        sh("ip", "link", "set", self.hosts[name][1], "up" if up else "down")

    def destroy(self):
        for ns, veth, _ in self.hosts.values():
            sh("ip", "netns", "del", ns, check=False)  # takes its end of the veth along
            sh("ip", "link", "del", veth, check=False)
        if self.up:
            sh("ip", "link", "del", self.bridge, check=False)


class Procs:
    def __init__(self, logdir):
        self.logdir = logdir
        self.procs = {}

    def start(self, net, host, argv, env=None):
        ns = net.hosts[host][0]
        log = open(os.path.join(self.logdir, host + ".log"), "w")
        # Own UTS namespace: each "host" has its own host name (what the world reports).
        inner = "hostname %s && exec %s" % (host, " ".join("'%s'" % a for a in argv))
        cmd = ["ip", "netns", "exec", ns, "unshare", "--uts", "sh", "-c", inner]
        self.procs[host] = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                                            env=dict(os.environ, **(env or {})))
        return self.procs[host]

    def shm_mapped(self):
        """/dev/shm files mapped by any running child or its descendants (same session)."""
        found = set()
        sessions = {p.pid for p in self.procs.values()}
        pids = []
        for n in os.listdir("/proc"):
            if n.isdigit():
                try:
                    if os.getsid(int(n)) in sessions:
                        pids.append(int(n))
                except (ProcessLookupError, PermissionError):
                    pass
        for pid in pids:
            try:
                with open("/proc/%d/maps" % pid) as f:
                    for line in f:
                        if "/dev/shm/" in line:
                            found.add(line.split()[-1])
            except (FileNotFoundError, ProcessLookupError):
                pass
        return found

    def log(self, host):
        try:
            return open(os.path.join(self.logdir, host + ".log")).read()
        except FileNotFoundError:
            return ""

    def stop_all(self):
        for p in self.procs.values():
            if p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGTERM)
                except ProcessLookupError:
                    pass
        deadline = time.time() + 5
        for p in self.procs.values():
            try:
                p.wait(timeout=max(0.1, deadline - time.time()))
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


def outcome(path):
    with open(os.path.join(path, "result.json")) as f:
        r = json.load(f)
    return {k: v for k, v in r.items() if k not in OUTCOME_SKIP}, r


def peers_profile(src, addrs, out):
    """deploy/dds/initial-peers.xml with its peer list replaced by the namespaces' addresses."""
    text = open(src).read()
    peers = "".join("\n            <locator><udpv4><address>%s</address></udpv4></locator>" % a for a in addrs)
    text, n = re.subn(r"<initialPeersList>.*?</initialPeersList>",
                      "<initialPeersList>%s\n          </initialPeersList>" % peers, text, flags=re.S)
    if n != 1:
        fail("%s has no <initialPeersList>" % src)
    open(out, "w").write(text)


def wait_for(pred, timeout, step=0.1):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if pred():
            return True
        time.sleep(step)
    return pred()


def main():
    corral, mode, domain, src = sys.argv[1], sys.argv[2], claim_domain(int(sys.argv[3])), sys.argv[4]
    if os.geteuid() != 0:
        print("SKIP: needs root (network namespaces, veth, a bridge); run as root to test several hosts")
        sys.exit(SKIP)
    for tool in ("ip", "unshare"):
        if not shutil.which(tool):
            print("SKIP: `%s` not found (Debian: iproute2, util-linux)" % tool)
            sys.exit(SKIP)
    probe = "corral-mhprobe-%d" % os.getpid()
    if sh("ip", "netns", "add", probe, check=False).returncode != 0:
        print("SKIP: cannot create a network namespace here (`ip netns add` refused)")
        sys.exit(SKIP)
    sh("ip", "netns", "del", probe, check=False)
    if mode == "ds" and not shutil.which("fastdds"):
        print("SKIP: `fastdds` (Debian: fastdds-tools) not found for the discovery server")
        sys.exit(SKIP)

    scenario = os.path.join(src, "deploy/scenarios/paper-5.2.yaml")
    hunters = [1, 2, 3, 4]
    net = Net(domain, multicast_route=mode in ("lockstep", "cut"))
    tmp = tempfile.mkdtemp(prefix="corral-mh-")
    procs = Procs(tmp)
    shm0 = set(os.listdir("/dev/shm"))

    def cleanup(*_):
        procs.stop_all()
        net.destroy()
        shutil.rmtree(tmp, ignore_errors=True)

    signal.signal(signal.SIGTERM, lambda *_: (cleanup(), sys.exit(1)))
    try:
        net.create()
        roles = ["world", "decision", "target"] + ["hunter%d" % h for h in hunters]
        addrs = [net.add_host(r) for r in roles]
        extra = []
        if mode == "ds":
            ds_addr = net.add_host("discovery")
            # The server too on UDP only: the transports of -x's profile (its default one).
            procs.start(net, "discovery", ["fastdds", "discovery", "-i", "0", "-l", ds_addr, "-p", "11811",
                                           "-x", os.path.join(src, "deploy/dds/discovery-server-host.xml")])
            extra = ["--profile", os.path.join(src, "deploy/dds/udp-multicast.xml"),
                     "--discovery-server", ds_addr + ":11811"]
        elif mode == "peers":
            prof = os.path.join(tmp, "initial-peers.xml")
            peers_profile(os.path.join(src, "deploy/dds/initial-peers.xml"), addrs, prof)
            extra = ["--profile", prof]
        else:
            extra = ["--profile", os.path.join(src, "deploy/dds/udp-multicast.xml")]
        clock = "realtime" if mode == "cut" else "lockstep"
        out = os.path.join(tmp, "world-out")
        common = ["--domain", str(domain)] + extra
        world = procs.start(net, "world", [corral, "world", "--scenario", scenario, "--clock", clock, "--out", out,
                                           "--startup-timeout", "90"] + common)
        # Everyone else starts with only --domain, --id and a profile: no scenario file.
        procs.start(net, "decision", [corral, "decision", "--startup-timeout", "90"] + common)
        procs.start(net, "target", [corral, "target", "--startup-timeout", "90"] + common)
        for h in hunters:
            procs.start(net, "hunter%d" % h, [corral, "vehicle", "--id", str(h), "--startup-timeout", "90"] + common)

        shm_seen = set()
        started = wait_for(lambda: "started at tick 0" in procs.log("world") or world.poll() is not None, 120)
        if not started or world.poll() not in (None, 0, 1):
            fail("the run did not start across the namespaces:\n" +
                 "\n".join("[%s] %s" % (r, procs.log(r)[-800:]) for r in roles))
        cut_at = None
        if mode == "cut":
            # Mid-run: hunter 3's link down for longer than the participant lease (3 s),
            # then back up.
            time.sleep(4)
            shm_seen |= procs.shm_mapped()
            cut_at = time.time()
            net.link("hunter3", False)
            time.sleep(6)
            net.link("hunter3", True)
        while world.poll() is None:
            shm_seen |= procs.shm_mapped()
            time.sleep(0.2)
            if time.time() > (cut_at or time.time()) + 300:
                fail("the world did not finish")
        rc = world.returncode
        for r in roles[1:]:
            p = procs.procs[r]
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                fail("%s did not exit after the world finished:\n%s" % (r, procs.log(r)[-1500:]))
            if p.returncode != 0:
                fail("%s exited %d:\n%s" % (r, p.returncode, procs.log(r)[-1500:]))
        if rc not in (0, 1):
            fail("world exited %d:\n%s" % (rc, procs.log("world")[-3000:]))
        o, r = outcome(out)
        if shm_seen:
            fail("corral processes mapped /dev/shm files: %s" % sorted(shm_seen))
        new_shm = {n for n in set(os.listdir("/dev/shm")) - shm0 if "fast" in n}
        hosts = r["run"].get("clock_offset_ms", {}).get("hosts", {})
        procs_rep = r["run"]["processes"]
        for h in hunters:
            rep = procs_rep.get("vehicle-%d" % h)
            if not rep or rep.get("steps", 0) <= 0:
                fail("vehicle %d (started with no scenario file in its own namespace) took no part: %s" %
                     (h, json.dumps(rep)))
        want_hosts = {"target"} | {"hunter%d" % h for h in hunters}
        if set(hosts) != want_hosts:
            fail("clock offsets reported for hosts %s, expected %s" % (sorted(hosts), sorted(want_hosts)))

        if mode != "cut":
            sim_out = os.path.join(tmp, "sim-out")
            p = subprocess.run([corral, "sim", scenario, "--out", sim_out], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, timeout=300)
            so, _ = outcome(sim_out)
            if so != o:
                diff = {k: (so.get(k), o.get(k)) for k in set(so) | set(o) if so.get(k) != o.get(k)}
                fail("distributed over namespaces differs from corral sim: %s" % json.dumps(diff)[:2000])
            ca = open(os.path.join(sim_out, "trajectory.csv"), "rb").read()
            cb = open(os.path.join(out, "trajectory.csv"), "rb").read()
            if ca != cb:
                fail("trajectory CSVs differ between corral sim and the namespaced run")
            if not o["captured"]:
                fail("the default scenario was not captured")
            print("ok: %s over %d namespaces (UDP, no /dev/shm; %s): captured at %.2f s, outcome and CSV (%d bytes) "
                  "equal to corral sim; %.0f ticks/s; clock offsets %s" %
                  (mode, len(net.hosts), "discovery server " + ds_addr if mode == "ds" else
                   "initial peers" if mode == "peers" else "multicast discovery", o["capture_time"], len(cb),
                   r["run"]["ticks_per_s"], {h: round(v["offset_ms"], 3) for h, v in hosts.items()}))
        else:
            links = r["run"].get("links", {}).get("vehicle-3", [])
            events = [e["event"] for e in links]
            if not any(e.startswith("unmatched") for e in events):
                fail("the world did not report vehicle 3's lost link: %s" % json.dumps(r["run"].get("links")))
            if not any(e == "matched again" for e in events):
                fail("the world did not report vehicle 3 back: %s" % json.dumps(links))
            gaps = [e for e in links if e["event"] == "commands missing"]
            if not gaps or gaps[0]["until_tick"] is None:
                fail("vehicle 3's commands did not come back after the link: %s" % json.dumps(links))
            if procs_rep.get("vehicle-3", {}).get("steps", 0) * r["run"].get("rate", 1) <= 0:
                fail("vehicle 3 made no steps")
            late = {h: procs_rep.get("vehicle-%d" % h, {}).get("late", 0) for h in (2, 4)}
            # Its ring neighbours (2 and 4) went without its samples while it was cut.
            if not all(n > 0 for n in late.values()):
                fail("neighbours of hunter 3 saw no late samples while it was cut: %s" % late)
            # Its neighbours and the decision noticed through DDS liveliness (the cut
            # writer stops asserting it; its lease is 0.7 s): each reports, under
            # went_silent, the wall time its reader lost hunter 3 (the namespaces share
            # this host's clock, so it compares with the time of the cut).
            noticed = {}
            for role in ("vehicle-2", "vehicle-4", "decision"):
                times = [t for t in procs_rep.get(role, {}).get("went_silent", {}).get("3", [])
                         if t >= cut_at * 1e3 - 50]
                if not times:
                    fail("%s did not notice through DDS liveliness that hunter 3 went silent: %s\n%s" %
                         (role, json.dumps(procs_rep.get(role, {}).get("went_silent")),
                          procs.log("decision" if role == "decision" else "hunter" + role[-1])[-1500:]))
                noticed[role] = round(times[0] - cut_at * 1e3)
                if noticed[role] > 2000:
                    fail("%s noticed hunter 3's cut link only after %d ms" % (role, noticed[role]))
            print("ok: realtime, hunter 3's link cut for 6 s: world saw %s; commands missing ticks %d-%d, then back; "
                  "neighbours' late samples %s; liveliness loss noticed after %s ms; the run went on: captured=%s, "
                  "lost=%s, exit %d" % (events, gaps[0]["tick"], gaps[0]["until_tick"], late, noticed, o["captured"],
                                        o["lost"], rc))
        if new_shm:
            print("note: /dev/shm gained %s during the test (not mapped by this test's processes: another test's)" %
                  sorted(new_shm))
    finally:
        cleanup()


if __name__ == "__main__":
    main()
