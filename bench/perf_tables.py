#!/usr/bin/env python3
"""Markdown tables of docs/performance.md from a bench/run-all.sh JSON.

    python3 bench/perf_tables.py bench/results/latest.json
"""
import json
import re
import sys


def rows(run, prefix):
    return [b for b in run["benchmarks"] if b["name"].startswith(prefix)
            and b.get("run_type", "iteration") == "iteration"]


def main(path):
    data = json.load(open(path))
    runs = data["benchmarks"]
    m = data["machine"]
    print(f"Machine: {m['cpu']}, {m['cores']} cores, {m['compiler']}; "
          f"load average at the end {m['load_average_at_end'][0]:.1f}.\n")

    print("### INN passes against their GEMM chain (`innik_inn_bench`)\n")
    print("| pass | width | batch | samples/s | INN µs/call | GEMM µs/call | gemm_ratio |")
    print("|---|---|---|---|---|---|---|")
    for b in rows(runs["inn"], "BM_Inn"):
        w, batch = re.findall(r"width:(\d+)/batch:(\d+)", b["name"])[0]
        kind = "inverse" if "Inverse" in b["name"] else "forward"
        per_second = int(batch) / (b["inn_us"] * 1e-6)  # thread CPU time per call
        print(f"| {kind} | {w} | {batch} | {per_second:.3g} | {b['inn_us']:.4g} | "
              f"{b['gemm_us']:.4g} | {b['gemm_ratio']:.2f} |")

    print("\n### Training step, batch 500 (`innik_train_bench`)\n")
    print("| recipe | width | samples/s (CPU) | ms per step (CPU) |")
    print("|---|---|---|---|")
    for b in rows(runs["train"], "BM_TrainStep"):
        recipe = b["name"].split("/")[0].replace("BM_TrainStep", "")
        print(f"| {recipe} | {b['name'].split('/')[1]} | {b['items_per_second']:.3g} | "
              f"{b['cpu_time']:.3g} |")

    print("\n### Refinement of one seed (`innik_refine_bench`)\n")
    print("| benchmark | µs per seed (CPU) |")
    print("|---|---|")
    for b in rows(runs["refine"], "BM_"):
        print(f"| {b['name']} | {b['cpu_time']:.3g} |")

    print("\n### One refined solution against one Newton–Raphson solve (`innik_solve_bench`)\n")
    print("| k | width | INN µs per solution | NR µs per solve | ratio_to_nr | INN success | NR success |")
    print("|---|---|---|---|---|---|---|")
    for b in rows(runs["solve"], "BM_PerSolutionVsNewton") + rows(runs["solve_w128"], "BM_PerSolutionVsNewton"):
        print(f"| {b['name'].split('/')[1]} | {b['hidden']:.0f} | {b['inn_us']:.3g} | "
              f"{b['nr_us']:.3g} | {b['ratio_to_nr']:.2f} | {b['inn_success']:.3f} | "
              f"{b['nr_success']:.3f} |")

    print("\n### solve(pose, k), µs per call (CPU) (`innik_solve_bench`)\n")
    print("| k | INN refined | INN refined, reused workspace | INN seeds only | Newton–Raphson |")
    print("|---|---|---|---|---|")
    table = {}
    for b in rows(runs["solve"], "BM_Solve"):
        name, k = b["name"].split("/")[:2]
        if name == "BM_SolveBatch":
            continue
        table.setdefault(k, {})[name] = b["cpu_time"]
    for k, t in table.items():
        print(f"| {k} | {t.get('BM_SolveInnRefined', 0):.4g} | {t.get('BM_SolveInnRefinedReused', 0):.4g} | "
              f"{t.get('BM_SolveInnSeedsOnly', 0):.4g} | {t.get('BM_SolveNewtonRaphson', 0):.4g} |")

    batch = {b["name"].split("/")[1]: b for b in rows(runs["solve"], "BM_SolveBatch")}
    if "1" in batch and "2" in batch:
        t1, t2 = batch["1"]["real_time"], batch["2"]["real_time"]
        print(f"\n`solve_batch` (1000 poses, k = 10, wall time): 1 thread {t1:.4g} ms, "
              f"2 threads {t2:.4g} ms, speed-up {t1 / t2:.2f}x.")


if __name__ == "__main__":
    main(sys.argv[1])
