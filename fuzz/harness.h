#pragma once
/// The bodies of the libFuzzer harnesses, as plain functions: the fuzzers (fuzz/fuzz_main.cpp)
/// and the regression test of their findings (tests/fuzz/) run the same code on an input. Each
/// feeds the bytes to one reader of files that come from outside. stencilref::Error is the
/// reader's way of refusing input and is caught here; anything else (another exception, a crash,
/// a failed check, a sanitizer report) is a finding. docs/limits.md, "Fuzzing", lists them.

#include <cstdint>
#include <span>

namespace stencilref::fuzz {

/// The bytes of one input.
using Input = std::span<const std::uint8_t>;

/// scenes::parseScene on the bytes, as a scene file in the repository's scenes/ folder (so that
/// the seeds' meshes/ and textures/ paths load), memory limit 256 MiB.
void runScene(Input input);
/// scenes::loadObj on the bytes as an .obj file.
void runObj(Input input);
/// readImageHeader and readImage (at most 512 pixels a side) on the bytes as an .exr file (when
/// they start with OpenEXR's magic number) or a .png file.
void runImage(Input input);
/// validate::readReportJson on the bytes as report.json.
void runReport(Input input);
/// An image pair read and compared as `stencilref compare REF TEST` does. The bytes are a 4-byte
/// little-endian length N, then the reference, then the test: the reference is the first
/// N mod (size − 4 + 1) bytes after the length, the test the rest. Each image is an .exr file when
/// it starts with OpenEXR's magic number, else a .png file; at most 64 pixels a side. The pair
/// goes through compare::compareFiles as the CLI's does: read whole, compared and drawn as the
/// diff and class maps; and, when the reference cannot be diagnosed, compared again in bands,
/// which must agree.
void runCompare(Input input);

/// `merge` on a shard made from the bytes: records split by NUL bytes, the first report.json's
/// text, each other `PATH\nCONTENT` (a file of the shard) or `@PATH\nTARGET` (a symbolic link;
/// the harness itself makes no path with '..'). The shard is read, merged and its files copied as
/// `stencilref merge` does; a finding is anything written outside the merged folder, or anything
/// in it but regular files and folders.
void runMerge(Input input);
/// The `--only` / `--exclude` matcher: the bytes are a glob, a NUL, a name. checkGlob and
/// globMatch must neither crash nor hang, and a glob that matches must match with `*` before it.
void runGlob(Input input);

/// One harness and its target name in scripts/fuzz.sh and fuzz/corpus/, fuzz/regressions/.
struct Harness {
    const char* target;
    void (*run)(Input);
};

/// Every harness: scene, obj, image, report, compare, merge, glob.
std::span<const Harness> harnesses();

}  // namespace stencilref::fuzz
