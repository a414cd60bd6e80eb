#!/usr/bin/env python3
"""Renders exported scenes with the example WebGL 2 engine in headless Chromium.

    render.py --exports DIR --scenes DIR --out DIR [--exr-out DIR] [--only NAME ...]

For every DIR/<scene>.glb written by `stencilref export`, it renders the variants the scene's
expect blocks name ("stencil", "naive", or toggles such as "no-clip-plane"; engine.js's TOGGLES
are the ones it draws) and saves them as the PNG screenshots that `stencilref validate --test`
reads: OUT/<scene>.png for stencil, OUT/<scene>.<variant>.png for the others. With --exr-out,
the same renders are also saved there as EXRs: the float colour and the engine's AOVs
(docs/engines.md, section 6), written by oiiotool (openimageio-tools). The page is served from a
loopback HTTP server (a page opened from file:// may not fetch files); Chromium reaches nothing
else.
"""

import argparse
import base64
import functools
import http.server
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import threading
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service

HERE = pathlib.Path(__file__).resolve().parent
CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
    "--disable-background-networking",
    # WebGL without a GPU: SwiftShader through ANGLE, which Chromium enables only when asked.
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
]


def expected_variants(scene_file, toggles):
    """The variants the scene's expect blocks name that the engine draws: stencil, naive, and
    those made of `toggles` joined by commas; stencil first, then in name order."""
    scene = json.loads(pathlib.Path(scene_file).read_text())
    named = set(scene.get("expect", {}))
    for s in scene.get("expectations", []):
        named |= set(s.get("expect", {}))
    drawn = [v for v in named
             if v in ("stencil", "naive") or all(t in toggles for t in v.split(","))]
    return sorted(drawn, key=lambda v: (v != "stencil", v))


class Handler(http.server.SimpleHTTPRequestHandler):
    """Serves the page and the exports, and takes the AOVs the page PUTs (kept in `uploads`)."""
    uploads = {}

    def do_PUT(self):
        body = self.rfile.read(int(self.headers["Content-Length"]))
        Handler.uploads[self.path] = body
        self.send_response(204)
        self.end_headers()

    def log_message(self, *args):
        pass


def write_exr(path, width, height, groups, data):
    """Writes the page's AOV floats (pixel-interleaved groups of 3 or 1 channels, rows bottom
    up) as one EXR: each group as a Portable Float Map, joined by oiiotool."""
    with tempfile.TemporaryDirectory(prefix="stencilref-exr-") as folder:
        command = [find("oiiotool")]
        at = 0
        for i, group in enumerate(groups):
            size = width * height * len(group) * 4
            pfm = pathlib.Path(folder) / f"{i}.pfm"
            # PF: 3 channels, Pf: 1; scale -1: little-endian floats; rows bottom up.
            header = f"{'PF' if len(group) == 3 else 'Pf'}\n{width} {height}\n-1.0\n".encode()
            pfm.write_bytes(header + data[at:at + size])
            at += size
            command += [str(pfm)] + (["--chappend"] if i else [])
        if at != len(data):
            raise ValueError(f"{path.name}: {len(data)} bytes of AOVs, {at} expected")
        names = ",".join(name for group in groups for name in group)
        temporary = path.with_name(path.stem + ".tmp.exr")
        command += ["--chnames", names, "-d", "float", "--compression", "zip",
                    "-o", str(temporary)]
        subprocess.run(command, check=True)
        os.replace(temporary, path)


def find(program, *candidates):
    for c in (program,) + candidates:
        path = shutil.which(c)
        if path:
            return path
    sys.exit(f"render.py: {program} is not installed (scripts/install-deps.sh)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--exports", required=True, help="folder of <scene>.glb exports")
    parser.add_argument("--scenes", required=True, help="folder of the scene files")
    parser.add_argument("--out", required=True, help="folder for the PNG screenshots")
    parser.add_argument("--exr-out", help="folder for EXRs with the engine's AOVs (default: none)")
    parser.add_argument("--only", nargs="*", help="scene names to render (default: every export)")
    parser.add_argument("--centre-of", type=int, default=1, metavar="S",
                        help="render S x S times the pixels and keep each pixel's centre sample "
                             "(odd; default 1: the engine as it is)")
    args = parser.parse_args()

    exports = sorted(pathlib.Path(args.exports).glob("*.glb"))
    if args.only:
        exports = [e for e in exports if e.stem in args.only]
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    exr_out = pathlib.Path(args.exr_out) if args.exr_out else None
    if exr_out:
        exr_out.mkdir(parents=True, exist_ok=True)

    # Serve the page and the exports from one folder on the loopback interface.
    root = pathlib.Path(tempfile.mkdtemp(prefix="stencilref-webgl-"))
    for f in ("index.html", "engine.js"):
        shutil.copy(HERE / f, root / f)
    for e in exports:
        shutil.copy(e, root / e.name)
    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(Handler, directory=str(root)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    url = f"http://127.0.0.1:{server.server_address[1]}/index.html"

    options = webdriver.ChromeOptions()
    options.binary_location = find("chromium", "chromium-browser")
    for flag in CHROMIUM_FLAGS:
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(find("chromedriver")), options=options)
    failures = 0
    try:
        driver.set_script_timeout(300)
        driver.get(url)
        toggles = driver.execute_script("return Object.keys(TOGGLES);")
        groups = driver.execute_script("return AOV_GROUPS;")
        for e in exports:
            scene_file = pathlib.Path(args.scenes) / (e.stem + ".json")
            for variant in expected_variants(scene_file, toggles):
                start = time.monotonic()
                stem = e.stem + ("" if variant == "stencil" else "." + variant)
                upload = f"/aovs/{stem}" if exr_out else None
                result = driver.execute_async_script(
                    "const [scene, variant, scale, upload, done] = arguments;"
                    "renderScene(scene, variant, scale, {aovs: !!upload}).then(async (r) => {"
                    "  if (upload && !(await fetch(upload, {method: 'PUT', body: r.aovs})).ok)"
                    "    throw new Error('the AOVs were not taken');"
                    "  delete r.aovs;"
                    "  done(r);"
                    "}).catch((e) => done({error: String(e && e.stack || e)}));",
                    e.name, variant, args.centre_of, upload)
                name = stem + ".png"
                if "error" in result:
                    print(f"render.py: {name}: {result['error']}", file=sys.stderr)
                    failures += 1
                    continue
                png = base64.b64decode(result["png"].split(",", 1)[1])
                temporary = out / (name + ".tmp")
                temporary.write_bytes(png)
                os.replace(temporary, out / name)
                if exr_out:
                    write_exr(exr_out / (stem + ".exr"), result["width"], result["height"],
                              groups, Handler.uploads.pop(upload))
                print(f"{name}: {result['width']}x{result['height']} "
                      f"{result['renderer']} {time.monotonic() - start:.2f} s")
    finally:
        driver.quit()
        server.shutdown()
        shutil.rmtree(root, ignore_errors=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
