#!/usr/bin/env python3
"""Hostile-input probe of the stencilref command line (validate, merge, compare, info, trace,
raster, export): shell code in names, paths that leave the report, outputs that are inputs,
interrupted and concurrent runs, full disks, false passes, hangs, broken formats, messages and
PNGs written by other tools.

usage: probe.py STENCILREF [--keep] [--only SUBSTRING]

Every case runs in a folder of its own under one scratch folder. After each command the probe
checks what must hold whatever the input (docs/cli.md): the exit code is the one the case
expects (0, 1 or 2; never a signal), the command ends within its time limit, a failure is one
line "stencilref: error: ..." naming the file at fault, nothing outside the case's outputs was
created, changed or removed (every file hashed before and after), no temporary or partial file
is left behind, no raw library message ("filesystem error", "json.exception") reaches the user,
and stdout holds no control character. Reports are checked for their formats: report.json is
strict UTF-8 JSON, junit.xml is well-formed XML, summary.md and the terminal lines hold no raw
control bytes, and every image a row names is inside the report.

Prints "ok FAMILY/NAME" or "FAIL FAMILY/NAME: why" per case, then the counts; exits 1 on any
failure. Cases that need root (a small tmpfs for full disks) or oiiotool are skipped where those
are missing.
"""

import hashlib
import json
import os
import resource
import shlex
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import time
import xml.dom.minidom

if len(sys.argv) < 2:
    sys.exit(__doc__)
CLI = os.path.abspath(sys.argv[1])
KEEP = "--keep" in sys.argv
ONLY = sys.argv[sys.argv.index("--only") + 1] if "--only" in sys.argv else ""
ROOT = tempfile.mkdtemp(prefix="stencilref-probe-")
BIN = os.path.dirname(CLI)
START = time.monotonic()
# AddressSanitizer reserves terabytes of address space for its shadow memory, so a build with it
# cannot run under an address-space limit; the cases keep their other limits.
SANITIZED = b"libasan" in subprocess.run(["ldd", CLI], capture_output=True).stdout

results = {"ok": 0, "fail": 0, "skip": 0}
families = {}


def report(family, name, why):
    families.setdefault(family, 0)
    families[family] += 1
    if why is None:
        results["skip"] += 1
        print("skip %s/%s" % (family, name), flush=True)
    elif why == "":
        results["ok"] += 1
        print("ok %s/%s" % (family, name), flush=True)
    else:
        results["fail"] += 1
        print("FAIL %s/%s: %s" % (family, name, why), flush=True)


# --- files ------------------------------------------------------------------------------------

def scene_text(width=8, height=6, extra="", materials="", crate_material=""):
    """A small scene (fast to render) with a mirror, a receiver and a caster."""
    crate = '{"name": "crate", "mesh": {"type": "box"}, "transform": {"translate": [0, 0.5, 0.5]}%s}' % (
        ', "material": "%s"' % crate_material if crate_material else "")
    text = """{
  "camera": {"eye": [0, 2.5, -6], "target": [0, 0.8, 0.5], "width": %d, "height": %d},
  "lights": [{"type": "point", "position": [2.5, 6, -3]}],
  "shadow": {"light": 0, "alpha": 0.5},%s
  "objects": [
    {"name": "ground", "mesh": {"type": "quad", "size": [10, 10]}, "receiver": true,
     "transform": {"rotate_deg": [-90, 0, 0]}},
    {"name": "mirror", "mesh": {"type": "quad", "size": [4, 3]},
     "transform": {"rotate_deg": [0, 180, 0], "translate": [0, 1.5, 3]}, "mirror": true},
    %s
  ]%s
}
""" % (width, height, ("\n  \"materials\": " + materials + ",") if materials else "", crate,
       (",\n  " + extra) if extra else "")
    return text


