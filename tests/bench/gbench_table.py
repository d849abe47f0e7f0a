#!/usr/bin/env python3
"""Turns a Google Benchmark JSON file into a markdown table (name, time per iteration, counters)."""
import json
import sys


def fmt_time(ns):
    if ns < 1e3:
        return f"{ns:.1f} ns"
    if ns < 1e6:
        return f"{ns / 1e3:.2f} us"
    if ns < 1e9:
        return f"{ns / 1e6:.2f} ms"
    return f"{ns / 1e9:.3f} s"


def main(path):
    with open(path) as f:
        data = json.load(f)
    scale = {"ns": 1, "us": 1e3, "ms": 1e6, "s": 1e9}
    rows = []
    counters = []
    for b in data.get("benchmarks", []):
        if b.get("run_type") == "aggregate":
            continue
        extra = {k: v for k, v in b.items()
                 if k not in ("name", "family_index", "per_family_instance_index", "run_name",
                              "run_type", "repetitions", "repetition_index", "threads",
                              "iterations", "real_time", "cpu_time", "time_unit", "label",
                              "aggregate_name", "aggregate_unit", "error_occurred", "error_message")}
        for k in extra:
            if k not in counters:
                counters.append(k)
        rows.append((b, extra))
    print("| benchmark | wall time / iter | cpu time / iter | iterations | "
          + " | ".join(counters) + (" |" if counters else ""))
    print("|---|---|---|---|" + "---|" * len(counters))
    for b, extra in rows:
        unit = scale[b.get("time_unit", "ns")]
        cells = [b["name"], fmt_time(b["real_time"] * unit), fmt_time(b["cpu_time"] * unit),
                 str(b["iterations"])]
        cells += [f"{extra[c]:.4g}" if isinstance(extra.get(c), (int, float)) else str(extra.get(c, ""))
                  for c in counters]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1])
