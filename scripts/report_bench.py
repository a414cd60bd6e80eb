#!/usr/bin/env python3
"""Measures the report page (validate/report/) in headless Chromium against the goals of
docs/report.md: a 4K report of 10 rows shows its list in <= 1 s and opens a detail view in
<= 0.5 s with the renderer process under 300 MB; a 1000-row report scrolls at 60 fps and filters
in <= 100 ms. A benchmark, not a test: it prints the figures and exits 0 unless it cannot run.

usage: scripts/report_bench.py STENCILREF [WORK_DIR]

It writes two synthetic reports into WORK_DIR (default: a temporary folder, removed after):
report.json and row PNGs (4K ones of random pixels, which PNG cannot compress: the costliest to
decode) in a shard folder, then lets `STENCILREF merge` copy them into the report folder and
write the page and the thumbnails, as validate does. REUSE=1 keeps the shard folders of an
earlier run in WORK_DIR.
Needs chromium, chromedriver and python3-selenium (scripts/install-deps.sh).
"""

import json
import os
import random
import shutil
import statistics
import struct
import subprocess
import sys
import tempfile
import time
import zlib

from selenium import webdriver
from selenium.webdriver.chrome.service import Service


def write_png(path, width, height, rows):
    """An 8-bit RGB PNG whose row y is rows(y) (width * 3 bytes)."""
    raw = b"".join(b"\x00" + rows(y) for y in range(height))

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw, 1)))
        f.write(chunk(b"IEND", b""))


def row_images(folder, name, width, height, seed):
    """Reference, test (the reference with a 5 x 5 square changed), diff and class maps (black or
    dim with that square lit): the few failing pixels a 4K fit view would lose."""
    rng = random.Random(seed)
    pool = [rng.randbytes(width * 3) for _ in range(8)]
    x0, y0 = width * 3 // 10, height // 2
    black, lit = bytes(width * 3), bytearray(width * 3)
    lit[x0 * 3:(x0 + 5) * 3] = b"\xff\xff\x00" * 5
    lit = bytes(lit)

    def photo(marked):
        def rows(y):
            row = pool[y % len(pool)]
            if marked and y0 <= y < y0 + 5:
                row = row[:x0 * 3] + b"\x00\xff\xff" * 5 + row[(x0 + 5) * 3:]
            return row
        return rows

    paths = {}
    for what, rows in (("reference", photo(False)), ("test", photo(True)),
                       ("diff", lambda y: lit if y0 <= y < y0 + 5 else black),
                       ("classes", lambda y: lit if y0 <= y < y0 + 5 else black)):
        rel = "%s/0/%s.png" % (name, what)
        write_png(os.path.join(folder, rel), width, height, rows)
        paths[what] = rel
    return paths, (x0, y0, x0 + 4, y0 + 4)


def merge(stencilref, shard, folder):
    """`stencilref merge SHARD --out FOLDER`: the page and thumbnails, as validate writes them."""
    shutil.rmtree(folder, ignore_errors=True)  # the bench's own output: merge writes it anew
    start = time.monotonic()
    subprocess.run([stencilref, "merge", shard, "--out", folder, "-q"], check=False)
    if not os.path.exists(os.path.join(folder, "index.html")):
        sys.exit("report_bench: stencilref merge wrote no %s/index.html" % folder)
    return time.monotonic() - start


def make_report(folder, stencilref, count, width, height, distinct):
    """A report of `count` rows in `folder`, over `distinct` sets of images: a shard's
    report.json and images in FOLDER.shard, which merge copies into `folder`."""
    shard = folder + ".shard"
    if os.path.exists(os.path.join(shard, "report.json")) and os.environ.get("REUSE"):
        return merge(stencilref, shard, folder)
    shutil.rmtree(shard, ignore_errors=True)
    sets = []
    for k in range(distinct):
        sets.append(row_images(shard, "img-%03d" % k, width, height, k))
    rows, scenes = [], []
    for i in range(count):
        paths, box = sets[i % distinct]
        scene = "scene-%04d" % i
        scenes.append("scenes/%s.json" % scene)
        failing = i % 3 == 0
        rows.append({
            "scene": scene, "sceneFile": scenes[-1], "set": 0, "reference": "max depth 4, spp 1",
            "variant": "naive" if failing else "stencil",
            "expected": "mirror_leak" if failing else "pass", "status": "pass",
            "verdict": "fail" if failing else "pass",
            "reason": "25 pixels fail: mirror_leak" if failing else "no pixel fails",
            "message": None,
            "classes": [{"name": "mirror_leak", "pixels": 25, "fails": True, "expected": True,
                         "box": dict(zip(("x0", "y0", "x1", "y1"), box))}] if failing else [],
            "metrics": {"meanError": 0.01, "maxError": 200.0, "maxX": box[0], "maxY": box[1],
                        "rmse": 0.5, "psnr": 54.0, "p99": 0.0, "pixels": width * height,
                        "pixelsOverWarn": 25, "pixelsOverFail": 25},
            "images": dict(paths, referenceExr=None, testExr=None, diffScale=10.0),
            "commands": ["stencilref raster scenes/%s.json -o %s.exr" % (scene, scene)],
            "seconds": 1.0,
        })
    report = {
        "schemaVersion": 1, "status": "pass", "exitCode": 0,
        "settings": {"toolVersion": "bench", "spp": 1, "testMode": False, "shard": None,
                     "scenes": sorted(scenes)},
        "environment": {k: "" for k in ("cpu", "isa", "embreeVersion", "mesaVersion",
                                        "llvmVersion", "glRenderer", "openImageIOVersion")},
        "rows": rows, "goldens": [], "goldensUpdated": False, "totalSeconds": 1.0,
        "cpuSeconds": 1.0, "slowestScene": None, "slowestSeconds": 0.0,
    }
    with open(os.path.join(shard, "report.json"), "w") as f:
        json.dump(report, f)
    return merge(stencilref, shard, folder)


