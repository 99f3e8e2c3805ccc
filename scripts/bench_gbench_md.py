#!/usr/bin/env python3
"""Google Benchmark JSON (--benchmark_format=json) -> one markdown table, for the page generators.

Usage: bench_gbench_md.py FILE.json [--repetitions-note]
One row per benchmark run (aggregates such as _mean/_median kept as their own rows); columns:
name, iterations, CPU time, wall (real) time in the benchmark's unit, then every user counter.
Prints the context line (Google Benchmark's own view of the machine) after the table.
"""
import json
import sys


def fmt(v):
    if isinstance(v, float):
        a = abs(v)
        if v == int(v) and a < 1e15:
            return "%d" % int(v)
        if a == 0:
            return "0"
        if a >= 1000:
            return "%.0f" % v
        if a >= 100:
            return "%.1f" % v
        if a >= 1:
            return "%.3g" % v if a < 10 else "%.2f" % v
        return "%.3g" % v
    return str(v)


def main():
    data = json.load(open(sys.argv[1]))
    runs = data.get("benchmarks", [])
    std = {"name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
           "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit",
           "aggregate_name", "aggregate_unit", "error_occurred", "error_message", "label"}
    counters = []
    for r in runs:
        for k in r:
            if k not in std and k not in counters:
                counters.append(k)
    head = ["benchmark", "iterations", "CPU time", "wall time"] + counters
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in runs:
        if r.get("error_occurred"):
            print("| %s | error: %s |" % (r["name"], r.get("error_message", "")) + " |" * (len(head) - 2))
            continue
        unit = r.get("time_unit", "ns")
        row = [("`%s`" % r["name"]) + (" (%s)" % r["label"] if r.get("label") else ""), str(r.get("iterations", "")),
               "%s %s" % (fmt(float(r["cpu_time"])), unit), "%s %s" % (fmt(float(r["real_time"])), unit)]
        row += [fmt(r[c]) if c in r else "" for c in counters]
        print("| " + " | ".join(row) + " |")
    ctx = data.get("context", {})
    caches = ", ".join("L%d %s %d KiB" % (c["level"], c["type"][0].lower(), c["size"] // 1024)
                       for c in ctx.get("caches", []))
    print()
    print("Google Benchmark context: %s CPUs at %s MHz%s; library build type %s; load average at start %s." % (
        ctx.get("num_cpus", "?"), ctx.get("mhz_per_cpu", "?"), (", caches " + caches) if caches else "",
        ctx.get("library_build_type", "?"), " ".join("%.2f" % x for x in ctx.get("load_avg", []))))


if __name__ == "__main__":
    main()
