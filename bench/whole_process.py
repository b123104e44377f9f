#!/usr/bin/python3
"""Whole-process benchmark: kdes_extract as a user runs it, against the PCL peer.

The frames are those of the issue and of bench_pipeline: every 20th frame of apple_1 and
ball_1 of the shared RGB-D Object sample (73 frames). In one sitting, this script runs

  1. kdes_extract once to learn the codebooks (1000 words) from those frames (not timed);
  2. `kdes_extract D -o OUT --instance apple_1,ball_1 --subsample 20 --descriptors all
     --threads 1 --codebooks CB` into a fresh OUT, RUNS times: whole-process wall and CPU
     time, and the frame loop's time (from its summary line, `frames/s`);
  3. the same with the reference package's six descriptors;
  4. `kdes_extract --version` (start-up: dynamic linking and static initialisation);
  5. a rerun into the finished OUT (every frame done: loading, checks and merge only);
  6. bench_pcl_peer (OpenCV + PCL only: masked cloud, NormalEstimationOMP r = 1 cm on one
     thread, VFH, ESF; bench/pcl_peer.cpp) on the same frames, RUNS times;
  7. bench_pipeline's BM_PipelineAll/1 (the nine descriptors on frames in memory).

and prints the medians (and minima) with the ratios the issue asks for: kdes_extract /
PCL peer, kdes_extract / BM_PipelineAll, and the time outside the frame loop.

Usage: bench/whole_process.py [--build BUILD] [--data DIR] [--runs N] [--json FILE]
"""
import argparse
import json
import os
import pathlib
import platform
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
SELECT = ["--instance", "apple_1,ball_1", "--subsample", "20"]
SIX = "depth-gradient,depth-lbp,rgb-gradient,rgb-lbp,size,spin"


def timed(cmd, env=None):
    """(wall s, CPU s of the child, stdout+stderr) of one run; fails loudly."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        sys.exit(f"failed ({p.returncode}): {' '.join(map(str, cmd))}\n{p.stdout}")
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return wall, cpu, p.stdout


def loop_seconds(output, frames):
    m = re.search(r"summary: (\d+) frames described.*\(([0-9.e+]+) frames/s\)", output)
    if not m or float(m.group(2)) == 0:
        sys.exit("kdes_extract printed no summary line with frames/s:\n" + output)
    return int(m.group(1)) / float(m.group(2))


def frame_list(store, data, out):
    """The store's frames (frames/name) as depth, mask and _loc.txt paths for the peer."""
    try:
        import h5py
    except ImportError:
        sys.exit("bench/whole_process.py reads the store's frame names with h5py: apt-get install python3-h5py")
    with h5py.File(store, "r") as f:
        names = json.loads(f["frames/name"][()].decode())  # a JSON array (docs/feature_store.md)
    lines = []
    for n in names:
        instance = n.rsplit("_", 2)[0]
        category = instance.rsplit("_", 1)[0]
        d = pathlib.Path(data) / category / instance
        lines.append(f"{d / (n + '_depthcrop.png')} {d / (n + '_maskcrop.png')} {d / (n + '_loc.txt')}")
    pathlib.Path(out).write_text("\n".join(lines) + "\n")
    return len(names)