def browser(width, height):
    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium")
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                 "--disable-background-networking", "--disable-dev-shm-usage",
                 "--window-size=%d,%d" % (width, height)):
        options.add_argument(flag)
    return webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=options)


def renderer_mb():
    """The resident memory of Chromium's renderer processes (the page's), in MB (the largest)."""
    best = 0
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open("/proc/%s/cmdline" % pid, "rb") as f:
                cmdline = f.read()
            if b"--type=renderer" not in cmdline or b"chrom" not in cmdline:
                continue
            with open("/proc/%s/status" % pid) as f:
                for line in f:
                    if line.startswith("VmRSS:"):
                        best = max(best, int(line.split()[1]) / 1024.0)
        except OSError:
            continue
    return best


def main_thread(driver):
    """The renderer main thread's cumulative seconds so far: all tasks, script, style, layout."""
    metrics = driver.execute_cdp_cmd("Performance.getMetrics", {})["metrics"]
    wanted = ("TaskDuration", "ScriptDuration", "RecalcStyleDuration", "LayoutDuration")
    return {m["name"]: m["value"] for m in metrics if m["name"] in wanted}


LIST_SHOWN = """
const done = arguments[arguments.length - 1];
const visible = () => Array.from(document.querySelectorAll('#rows-body img')).filter(i => {
  const r = i.getBoundingClientRect(); return r.bottom > 0 && r.top < innerHeight; });
(function poll() {
  const imgs = visible();
  if (imgs.length && imgs.every(i => i.complete))
    Promise.all(imgs.map(i => i.decode().catch(() => 0))).then(() =>
      requestAnimationFrame(() => done([performance.now(), imgs.length])));
  else setTimeout(poll, 5);
})();"""

# The time until the detail view is first drawn (two frames after the hash changes: the
# thumbnails, scaled up, stand in for full images still being decoded), and until every full
# image is decoded and drawn.
DETAIL_OPEN = """
const done = arguments[arguments.length - 1];
const t0 = performance.now();
let shown = 0;
location.hash = 'row=' + arguments[0];
const ready = () => {
  const imgs = Array.from(document.querySelectorAll('#d-stage img'));
  return imgs.length && imgs.every(i => i.complete && i.naturalWidth && i.dataset.ready);
};
requestAnimationFrame(() => requestAnimationFrame(() => { shown = performance.now() - t0; }));
(function poll() {
  if (shown && ready())
    requestAnimationFrame(() => requestAnimationFrame(() => done([shown, performance.now() - t0])));
  else setTimeout(poll, 2);
})();"""

SCROLL = """
const done = arguments[arguments.length - 1];
const times = [];
window.scrollTo(0, 0);
const end = performance.now() + 3000;
(function frame(t) {
  times.push(t);
  window.scrollBy(0, 60);
  if (t < end && window.scrollY + innerHeight < document.documentElement.scrollHeight)
    requestAnimationFrame(frame);
  else done(times);
})(performance.now());"""

FILTER = """
const done = arguments[arguments.length - 1];
const input = document.getElementById('f-text');
const t0 = performance.now();
input.value = arguments[0];
input.dispatchEvent(new Event('input'));
void document.body.offsetHeight;
requestAnimationFrame(() => done(performance.now() - t0));"""


