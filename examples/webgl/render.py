#!/usr/bin/env python3
"""Renders exported scenes with the example WebGL 2 engine in headless Chromium.

    render.py --exports DIR --scenes DIR --out DIR [--only NAME ...]

For every DIR/<scene>.glb written by `stencilref export`, it renders the variants the scene's
expect blocks name among those the engine draws (stencil, naive, no-mirror-stencil,
no-shadow-stencil, no-receiver-stencil) and saves them as the PNG screenshots that
`stencilref validate --test` reads: OUT/<scene>.png for stencil, OUT/<scene>.<variant>.png for
the others. The page is served from a loopback HTTP server (a page opened from file:// may not
fetch files); Chromium reaches nothing else.
"""

import argparse
import base64
import functools
import http.server
import json
import os
import pathlib
import shutil
import sys
import tempfile
import threading
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service

HERE = pathlib.Path(__file__).resolve().parent
# The variants engine.js draws (its PROTECTIONS table).
VARIANTS = ["stencil", "no-mirror-stencil", "no-shadow-stencil", "no-receiver-stencil", "naive"]
CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
    "--disable-background-networking",
    # WebGL without a GPU: SwiftShader through ANGLE, which Chromium enables only when asked.
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
]


def expected_variants(scene_file):
    """The variants the scene's expect blocks name, in VARIANTS order."""
    scene = json.loads(pathlib.Path(scene_file).read_text())
    named = set(scene.get("expect", {}))
    for s in scene.get("expectations", []):
        named |= set(s.get("expect", {}))
    return [v for v in VARIANTS if v in named]


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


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

    # Serve the page and the exports from one folder on the loopback interface.
    root = pathlib.Path(tempfile.mkdtemp(prefix="stencilref-webgl-"))
    for f in ("index.html", "engine.js"):
        shutil.copy(HERE / f, root / f)
    for e in exports:
        shutil.copy(e, root / e.name)
    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(QuietHandler, directory=str(root)))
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
        for e in exports:
            for variant in expected_variants(pathlib.Path(args.scenes) / (e.stem + ".json")):
                start = time.monotonic()
                result = driver.execute_async_script(
                    "const done = arguments[arguments.length - 1];"
                    "renderScene(arguments[0], arguments[1], arguments[2]).then(done,"
                    " (e) => done({error: String(e && e.stack || e)}));",
                    e.name, variant, args.centre_of)
                name = e.stem + ("" if variant == "stencil" else "." + variant) + ".png"
                if "error" in result:
                    print(f"render.py: {name}: {result['error']}", file=sys.stderr)
                    failures += 1
                    continue
                png = base64.b64decode(result["png"].split(",", 1)[1])
                temporary = out / (name + ".tmp")
                temporary.write_bytes(png)
                os.replace(temporary, out / name)
                print(f"{name}: {result['width']}x{result['height']} "
                      f"{result['renderer']} {time.monotonic() - start:.2f} s")
    finally:
        driver.quit()
        server.shutdown()
        shutil.rmtree(root, ignore_errors=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
