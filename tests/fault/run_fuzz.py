#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""A bounded libFuzzer run of one corral fuzz target (docs/FAULTS.md).

Usage: run_fuzz.py TARGET SECONDS CORPUS_DIR [SEED_DIR...]
Fails when the target finds a crash, a sanitizer report or a failed check; prints how
many inputs it ran.
"""
import os
import re
import subprocess
import sys
import tempfile


def main():
    target, seconds, corpus = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    seeds = [d for d in sys.argv[4:] if os.path.isdir(d)]
    os.makedirs(corpus, exist_ok=True)
    env = dict(os.environ)
    # A sequence length of 2^32 is a bad_alloc that the harness refuses (bus::SafeType
    # does the same in the processes): let ASan return null instead of aborting.
    env["ASAN_OPTIONS"] = "allocator_may_return_null=1:max_allocation_size_mb=256:detect_leaks=1"
    env["UBSAN_OPTIONS"] = "print_stacktrace=1:halt_on_error=1"
    with tempfile.TemporaryDirectory() as art:
        cmd = [target, "-max_total_time=%d" % seconds, "-timeout=10", "-rss_limit_mb=2048", "-malloc_limit_mb=512",
               "-max_len=8192", "-print_final_stats=1", "-artifact_prefix=" + art + "/", corpus] + seeds
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                           timeout=seconds + 300)
        found = os.listdir(art)
        runs = re.findall(r"stat::number_of_executed_units:\s*(\d+)", p.stdout)
        if p.returncode != 0 or found:
            print(p.stdout[-6000:])
            print("FAIL: %s exited %d; artifacts %s" % (os.path.basename(target), p.returncode, found))
            sys.exit(1)
        print("ok: %s ran %s inputs in %d s, clean (corpus %d files)" %
              (os.path.basename(target), runs[-1] if runs else "?", seconds, len(os.listdir(corpus))))


if __name__ == "__main__":
    main()
