#!/usr/bin/env python3
"""Start-up benchmark: the wall time and peak memory of whole stencilref processes, medians of
--runs runs, for the commands whose goals docs/performance.md lists (--version, info, compare of
two 320 x 240 PNGs against idiff on the same pair, a small raster, a 1920 x 1080 trace to EXR
with its time split). Runs are interleaved (each round runs every case once), so a busy machine
slows every case alike; compare ratios measured in one run.

    scripts/bench-startup.py [--exe build/release/cli/stencilref] [--baseline OTHER_EXE] [--runs 7]
"""
import argparse
import json
import os
import shutil
import pathlib
import statistics
import struct
import subprocess
import tempfile
import time
import zlib

root = pathlib.Path(__file__).resolve().parent.parent


def write_png(path, width, height, pixel):
    """An 8-bit RGB PNG whose pixel (x, y) is pixel(x, y) -> (r, g, b)."""
    rows = b"".join(b"\0" + bytes(v for x in range(width) for v in pixel(x, y))
                    for y in range(height))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(
            ">I", zlib.crc32(kind + data) & 0xffffffff)

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) +
                     chunk(b"IDAT", zlib.compress(rows, 6)) + chunk(b"IEND", b""))


def scene_copy(path, width, height):
    """demo.json at another size, its texture paths made absolute so the copy can live anywhere."""
    scene = json.loads((root / "scenes" / "demo.json").read_text())
    scene["camera"]["width"], scene["camera"]["height"] = width, height
    for material in scene.get("materials", {}).values():
        if "texture" in material:
            material["texture"] = str(root / "scenes" / material["texture"])
    path.write_text(json.dumps(scene))


def run(argv):
    """Wall seconds, CPU seconds (user + system), peak RSS in MiB, and stdout of one process."""
    start = time.perf_counter()
    p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    out = p.stdout.read()
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - start
    p.stdout.close()
    p.returncode = os.waitstatus_to_exitcode(status)
    # idiff exits 2 when the images differ by more than its thresholds, as these do.
    if p.returncode not in ((0, 1, 2) if argv[0] == "idiff" else (0, 1)):
        raise SystemExit(f"{' '.join(map(str, argv))}: exit {p.returncode}")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0, out


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--exe", default=str(root / "build/release/cli/stencilref"))
    parser.add_argument("--baseline", help="another stencilref to measure in the same rounds")
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--no-trace", action="store_true", help="leave out the 1080p trace")
    args = parser.parse_args()

    tmp = pathlib.Path(tempfile.mkdtemp(prefix="bench-startup-"))
    a, b = tmp / "a.png", tmp / "b.png"
    write_png(a, 320, 240, lambda x, y: ((x * 255) // 319, (y * 255) // 239, 128))
    write_png(b, 320, 240, lambda x, y: (min(255, (x * 255) // 319 + (1 if (x + y) % 97 == 0 else 0)),
                                         (y * 255) // 239, 128))
    small, hd = tmp / "small.json", tmp / "hd.json"
    scene_copy(small, 64, 48)
    scene_copy(hd, 1920, 1080)
    demo = str(root / "scenes" / "demo.json")

    exes = {"": args.exe}
    if args.baseline:
        exes["baseline "] = args.baseline
    cases = {}
    for tag, exe in exes.items():
        cases[tag + "--version"] = [exe, "--version"]
        cases[tag + "info demo.json"] = [exe, "info", demo]
        cases[tag + "compare a.png b.png (320x240)"] = [exe, "compare", a, b, "--quiet"]
        cases[tag + "raster 64x48"] = [exe, "raster", small, "-o", tmp / f"{tag.strip()}r.png"]
        if not args.no_trace:
            cases[tag + "info 1920x1080 scene"] = [exe, "info", hd]
            cases[tag + "trace 1920x1080 -> EXR"] = [
                exe, "trace", hd, "-o", tmp / f"{tag.strip()}t.exr", "--json", "-"]
    cases["idiff a.png b.png (320x240)"] = ["idiff", a, b]

    times = {name: [] for name in cases}
    cpu = {name: [] for name in cases}
    rss = {name: [] for name in cases}
    figures = {name: [] for name in cases}
    for _ in range(args.runs):
        for name, argv in cases.items():
            wall, seconds, peak, out = run([str(x) for x in argv])
            times[name].append(wall)
            cpu[name].append(seconds)
            rss[name].append(peak)
            if "trace" in name:
                figures[name].append(json.loads(out))

    shutil.rmtree(tmp)
    print(f"medians of {args.runs} interleaved runs, {os.cpu_count()} cores")
    print(f"{'case':44} {'wall s':>8} {'CPU s':>8} {'peak MiB':>9}")
    for name in cases:
        print(f"{name:44} {statistics.median(times[name]):8.3f} "
              f"{statistics.median(cpu[name]):8.3f} {statistics.median(rss[name]):9.1f}")
    idiff = statistics.median(times["idiff a.png b.png (320x240)"])
    idiff_cpu = statistics.median(cpu["idiff a.png b.png (320x240)"])
    for tag in exes:
        name = tag + "compare a.png b.png (320x240)"
        print(f"{name} / idiff: wall {statistics.median(times[name]) / idiff:.3f}, CPU "
              f"{statistics.median(cpu[name]) / idiff_cpu:.3f}")
        name = tag + "trace 1920x1080 -> EXR"
        if figures.get(name):
            wall = statistics.median(times[name])
            build = statistics.median(f["buildSeconds"] for f in figures[name])
            render = statistics.median(f["renderSeconds"] for f in figures[name])
            info = statistics.median(times[tag + "info 1920x1080 scene"])
            rest = wall - build - render - info
            print(f"{name}: whole {wall:.3f} s = start-up and scene (info of the same scene) "
                  f"{info:.3f} + BVH build {build:.3f} + render {render:.3f} + the rest "
                  f"{rest:.3f} (the frame's AOVs, EXR encoding and writing)")


if __name__ == "__main__":
    main()