def png_bytes(width, height, rows, color_type=2, bit_depth=8, palette=None, text=None,
              interlace=False):
    """A PNG from rows of channel values (ints for the bit depth), written here by hand so that
    every colour type, depth and interlacing is at hand without an image library."""
    import struct
    import zlib

    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[color_type]

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(
            ">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    def scanline(values):
        if bit_depth == 16:
            return b"\0" + b"".join(struct.pack(">H", v) for v in values)
        return b"\0" + bytes(values)

    def pixels(x0, dx, y0, dy):
        out = b""
        for y in range(y0, height, dy):
            row = rows[y]
            values = []
            for x in range(x0, width, dx):
                values.extend(row[x * channels:(x + 1) * channels])
            if values:
                out += scanline(values)
        return out

    if interlace:
        raw = b"".join(pixels(*p) for p in [(0, 8, 0, 8), (4, 8, 0, 8), (0, 4, 4, 8),
                                             (2, 4, 0, 4), (0, 2, 2, 4), (1, 2, 0, 2),
                                             (0, 1, 1, 2)])
    else:
        raw = pixels(0, 1, 0, 1)
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(
        ">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 1 if interlace else 0))
    if palette:
        data += chunk(b"PLTE", b"".join(bytes(c) for c in palette))
    for key, value in (text or {}).items():
        data += chunk(b"tEXt", key.encode() + b"\0" + value.encode())
    data += chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
    return data


def write(path, data, mode="w"):
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    with open(path, mode + ("b" if isinstance(data, bytes) else "")) as f:
        f.write(data)
    return path


def snapshot(top, skip=()):
    """Every entry below `top` (links not followed): kind and content hash."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(top):
        for name in dirnames + filenames:
            path = os.path.join(dirpath, name)
            rel = os.path.relpath(path, top)
            st = os.lstat(path)
            if stat.S_ISREG(st.st_mode) and st.st_size > (16 << 20):
                # A large (sparse) file of a case: its size and time stand for its bytes.
                out[rel] = "file %d %d" % (st.st_size, st.st_mtime_ns)
            elif stat.S_ISREG(st.st_mode):
                h = hashlib.sha256()
                with open(path, "rb") as f:
                    for block in iter(lambda: f.read(1 << 20), b""):
                        h.update(block)
                out[rel] = "file " + h.hexdigest()
            elif stat.S_ISLNK(st.st_mode):
                out[rel] = "link " + os.readlink(path)
            elif stat.S_ISDIR(st.st_mode):
                out[rel] = "dir"
            else:
                out[rel] = "special %o" % stat.S_IFMT(st.st_mode)
    return out


def under(rel, prefixes):
    rel = rel.replace(os.sep, "/")
    for p in prefixes:
        p = p.rstrip("/")
        if rel == p or rel.startswith(p + "/"):
            return True
    return False


# --- running ----------------------------------------------------------------------------------

class Result:
    def __init__(self, rc, out, err, seconds, timed_out):
        self.rc, self.out, self.err, self.seconds, self.timed_out = rc, out, err, seconds, timed_out


def run(argv, cwd, timeout=30, env=None, stdout=None, limits=None):
    full_env = dict(os.environ)
    full_env["PATH"] = BIN + os.pathsep + full_env.get("PATH", "")
    full_env.update(env or {})

    def pre():
        os.setsid()
        for what, value in (limits or {}).items():
            if not (SANITIZED and what == resource.RLIMIT_AS):
                resource.setrlimit(what, (value, value))

    t0 = time.monotonic()
    p = subprocess.Popen([CLI] + argv, cwd=cwd, env=full_env, preexec_fn=pre,
                         stdin=subprocess.DEVNULL,
                         stdout=stdout if stdout is not None else subprocess.PIPE,
                         stderr=subprocess.PIPE)
    try:
        out, err = p.communicate(timeout=timeout)
        timed_out = False
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, err = p.communicate()
        timed_out = True
    return Result(p.returncode, out or b"", err or b"", time.monotonic() - t0, timed_out)


def control_bytes(data, allow=b"\n"):
    return [c for c in data if (c < 0x20 and c not in allow) or c == 0x7F]


def check_common(r, rc, err_has, nothing_on_stdout=False, suite=False):
    """What holds for every run; returns the problems found. A suite (validate, merge) that
    exits 2 for an errored row prints the row on stdout instead of an error line."""
    problems = []
    if r.timed_out:
        return ["did not end within its time limit (a hang)"]
    if r.rc < 0:
        problems.append("killed by signal %d" % -r.rc)
    elif rc is not None and r.rc not in (rc if isinstance(rc, tuple) else (rc,)):
        problems.append("exit %d, expected %s" % (r.rc, rc))
    err = r.err.decode("utf-8", "replace")
    for raw in ("filesystem error", "json.exception", "terminate called", "std::bad_alloc",
                "basic_string", "Assertion", "libpng", "Segmentation"):
        if raw in err:
            problems.append("raw library text on stderr: %r" % err[:300])
            break
    lines = [l for l in err.split("\n") if l]
    errors = [l for l in lines if not l.startswith("stencilref: warning: ")]
    out = r.out.decode("utf-8", "replace")
    row_errors = suite and not errors and any(l.startswith("error ") for l in out.split("\n"))
    if r.rc == 2 and not r.timed_out and not row_errors:
        if len(errors) != 1 or not errors[0].startswith("stencilref: error: "):
            problems.append("expected one error line, got %r" % err[:400])
    if control_bytes(r.err, b"\n"):
        problems.append("control bytes on stderr: %r" % err[:300])
    if control_bytes(r.out, b"\n"):
        problems.append("control bytes on stdout: %r" % r.out[:300])
    if nothing_on_stdout and r.out:
        problems.append("stdout not empty: %r" % r.out[:200])
    for needle in ([err_has] if isinstance(err_has, str) else (err_has or [])):
        if needle not in err and not (suite and needle in out):
            problems.append("output lacks %r: %r %r" % (needle, err[:300], out[:300]))
    return problems


def check_report(folder):
    """The formats of a report folder; returns the problems found."""
    problems = []
    path = os.path.join(folder, "report.json")
    if not os.path.isfile(path):
        return ["no report.json in %s" % folder]
    try:
        with open(path, "rb") as f:
            report = json.loads(f.read().decode("utf-8"))
    except (ValueError, UnicodeDecodeError) as e:
        return ["report.json is not strict UTF-8 JSON: %s" % e]
    try:
        xml.dom.minidom.parse(os.path.join(folder, "junit.xml"))
    except Exception as e:  # expat's errors have no common base but Exception
        problems.append("junit.xml is not well-formed: %s" % e)
    with open(os.path.join(folder, "summary.md"), "rb") as f:
        md = f.read()
    if control_bytes(md, b"\n"):
        problems.append("summary.md holds control bytes")
    real = os.path.realpath(folder)
    for row in report.get("rows", []):
        for key, file in (row.get("images") or {}).items():
            if not isinstance(file, str) or not file:
                continue
            target = os.path.realpath(os.path.join(folder, file))
            if not target.startswith(real + os.sep):
                problems.append("row image %r leaves the report" % file)
            elif not os.path.isfile(target):
                problems.append("row image %r is missing" % file)
    leftovers = [n for n in os.listdir(os.path.dirname(real) or ".") if ".partial-" in n]
    if leftovers:
        problems.append("partial folders left: %s" % leftovers)
    return problems


def case(family, name, argv, cwd, rc, outputs=(), err_has=None, timeout=30, env=None,
         check=None, limits=None, stdout=None, nothing_on_stdout=False, background=()):
    """Runs one command in the case folder `cwd`; only the paths in `outputs` (relative to cwd)
    may change. `check(result)` returns further problems."""
    if ONLY and ONLY not in family + "/" + name:
        return None
    before = snapshot(cwd)
    r = run(argv, cwd, timeout=timeout, env=env, limits=limits, stdout=stdout)
    after = snapshot(cwd)
    problems = check_common(r, rc, err_has, nothing_on_stdout,
                            suite=argv[0] in ("validate", "merge"))
    allowed = list(outputs)
    # A report folder's lock sits beside it, by design (docs/cli.md); so does a refused one's.
    out = argv[argv.index("--out") + 1] if "--out" in argv[:-1] else None
    for o in list(outputs) + ([out] if isinstance(out, str) else []):
        head, tail = os.path.split(o.rstrip("/"))
        allowed.append(os.path.join(head, "." + tail + ".lock"))
    for rel in sorted(set(before) | set(after)):
        if under(rel, allowed):
            continue
        if before.get(rel) != after.get(rel):
            problems.append("%s %s" % (rel, "created" if rel not in before else
                                       "removed" if rel not in after else "changed"))
    for rel in after:
        if under(rel, background):
            continue  # another run's work in progress
        base = os.path.basename(rel)
        if ".partial-" in base or ".tmp" in base or base.startswith(".stencilref-"):
            if rel not in before:
                problems.append("left a temporary file %s" % rel)
    if check and not r.timed_out:
        problems += check(r) or []
    report(family, name, "; ".join(problems))
    return r


def fresh(name):
    path = os.path.join(ROOT, name.replace("/", "_"))
    os.makedirs(path)
    return path


# --- the cases --------------------------------------------------------------------------------

HOSTILE_STEMS = [
    "x;touch PWNED;#", "a b", "-lead", "new\nline", "$(touch PWNED)", "`touch PWNED`",
    "q'uote", 'd"q', "back\\slash", "star*", "~tilde", "a&b|c", ">redir", "tab\tx",
    "\u00e9t\u00e9", "esc\x1b[2Jx", "bell\x07", "nonchar\ufffe\uffff", "]]><x>&amp;",
    "md [l](http:x) ![i](y) |c|", "...", "..", ".hidden", "index.html", "report.json",
    "junit.xml", "summary.md", "INDEX.HTML",
]


def family_names():
    """Kinds 1, 2, 3 and 8: one suite of hostile names, its report, and its commands run."""
    fam = "names"
    d = fresh(fam)
    scenes = os.path.join(d, "scenes")
    for k, stem in enumerate(HOSTILE_STEMS):
        write(os.path.join(scenes, stem + ".json"), scene_text(4 + k % 5, 3 + k % 4))
    # A non-UTF-8 file name.
    with open(os.path.join(scenes.encode(), b"latin\xff1.json"), "w") as f:
        f.write(scene_text())
    r = case(fam, "suite-of-hostile-names", ["validate", "scenes", "--out", "report", "--jobs",
                                             "2"], d, 0, outputs=["report"], timeout=120)
    rep = os.path.join(d, "report")
    report(fam, "report-formats", "; ".join(check_report(rep)))
    with open(os.path.join(rep, "report.json"), "rb") as f:
        data = json.loads(f.read().decode("utf-8"))
    rows = data["rows"]
    folders = set()
    for row in rows:
        folder = row["images"]["reference"].split("/")[0]
        folders.add(folder)
    report(fam, "row-folders-unique", "" if len(folders) == len(rows) == len(HOSTILE_STEMS) + 1
           else "%d rows, %d folders" % (len(rows), len(folders)))
    tops = sorted(os.listdir(rep))
    expected_tops = {"index.html", "report.json", "junit.xml", "summary.md",
                     ".report-manifest.json"} | folders
    report(fam, "report-holds-only-its-files", "" if set(tops) == expected_tops
           else "unexpected entries %s" % sorted(set(tops) - expected_tops))
    # Each row's commands parse as sh words naming the scene's relative path.
    for row in rows:
        trace = [c for c in row["commands"] if c.startswith("stencilref trace")]
        words = shlex.split(trace[0]) if trace else []
        ok = len(words) > 2 and os.path.realpath(os.path.join(rep, words[2])) == \
            os.path.realpath(os.path.join(d, row["sceneFile"]))
        if "latin" in row["scene"]:
            continue  # a non-UTF-8 name has no exact spelling in JSON
        report(fam, "commands-quote %r" % row["scene"], "" if ok else "trace command %r" % trace)
    # The commands of the most hostile rows, run by sh in an empty folder beside the report.
    for stem in ["x;touch PWNED;#", "-lead", "new\nline", "$(touch PWNED)", "q'uote", "a b"]:
        row = [r for r in rows if r["scene"] == stem][0]
        scratch = os.path.join(d, "scratch-%d" % HOSTILE_STEMS.index(stem))
        os.makedirs(scratch)
        script = "\n".join(row["commands"]) + "\n"
        p = subprocess.run(["sh", "-e", "-c", script], cwd=scratch,
                           env=dict(os.environ, PATH=BIN + os.pathsep + os.environ["PATH"]),
                           capture_output=True, timeout=60)
        problems = []
        if p.returncode != 0:
            problems.append("commands exit %d: %r" % (p.returncode, p.stderr[-300:]))
        for key in ("referenceExr", "testExr"):
            if not os.path.isfile(os.path.join(scratch, row["images"][key])):
                problems.append("commands did not remake " + row["images"][key])
        for dirpath, _, files in os.walk(ROOT):
            if "PWNED" in files:
                problems.append("PWNED created in " + dirpath)
        report(fam, "commands-run %r" % stem, "; ".join(problems))


def family_test_commands():
    """Kind 1 with --test: the commands must also reproduce in a folder beside the report."""
    fam = "names"
    d = fresh("test-commands")
    write(os.path.join(d, "s p a c e.json"), scene_text())
    os.makedirs(os.path.join(d, "my tests"))
    run(["trace", "s p a c e.json", "-o", "my tests/s p a c e.exr", "-q"], d)
    case(fam, "validate-test-hostile-dir", ["validate", "s p a c e.json", "--test", "my tests",
                                            "--out", "r"], d, 0, outputs=["r"])
    with open(os.path.join(d, "r", "report.json")) as f:
        row = json.load(f)["rows"][0]
    scratch = os.path.join(d, "scratch")
    os.makedirs(scratch)
    p = subprocess.run(["sh", "-e", "-c", "\n".join(row["commands"])], cwd=scratch,
                       env=dict(os.environ, PATH=BIN + os.pathsep + os.environ["PATH"]),
                       capture_output=True, timeout=60)
    report(fam, "test-commands-run-beside-the-report",
           "" if p.returncode == 0 else "commands exit %d: %r (%s)" % (
               p.returncode, p.stderr[-300:], row["commands"]))


def family_collisions():
    fam = "collide"
    d = fresh(fam)
    write(os.path.join(d, "a", "scene.json"), scene_text(8, 6))
    write(os.path.join(d, "b", "scene.json"), scene_text(6, 4))
    tex = png_bytes(2, 2, [[255, 0, 0, 0, 255, 0], [0, 0, 255, 255, 255, 255]])
    write(os.path.join(d, "t", "tex.png"), tex)
    write(os.path.join(d, "t", "t.json"), scene_text(
        materials='{"m": {"texture": "tex.png"}}', crate_material="m"))
    write(os.path.join(d, "s.json"), scene_text())

    def distinct(r):
        rep = os.path.join(d, "r1")
        with open(os.path.join(rep, "report.json")) as f:
            rows = json.load(f)["rows"]
        sizes = set()
        for row in rows:
            with open(os.path.join(rep, row["images"]["reference"]), "rb") as f:
                sizes.add(f.read()[16:24])
        return [] if len(rows) == 2 and len(sizes) == 2 else ["the two rows share images"]

    case(fam, "same-name-two-folders", ["validate", "a/scene.json", "b/scene.json", "--out",
                                        "r1"], d, 0, outputs=["r1"], check=distinct)
    case(fam, "json-is-the-scene", ["validate", "s.json", "--out", "r2", "--json", "s.json"], d,
         2, err_has="s.json", outputs=["r2"])
    case(fam, "json-is-a-texture", ["validate", "t/t.json", "--out", "r3", "--json",
                                    "t/tex.png"], d, 2, err_has="tex.png", outputs=["r3"])
    case(fam, "out-is-the-scene-folder", ["validate", "t/t.json", "--out", "t"], d, 2,
         err_has="t")
    case(fam, "out-is-the-scenes-parent", ["validate", "t/t.json", "--out", "."], d, 2)
    os.symlink("t", os.path.join(d, "tlink"))
    case(fam, "out-is-a-link-to-the-scene-folder", ["validate", "t/t.json", "--out", "tlink"],
         d, 2)
    case(fam, "scene-given-twice", ["validate", "s.json", "./s.json", "s.json", "--out", "r4"],
         d, 0, outputs=["r4"], check=lambda r: [] if b"1 row:" in r.out else [r.out.decode()])
    # Goldens: two scenes of one name sharing --goldens must not share a golden.
    case(fam, "update-goldens-same-name-shared-dir",
         ["validate", "a/scene.json", "b/scene.json", "--goldens", "g", "--update-goldens",
          "--out", "r5"], d, 2, outputs=["r5", "g"], err_has="scene.json")
    # A golden that is a link to an input (the texture) is not written through.
    os.makedirs(os.path.join(d, "t", "goldens"))
    os.symlink("../tex.png", os.path.join(d, "t", "goldens", "t.0.exr"))
    case(fam, "update-goldens-link-to-texture", ["validate", "t/t.json", "--update-goldens",
                                                 "--out", "r6"], d, 2, outputs=["r6"],
         err_has="tex.png")
    os.makedirs(os.path.join(d, "g2"))
    os.symlink("../s.json", os.path.join(d, "g2", "s.0.exr"))
    case(fam, "update-goldens-link-to-scene", ["validate", "s.json", "--goldens", "g2",
                                               "--update-goldens", "--out", "r7"], d, 2,
         outputs=["r7"], err_has="s.json")
    case(fam, "goldens-inside-out", ["validate", "s.json", "--goldens", "r8/g",
                                     "--update-goldens", "--out", "r8"], d, 2)
    case(fam, "test-inside-out", ["validate", "s.json", "--test", "r1", "--out", "r1"], d, 2)
    case(fam, "out-is-a-file", ["validate", "s.json", "--out", "s.json"], d, 2, err_has="s.json")
    case(fam, "json-is-out", ["validate", "s.json", "--out", "r9", "--json", "r9"], d, 2,
         outputs=["r9"])
    case(fam, "json-into-missing-folder", ["validate", "s.json", "--out", "r10", "--json",
                                           "nope/x.json"], d, 2, err_has="nope",
         outputs=["r10"])


def make_shard(d, name="s1", scenes=("s.json",)):
    for s in scenes:
        if not os.path.exists(os.path.join(d, s)):
            write(os.path.join(d, s), scene_text())
    run(["validate"] + list(scenes) + ["--shard", "1/1", "--out", name, "-q"], d)
    return os.path.join(d, name)


def tamper(d, base, name, edit):
    """A copy of shard `base` as `name` whose report.json's first row `edit` changes."""
    dst = os.path.join(d, name)
    shutil.copytree(base, dst, symlinks=True)
    path = os.path.join(dst, "report.json")
    with open(path) as f:
        rep = json.load(f)
    edit(rep, dst)
    with open(path, "w") as f:
        json.dump(rep, f)
    return name


def family_merge():
    fam = "merge"
    d = fresh(fam)
    os.makedirs(os.path.join(d, "victim"))
    write(os.path.join(d, "victim", "v.png"), b"victim")
    base = make_shard(d, "base")

    def set_image(value):
        def edit(rep, dst):
            rep["rows"][0]["images"]["reference"] = value
        return edit

    tampered = [
        ("dotdot", "../victim/v.png"), ("dotdot-deep", "s/0/../../../victim/v.png"),
        ("absolute", "/etc/passwd"), ("dot", "./s/0/reference.png"),
        ("empty-part", "s//0/reference.png"), ("trailing-slash", "s/0/"),
        ("report-json", "report.json"), ("index-html", "index.html"),
        ("nul", "s/0/reference.png\u0000x"), ("folder", "s/0"), ("missing", "s/0/none.png"),
        ("long", "a" * 5000), ("backslash-dotdot", "..\\victim\\v.png"),
    ]
    for label, value in tampered:
        name = tamper(d, base, "t-" + label, set_image(value))
        case(fam, "row-file-" + label, ["merge", name, "--out", "m-" + label], d, 2,
             outputs=["m-" + label], err_has=name)

    def link_file(target):
        def edit(rep, dst):
            p = os.path.join(dst, "s", "0", "reference.png")
            os.remove(p)
            os.symlink(target, p)
        return edit

    for label, target in [("link-to-passwd", "/etc/passwd"), ("link-to-zero", "/dev/zero"),
                          ("link-relative", "../../../victim/v.png")]:
        name = tamper(d, base, "t-" + label, link_file(target))
        case(fam, "row-file-" + label, ["merge", name, "--out", "m-" + label], d, 2,
             outputs=["m-" + label], err_has=name)

    def fifo_file(rep, dst):
        p = os.path.join(dst, "s", "0", "reference.png")
        os.remove(p)
        os.mkfifo(p)

    name = tamper(d, base, "t-fifo-file", fifo_file)
    case(fam, "row-file-fifo", ["merge", name, "--out", "m-fifo"], d, 2, outputs=["m-fifo"],
         timeout=10)

    def link_folder(rep, dst):
        shutil.move(os.path.join(dst, "s"), os.path.join(d, "moved-" + os.path.basename(dst)))
        os.symlink(os.path.join(d, "moved-" + os.path.basename(dst)), os.path.join(dst, "s"))

    name = tamper(d, base, "t-link-folder", link_folder)
    case(fam, "row-folder-link", ["merge", name, "--out", "m-lf"], d, 2, outputs=["m-lf"])

    def sparse_file(rep, dst):
        p = os.path.join(dst, "s", "0", "reference.png")
        with open(p, "r+b") as f:
            f.truncate(64 << 30)  # 64 GiB of holes: no disk, but a reader must not take it all

    name = tamper(d, base, "t-sparse", sparse_file)
    case(fam, "row-file-64GiB-sparse", ["merge", name, "--out", "m-sparse"], d, 2,
         outputs=["m-sparse"], timeout=20, err_has="reference.png",
         limits={resource.RLIMIT_AS: 4 << 30})

    # report.json itself.
    def replace_report(kind):
        def edit(rep, dst):
            pass
        return edit

    for label in ["fifo", "zero", "folder", "sparse", "garbage", "deep", "missing"]:
        dst = os.path.join(d, "r-" + label)
        shutil.copytree(base, dst)
        p = os.path.join(dst, "report.json")
        os.remove(p)
        if label == "fifo":
            os.mkfifo(p)
        elif label == "zero":
            os.symlink("/dev/zero", p)
        elif label == "folder":
            os.mkdir(p)
        elif label == "sparse":
            with open(p, "wb") as f:
                f.truncate(300 << 20)
        elif label == "garbage":
            write(p, b"\xff\xfe{\"rows\": [")
        elif label == "deep":
            write(p, "[" * 200000)
        case(fam, "report-json-" + label, ["merge", "r-" + label, "--out", "mr-" + label], d, 2,
             outputs=["mr-" + label], timeout=15, err_has="report.json")

    # Shards and --out.
    make_shard(d, "half1", ["a.json", "b.json"])
    run(["validate", "a.json", "b.json", "--shard", "1/2", "--out", "h1", "-q"], d)
    run(["validate", "a.json", "b.json", "--shard", "2/2", "--out", "h2", "-q"], d)
    case(fam, "out-is-a-shard", ["merge", "h1", "h2", "--out", "h1"], d, 2, err_has="h1")
    os.symlink("h1", os.path.join(d, "h1link"))
    case(fam, "out-is-a-link-to-a-shard", ["merge", "h1", "h2", "--out", "h1link"], d, 2)
    case(fam, "out-inside-a-shard", ["merge", "h1", "h2", "--out", "h1/m"], d, 2)
    case(fam, "same-shard-twice", ["merge", "h1", "h1", "--out", "m2"], d, 2, outputs=["m2"])
    case(fam, "shard-and-its-link", ["merge", "h1", "h1link", "--out", "m3"], d, 2,
         outputs=["m3"])
    case(fam, "a-shard-missing", ["merge", "h1", "--out", "m4"], d, 2, outputs=["m4"])
    case(fam, "two-good-shards", ["merge", "h1", "h2", "--out", "m5"], d, 0, outputs=["m5"],
         check=lambda r: check_report(os.path.join(d, "m5")))
    case(fam, "merge-again-into-the-report", ["merge", "h1", "h2", "--out", "m5"], d, 0,
         outputs=["m5"], check=lambda r: check_report(os.path.join(d, "m5")))
    case(fam, "out-is-a-file", ["merge", "h1", "h2", "--out", "victim/v.png"], d, 2,
         err_has="v.png")
    case(fam, "out-holds-other-files", ["merge", "h1", "h2", "--out", "victim"], d, 2,
         err_has="victim")


def family_interrupts():
    fam = "all-or-nothing"
    d = fresh(fam)
    write(os.path.join(d, "s.json"), scene_text())
    # Slow enough on any machine (about 300 M rays) that the signal lands while it works.
    write(os.path.join(d, "slow.json"), scene_text(1280, 960))
    run(["validate", "s.json", "--out", "r", "-q"], d)
    old = snapshot(os.path.join(d, "r"))
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        if ONLY and ONLY not in fam:
            break
        p = subprocess.Popen([CLI, "validate", "slow.json", "--spp", "256", "--out", "r", "-q"],
                             cwd=d, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(0.8)
        problems = []
        if p.poll() is not None:
            problems.append("the run ended before the signal: the case needs a slower scene")
        p.send_signal(sig)
        p.wait(timeout=20)
        if snapshot(os.path.join(d, "r")) != old:
            problems.append("the old report changed")
        # The partial folder an interrupted run leaves is removed by the next run (docs/cli.md);
        # its temporary files are removed on SIGINT and SIGTERM.
        left = [os.path.join(dp, f) for dp, _, fs in os.walk(d) for f in fs
                if f.startswith(".stencilref-")]
        if sig != signal.SIGKILL and left:
            problems.append("left %s" % left)
        report(fam, "interrupted-by-%s" % signal.Signals(sig).name, "; ".join(problems))
    case(fam, "rerun-after-kill-removes-the-partial", ["validate", "s.json", "--out", "r", "-q"],
         d, 0, outputs=["r"] + [n for n in os.listdir(d) if ".partial-" in n],
         check=lambda r: ["partial left"] if any(".partial-" in n for n in os.listdir(d))
         else [])
    old = snapshot(os.path.join(d, "r"))
    # A second run while one holds the report, under several spellings of the folder.
    os.symlink("r", os.path.join(d, "rlink"))
    p = subprocess.Popen([CLI, "validate", "slow.json", "--spp", "64", "--out", "r", "-q"],
                         cwd=d, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(0.5)
    for label, out in [("same", "r"), ("slash", "r/"), ("dot", "./r"), ("link", "rlink")]:
        partials = [n for n in os.listdir(d) if ".partial-" in n]
        case(fam, "concurrent-" + label, ["validate", "s.json", "--out", out, "-q"], d, 2,
             err_has="another run", outputs=["r"] + partials, background=partials)
    partials = [n for n in os.listdir(d) if ".partial-" in n]
    case(fam, "concurrent-merge", ["merge", "r", "--out", "r"], d, 2,
         outputs=["r"] + partials, background=partials)
    p.send_signal(signal.SIGTERM)
    p.wait(timeout=20)
    report(fam, "old-report-after-concurrent-runs",
           "" if snapshot(os.path.join(d, "r")) == old else "the old report changed")
    # A run that fails late (its --json cannot be written) keeps the old report.
    if os.path.exists("/dev/full"):
        # (the interrupted run's partial folder is the next run's to remove: docs/cli.md)
        case(fam, "json-to-dev-full-keeps-the-old-report",
             ["validate", "s.json", "--out", "r", "--json", "/dev/full", "-q"], d, 2,
             err_has="No space left on device",
             outputs=["r"] + [n for n in os.listdir(d) if ".partial-" in n],
             check=lambda r: [] if snapshot(os.path.join(d, "r")) == old
             else ["the report was replaced although the run failed"])


class Tmpfs:
    def __init__(self, path, size):
        self.path = path
        os.makedirs(path)
        self.ok = os.geteuid() == 0 and subprocess.run(
            ["mount", "-t", "tmpfs", "-o", "size=%d" % size, "tmpfs", path],
            capture_output=True).returncode == 0

    def fill(self):
        """Fills the file system but for a few bytes."""
        for name, block in (("filler", 4096), ("filler2", 1)):
            fd = os.open(os.path.join(self.path, name), os.O_WRONLY | os.O_CREAT, 0o644)
            try:
                while True:
                    os.write(fd, b"\0" * block)
            except OSError:
                pass
            finally:
                os.close(fd)

    def close(self):
        if self.ok:
            subprocess.run(["umount", self.path], capture_output=True)


def family_full_disk():
    fam = "full-disk"
    d = fresh(fam)
    write(os.path.join(d, "s.json"), scene_text())
    run(["trace", "s.json", "-o", "ref.exr", "--layers", "--virtual", "-q"], d)
    run(["raster", "s.json", "-o", "test.exr", "--variant", "naive", "-q"], d)
    disk = Tmpfs(os.path.join(d, "full"), 512 << 10)
    outputs = [("trace-exr", ["trace", "s.json", "-o", "full/x.exr"], "full/x.exr"),
               ("trace-png", ["trace", "s.json", "-o", "x.exr", "--png", "full/x.png"],
                "full/x.png"),
               ("raster-png", ["raster", "s.json", "-o", "y.exr", "--png", "full/y.png"],
                "full/y.png"),
               ("raster-json", ["raster", "s.json", "-o", "y2.exr", "--json", "full/y.json"],
                "full/y.json"),
               ("compare-diff", ["compare", "ref.exr", "test.exr", "--diff-map",
                                 "full/d.png"], "full/d.png"),
               ("compare-class", ["compare", "ref.exr", "test.exr", "--class-map",
                                  "full/c.png"], "full/c.png"),
               ("compare-json", ["compare", "ref.exr", "test.exr", "--json", "full/c.json"],
                "full/c.json"),
               ("info-json", ["info", "s.json", "--json", "full/i.json"], "full/i.json"),
               ("export-gltf", ["export", "s.json", "-o", "full/e.gltf"], "full/e.gltf"),
               ("validate-out", ["validate", "s.json", "--out", "full/r"], "full/r"),
               ("validate-json", ["validate", "s.json", "--out", "vr", "--json",
                                  "full/v.json"], "full/v.json")]
    if not disk.ok:
        for label, _, _ in outputs:
            report(fam, label, None)
    else:
        try:
            for _, _, target in outputs:
                if target.endswith("/r"):
                    run(["validate", "s.json", "--out", target, "-q"], d)
                else:
                    write(os.path.join(d, target), b"previous")
            disk.fill()
            for label, argv, target in outputs:
                extra = ["vr"] if "vr" in argv else []
                # Images say why and name the user's file; text outputs and the report folder
                # are held to the exit code, the previous file and no temporary file left.
                images = target.endswith(".png") or target.endswith(".exr")
                case(fam, label, argv, d, 2, err_has=["No space left on device",
                                                     os.path.basename(target)] if images else
                     None,
                     outputs=extra + [a for a in argv if a.endswith(".exr") and
                                      not a.startswith("full") and a not in ("ref.exr",
                                                                           "test.exr")])
        finally:
            disk.close()
    # /dev/full as a write-through target.
    for label, argv in [("info-json", ["info", "s.json", "--json", "/dev/full"]),
                        ("compare-json", ["compare", "ref.exr", "test.exr", "--json",
                                          "/dev/full"]),
                        ("trace-json", ["trace", "s.json", "-o", "t.exr", "--json",
                                        "/dev/full"]),
                        ("validate-json", ["validate", "s.json", "--out", "vf", "--json",
                                           "/dev/full"])]:
        case(fam, "dev-full-" + label, argv, d, 2, err_has="No space left on device",
             outputs=["t.exr", "vf"])
    # A file-size limit (ulimit -f): a write that fails with EFBIG, not a killed process.
    for label, argv in [("trace-exr", ["trace", "s.json", "-o", "big.exr"]),
                        ("validate", ["validate", "s.json", "--out", "vbig"])]:
        case(fam, "ulimit-f-" + label, argv, d, 2,
             err_has="File too large" if label == "trace-exr" else None,
             limits={resource.RLIMIT_FSIZE: 1024}, outputs=["vbig"])


def family_single_outputs():
    """Kind 3 for the single-run subcommands: no output may be one of the run's inputs, under
    any spelling (a link, a hard link, ./ or a folder's ..)."""
    fam = "outputs"
    d = fresh(fam)
    write(os.path.join(d, "m", "box.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    write(os.path.join(d, "m", "tex.png"), png_bytes(2, 2, [[9] * 6, [200] * 6]))
    write(os.path.join(d, "m", "s.json"), scene_text(
        materials='{"t": {"texture": "tex.png"}}', crate_material="t").replace(
        '{"type": "box"}', '{"type": "obj", "path": "box.obj"}'))
    run(["trace", "m/s.json", "-o", "ref.exr", "--layers", "--virtual", "-q"], d)
    run(["raster", "m/s.json", "-o", "test.exr", "-q"], d)
    os.symlink("m/tex.png", os.path.join(d, "texlink.png"))
    os.link(os.path.join(d, "ref.exr"), os.path.join(d, "hard.exr"))
    for label, argv in [
            ("trace-png-is-texture", ["trace", "m/s.json", "-o", "a.exr", "--png", "m/tex.png"]),
            ("trace-png-link-to-texture", ["trace", "m/s.json", "-o", "a.exr", "--png",
                                           "texlink.png"]),
            ("trace-json-is-scene", ["trace", "m/s.json", "-o", "a.exr", "--json", "m/s.json"]),
            ("trace-json-is-mesh", ["trace", "m/s.json", "-o", "a.exr", "--json",
                                    "m/../m/box.obj"]),
            ("raster-png-is-texture", ["raster", "m/s.json", "-o", "a.exr", "--png",
                                       "./m/tex.png"]),
            ("trace-o-equals-png", ["trace", "m/s.json", "-o", "x.png", "--png", "x.png"]),
            ("compare-diff-is-reference", ["compare", "ref.exr", "test.exr", "--diff-map",
                                           "hard.exr"]),
            ("compare-json-is-test", ["compare", "ref.exr", "test.exr", "--json", "test.exr"]),
            ("compare-class-is-diff", ["compare", "ref.exr", "test.exr", "--diff-map", "d.png",
                                       "--class-map", "d.png"]),
            ("info-json-is-scene", ["info", "m/s.json", "--json", "m/s.json"]),
            ("export-is-mesh", ["export", "m/s.json", "-o", "m/box.obj"]),
            ("export-unknown-extension", ["export", "m/s.json", "-o", "x.png"]),
            ("trace-o-a-folder", ["trace", "m/s.json", "-o", "m"]),
            ("trace-o-missing-folder", ["trace", "m/s.json", "-o", "nope/a.exr"])]:
        case(fam, label, argv, d, 2)


def family_verdicts():
    fam = "verdicts"
    d = fresh(fam)
    write(os.path.join(d, "s.json"), scene_text())
    write(os.path.join(d, "two.json"), scene_text(6, 4))
    for label, flags in [("only-nothing", ["--only", "nope"]),
                         ("only-with-extension", ["--only", "s.json"]),
                         ("only-empty", ["--only", ""]),
                         ("exclude-everything", ["--exclude", "*"]),
                         ("only-then-exclude", ["--only", "s", "--exclude", "s"]),
                         ("only-unbalanced-bracket", ["--only", "["]),
                         ("only-trailing-backslash", ["--only", "s\\"]),
                         ("only-too-long", ["--only", "*" * 1025]),
                         ("only-many-stars", ["--only", "*" * 1000 + "x"])]:
        case(fam, label, ["validate", "s.json", "two.json", "--out", "r-" + label] + flags, d,
             2, err_has=flags[0],
             outputs=["r-" + label], timeout=10)
    # Expectations that do not hold fail the run.
    write(os.path.join(d, "e1.json"), scene_text(extra='"expect": {"naive": ["mirror_leak"]}'))
    write(os.path.join(d, "e2.json"), scene_text(extra='"expect": {"stencil": ["edge"]}'))
    write(os.path.join(d, "e3.json"), scene_text(extra='"expect": {"stenci": "pass"}'))
    case(fam, "expected-class-not-caught", ["validate", "e1.json", "--out", "re1"], d, (0, 1),
         outputs=["re1"])
    case(fam, "stencil-expected-to-fail-passes", ["validate", "e2.json", "--out", "re2"], d, 1,
         outputs=["re2"])
    case(fam, "unknown-variant", ["validate", "e3.json", "--out", "re3"], d, 2,
         outputs=["re3"], err_has="e3.json")
    # --test images.
    os.makedirs(os.path.join(d, "T"))
    run(["trace", "s.json", "-o", "T/s.exr", "-q"], d)
    write(os.path.join(d, "T", "two.png"), png_bytes(6, 4, [[0] * 18] * 4))
    case(fam, "test-black-image-fails", ["validate", "s.json", "two.json", "--test", "T",
                                         "--out", "rt1"], d, 1, outputs=["rt1"])
    write(os.path.join(d, "T2", "s.png"), png_bytes(3, 2, [[0] * 9] * 2))
    case(fam, "test-wrong-size", ["validate", "s.json", "--test", "T2", "--out", "rt2"], d,
         (1, 2), outputs=["rt2"])
    os.makedirs(os.path.join(d, "T3"))
    case(fam, "test-missing-is-an-error", ["validate", "s.json", "--test", "T3", "--out",
                                           "rt3"], d, 2, outputs=["rt3"], err_has=None)
    case(fam, "test-missing-skip", ["validate", "s.json", "--test", "T3", "--missing", "skip",
                                    "--out", "rt4"], d, 0, outputs=["rt4"],
         check=lambda r: [] if b"1 skipped" in r.out else ["not counted skipped: %r" % r.out])
    write(os.path.join(d, "T", "s.stencl.png"), png_bytes(8, 6, [[0] * 24] * 6))
    case(fam, "test-misspelled-variant-warned", ["validate", "s.json", "--test", "T", "--out",
                                                 "rt5"], d, 0, outputs=["rt5"],
         err_has="s.stencl.png")
    # A left-out scene with dots in its name: its image is not "unused".
    write(os.path.join(d, "d.o.t.json"), scene_text())
    os.makedirs(os.path.join(d, "T4"))
    shutil.copy(os.path.join(d, "T", "s.exr"), os.path.join(d, "T4", "s.exr"))
    write(os.path.join(d, "T4", "d.o.t.png"), png_bytes(8, 6, [[0] * 24] * 6))
    case(fam, "test-left-out-dotted-scene-not-warned",
         ["validate", "s.json", "d.o.t.json", "--test", "T4", "--only", "s", "--out", "rt6"], d,
         0, outputs=["rt6"], check=lambda r: ["warned about d.o.t.png"] if b"d.o.t.png" in r.err
         else [])
    # Goldens.
    case(fam, "check-goldens-missing", ["validate", "s.json", "--check-goldens", "--out",
                                        "rg1"], d, 2, outputs=["rg1"])
    write(os.path.join(d, "goldens", "s.0.exr"), b"not an exr")
    case(fam, "check-goldens-corrupt", ["validate", "s.json", "--check-goldens", "--out",
                                        "rg2"], d, 2, outputs=["rg2"],
         check=lambda r: [] if b"1 error" in r.out else ["not counted an error: %r" % r.out])
    os.remove(os.path.join(d, "goldens", "s.0.exr"))
    run(["trace", "two.json", "-o", "goldens/s.0.exr", "--layers", "--virtual", "-q"], d)
    case(fam, "check-goldens-of-another-scene", ["validate", "s.json", "--check-goldens",
                                                 "--out", "rg3"], d, 1, outputs=["rg3"])
    write(os.path.join(d, "ro"), b"a file where the goldens folder would be")
    case(fam, "update-goldens-unwritable", ["validate", "s.json", "--update-goldens",
                                            "--goldens", "ro/g", "--out", "rg4"], d, 2,
         outputs=["rg4"], check=lambda r: ["says updated"] if b"goldens updated" in r.out
         else [])
    case(fam, "timeout-tiny", ["validate", "s.json", "--timeout", "0.000001", "--out", "rto"],
         d, 2, outputs=["rto"])
    # --shard and the name filter together: a shard the filter empties has nothing to run.
    case(fam, "shard-emptied-by-only", ["validate", "s.json", "two.json", "--shard", "1/2",
                                        "--only", "two", "--out", "rsh"], d, (0, 2),
         outputs=["rsh"])


def family_arguments():
    fam = "arguments"
    d = fresh(fam)
    write(os.path.join(d, "s.json"), scene_text())
    bad = [("shard-0-of-1", ["--shard", "0/1"]), ("shard-2-of-1", ["--shard", "2/1"]),
           ("shard-1-of-0", ["--shard", "1/0"]), ("shard-negative", ["--shard", "-1/2"]),
           ("shard-overflow", ["--shard", "1/99999999999999999999"]),
           ("shard-words", ["--shard", "a/b"]), ("shard-three", ["--shard", "1/2/3"]),
           ("shard-space", ["--shard", " 1/2"]), ("shard-empty", ["--shard", ""]),
           ("timeout-nan", ["--timeout", "nan"]), ("timeout-inf", ["--timeout", "inf"]),
           ("timeout-negative", ["--timeout", "-1"]), ("timeout-huge", ["--timeout", "1e400"]),
           ("jobs-huge", ["--jobs", "100000"]), ("spp-zero", ["--spp", "0"]),
           ("threads-negative", ["--threads", "-1"]), ("missing-bad", ["--missing", "maybe"]),
           ("test-not-a-folder", ["--test", "s.json"]),
           ("check-and-update", ["--check-goldens", "--update-goldens"]),
           ("memory-limit-words", ["--memory-limit", "lots"])]
    for label, flags in bad:
        case(fam, label, ["validate", "s.json", "--out", "r"] + flags, d, 2, outputs=["r"],
             timeout=10)
    case(fam, "no-out", ["validate", "s.json"], d, 2, err_has="--out")
    case(fam, "no-scenes", ["validate", "--out", "r"], d, 2, outputs=["r"])
    case(fam, "scene-missing", ["validate", "none.json", "--out", "r"], d, 2,
         err_has="none.json", outputs=["r"])
    os.mkfifo(os.path.join(d, "fifo.json"))
    case(fam, "scene-is-a-fifo", ["validate", "fifo.json", "--out", "r"], d, 2, timeout=10,
         err_has="fifo.json", outputs=["r"])
    os.mkdir(os.path.join(d, "dir.json"))
    case(fam, "scene-is-a-folder", ["validate", "dir.json", "--out", "r"], d, 2,
         err_has="dir.json", outputs=["r"])
    os.makedirs(os.path.join(d, "loop"))
    os.symlink("..", os.path.join(d, "loop", "up"))
    write(os.path.join(d, "loop", "l.json"), scene_text())
    case(fam, "recursive-link-loop", ["validate", "loop", "-r", "--out", "rl"], d, 0,
         outputs=["rl"], timeout=30)
    # A report inside the scene folder is not searched for scenes: a rerun works.
    write(os.path.join(d, "sc", "a.json"), scene_text())
    for k in (1, 2):
        case(fam, "recursive-report-inside-scenes-run-%d" % k, ["validate", "sc", "-r", "--out",
                                                                "sc/report"], d, 0,
             outputs=["sc/report"])
    os.makedirs(os.path.join(d, "nested", "deeper"))
    write(os.path.join(d, "nested", "deeper", "n.json"), scene_text())
    case(fam, "subfolders-named-without-recursive", ["validate", "nested", "--out", "rn"], d,
         2, err_has="--recursive", outputs=["rn"])
    case(fam, "out-under-a-file", ["validate", "s.json", "--out", "s.json/r"], d, 2,
         err_has="s.json")
    case(fam, "out-in-proc", ["validate", "s.json", "--out", "/proc/stencilref-probe"], d, 2,
         err_has="/proc")
    case(fam, "out-root", ["validate", "s.json", "--out", "/"], d, 2)
    case(fam, "json-stdout-only-json", ["validate", "s.json", "--out", "rj", "--json", "-"], d,
         0, outputs=["rj"], check=lambda r: [] if r.out.startswith(b"{") and
         json.loads(r.out) else ["stdout is not the JSON alone"])
    # Test images that are not files.
    os.makedirs(os.path.join(d, "TF"))
    os.mkfifo(os.path.join(d, "TF", "s.png"))
    case(fam, "test-image-is-a-fifo", ["validate", "s.json", "--test", "TF", "--out", "rtf"], d,
         2, timeout=10, outputs=["rtf"], err_has="s.png")
    os.makedirs(os.path.join(d, "TZ"))
    os.symlink("/dev/zero", os.path.join(d, "TZ", "s.exr"))
    case(fam, "test-image-is-dev-zero", ["validate", "s.json", "--test", "TZ", "--out", "rtz"],
         d, 2, timeout=10, outputs=["rtz"], err_has="s.exr")
    os.makedirs(os.path.join(d, "TD", "s.png"))
    case(fam, "test-image-is-a-folder", ["validate", "s.json", "--test", "TD", "--out", "rtd"],
         d, 2, timeout=10, outputs=["rtd"], err_has="s.png")
    write(os.path.join(d, "TH", "s.png"), png_bytes(1, 1, [[0, 0, 0]])[:16] +
          bytes.fromhex("000f4240000f4240") + png_bytes(1, 1, [[0, 0, 0]])[24:])
    case(fam, "test-image-huge-header", ["validate", "s.json", "--test", "TH", "--out", "rth"],
         d, 2, timeout=10, outputs=["rth"], err_has="s.png")
    os.makedirs(os.path.join(d, "gf", "goldens"))
    write(os.path.join(d, "gf", "g.json"), scene_text())
    os.mkfifo(os.path.join(d, "gf", "goldens", "g.0.exr"))
    case(fam, "golden-is-a-fifo", ["validate", "gf/g.json", "--check-goldens", "--out", "rgf"],
         d, 2, timeout=10, outputs=["rgf"], err_has="g.0.exr")


def family_text():
    fam = "text"
    d = fresh(fam)
    hostile = "esc\\u001b[31m bell\\u0007 nl\\n cr\\r nonchar\\ufffe ]]> <&> |"
    write(os.path.join(d, "h.json"), scene_text().replace('"crate"', '"%s"' % hostile))
    case(fam, "info-hostile-object-name", ["info", "h.json"], d, 0)
    case(fam, "info-json-hostile-object-name", ["info", "h.json", "--json", "i.json"], d, 0,
         outputs=["i.json"], check=lambda r: [] if json.load(open(os.path.join(d, "i.json")))
         else ["bad json"])
    write(os.path.join(d, "k.json"), scene_text(extra='"bad\\u001b[2J\\nkey": 1'))
    case(fam, "unknown-key-with-escapes", ["validate", "k.json", "--out", "rk"], d, 2,
         outputs=["rk"], check=lambda r: check_report(os.path.join(d, "rk")))
    case(fam, "export-obj-hostile-name", ["export", "h.json", "-o", "h.obj"], d, 0,
         outputs=["h.obj"], check=lambda r: [
             "OBJ line breaks from a name" for line in open(os.path.join(d, "h.obj"), "rb")
             if line.startswith(b" cr") or line.startswith(b" nonchar")])
    case(fam, "export-gltf-hostile-name", ["export", "h.json", "-o", "h.gltf"], d, 0,
         outputs=["h.gltf"], check=lambda r: [] if json.load(open(os.path.join(d, "h.gltf")))
         else ["bad gltf"])
    raw = os.path.join(d.encode(), b"\xffname.json")
    with open(raw, "w") as f:
        f.write(scene_text())
    for label, argv, out in [("info-json", ["info", b"\xffname.json", "--json", "n1.json"],
                              "n1.json"),
                             ("trace-json", ["trace", b"\xffname.json", "-o", b"\xff.exr",
                                             "--json", "n2.json"], "n2.json"),
                             ("raster-json", ["raster", b"\xffname.json", "-o", b"\xfe.exr",
                                              "--json", "n3.json"], "n3.json")]:
        case(fam, "non-utf8-" + label, argv, d, 0,
             outputs=[out, "\udcff.exr", "\udcfe.exr"],
             check=lambda r, out=out: [] if json.loads(open(os.path.join(d, out), "rb").read()
                                                       .decode("utf-8")) else ["bad json"])
    case(fam, "compare-non-utf8", ["compare", b"\xff.exr", b"\xfe.exr", "--json", "n4.json"], d,
         (0, 1), outputs=["n4.json"])


def family_pngs():
    fam = "png"
    d = fresh(fam)
    write(os.path.join(d, "s.json"), scene_text())
    run(["trace", "s.json", "-o", "ref.exr", "--layers", "--virtual", "--png", "ref.png", "-q"],
        d)
    w, h = 8, 6
    grey = [[128] * w for _ in range(h)]
    rgb = [[100, 150, 200] * w for _ in range(h)]
    pngs = {
        "grey8": png_bytes(w, h, grey, 0), "grey16": png_bytes(w, h, [[33000] * w] * h, 0, 16),
        "grey-alpha": png_bytes(w, h, [[90, 255] * w] * h, 4),
        "rgb8": png_bytes(w, h, rgb), "rgb16": png_bytes(w, h, [[30000, 40000, 50000] * w] * h,
                                                          2, 16),
        "rgba8": png_bytes(w, h, [[10, 20, 30, 255] * w] * h, 6),
        "rgba-translucent": png_bytes(w, h, [[10, 20, 30, 100] * w] * h, 6),
        "palette": png_bytes(w, h, [[0] * w] * h, 3, 8, palette=[(1, 2, 3)]),
        "interlaced": png_bytes(w, h, rgb, interlace=True),
        "foreign-text": png_bytes(w, h, rgb, text={"Software": "GIMP", "Comment": "\x1b[2J"}),
    }
    for label, data in pngs.items():
        write(os.path.join(d, label + ".png"), data)
        case(fam, "compare-" + label, ["compare", "ref.exr", label + ".png"], d, (0, 1))
    os.makedirs(os.path.join(d, "T"))
    shutil.copy(os.path.join(d, "ref.png"), os.path.join(d, "T", "s.png"))
    case(fam, "validate-test-own-png", ["validate", "s.json", "--test", "T", "--out", "r1"], d,
         0, outputs=["r1"])
    if shutil.which("oiiotool"):
        for label, argv in [("plain", ["ref.exr", "--ch", "R,G,B", "--eraseattrib",
                                       "stencilref:.*", "-o", "o1.png"]),
                            ("uint16", ["ref.exr", "--ch", "R,G,B", "--eraseattrib",
                                        "stencilref:.*", "-d", "uint16", "-o", "o2.png"]),
                            ("rgba", ["ref.png", "--ch", "R,G,B,A=1.0", "-o", "o4.png"])]:
            subprocess.run(["oiiotool"] + argv, cwd=d, capture_output=True)
            out = argv[-1]
            if not os.path.exists(os.path.join(d, out)):
                report(fam, "oiiotool-" + label, "oiiotool wrote nothing")
                continue
            case(fam, "oiiotool-" + label, ["compare", "ref.exr", out], d, (0, 1))
    else:
        report(fam, "oiiotool", None)


def main():
    for f in [family_names, family_test_commands, family_collisions, family_merge,
              family_interrupts, family_full_disk, family_single_outputs, family_verdicts, family_arguments,
              family_text, family_pngs]:
        t0 = time.monotonic()
        try:
            f()
            print("# %s: %.1f s" % (f.__name__, time.monotonic() - t0), flush=True)
        except Exception as e:  # a probe bug or a missing file: reported, the others still run
            import traceback
            traceback.print_exc()
            report(f.__name__, "ran", "the family stopped: %r" % e)
    print("%d ok, %d failed, %d skipped in %.1f s (%s)" % (
        results["ok"], results["fail"], results["skip"], time.monotonic() - START,
        ", ".join("%s %d" % kv for kv in families.items())))
    if not KEEP:
        for dirpath, dirnames, _ in os.walk(ROOT):
            for n in dirnames:
                os.chmod(os.path.join(dirpath, n), 0o755)
        shutil.rmtree(ROOT, ignore_errors=True)
    else:
        print("kept " + ROOT)
    return 1 if results["fail"] else 0


if __name__ == "__main__":
    sys.exit(main())
