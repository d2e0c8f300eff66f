"""`ringc live` on the emulator, sustained: a sender feeds 100 velocity samples per second (a
0.2 Hz sine of +-60 deg/s after the 1 s cue) into `ringc live --placement P` through a pipe for
--minutes; ringc's own stats (`--stats`) give the latency percentiles (arrival of a sample to the
write of its angle) and the loop's lag (wall minus emulated time) at the start and the end.
Printed beside the 20 ms goal; the sender's own pacing error is printed too (the baseline: what
any loop reading this pipe would see).

    python benchmarks/live_latency.py [--minutes 10] [--spec dynapse1_ring40]"""
from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _say import say  # run as a script: benchmarks/ is on sys.path

GOAL_MS = 20.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--spec", default="dynapse1_ring40")
    parser.add_argument("--rate-hz", type=float, default=100.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        chip = Path(folder) / "chip"
        say(f"compile and calibrate {args.spec} (1 repetition)")
        subprocess.run(["ringc", "compile", args.spec, "--target", "dynapse1", "-o", str(chip)], check=True,
                       capture_output=True)
        subprocess.run(["ringc", "calibrate", "--placement", str(chip / "placement.json"), "--repetitions", "1"],
                       check=True, capture_output=True)
        stats = Path(folder) / "stats.json"
        say(f"ringc live for {args.minutes:g} min at {args.rate_hz:g} samples/s")
        proc = subprocess.Popen(["ringc", "live", "--placement", str(chip / "placement.json"), "--stats", str(stats),
                                 "--angle-out", str(Path(folder) / "angles.csv")],
                                stdin=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        period = 1.0 / args.rate_hz
        count = int(args.minutes * 60 * args.rate_hz)
        start = time.monotonic()
        late = []
        for i in range(count):
            due = start + i * period
            time.sleep(max(0.0, due - time.monotonic()))
            late.append((time.monotonic() - due) * 1e3)
            t = i * period
            v = 0.0 if t < 1.0 else 60.0 * math.sin(2 * math.pi * 0.2 * (t - 1.0))
            proc.stdin.write(f"{t:.3f},{v:.3f}\n")
            proc.stdin.flush()
        proc.stdin.close()
        err = proc.stderr.read()
        proc.wait()
        if proc.returncode:
            sys.exit(f"ringc live failed: {err}")
        summary = json.loads(stats.read_text())
    lat, lag = summary["latency_ms"], summary["lag_ms"]
    late.sort()
    print(f"{summary['samples']} samples in {args.minutes:g} min ({args.spec}, emulator)")
    print(f"latency ms: p50 {lat['p50']:.2f}, p90 {lat['p90']:.2f}, p99 {lat['p99']:.2f}, max {lat['max']:.2f}; "
          f"p99 / {GOAL_MS:g} ms goal = {lat['p99'] / GOAL_MS:.2f}, max / goal = {lat['max'] / GOAL_MS:.2f}")
    print(f"loop lag ms (wall - emulated): first {lag['first']:.2f}, last {lag['last']:.2f}, max {lag['max']:.2f}")
    print(f"sender pacing (baseline) ms late: p50 {late[len(late) // 2]:.2f}, p99 {late[int(len(late) * 0.99)]:.2f}, "
          f"max {late[-1]:.2f}")


if __name__ == "__main__":
    main()
