// The error line as a hostile user meets it (docs/cli.md, "Errors"): whatever the input, stderr
// holds exactly one line, `stencilref: error: ...`; the values in it are the ones written;
// control characters from the input are escaped; libpng and TBB add nothing of their own.

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/run_cli.h"
#include "tests/support/tiny_scene.h"

namespace {

using stencilref::testing::CliStreams;
using stencilref::testing::shellWord;

CliStreams run(const std::string& arguments) {
    return stencilref::testing::runCliStreams(arguments);
}

std::filesystem::path scratch(const std::string& name) {
    return stencilref::testing::scratchPath("messages_test", name);
}

std::string write(const std::string& name, const std::string& bytes) {
    const auto path = scratch(name);
    std::ofstream(path, std::ios::binary) << bytes;
    return path.string();
}

/// Whether `err` is exactly one line: one '\n', at the end, and no other control character.
bool isOneLine(const std::string& err) {
    if (err.empty() || err.back() != '\n') return false;
    for (std::size_t i = 0; i + 1 < err.size(); ++i)
        if (static_cast<unsigned char>(err[i]) < 0x20 || err[i] == '\x7f') return false;
    return true;
}

/// Expects a run that exits 2 with exactly one error line on stderr; returns that line.
std::string expectOneErrorLine(const std::string& arguments) {
    const CliStreams r = run(arguments);
    EXPECT_EQ(r.status, 2) << arguments << "\n" << r.err;
    EXPECT_TRUE(isOneLine(r.err)) << arguments << "\n[" << r.err << "]";
    EXPECT_EQ(r.err.rfind("stencilref: error: ", 0), 0u) << arguments << "\n" << r.err;
    return r.err;
}

// --- PNG files built byte by byte (RFC 2083): 4 × 4 RGB, 8 bits, one stored deflate block.

std::uint32_t crc32(const std::string& bytes) {
    std::uint32_t crc = 0xffffffffu;
    for (const char c : bytes) {
        crc ^= static_cast<unsigned char>(c);
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

std::string bigEndian(std::uint32_t v) {
    return {char(v >> 24), char((v >> 16) & 0xff), char((v >> 8) & 0xff), char(v & 0xff)};
}

/// A chunk: length, type, data and the CRC of type and data (`crcDelta` spoils it).
std::string chunk(const std::string& type, const std::string& data, std::uint32_t crcDelta = 0) {
    return bigEndian(std::uint32_t(data.size())) + type + data +
           bigEndian(crc32(type + data) ^ crcDelta);
}

/// A zlib stream of one stored (uncompressed) deflate block holding `raw`.
std::string zlibStored(const std::string& raw) {
    std::uint32_t a = 1, b = 0;
    for (const char c : raw) {
        a = (a + static_cast<unsigned char>(c)) % 65521u;
        b = (b + a) % 65521u;
    }
    const auto n = std::uint16_t(raw.size());
    const auto complement = std::uint16_t(~n);
    return std::string("\x78\x01\x01", 3) + char(n & 0xff) + char(n >> 8) +
           char(complement & 0xff) + char(complement >> 8) + raw + bigEndian((b << 16) | a);
}

const std::string kSignature("\x89PNG\r\n\x1a\n", 8);

std::string ihdr() {
    return chunk("IHDR", bigEndian(4) + bigEndian(4) + std::string("\x08\x02\0\0\0", 5));
}

std::string pixels() {
    std::string raw;
    for (int y = 0; y < 4; ++y) raw += std::string(1, '\0') + std::string(12, '\x80');
    return raw;
}

std::string goodPng() {
    return kSignature + ihdr() + chunk("IDAT", zlibStored(pixels())) + chunk("IEND", "");
}

TEST(Messages, AGoodCraftedPngReadsWithAnEmptyStderr) {
    // The check on the crafted files below: built right, they read.
    const std::string png = write("good.png", goodPng());
    const CliStreams r = run("compare " + shellWord(png) + " " + shellWord(png));
    EXPECT_EQ(r.status, 0) << r.out << r.err;
    EXPECT_EQ(r.err, "");
}

TEST(Messages, LibpngsOwnPrintsStayOffStderr) {
    const std::string good = write("reference.png", goodPng());
    const std::string idat = chunk("IDAT", zlibStored(pixels()));
    const struct {
        const char* name;
        std::string bytes;
        const char* mentions;  ///< in the one line: libpng's reason, folded in
    } broken[] = {
        {"crc.png",
         kSignature + ihdr() + chunk("IDAT", zlibStored(pixels()), 1) + chunk("IEND", ""),
         "CRC error"},
        {"truncated.png", (kSignature + ihdr() + idat).substr(0, 8 + 25 + 20), "end of file"},
        {"header-only.png", (kSignature + ihdr()).substr(0, 20), "end of file"},
        {"bad-zlib.png",
         kSignature + ihdr() + chunk("IDAT", std::string("\x78\x01\x07garbage", 10)) +
             chunk("IEND", ""),
         ""},
        // A PNG's bytes under an EXR's name: OpenImageIO falls back to its PNG reader.
        {"crc-named.exr",
         kSignature + ihdr() + chunk("IDAT", zlibStored(pixels()), 1) + chunk("IEND", ""),
         "CRC error"},
    };
    for (const auto& b : broken) {
        const std::string path = write(b.name, b.bytes);
        const std::string line =
            expectOneErrorLine("compare " + shellWord(path) + " " + shellWord(good) + " --quiet");
        EXPECT_EQ(line.rfind("stencilref: error: " + path + ": cannot read image: ", 0), 0u)
            << line;
        EXPECT_NE(line.find(b.mentions), std::string::npos) << line;
        EXPECT_EQ(line.find("libpng"), std::string::npos) << line;
    }
    // What libpng only warns about (an iCCP profile that is not one, a bad CRC in an ancillary
    // chunk, which it skips) is read, with nothing on stderr at all.
    const std::string accepted[] = {
        kSignature + ihdr() + chunk("iCCP", std::string("bad\0\0", 5) + zlibStored("not icc")) +
            idat + chunk("IEND", ""),
        kSignature + ihdr() + chunk("tEXt", std::string("a\0b", 3), 1) + idat + chunk("IEND", ""),
    };
    for (const std::string& bytes : accepted) {
        const std::string path = write("warned.png", bytes);
        const CliStreams r = run("compare " + shellWord(path) + " " + shellWord(good) + " --quiet");
        EXPECT_EQ(r.status, 0) << r.out << r.err;
        EXPECT_EQ(r.err, "");
    }
}

TEST(Messages, ABrokenTextureIsOneLineAtItsMaterial) {
    write("textures-crc.png",
          kSignature + ihdr() + chunk("IDAT", zlibStored(pixels()), 1) + chunk("IEND", ""));
    const std::string scene = write("textured.json", R"({
      "camera": {"eye": [0, 1, -5], "target": [0, 0, 0], "width": 8, "height": 8},
      "materials": {"wood": {"texture": "textures-crc.png"}},
      "objects": [{"mesh": {"type": "box"}, "material": "wood"}]})");
    const std::string line = expectOneErrorLine("info " + shellWord(scene));
    EXPECT_EQ(line.rfind("stencilref: error: " + scene + ": /materials/wood/texture: " +
                             scratch("textures-crc.png").string() + ": cannot read texture: ",
                         0),
              0u)
        << line;
}

TEST(Messages, TbbPrintsNothingOfItsOwnAndTheThreadsUsedAreReported) {
    // More threads than cores: oneTBB runs one per core and used to print "TBB Warning" here.
    const std::string scene = stencilref::testing::writeTinyScene("messages_test");
    const std::string json = scratch("threads.json").string();
    CliStreams r = run("trace " + shellWord(scene) + " -o " + shellWord(scratch("t.exr").string()) +
                       " --threads 256 --json " + shellWord(json));
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err, "");
    const nlohmann::json figures = nlohmann::json::parse(std::ifstream(json));
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    EXPECT_GE(figures["threads"].get<int>(), 1);
    EXPECT_LE(figures["threads"].get<unsigned>(), cores);
    // compare's diagnosis runs its rows on a pool too (the trace's EXR carries the AOVs).
    const std::string exr = shellWord(scratch("t.exr").string());
    r = run("compare " + exr + " " + exr + " --threads 256 --quiet");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err, "");
}