def bench_4k(folder, stencilref):
    made = make_report(folder, stencilref, 10, 3840, 2160, 10)
    driver = browser(1440, 900)
    try:
        driver.set_script_timeout(60)
        driver.get("file://%s/index.html" % folder)
        shown, count = driver.execute_async_script(LIST_SHOWN)
        list_mb = renderer_mb()
        opens, mbs = [], []
        for i in (0, 3, 6, 9):
            opens.append(driver.execute_async_script(DETAIL_OPEN, i))
            mbs.append(renderer_mb())
            driver.execute_script("history.back()")
            time.sleep(0.5)
        after = renderer_mb()
    finally:
        driver.quit()
    print("4K report, 10 rows (3840 x 2160 PNGs; validate's thumbnails and page by merge in "
          "%.1f s)" % made)
    print("  list shown (%d thumbnails decoded): %.0f ms after navigation start" % (count, shown))
    print("  detail view drawn (thumbnails where the full image is not decoded yet): %s ms; "
          "median %.0f ms" % (", ".join("%.0f" % t[0] for t in opens),
                             statistics.median(t[0] for t in opens)))
    print("  detail view with its 4 images decoded and drawn (1280-px previews at fit): %s ms; "
          "median %.0f ms" %
          (", ".join("%.0f" % t[1] for t in opens), statistics.median(t[1] for t in opens)))
    print("  renderer memory: %.0f MB with the list; %s MB with each detail view open; "
          "%.0f MB after closing the last" % (list_mb, ", ".join("%.0f" % m for m in mbs), after))


def bench_1000(folder, stencilref):
    made = make_report(folder, stencilref, 1000, 640, 480, 20)
    driver = browser(1440, 900)
    try:
        driver.set_script_timeout(60)
        driver.get("file://%s/index.html" % folder)
        driver.execute_async_script(LIST_SHOWN)
        built = driver.execute_script(
            "return performance.getEntriesByType('navigation')[0].domComplete")
        # The renderer's main-thread time while scrolling (the DevTools protocol's cumulative
        # counters), per frame: less noisy than the frame rate on a busy machine.
        driver.execute_cdp_cmd("Performance.enable", {})
        before = main_thread(driver)
        times = driver.execute_async_script(SCROLL)
        after = main_thread(driver)
        gaps = [b - a for a, b in zip(times, times[1:])]
        filters = []
        for text in ("scene-05", "scene-0999", "", "scene-1", ""):
            filters.append(driver.execute_async_script(FILTER, text))
        mb = renderer_mb()
        # What this machine scrolls at all: 1000 rows of plain text, as tall as the report's.
        with open(os.path.join(folder + ".shard", "baseline.html"), "w") as f:
            f.write("<!DOCTYPE html><body style='margin:0;font:13px sans-serif'>" + "".join(
                "<div style='height:88px;border-bottom:1px solid #ccc'>row %d</div>" % i
                for i in range(1000)) + "</body>")
        driver.get("file://%s.shard/baseline.html" % folder)
        plain = driver.execute_async_script(SCROLL)
    finally:
        driver.quit()
    plain_fps = 1000.0 * (len(plain) - 1) / (plain[-1] - plain[0])
    per_frame = {k: 1000.0 * (after[k] - before[k]) / len(gaps) for k in after}
    print("1000 rows (640 x 480; page by merge in %.1f s)" % made)
    print("  page built (domComplete): %.0f ms" % built)
    print("  scroll: %d frames in %.2f s = %.1f fps; frame interval median %.1f ms, "
          "95th percentile %.1f ms, longest %.1f ms" %
          (len(gaps), (times[-1] - times[0]) / 1000.0,
           1000.0 * len(gaps) / (times[-1] - times[0]), statistics.median(gaps),
           sorted(gaps)[int(0.95 * (len(gaps) - 1))], max(gaps)))
    print("  scroll, main thread per frame: %.1f ms in all (script %.1f, style %.1f, layout %.1f)"
          % tuple(per_frame[k] for k in ("TaskDuration", "ScriptDuration", "RecalcStyleDuration",
                                         "LayoutDuration")))
    print("  scroll, 1000 rows of plain text on the same machine: %.1f fps" % plain_fps)
    print("  filter (input to next frame): %s ms; median %.0f ms" %
          (", ".join("%.0f" % t for t in filters), statistics.median(filters)))
    print("  renderer memory: %.0f MB" % mb)


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    stencilref = os.path.abspath(sys.argv[1])
    work = sys.argv[2] if len(sys.argv) == 3 else tempfile.mkdtemp(prefix="report-bench-")
    try:
        for name, bench in (("4k", bench_4k), ("1000", bench_1000)):
            bench(os.path.abspath(os.path.join(work, name)), stencilref)
    finally:
        if len(sys.argv) == 2:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
