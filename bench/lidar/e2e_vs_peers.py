#!/usr/bin/env python3
"""End-to-end LiDAR odometry speed as a user measures it: fieldslam against its peers.

Runs the whole `fieldslam run --config configs/lidar_only.yaml` on a folder of scans, then
KISS-ICP's C++ pipeline and small_gicp's frame-to-frame GICP (built from ../shared/peers) on the
same folder, each pinned to the same core, one after the other, and repeated. Every figure is of
the whole process: reading, the first scan and the allocator included. Start-up is the same
command on a folder holding only the first scan; ms per scan = (whole - start-up) / (scans - 1).

  python3 bench/lidar/e2e_vs_peers.py ../shared/data/kitti_raw_excerpt ../shared/data/kitti_scans

Options: --core N (default 0), --repeats N (default 3, the median is reported), --peers DIR
(default /tmp/fieldslam-peers; built there with ../shared/peers/build.sh when missing),
--fieldslam PATH (default build/apps/fieldslam), --set KEY=VALUE (passed to fieldslam run).
"""
import argparse
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCAN_EXTENSIONS = (".bin", ".pcd", ".ply")


def scan_files(folder):
    for sub in ("velodyne", "."):
        d = os.path.join(folder, sub)
        if os.path.isdir(d):
            files = sorted(f for f in os.listdir(d) if f.endswith(SCAN_EXTENSIONS))
            if files:
                return d, files
    sys.exit(f"{folder}: no .bin/.pcd/.ply scans")


def timed(cmd):
    """Wall seconds, peak RSS (MiB) and minor page faults of one child process."""
    start = time.perf_counter()
    child = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    stderr = child.stderr.read()
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - start
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode != 0:
        sys.exit(f"failed ({child.returncode}): {' '.join(cmd)}\n{stderr[-2000:]}")
    return wall, usage.ru_maxrss / 1024.0, usage.ru_minflt


def read_positions(path):
    rows = []
    with open(path) as f:
        for line in f:
            v = line.split()
            if not v or v[0].startswith("#"):
                continue
            v = [float(x) for x in v]
            rows.append((v[1], v[2], v[3]) if len(v) == 8 else (v[3], v[7], v[11]))
    return rows


def path_length(rows):
    return sum(math.dist(a, b) for a, b in zip(rows, rows[1:]))


class System:
    def __init__(self, name, command, trajectory):
        self.name, self.command, self.trajectory = name, command, trajectory
        self.whole, self.startup, self.rss, self.faults, self.length = [], [], [], [], None


def make_systems(args):
    sets = [x for s in args.set for x in ("--set", s)]
    fieldslam = System(
        "fieldslam",
        lambda d, o: [args.fieldslam, "-q", "run", "--config",
                      os.path.join(ROOT, "configs/lidar_only.yaml"), "--dataset", d, "--out", o]
        + sets,
        lambda o: os.path.join(o, "trajectory.tum"))
    kiss = System(
        "KISS-ICP",
        lambda d, o: [os.path.join(args.peers, "bin/kiss_icp_kitti"), d, "--threads", "1",
                      "--quiet", "--out", os.path.join(o, "poses.txt")],
        lambda o: os.path.join(o, "poses.txt"))
    gicp = System(
        "small_gicp",
        lambda d, o: [os.path.join(args.peers, "bin/small_gicp_kitti"), d, "--mode", "gicp",
                      "--max-corr", "3", "--threads", "1", "--quiet", "--out",
                      os.path.join(o, "poses.txt")],
        lambda o: os.path.join(o, "poses.txt"))
    return [fieldslam, kiss, gicp]


def bench_folder(folder, args):
    scan_dir, files = scan_files(folder)
    if len(files) < 2:
        sys.exit(f"{folder}: needs at least two scans")
    work = tempfile.mkdtemp(prefix="fieldslam-e2e-")
    first = os.path.join(work, "first_scan")
    os.makedirs(first)
    os.symlink(os.path.join(os.path.abspath(scan_dir), files[0]), os.path.join(first, files[0]))
    systems = make_systems(args)
    pin = ["taskset", "-c", str(args.core)]
    for rep in range(args.repeats):
        for s in systems:
            o = os.path.join(work, s.name, str(rep))
            os.makedirs(o, exist_ok=True)
            s.startup.append(timed(pin + s.command(first, o))[0])
            wall, rss, faults = timed(pin + s.command(os.path.abspath(folder), o))
            s.whole.append(wall)
            s.rss.append(rss)
            s.faults.append(faults)
            s.length = path_length(read_positions(s.trajectory(o)))
    report(folder, len(files), systems)
    shutil.rmtree(work)


def report(folder, n, systems):
    print(f"\n{folder}: {n} scans, core pinned, median of {len(systems[0].whole)} runs")
    print(f"{'system':<11} {'ms/scan':>8} {'whole s':>8} {'start-up s':>10} {'peak MiB':>9} "
          f"{'minor faults':>12} {'path m':>8}")
    per_scan = {}
    for s in systems:
        whole, start = statistics.median(s.whole), statistics.median(s.startup)
        per_scan[s.name] = (whole - start) / (n - 1) * 1e3
        print(f"{s.name:<11} {per_scan[s.name]:8.2f} {whole:8.3f} {start:10.3f} "
              f"{max(s.rss):9.1f} {int(statistics.median(s.faults)):12d} {s.length:8.3f}")
    fs, kiss, gicp = systems
    print(f"ratio KISS-ICP / fieldslam: {per_scan['KISS-ICP'] / per_scan['fieldslam']:.2f}x; "
          f"small_gicp / fieldslam: {per_scan['small_gicp'] / per_scan['fieldslam']:.2f}x")
    print(f"path length fieldslam vs KISS-ICP {100 * (fs.length / kiss.length - 1):+.2f} %, "
          f"vs small_gicp {100 * (fs.length / gicp.length - 1):+.2f} %; "
          f"KISS-ICP vs small_gicp {100 * (kiss.length / gicp.length - 1):+.2f} %")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folders", nargs="+")
    p.add_argument("--core", type=int, default=0)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--peers", default="/tmp/fieldslam-peers")
    p.add_argument("--fieldslam", default=os.path.join(ROOT, "build/apps/fieldslam"))
    p.add_argument("--set", action="append", default=[])
    args = p.parse_args()
    if not os.path.exists(os.path.join(args.peers, "bin/kiss_icp_kitti")):
        subprocess.run([os.path.join(ROOT, "../shared/peers/build.sh"), args.peers], check=True)
    for folder in args.folders:
        bench_folder(folder, args)


if __name__ == "__main__":
    main()