TEST(Messages, RangeChecksQuoteTheValueAsWrittenAndTheExactRange) {
    const std::string png = shellWord(write("range.png", goodPng()));
    const std::string scene = stencilref::testing::writeTinyScene("messages_test");
    const std::string trace =
        "trace " + shellWord(scene) + " -o " + shellWord(scratch("r.exr").string()) + " ";
    const struct {
        std::string arguments;
        std::string line;
    } cases[] = {
        {"compare " + png + " " + png + " --fail-percent 100.0000001",
         "--fail-percent: expected a number in [0, 100], got '100.0000001' (see 'stencilref "
         "compare --help')"},
        {"compare " + png + " " + png + " --fail -1e-7",
         "--fail: expected a non-negative number, got '-1e-7' (see 'stencilref compare --help')"},
        {"compare " + png + " " + png + " --warn nan",
         "--warn: expected a non-negative number, got 'nan' (see 'stencilref compare --help')"},
        {"compare " + png + " " + png + " --diff-scale 1e-400",
         "--diff-scale: expected a positive number, got '1e-400', beyond what a double holds "
         "(see 'stencilref compare --help')"},
        {"compare " + png + " " + png + " --diff-scale 0",
         "--diff-scale: expected a positive number, got '0' (see 'stencilref compare --help')"},
        {"compare " + png + " " + png + " --edge-radius 1.0000001",
         "--edge-radius: expected an integer in 0..64, got '1.0000001' (see 'stencilref compare "
         "--help')"},
        {trace + "--spp 1.5",
         "--spp: expected an integer in 1..4096, got '1.5' (see 'stencilref trace --help')"},
        {trace + "--threads 1e2",
         "--threads: expected an integer in 0..256, got '1e2' (see 'stencilref trace --help')"},
        {trace + "--memory-limit 1e-7",
         "--memory-limit: '1e-7' is less than one byte (see 'stencilref trace --help')"},
        {trace + "--memory-limit 0x10G",
         "--memory-limit: expected a size such as 8G, 512M or 1000000, got '0x10G' (see "
         "'stencilref trace --help')"},
        {"validate . --out x --timeout 1000000.5",
         "--timeout: expected a number in [0, 1e6], got '1000000.5' (see 'stencilref validate "
         "--help')"},
    };
    for (const auto& c : cases)
        EXPECT_EQ(expectOneErrorLine(c.arguments), "stencilref: error: " + c.line + "\n");
}