def summary(xs):
    return {"median": statistics.median(xs), "min": min(xs), "runs": len(xs)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=str(HERE.parent / "build"))
    ap.add_argument("--data", default=str(HERE.parent.parent / "shared" / "data" / "rgbd-object-sample"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--json", help="also write the figures as JSON")
    a = ap.parse_args()
    build = pathlib.Path(a.build)
    extract = build / "apps" / "kdes_extract"
    peer = build / "bench" / "bench_pcl_peer"
    pipeline = build / "bench" / "bench_pipeline"
    for tool in (extract, peer, pipeline):
        if not tool.exists():
            sys.exit(f"missing {tool}: build the targets kdes_extract bench_pcl_peer bench_pipeline")
    if not pathlib.Path(a.data).is_dir():
        sys.exit(f"missing data folder {a.data}")
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    work = pathlib.Path(tempfile.mkdtemp(prefix="kdes_whole_process_"))
    try:
        cb = work / "cb"
        timed([extract, a.data, "-o", cb, *SELECT, "--descriptors", "all", "--threads", "2"], env)
        nframes = frame_list(cb / "features.h5", a.data, work / "frames.txt")
        fig = {"frames": nframes, "machine": f"{platform.node()}, {os.cpu_count()} cores",
               "load_before": os.getloadavg()[0]}

        def extraction(descriptors):
            walls, cpus, loops = [], [], []
            for _ in range(a.runs):
                out = work / "out"
                shutil.rmtree(out, ignore_errors=True)
                w, c, text = timed([extract, a.data, "-o", out, *SELECT, "--descriptors", descriptors,
                                    "--threads", "1", "--codebooks", cb], env)
                walls.append(w), cpus.append(c), loops.append(loop_seconds(text, nframes))
            return {"wall_s": summary(walls), "cpu_s": summary(cpus), "loop_s": summary(loops)}

        fig["kdes_extract_all"] = extraction("all")
        rerun = [timed([extract, a.data, "-o", work / "out", *SELECT, "--descriptors", "all", "--threads", "1",
                        "--codebooks", cb], env)[0] for _ in range(a.runs)]
        fig["kdes_extract_rerun_done_s"] = summary(rerun)
        fig["kdes_extract_six"] = extraction(SIX)
        fig["startup_s"] = summary([timed([extract, "--version"], env)[0] for _ in range(max(5, a.runs))])
        peer_w, peer_c = [], []
        for _ in range(a.runs):
            w, c, _ = timed([peer, work / "frames.txt", work / "peer.bin"], env)
            peer_w.append(w), peer_c.append(c)
        fig["pcl_peer"] = {"wall_s": summary(peer_w), "cpu_s": summary(peer_c)}
        pipe = []
        for _ in range(a.runs):
            timed([pipeline, "--benchmark_filter=BM_PipelineAll/1/", f"--benchmark_out={work / 'bench.json'}",
                   "--benchmark_out_format=json"], env)
            bench = json.loads((work / "bench.json").read_text())
            row = next(b for b in bench["benchmarks"] if b["name"].startswith("BM_PipelineAll/1/"))
            pipe.append(row["real_time"] / {"ms": 1e3, "us": 1e6, "ns": 1e9, "s": 1.0}[row["time_unit"]])
        fig["bm_pipeline_all_1_s"] = summary(pipe)
        fig["load_after"] = os.getloadavg()[0]
    finally:
        shutil.rmtree(work, ignore_errors=True)

    ext = fig["kdes_extract_all"]
    med = lambda k: k["median"]  # noqa: E731
    fig["ratio_extract_to_peer"] = med(ext["wall_s"]) / med(fig["pcl_peer"]["wall_s"])
    fig["ratio_extract_to_pipeline"] = med(ext["wall_s"]) / med(fig["bm_pipeline_all_1_s"])
    fig["outside_loop_s"] = med(ext["wall_s"]) - med(ext["loop_s"])
    n = fig["frames"]
    rows = [
        ("kdes_extract --descriptors all --threads 1", ext["wall_s"]),
        ("  its frame loop", ext["loop_s"]),
        ("kdes_extract, the reference's six descriptors", fig["kdes_extract_six"]["wall_s"]),
        ("PCL peer (NormalEstimationOMP r=1cm, VFH, ESF)", fig["pcl_peer"]["wall_s"]),
        ("bench_pipeline BM_PipelineAll/1 (in memory)", fig["bm_pipeline_all_1_s"]),
        ("kdes_extract rerun, every frame done", fig["kdes_extract_rerun_done_s"]),
        ("kdes_extract --version (start-up)", fig["startup_s"]),
    ]
    print(f"{n} frames; {fig['machine']}; load {fig['load_before']:.1f} before, {fig['load_after']:.1f} after")
    print(f"| what | median s (min) | ms per frame |")
    print(f"|---|---|---|")
    for what, s in rows:
        per = f"{1000 * s['median'] / n:.1f}" if "version" not in what and "rerun" not in what else "-"
        print(f"| {what} | {s['median']:.3f} ({s['min']:.3f}) | {per} |")
    print(f"kdes_extract / PCL peer: {fig['ratio_extract_to_peer']:.2f}; "
          f"kdes_extract / BM_PipelineAll: {fig['ratio_extract_to_pipeline']:.2f}; "
          f"outside the frame loop: {1000 * fig['outside_loop_s']:.0f} ms")
    if a.json:
        pathlib.Path(a.json).write_text(json.dumps(fig, indent=2) + "\n")


if __name__ == "__main__":
    main()
