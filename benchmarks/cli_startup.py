"""Wall time of `ringc --help` against bare Python start-up and `import brian2`, median of runs.

    python benchmarks/cli_startup.py [--runs 10]

The CLI must answer in under 0.5 s, so it imports Brian2 only in commands that simulate."""
from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

COMMANDS = {
    "python -c pass (baseline)": [sys.executable, "-c", "pass"],
    "ringc --help": [sys.executable, "-m", "ringc.cli", "--help"],
    "python -c 'import brian2'": [sys.executable, "-c", "import brian2"],
}


def median_wall_s(command: list[str], runs: int) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=10)
    args = parser.parse_args()
    results = {name: median_wall_s(cmd, args.runs) for name, cmd in COMMANDS.items()}
    base = results["python -c pass (baseline)"]
    print(f"median of {args.runs} runs")
    for name, seconds in results.items():
        print(f"{name:<28}{seconds:>8.3f} s{seconds / base:>8.1f}x baseline")


if __name__ == "__main__":
    main()