TEST(Messages, TheMemoryLimitIsQuotedAsGiven) {
    const std::string scene = stencilref::testing::writeTinyScene("messages_test");
    const std::string line =
        expectOneErrorLine("trace " + shellWord(scene) + " -o " +
                           shellWord(scratch("m.exr").string()) + " --memory-limit 50000");
    EXPECT_NE(line.find("over the memory limit of 50000 bytes (48.8 KiB)"), std::string::npos)
        << line;
}

TEST(Messages, ControlCharactersFromTheInputAreEscaped) {
    // A name from the scene: JSON's escapes make real control characters in the string.
    const std::string scene = write("forged.json", R"({
      "camera": {"eye": [0, 1, -5], "target": [0, 0, 0], "width": 8, "height": 8},
      "objects": [{"mesh": {"type": "box"},
                   "material": "wood\n\rstencilref: error: forged\u001b[2K"}]})");
    EXPECT_EQ(expectOneErrorLine("info " + shellWord(scene)),
              "stencilref: error: " + scene +
                  ": /objects/0/material: undefined material \"wood\\n\\rstencilref: error: "
                  "forged\\x1b[2K\" (defined: \"default\")\n");
    // A key: in the message and in the pointer.
    const std::string key = write("key.json", R"({
      "camera": {"eye": [0, 1, -5], "target": [0, 0, 0], "zo\u001bom": 2}, "objects": []})");
    EXPECT_EQ(expectOneErrorLine("info " + shellWord(key))
                  .rfind("stencilref: error: " + key +
                             ": /camera/zo\\x1bom: unknown key \"zo\\x1bom\" in the camera",
                         0),
              0u);
    // An OBJ token.
    write("forged.obj", "v 0 0 0\nv 1 \x1b[2J 0\nv 0 1 0\nf 1 2 3\n");
    const std::string obj = write("obj.json", R"({
      "camera": {"eye": [0, 1, -5], "target": [0, 0, 0], "width": 8, "height": 8},
      "objects": [{"mesh": {"type": "obj", "path": "forged.obj"}}]})");
    EXPECT_EQ(expectOneErrorLine("info " + shellWord(obj)),
              "stencilref: error: " + obj + ": /objects/0/mesh/path: OBJ file '" +
                  scratch("forged.obj").string() + "': line 2: '\\x1b[2J' is not a number\n");
    // Command-line arguments: a file name, an unknown option, a channel name.
    EXPECT_EQ(expectOneErrorLine("info " + shellWord("no\nsuch\x1b.json")),
              "stencilref: error: no\\nsuch\\x1b.json: no such file\n");
    EXPECT_NE(expectOneErrorLine("info " + shellWord(scene) + " " + shellWord("--x\n\x1b[31m"))
                  .find("--x\\n\\x1b[31m"),
              std::string::npos);
    const std::string png = shellWord(write("channels.png", goodPng()));
    EXPECT_NE(
        expectOneErrorLine("compare " + png + " " + png + " --channels " + shellWord("Z\nfake\x1b"))
            .find("Z\\nfake\\x1b"),
        std::string::npos);
}

TEST(Messages, AUsageErrorIsOneLineNamingTheHelpToRead) {
    EXPECT_EQ(expectOneErrorLine("trace"),
              "stencilref: error: scene is required (see 'stencilref trace --help')\n");
    EXPECT_EQ(expectOneErrorLine("frobnicate").rfind("stencilref: error: ", 0), 0u);
}

}  // namespace
