#!/usr/bin/env python3
"""Loose against tight visual coupling through the whole `fieldslam run`: APE, the window solve
per keyframe (mean, median, longest) and the final batch, each run pinned to one core.

Inputs: KITTI 06 frames 0-50 (configs/kitti_stereo.yaml, stereo only), EuRoC V1_01's excerpt
(configs/euroc_stereo_imu.yaml: 40 stereo pairs, 145.6 s of IMU) and simulated stereo + IMU
flights without GNSS (configs/sim_stereo_imu.yaml): the canal (configs/sim_canal_small.yaml,
15 s, no LiDAR) and the forest (configs/sim_forest.yaml, 10 s, no LiDAR) for each seed.

  python3 bench/visual/coupling_bench.py               # seeds 1-4
  python3 bench/visual/coupling_bench.py --seeds 1 2 --set backend.window_size=8

Options: --seeds N... (simulated flights), --core N (default 0), --fieldslam PATH (default
build/apps/fieldslam), --work DIR (flights and runs; default a temporary folder, removed),
--set KEY=VALUE (passed to every fieldslam run). The timing figures are timing.json's `backend`
`solve` and `batch` (wall time of the calls; median within 1 %).
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(os.path.dirname(ROOT), "shared", "data")


def run(cmd, core):
    if shutil.which("taskset"):
        cmd = ["taskset", "-c", str(core)] + cmd
    done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        sys.exit(f"failed ({done.returncode}): {' '.join(cmd)}\n{done.stderr[-2000:]}")


def simulate(args, config, out, seed, sets):
    if os.path.exists(os.path.join(out, "manifest.json")):
        return
    cmd = [args.fieldslam, "simulate", "--config", os.path.join(ROOT, "configs", config),
           "--out", out, "--set", f"sim.seed={seed}", "--set", "sim.lidar.enabled=false"]
    for s in sets:
        cmd += ["--set", s]
    run(cmd, args.core)


def estimate(args, config, dataset, out, coupling):
    cmd = [args.fieldslam, "run", "--config", os.path.join(ROOT, "configs", config),
           "--dataset", dataset, "--out", out, "--set", f"visual_frontend.coupling={coupling}"]
    for s in args.set:
        cmd += ["--set", s]
    if os.path.exists(out):
        shutil.rmtree(out)
    run(cmd, args.core)
    timing = json.load(open(os.path.join(out, "timing.json")))["modules"]["backend"]
    report = os.path.join(out, "report.json")
    ape = None
    if os.path.exists(report):
        ape = json.load(open(report))["estimates"][0]["ape"]["stats"]["rmse"]
    solve = timing.get("solve", {})
    return {
        "ape": ape,
        "solve_mean": solve.get("ms_per_item", 0.0),
        "solve_median": solve.get("median_ms", 0.0),
        "solve_max": solve.get("max_ms", 0.0),
        "keyframes": solve.get("count", 0),
        "batch": timing.get("batch", {}).get("total_ms", 0.0),
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    p.add_argument("--core", type=int, default=0)
    p.add_argument("--fieldslam", default=os.path.join(ROOT, "build", "apps", "fieldslam"))
    p.add_argument("--work", default=None)
    p.add_argument("--set", action="append", default=[])
    args = p.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="fieldslam-coupling.")
    os.makedirs(work, exist_ok=True)
    cases = []
    if os.path.isdir(os.path.join(DATA, "kitti06_stereo")):
        cases.append(("KITTI 06 frames 0-50", "kitti_stereo.yaml",
                      os.path.join(DATA, "kitti06_stereo")))
    if os.path.isdir(os.path.join(DATA, "euroc_v101_excerpt")):
        cases.append(("EuRoC V1_01 excerpt, 145.6 s", "euroc_stereo_imu.yaml",
                      os.path.join(DATA, "euroc_v101_excerpt")))
    for seed in args.seeds:
        canal = os.path.join(work, f"canal_{seed}")
        simulate(args, "sim_canal_small.yaml", canal, seed, ["sim.duration_s=15"])
        cases.append((f"sim canal 15 s, seed {seed}", "sim_stereo_imu.yaml", canal))
        forest = os.path.join(work, f"forest_{seed}")
        simulate(args, "sim_forest.yaml", forest, seed,
                 ["sim.duration_s=10", "sim.camera.write_labels=false"])
        cases.append((f"sim forest 10 s, seed {seed}", "sim_stereo_imu.yaml", forest))
    print("| input | coupling | APE (m) | window solve mean / median / max (ms per keyframe) "
          "| keyframes | final batch (ms) |")
    print("|---|---|---|---|---|---|")
    try:
        for i, (name, config, dataset) in enumerate(cases):
            for coupling in ("loose", "tight"):
                r = estimate(args, config, dataset, os.path.join(work, f"run_{i}_{coupling}"),
                             coupling)
                ape = "-" if r["ape"] is None else f"{r['ape']:.4f}"
                print(f"| {name} | {coupling} | {ape} | {r['solve_mean']:.1f} / "
                      f"{r['solve_median']:.1f} / {r['solve_max']:.1f} | {r['keyframes']} | "
                      f"{r['batch']:.1f} |", flush=True)
    finally:
        if args.work is None:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
