// The core module: Error's text, the Image type, its EXR and PNG files, sRGB, the AOV names.
// Expected values are worked out here from the definitions (IEC 61966-2-1, the OpenEXR header
// layout), not from the code under test.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "core/aov.h"
#include "core/error.h"
#include "core/image.h"
#include "tests/support/temp_dir.h"

namespace stencilref {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Helpers

/// A fresh, empty folder per test, removed afterwards.
class ImageFileTest : public testing::TempDirTest {
protected:
    ImageFileTest() : TempDirTest("stencilref-core-test") {}
};

std::vector<unsigned char> readBytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint32_t bits(float value) { return std::bit_cast<std::uint32_t>(value); }

/// One attribute of an OpenEXR header: its type name and raw value bytes.
struct ExrAttribute {
    std::string type;
    std::string value;
};

/// Overwrites int32s of the attribute `name` (of `type`) in the OpenEXR file at `path`, starting
/// `offset` bytes after its type name (0: its declared size; 4: its value), and returns the
/// int32 that was there.
std::int32_t patchExrAttribute(const fs::path& path, const std::string& name,
                               const std::string& type, std::size_t offset,
                               const std::vector<std::int32_t>& values) {
    std::vector<unsigned char> bytes = readBytes(path);
    const std::string key = name + '\0' + type + '\0';
    const auto at = std::search(bytes.begin(), bytes.end(), key.begin(), key.end());
    const std::size_t start = std::size_t(at - bytes.begin()) + key.size() + offset;
    if (at == bytes.end() || start + 4 * values.size() > bytes.size()) {
        ADD_FAILURE() << path << " has no attribute " << name << " (" << type << ")";
        return 0;
    }
    std::int32_t before = 0;
    std::memcpy(&before, bytes.data() + start, 4);
    std::memcpy(bytes.data() + start, values.data(), 4 * values.size());
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    return before;
}

/// The attributes of a single-part OpenEXR file's header, parsed from the layout in the OpenEXR
/// file-format document: magic 76 2f 31 01, 4 version bytes, then `name\0 type\0 int32 size
/// value` until an empty name.
std::map<std::string, ExrAttribute> readExrHeader(const fs::path& path) {
    const std::vector<unsigned char> bytes = readBytes(path);
    std::map<std::string, ExrAttribute> header;
    if (bytes.size() < 8 || bytes[0] != 0x76 || bytes[1] != 0x2f || bytes[2] != 0x31 ||
        bytes[3] != 0x01) {
        ADD_FAILURE() << path << " is not an OpenEXR file";
        return header;
    }
    std::size_t at = 8;
    const auto readString = [&] {
        std::string text;
        while (at < bytes.size() && bytes[at] != 0) text += char(bytes[at++]);
        ++at;
        return text;
    };
    while (at < bytes.size()) {
        const std::string name = readString();
        if (name.empty()) break;
        ExrAttribute attribute;
        attribute.type = readString();
        std::uint32_t size = 0;
        for (int i = 3; i >= 0; --i) size = (size << 8) | bytes[at + std::size_t(i)];
        at += 4;
        attribute.value.assign(bytes.begin() + std::ptrdiff_t(at),
                               bytes.begin() + std::ptrdiff_t(at + size));
        at += size;
        header[name] = attribute;
    }
    return header;
}

/// The `chlist` attribute as (name, OpenEXR pixel type: 0 uint, 1 half, 2 float) pairs.
std::vector<std::pair<std::string, int>> exrChannels(const std::string& chlist) {
    std::vector<std::pair<std::string, int>> channels;
    std::size_t at = 0;
    while (at < chlist.size() && chlist[at] != 0) {
        const std::size_t end = chlist.find('\0', at);
        const std::string name = chlist.substr(at, end - at);
        const int type = static_cast<unsigned char>(chlist[end + 1]);
        channels.emplace_back(name, type);
        at = end + 1 + 16;  // pixel type, pLinear + 3 reserved, x and y sampling
    }
    return channels;
}

/// An image whose every value is distinct, so a swapped row, column or channel shows.
Image makeNumberedImage(int width, int height, const std::vector<std::string>& extras) {
    Image image(width, height);
    for (const std::string& name : extras) image.addChannel(name);
    for (std::size_t c = 0; c < image.channelNames().size(); ++c)
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x)
                image.at(c, x, y) = float(c * 1000 + std::size_t(y * width + x)) + 0.25f;
    return image;
}

/// The sRGB 8-bit code of a linear value, straight from IEC 61966-2-1 in double precision.
int srgbByte(double linear) {
    const double clamped = std::min(1.0, std::max(0.0, linear));
    const double encoded =
        clamped <= 0.0031308 ? 12.92 * clamped : 1.055 * std::pow(clamped, 1.0 / 2.4) - 0.055;
    return int(std::lround(encoded * 255.0));
}

// ---------------------------------------------------------------------------------------------
// Error and checks

TEST(Error, WhatJoinsFileLocationAndMessage) {
    const Error error("demo.json", "/objects/2/mesh/size",
                      "expected 3 positive numbers, got [1,-2,1]");
    EXPECT_STREQ(error.what(),
                 "demo.json: /objects/2/mesh/size: expected 3 positive numbers, got [1,-2,1]");
    EXPECT_EQ(error.file(), "demo.json");
    EXPECT_EQ(error.location(), "/objects/2/mesh/size");
    EXPECT_EQ(error.message(), "expected 3 positive numbers, got [1,-2,1]");
}

TEST(Error, WhatEscapesControlCharactersSoAnErrorIsOneLine) {
    // An object named "a\nstencilref: error: forged" must not print a second error line.
    const Error error("in\tput.json", "/objects/0/name",
                      "object \"a\nstencilref: error: forged\" \x01\x7f\r");
    EXPECT_EQ(std::string(error.what()),
              "in\\tput.json: /objects/0/name: object \"a\\nstencilref: error: forged\" "
              "\\x01\\x7f\\r");
    EXPECT_EQ(error.message(), "object \"a\nstencilref: error: forged\" \x01\x7f\r");
    EXPECT_EQ(std::string(Error("", "", "UTF-8 stays: é ×").what()), "UTF-8 stays: é ×");
}

TEST(Error, EscapingIsIdempotentSoAnEscapedWhatPrintsAsItIs) {
    const std::string once = escapeControlCharacters("a\nb\x1b[2K\r\t\x7f");
    EXPECT_EQ(once, "a\\nb\\x1b[2K\\r\\t\\x7f");
    EXPECT_EQ(escapeControlCharacters(once), once);
}

TEST(FormatNumber, IsTheShortestTextThatReadsBackAsTheSameNumber) {
    // The values of the issue: none is rounded, as "{:g}" rounds 179.999999 to "180".
    EXPECT_EQ(formatNumber(179.999999), "179.999999");
    EXPECT_EQ(formatNumber(1e-7), "1e-7");
    EXPECT_EQ(formatNumber(1.0000001), "1.0000001");
    EXPECT_EQ(fmt::format("{:g}", 179.999999), "180");  // what the messages printed before
    // Bounds as the docs write them; fixed notation where it is no longer.
    EXPECT_EQ(formatNumber(1e6), "1e6");
    EXPECT_EQ(formatNumber(1e-9), "1e-9");
    EXPECT_EQ(formatNumber(100.0), "100");
    EXPECT_EQ(formatNumber(0.1), "0.1");
    EXPECT_EQ(formatNumber(0.0), "0");
    EXPECT_EQ(formatNumber(-2.5e-300), "-2.5e-300");
    EXPECT_EQ(formatNumber(1.5e300), "1.5e300");
    // A float is shown as the float it is: 179.999999 held in single precision is 180.
    EXPECT_EQ(formatNumber(180.0f), "180");
    EXPECT_EQ(formatNumber(179.99998f), "179.99998");
    EXPECT_EQ(formatNumber(0.05f), "0.05");
    EXPECT_EQ(formatNumber(5e9f), "5e9");
    // Every text reads back exactly: doubles by strtod, floats by strtof.
    for (const double x : {1.0 / 3.0, 2.0 / 3.0 * 1e-200, 123456789.123, 6.02214076e23,
                           std::numeric_limits<double>::min(), std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::denorm_min()}) {
        EXPECT_EQ(std::strtod(formatNumber(x).c_str(), nullptr), x) << formatNumber(x);
        EXPECT_EQ(std::strtof(formatNumber(float(x)).c_str(), nullptr), float(x));
    }
}

TEST(Error, WhatLeavesOutEmptyParts) {
    EXPECT_STREQ(Error("demo.json", "cannot open").what(), "demo.json: cannot open");
    EXPECT_STREQ(Error("demo.json", "line 3, column 7", "bad token").what(),
                 "demo.json: line 3, column 7: bad token");
    EXPECT_STREQ(Error("", "/camera", "missing").what(), "/camera: missing");
    EXPECT_STREQ(Error("", "", "plain").what(), "plain");
    EXPECT_TRUE(Error("a", "b").location().empty());
}

TEST(Error, IsARuntimeError) {
    try {
        throw Error("f.exr", "broken");
    } catch (const std::runtime_error& error) {
        EXPECT_STREQ(error.what(), "f.exr: broken");
    }
}

TEST(CheckDeathTest, FailedCheckPrintsBothValuesAndAborts) {
    const int one = 1;
    const int two = 2;
    EXPECT_DEATH(STENCILREF_CHECK_EQ(one, two),
                 "stencilref: internal check failed at .*image_test\\.cpp:[0-9]+: "
                 "one == two \\(1 vs\\. 2\\)");
    EXPECT_DEATH(STENCILREF_CHECK(one > two),
                 "stencilref: internal check failed at .*image_test\\.cpp:[0-9]+: one > two");
}

// ---------------------------------------------------------------------------------------------
// Image

TEST(Image, NewImageIsBlackAndOpaque) {
    const Image image(3, 2);
    EXPECT_EQ(image.width(), 3);
    EXPECT_EQ(image.height(), 2);
    EXPECT_EQ(image.pixelCount(), 6u);
    EXPECT_EQ(image.channelNames(), (std::vector<std::string>{"R", "G", "B", "A"}));
    for (std::size_t c = 0; c < 4; ++c) {
        ASSERT_EQ(image.channel(c).size(), 6u);
        for (const float v : image.channel(c)) EXPECT_EQ(v, c == 3 ? 1.0f : 0.0f);
    }
}

TEST(Image, NewImageCanStartWithAColourAndIsOpaque) {
    const Image image(2, 3, {0.25f, 0.5f, 2.0f});
    ASSERT_EQ(image.channelNames(), (std::vector<std::string>{"R", "G", "B", "A"}));
    const float expected[4] = {0.25f, 0.5f, 2.0f, 1.0f};
    for (std::size_t c = 0; c < 4; ++c) {
        ASSERT_EQ(image.channel(c).size(), 6u);
        for (const float v : image.channel(c)) EXPECT_EQ(v, expected[c]);
    }
}

// Renderers stream whole cache lines into the planes: every plane starts on a 64-byte line,
// both the small ones (heap) and those of 1 MiB and more (mapped), and copies and moves keep
// their contents.
TEST(Image, PlanesStartOnCacheLinesAndKeepTheirValues) {
    for (const int side : {3, 1024}) {  // 36 bytes a plane; 4 MiB a plane
        Image image(side, side);
        const std::size_t z = image.addChannel("Z", 2.5f);
        image.at(0, side - 1, side - 1) = 7.0f;
        const Image copy = image;
        const Image moved = std::move(image);
        for (const Image* i : {&copy, &moved}) {
            for (std::size_t c = 0; c < i->channelNames().size(); ++c)
                EXPECT_EQ(reinterpret_cast<std::uintptr_t>(i->channel(c).data()) % 64, 0u)
                    << "side " << side << ", channel " << c;
            EXPECT_EQ(i->at(0, side - 1, side - 1), 7.0f);
            EXPECT_EQ(i->at(3, 0, 0), 1.0f);
            EXPECT_EQ(i->at(z, side / 2, side / 2), 2.5f);
        }
    }
}

TEST(Image, ChannelLookupByName) {
    Image image(2, 2);
    EXPECT_EQ(image.findChannel("R"), 0u);
    EXPECT_EQ(image.findChannel("A"), 3u);
    EXPECT_FALSE(image.findChannel("mirror").has_value());

    const std::size_t mirror = image.addChannel(aov::kMirror, 0.5f);
    EXPECT_EQ(mirror, 4u);
    EXPECT_TRUE(image.hasChannel("mirror"));
    EXPECT_EQ(image.channel("mirror")[3], 0.5f);
    const std::size_t z = image.addChannel(aov::kZ);
    EXPECT_EQ(z, 5u);

    // Adding an existing channel returns it and keeps its values.
    image.at(mirror, 1, 1) = 7.0f;
    EXPECT_EQ(image.addChannel("mirror", 0.0f), mirror);
    EXPECT_EQ(image.at(mirror, 1, 1), 7.0f);
    EXPECT_EQ(image.channelNames().size(), 6u);

    // at(c, x, y) is row-major with row 0 at the top: index y * width + x.
    image.at(0, 1, 0) = 3.0f;
    EXPECT_EQ(image.channel("R")[1], 3.0f);
    image.at(0, 0, 1) = 4.0f;
    EXPECT_EQ(image.channel(0)[2], 4.0f);
}

TEST(Image, MissingChannelThrowsErrorNamingIt) {
    const Image image(1, 1);
    try {
        (void)image.channel("objectId");
        FAIL() << "expected an Error";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("'objectId'"), std::string::npos) << error.what();
        EXPECT_NE(std::string(error.what()).find("R, G, B, A"), std::string::npos) << error.what();
    }
}

// ---------------------------------------------------------------------------------------------
// sRGB

TEST(Srgb, EdgePointsOfThePiecewiseCurve) {
    EXPECT_EQ(linearToSrgb(0.0f), 0.0f);
    EXPECT_NEAR(linearToSrgb(1.0f), 1.0f, 1e-6f);
    // The break point: 12.92 · 0.0031308 = 0.040449936 on both segments.
    EXPECT_NEAR(linearToSrgb(0.0031308f), 0.040449936f, 1e-6f);
    EXPECT_NEAR(srgbToLinear(0.04045f), 0.04045f / 12.92f, 1e-7f);
    EXPECT_EQ(srgbToLinear(0.0f), 0.0f);
    EXPECT_NEAR(srgbToLinear(1.0f), 1.0f, 1e-6f);
    // Mid grey: 1.055 · 0.5^(1/2.4) − 0.055 = 0.735356983.
    EXPECT_NEAR(linearToSrgb(0.5f), 0.735356983f, 1e-6f);
    EXPECT_NEAR(srgbToLinear(0.735356983f), 0.5f, 1e-6f);
}

TEST(Srgb, EncodeAndDecodeAreInverses) {
    for (int i = 0; i <= 1000; ++i) {
        const float v = float(i) / 1000.0f;
        EXPECT_NEAR(srgbToLinear(linearToSrgb(v)), v, 1e-6f + 1e-5f * v) << v;
        EXPECT_NEAR(linearToSrgb(srgbToLinear(v)), v, 1e-6f + 1e-5f * v) << v;
    }
    for (int code = 0; code < 256; ++code) {
        const float encoded = float(code) / 255.0f;
        EXPECT_EQ(std::lround(linearToSrgb(srgbToLinear(encoded)) * 255.0f), code);
    }
}

TEST(Srgb, EightBitLevelsOfKnownValues) {
    EXPECT_EQ(linearToSrgb8(0.0f), 0);
    EXPECT_EQ(linearToSrgb8(1.0f), 255);
    EXPECT_EQ(linearToSrgb8(0.5f), 188);       // 0.735356983 · 255 = 187.52
    EXPECT_EQ(linearToSrgb8(0.0031308f), 10);  // 0.040449936 · 255 = 10.31
    EXPECT_EQ(linearToSrgb8(-0.25f), 0);       // clamped
    EXPECT_EQ(linearToSrgb8(7.0f), 255);       // clamped
    EXPECT_EQ(linearToSrgb8(std::numeric_limits<float>::infinity()), 255);
    EXPECT_EQ(linearToSrgb8(std::numeric_limits<float>::quiet_NaN()), 0);
    for (int code = 0; code < 256; ++code)  // each level's own linear value gives the level
        EXPECT_EQ(linearToSrgb8(srgbToLinear(float(code) / 255.0f)), code) << code;
}

TEST(Srgb, EightBitLevelsAreTheRoundedTransferFunctionForEveryFloatTried) {
    // The table must agree with the formula it replaces: on every 257th float of [0, 1] (about
    // 4 million) and on the four floats around every step between two levels.
    const auto formula = [](float v) { return int(std::lround(linearToSrgb(v) * 255.0f)); };
    const std::uint32_t one = std::bit_cast<std::uint32_t>(1.0f);
    std::size_t mismatches = 0;
    for (std::uint32_t bits = 0; bits <= one; bits += 257) {
        const float v = std::bit_cast<float>(bits);
        mismatches += linearToSrgb8(v) != formula(v);
    }
    EXPECT_EQ(mismatches, 0u);
    for (int code = 1; code < 256; ++code) {
        // The step lies between the two levels' midpoint in sRGB, decoded.
        const float mid = srgbToLinear((float(code) - 0.5f) / 255.0f);
        std::uint32_t bits = std::bit_cast<std::uint32_t>(mid);
        for (std::uint32_t b = bits - 64; b <= bits + 64; ++b) {
            const float v = std::bit_cast<float>(b);
            EXPECT_EQ(linearToSrgb8(v), formula(v)) << v;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// EXR

TEST_F(ImageFileTest, ExrRoundTripKeepsEveryValueBitExactly) {
    Image image(4, 3);
    image.addChannel(aov::kZ);
    image.addChannel(aov::kObjectId);
    const std::vector<float> specials = {
        0.0f,
        -0.0f,
        -1.5f,
        1e-40f,  // denormal
        std::numeric_limits<float>::denorm_min(),
        -std::numeric_limits<float>::denorm_min(),
        std::numeric_limits<float>::infinity(),
        -std::numeric_limits<float>::infinity(),
        std::numeric_limits<float>::quiet_NaN(),
        std::bit_cast<float>(std::uint32_t(0x7fc12345)),  // NaN with a payload
        std::numeric_limits<float>::max(),
        std::numeric_limits<float>::lowest(),
        0.1f,
        1.0f / 3.0f,
        std::numeric_limits<float>::min(),
    };
    std::size_t k = 0;
    for (std::size_t c = 0; c < image.channelNames().size(); ++c)
        for (float& v : image.channel(c)) v = specials[k++ % specials.size()];

    const fs::path path = dir() / "specials.exr";
    writeImage(image, path);
    const Image back = readImage(path);
    ASSERT_EQ(back.width(), 4);
    ASSERT_EQ(back.height(), 3);
    for (const std::string& name : image.channelNames()) {
        ASSERT_TRUE(back.hasChannel(name)) << name;
        const auto expected = image.channel(name);
        const auto actual = back.channel(name);
        for (std::size_t i = 0; i < expected.size(); ++i)
            EXPECT_EQ(bits(actual[i]), bits(expected[i]))
                << name << "[" << i << "] = " << actual[i] << ", expected " << expected[i];
    }
}

TEST_F(ImageFileTest, ExrWithHalfAndFloatChannelsIsReadAsFloat) {
    // Files of other renderers: half colour beside a float AOV (stencilref writes float only;
    // OpenEXR converts the halves as it decodes).
    const fs::path path = dir() / "half.exr";
    OIIO::ImageSpec spec(3, 2, 5, OIIO::TypeDesc::HALF);
    spec.channelnames = {"R", "G", "B", "A", "Z"};
    spec.channelformats = {OIIO::TypeDesc::HALF, OIIO::TypeDesc::HALF, OIIO::TypeDesc::HALF,
                           OIIO::TypeDesc::HALF, OIIO::TypeDesc::FLOAT};
    std::vector<float> pixels(3 * 2 * 5);
    for (std::size_t i = 0; i < pixels.size(); ++i)
        pixels[i] = float(i) * 0.125f + (i % 5 == 4 ? 1.0f / 3.0f : 0.0f);  // halves are exact
    {
        std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path.string());
        ASSERT_TRUE(out && out->open(path.string(), spec));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
        ASSERT_TRUE(out->close());
    }
    const Image back = readImage(path);
    ASSERT_EQ(back.channelNames(), (std::vector<std::string>{"R", "G", "B", "A", "Z"}));
    for (std::size_t p = 0; p < 6; ++p)
        for (std::size_t c = 0; c < 5; ++c)
            EXPECT_EQ(back.channel(c)[p], pixels[p * 5 + c]) << "pixel " << p << " channel " << c;
}

TEST_F(ImageFileTest, GreyExrWithAnOffsetDataWindowIsReadFromItsFirstPixel) {
    // Another renderer's file: one Y channel, a data window starting at (5, -3) and the display
    // window the same, 40 rows (three of OpenEXR's 16-row zip chunks, the last one short).
    const fs::path path = dir() / "grey.exr";
    OIIO::ImageSpec spec(3, 40, 1, OIIO::TypeDesc::FLOAT);
    spec.x = spec.full_x = 5;
    spec.y = spec.full_y = -3;
    spec.channelnames = {"Y"};
    spec.attribute("compression", "zip");
    std::vector<float> pixels(3 * 40);
    for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = float(i) + 0.5f;
    {
        std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path.string());
        ASSERT_TRUE(out && out->open(path.string(), spec));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
        ASSERT_TRUE(out->close());
    }
    const Image whole = readImage(path);
    ASSERT_EQ(whole.width(), 3);
    ASSERT_EQ(whole.height(), 40);
    ASSERT_EQ(whole.channelNames(), (std::vector<std::string>{"R", "G", "B", "A"}));
    for (std::size_t i = 0; i < pixels.size(); ++i) {
        for (std::size_t c = 0; c < 3; ++c) EXPECT_EQ(whole.channel(c)[i], pixels[i]) << i;
        EXPECT_EQ(whole.channel(3)[i], 1.0f) << i;  // no alpha in the file: opaque
    }
    // In bands of 7 rows, which start and end inside the chunks.
    ImageReader reader(path);
    Image band = reader.makeBand(7);
    for (int y = 0; y < 40;) {
        const int rows = reader.readRows(y, band);
        ASSERT_EQ(rows, std::min(7, 40 - y));
        for (int r = 0; r < rows; ++r)
            for (int x = 0; x < 3; ++x)
                for (std::size_t c = 0; c < 3; ++c)
                    EXPECT_EQ(band.at(c, x, r), whole.at(c, x, y + r)) << x << ", " << y + r;
        y += rows;
    }
}

TEST_F(ImageFileTest, ExrRoundTripKeepsPixelPositions) {
    const Image image = makeNumberedImage(7, 5, {"mirror", "bounces"});
    const fs::path path = dir() / "numbered.exr";
    writeImage(image, path);
    const Image back = readImage(path);
    ASSERT_EQ(back.width(), 7);
    ASSERT_EQ(back.height(), 5);
    for (const std::string& name : image.channelNames())
        for (int y = 0; y < 5; ++y)
            for (int x = 0; x < 7; ++x)
                EXPECT_EQ(back.at(*back.findChannel(name), x, y),
                          image.at(*image.findChannel(name), x, y))
                    << name << " (" << x << ", " << y << ")";
}

TEST_F(ImageFileTest, ExrReadGivesRgbaThenExtrasInByteWiseNameOrder) {
    // Added in an order that is neither alphabetical nor OpenImageIO's layer grouping.
    const std::vector<std::string> extras = {
        aov::kObjectId,
        aov::kMirror,
        aov::virtualChannel(3, 'R'),
        aov::virtualChannel(3, 'G'),
        aov::virtualChannel(3, 'B'),
        aov::kZ,
        aov::kShadowLayers,
        aov::virtualChannel(12, 'R'),
    };
    const Image image = makeNumberedImage(2, 2, extras);
    const fs::path path = dir() / "order.exr";
    writeImage(image, path);
    const Image back = readImage(path);
    EXPECT_EQ(
        back.channelNames(),
        (std::vector<std::string>{"R", "G", "B", "A", "Z", "mirror", "objectId", "shadowLayers",
                                  "virtual12.R", "virtual3.B", "virtual3.G", "virtual3.R"}));
    for (const std::string& name : image.channelNames())
        EXPECT_EQ(back.channel(name)[3], image.channel(name)[3]) << name;
}

TEST_F(ImageFileTest, ExrKeepsMetadataUnderThePrefix) {
    Image image(2, 1);
    image.metadata()[aov::kMetaRenderer] = "raytrace";
    image.metadata()[aov::kMetaOffsets] = "0.5,0.5;0.25,0.75";
    image.metadata()[aov::kMetaSceneFile] = "scenes/demo.json";
    image.metadata()["empty"] = "";
    const fs::path path = dir() / "meta.exr";
    writeImage(image, path);

    const auto header = readExrHeader(path);
    ASSERT_TRUE(header.contains("stencilref:renderer"));
    EXPECT_EQ(header.at("stencilref:renderer").type, "string");
    EXPECT_EQ(header.at("stencilref:renderer").value, "raytrace");
    EXPECT_EQ(header.at("stencilref:sampleOffsets").value, "0.5,0.5;0.25,0.75");

    EXPECT_FALSE(header.contains("stencilref:empty"));

    const Image back = readImage(path);
    image.metadata().erase("empty");  // an empty value is not stored
    EXPECT_EQ(back.metadata(), image.metadata());
}

TEST_F(ImageFileTest, ExrHeaderHasFloatChannelsZipAndNoTimestamp) {
    Image image(3, 3);
    image.addChannel(aov::kMirror);
    image.addChannel(aov::virtualChannel(3, 'R'));
    const fs::path path = dir() / "header.exr";
    writeImage(image, path);

    const auto header = readExrHeader(path);
    ASSERT_TRUE(header.contains("channels"));
    const auto channels = exrChannels(header.at("channels").value);
    // OpenEXR keeps its channel list sorted by name, whatever order it was given.
    ASSERT_EQ(channels.size(), 6u);
    const std::vector<std::string> expectedNames = {"A", "B", "G", "R", "mirror", "virtual3.R"};
    for (std::size_t i = 0; i < channels.size(); ++i) {
        EXPECT_EQ(channels[i].first, expectedNames[i]);
        EXPECT_EQ(channels[i].second, 2) << channels[i].first << " is not 32-bit float";
    }
    ASSERT_TRUE(header.contains("compression"));
    ASSERT_EQ(header.at("compression").value.size(), 1u);
    EXPECT_EQ(int(header.at("compression").value[0]), 3) << "expected ZIP_COMPRESSION";
    // OpenImageIO would stamp the time of writing here; it must be empty or absent.
    if (header.contains("capDate")) {
        EXPECT_EQ(header.at("capDate").value, "");
    }
}

TEST_F(ImageFileTest, SameImageWritesIdenticalBytes) {
    Image image = makeNumberedImage(16, 9, {"objectId", "Z"});
    image.metadata()["renderer"] = "raster";
    for (const char* ext : {".exr", ".png"}) {
        const fs::path first = dir() / (std::string("first") + ext);
        const fs::path second = dir() / (std::string("second") + ext);
        writeImage(image, first);
        writeImage(image, second);
        const auto a = readBytes(first);
        EXPECT_FALSE(a.empty());
        EXPECT_TRUE(a == readBytes(second)) << ext;
    }
}

// ---------------------------------------------------------------------------------------------
// PNG

TEST_F(ImageFileTest, PngStoresSrgb8BitColourWithoutAlpha) {
    const std::vector<float> linear = {0.5f, 0.0f,  1.0f, 0.0031308f,
                                       0.2f, -1.0f, 2.0f, std::numeric_limits<float>::quiet_NaN()};
    Image image(int(linear.size()), 1);
    for (std::size_t i = 0; i < linear.size(); ++i) {
        image.at(0, int(i), 0) = linear[i];
        image.at(1, int(i), 0) = linear[i];
        image.at(2, int(i), 0) = linear[i];
        image.at(3, int(i), 0) = 0.25f;  // PNG is colour only: alpha is not stored
    }
    image.addChannel(aov::kMirror, 1.0f);
    image.metadata()["renderer"] = "raytrace";
    const fs::path path = dir() / "colour.png";
    writeImage(image, path);

    // IHDR right after the 8-byte signature: bit depth 8, colour type 2 (RGB, no alpha).
    const auto bytes = readBytes(path);
    ASSERT_GT(bytes.size(), 26u);
    EXPECT_EQ(std::memcmp(bytes.data() + 12, "IHDR", 4), 0);
    EXPECT_EQ(bytes[24], 8);
    EXPECT_EQ(bytes[25], 2);

    EXPECT_EQ(srgbByte(0.5), 188);  // the worked example: 0.735357 · 255 = 187.5 → 188
    const std::vector<int> expected = {188,           0,           255, srgbByte(0.0031308),
                                       srgbByte(0.2), 0 /*clamp*/, 255, 0 /*NaN*/};
    EXPECT_EQ(expected[3], 10);  // 0.040449936 · 255 = 10.3

    const Image back = readImage(path);
    EXPECT_EQ(back.channelNames(), (std::vector<std::string>{"R", "G", "B", "A"}));
    EXPECT_TRUE(back.metadata().empty());
    for (std::size_t i = 0; i < linear.size(); ++i) {
        for (std::size_t c = 0; c < 3; ++c) {
            // readImage decodes sRGB to linear: code / 255 through the inverse curve.
            const float value = back.at(c, int(i), 0);
            EXPECT_NEAR(value, srgbToLinear(float(expected[i]) / 255.0f), 1e-6f)
                << "pixel " << i << " channel " << c;
            EXPECT_EQ(std::lround(linearToSrgb(value) * 255.0f), expected[i]);
        }
        EXPECT_EQ(back.at(3, int(i), 0), 1.0f);
    }
}

TEST_F(ImageFileTest, DisplayImagePngHoldsItsLevelsAsTheyAre) {
    DisplayImage picture(3, 2);
    EXPECT_EQ(picture.at(2, 1), (DisplayImage::Colour{0, 0, 0}));  // new: black
    const std::vector<DisplayImage::Colour> colours = {{255, 0, 255}, {1, 2, 3},  {128, 64, 32},
                                                       {0, 0, 0},     {17, 0, 9}, {254, 255, 253}};
    for (std::size_t i = 0; i < colours.size(); ++i) picture.set(i, colours[i]);
    EXPECT_EQ(picture.at(1, 1), colours[4]);  // row-major
    const fs::path path = dir() / "picture.png";
    writeImage(picture, path);

    const auto bytes = readBytes(path);  // IHDR: bit depth 8, colour type 2 (RGB)
    ASSERT_GT(bytes.size(), 26u);
    EXPECT_EQ(bytes[24], 8);
    EXPECT_EQ(bytes[25], 2);
    const Image back = readImage(path);
    ASSERT_EQ(back.width(), 3);
    ASSERT_EQ(back.height(), 2);
    for (std::size_t i = 0; i < colours.size(); ++i)
        for (std::size_t c = 0; c < 3; ++c)
            EXPECT_EQ(std::lround(linearToSrgb(back.channel(c)[i]) * 255.0f), colours[i][c])
                << "pixel " << i << " channel " << c;
}

TEST_F(ImageFileTest, DisplayImageIsWrittenAsPngOnly) {
    try {
        writeImage(DisplayImage(2, 2), dir() / "picture.exr");
        FAIL() << "an 8-bit picture was written as EXR";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("PNG only"), std::string::npos) << e.what();
    }
    EXPECT_THROW(writeImage(DisplayImage(), dir() / "empty.png"), Error);
    EXPECT_TRUE(listing().empty());
}

// ---------------------------------------------------------------------------------------------
// Writing safely

TEST_F(ImageFileTest, WriteIntoMissingFolderThrowsAndLeavesNoFile) {
    const fs::path path = dir() / "missing" / "out.exr";
    try {
        writeImage(Image(2, 2), path);
        FAIL() << "expected an Error";
    } catch (const Error& error) {
        EXPECT_EQ(error.file(), path.string());
        EXPECT_EQ(std::string(error.what()).rfind(path.string() + ": ", 0), 0u) << error.what();
    }
    EXPECT_FALSE(fs::exists(dir() / "missing"));
    EXPECT_TRUE(listing().empty());
}

TEST_F(ImageFileTest, WriteReplacesAnExistingFile) {
    const fs::path path = dir() / "image.exr";
    Image first(2, 2);
    first.at(0, 0, 0) = 1.0f;
    first.addChannel("mirror");
    writeImage(first, path);

    Image second(3, 1);
    second.at(0, 0, 0) = 2.0f;
    writeImage(second, path);

    const Image back = readImage(path);
    EXPECT_EQ(back.width(), 3);
    EXPECT_EQ(back.at(0, 0, 0), 2.0f);
    EXPECT_FALSE(back.hasChannel("mirror"));
    EXPECT_EQ(listing(), (std::set<std::string>{"image.exr"}));
}

TEST_F(ImageFileTest, WritesLeaveNoTemporaryFiles) {
    const Image image = makeNumberedImage(5, 4, {"objectId"});
    for (int i = 0; i < 3; ++i) {
        writeImage(image, dir() / "a.exr");
        writeImage(image, dir() / "a.png");
        writeImage(image, dir() / "b.exr");
    }
    EXPECT_EQ(listing(), (std::set<std::string>{"a.exr", "a.png", "b.exr"}));
}

TEST_F(ImageFileTest, FailedRenameRemovesTheTemporaryFile) {
    // A folder where the file should go: the image is written, but cannot be renamed onto it.
    const fs::path path = dir() / "taken.exr";
    fs::create_directory(path);
    fs::create_directory(path / "keep");
    EXPECT_THROW(writeImage(Image(2, 2), path), Error);
    EXPECT_EQ(listing(), (std::set<std::string>{"taken.exr"}));
    EXPECT_TRUE(fs::is_directory(path / "keep"));
}

TEST_F(ImageFileTest, UnknownExtensionListsTheSupportedOnes) {
    const fs::path path = dir() / "image.tif";
    try {
        writeImage(Image(2, 2), path);
        FAIL() << "expected an Error";
    } catch (const Error& error) {
        const std::string what = error.what();
        EXPECT_EQ(error.file(), path.string());
        EXPECT_NE(what.find(".tif"), std::string::npos) << what;
        EXPECT_NE(what.find(".exr"), std::string::npos) << what;
        EXPECT_NE(what.find(".png"), std::string::npos) << what;
    }
    EXPECT_THROW(writeImage(Image(2, 2), dir() / "noextension"), Error);
    EXPECT_TRUE(listing().empty());
}

TEST_F(ImageFileTest, EmptyImageIsNotWritten) {
    EXPECT_THROW(writeImage(Image(), dir() / "empty.exr"), Error);
    EXPECT_TRUE(listing().empty());
}

// ---------------------------------------------------------------------------------------------
// Reading

TEST_F(ImageFileTest, ReadingAMissingFileNamesIt) {
    const fs::path path = dir() / "nothere.exr";
    try {
        (void)readImage(path);
        FAIL() << "expected an Error";
    } catch (const Error& error) {
        EXPECT_EQ(error.file(), path.string());
        EXPECT_STREQ(error.what(), (path.string() + ": cannot read image: no such file").c_str());
    }
}

TEST_F(ImageFileTest, ReadingACorruptFileNamesIt) {
    const fs::path path = dir() / "corrupt.exr";
    std::ofstream(path, std::ios::binary) << "this is not an OpenEXR file, only text";
    try {
        (void)readImage(path);
        FAIL() << "expected an Error";
    } catch (const Error& error) {
        EXPECT_EQ(error.file(), path.string());
        EXPECT_EQ(std::string(error.what()).rfind(path.string() + ": cannot read image", 0), 0u)
            << error.what();
    }
}

TEST_F(ImageFileTest, ReadingATruncatedExrFails) {
    const fs::path path = dir() / "truncated.exr";
    writeImage(makeNumberedImage(64, 64, {"Z"}), path);
    const auto bytes = readBytes(path);
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size() / 2));
    }
    EXPECT_THROW((void)readImage(path), Error);
}

TEST_F(ImageFileTest, FileLargerThanTheLimitIsRefusedNamingBothSizes) {
    const fs::path path = dir() / "wide.exr";
    writeImage(makeNumberedImage(40, 30, {}), path);
    EXPECT_EQ(readImage(path, 40).width(), 40);
    try {
        (void)readImage(path, 39, "texture");
        ADD_FAILURE() << "a 40-pixel-wide file was read with a limit of 39";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), path.string());
        EXPECT_EQ(e.message(), "cannot read texture: 40×30 pixels, at most 39 a side");
    }
}

TEST_F(ImageFileTest, ReadingInBandsGivesReadImagesPlanesAndMetadata) {
    // 37 rows read 8 at a time (the last band short), channels and metadata as readImage's.
    Image image(11, 37);
    image.addChannel("objectId");
    image.addChannel("Z");
    for (std::size_t c = 0; c < image.channelNames().size(); ++c)
        for (std::size_t i = 0; i < image.pixelCount(); ++i)
            image.channel(c)[i] = float(c * 1000 + i) * 0.25f;
    image.metadata()["spp"] = "1";
    const fs::path path = dir() / "bands.exr";
    writeImage(image, path);
    const Image whole = readImage(path);

    ImageReader reader(path);
    EXPECT_EQ(reader.width(), 11);
    EXPECT_EQ(reader.height(), 37);
    EXPECT_EQ(reader.channelNames(), whole.channelNames());
    EXPECT_EQ(reader.metadata(), whole.metadata());
    Image band = reader.makeBand(8);
    EXPECT_EQ(band.height(), 8);
    std::vector<int> counts;
    for (int y = 0; y < reader.height();) {
        const int rows = reader.readRows(y, band);
        counts.push_back(rows);
        for (std::size_t c = 0; c < whole.channelNames().size(); ++c)
            for (int r = 0; r < rows; ++r)
                for (int x = 0; x < 11; ++x)
                    ASSERT_EQ(band.at(c, x, r), whole.at(c, x, y + r))
                        << c << " " << x << " " << y + r;
        y += rows;
    }
    EXPECT_EQ(counts, (std::vector<int>{8, 8, 8, 8, 5}));
}

TEST_F(ImageFileTest, AReaderNamesAMissingFileBeforeAnyPixel) {
    try {
        ImageReader reader(dir() / "missing.exr");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.message(), "cannot read image: no such file");
    }
}

/// CRC-32 of PNG chunks (ISO 3309, reflected polynomial 0xEDB88320, as the PNG specification
/// gives it) over the chunk type and data.
std::uint32_t pngCrc(const std::string& bytes) {
    std::uint32_t crc = 0xffffffffu;
    for (const unsigned char byte : bytes) {
        crc ^= byte;
        for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    return crc ^ 0xffffffffu;
}

std::string bigEndian32(std::uint32_t value) {
    return {char(value >> 24), char(value >> 16), char(value >> 8), char(value)};
}

/// Inserts a chunk right after the IHDR chunk of the PNG file `path` (the 8-byte signature, then
/// IHDR: length, "IHDR", 13 bytes, CRC).
void insertPngChunk(const fs::path& path, const std::string& type, const std::string& data) {
    const std::vector<unsigned char> bytes = readBytes(path);
    const std::size_t afterIhdr = 8 + 4 + 4 + 13 + 4;
    ASSERT_GT(bytes.size(), afterIhdr);
    const std::string chunk =
        bigEndian32(std::uint32_t(data.size())) + type + data + bigEndian32(pngCrc(type + data));
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(afterIhdr));
    out << chunk;
    out.write(reinterpret_cast<const char*>(bytes.data() + afterIhdr),
              std::streamsize(bytes.size() - afterIhdr));
}

TEST_F(ImageFileTest, APngWhoseOriginPutsItsLastRowPastIntMaxIsRefused) {
    // An oFFs chunk (x and y as 32-bit big-endian, then the unit, 0 = pixels) places the image's
    // 12 rows at y = 2^31 − 12 .. 2^31 − 1: the last row is INT_MAX, and the end of the rows,
    // one past it, is not an int. (OpenEXR refuses such windows itself; PNG's oFFs does not.)
    const fs::path path = dir() / "offset.png";
    writeImage(Image(16, 12, {0.5f, 0.5f, 0.5f}), path);
    insertPngChunk(path, "oFFs", bigEndian32(0) + bigEndian32(2147483636u) + std::string(1, '\0'));
    try {
        (void)readImage(path);
        FAIL() << "an image with its last row at INT_MAX was read";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), path.string());
        EXPECT_EQ(e.message(),
                  "cannot read image: data window starts at row 2147483636, past the last row a "
                  "file can have");
    }
    // One row higher, at y = 2^31 − 13 .. 2^31 − 2, it reads as it was written.
    writeImage(Image(16, 12, {0.5f, 0.5f, 0.5f}), path);
    insertPngChunk(path, "oFFs", bigEndian32(0) + bigEndian32(2147483635u) + std::string(1, '\0'));
    const Image image = readImage(path);
    EXPECT_EQ(image.width(), 16);
    EXPECT_EQ(image.height(), 12);
    EXPECT_NEAR(image.at(0, 15, 11), 0.5f, 0.01f);
}

TEST_F(ImageFileTest, AnExrWhoseDataWindowEndsAtIntMaxIsRefusedByOpenExr) {
    // dataWindow is a box2i (xMin, yMin, xMax, yMax as little-endian int32): moved to rows
    // INT_MAX − 11 .. INT_MAX. OpenEXR refuses data windows beyond ±INT_MAX / 2 itself.
    const fs::path path = dir() / "window.exr";
    writeImage(Image(16, 12), path);
    patchExrAttribute(path, "dataWindow", "box2i", 4, {0, 2147483647 - 11, 15, 2147483647});
    try {
        ImageReader reader(path);
        FAIL() << "an EXR with rows up to INT_MAX was opened";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), path.string());
        EXPECT_NE(e.message().find("Invalid data window"), std::string::npos) << e.message();
    }
}

TEST_F(ImageFileTest, AnExrAttributeDeclaredLargerThanTheFileIsRefusedBeforeOpenExrReadsIt) {
    // An attribute is `name\0 type\0 int32 size value`: the compression attribute (1 byte) made
    // to declare 2^31 − 1 bytes, which OpenEXR would allocate before finding the end of the file.
    const fs::path path = dir() / "attribute.exr";
    writeImage(Image(4, 4), path);
    patchExrAttribute(path, "compression", "compression", 0, {2147483647});
    for (const bool header : {true, false}) {
        try {
            if (header)
                (void)readImageHeader(path, "texture");
            else
                (void)readImage(path, 16384, "texture");
            ADD_FAILURE() << "an EXR attribute larger than its file was read";
        } catch (const Error& e) {
            EXPECT_EQ(e.file(), path.string());
            EXPECT_EQ(e.message(),
                      "cannot read texture: its OpenEXR header attribute 'compression' declares "
                      "2147483647 bytes, past the end of the file");
        }
    }
}

TEST_F(ImageFileTest, AnExrAttributeWhoseValueDisagreesWithItsSizeIsRefused) {
    // OpenEXR reads a channel list up to its empty name and a fixed-layout value by its layout,
    // whatever size they declare, then reads the next attribute from there: a size that
    // disagrees would put that reading out of step with the walk that checks the sizes (a
    // fuzzed file had OpenEXR allocate 1.7 GB for a string). RGBA: 4 × (2 + 16) + 1 = 73 bytes.
    struct Case {
        std::string name, type;
        std::int32_t declared;
        std::string why;
    };
    const std::vector<Case> cases = {
        {"channels", "chlist", 74, "'channels' (chlist) declares 74 bytes, but its value takes 73"},
        {"channels", "chlist", 72, "'channels' (chlist) runs past the 72 bytes it declares"},
        {"compression", "compression", 2,
         "'compression' (compression) declares 2 bytes, but its value takes 1"},
    };
    for (const Case& c : cases) {
        const fs::path path = dir() / "disagrees.exr";
        writeImage(Image(4, 4), path);
        EXPECT_EQ(patchExrAttribute(path, c.name, c.type, 0, {c.declared}),
                  c.type == "chlist" ? 73 : 1);
        try {
            (void)readImage(path);
            ADD_FAILURE() << c.why << ": read";
        } catch (const Error& e) {
            EXPECT_EQ(e.message(), "cannot read image: its OpenEXR header attribute " + c.why);
        }
    }
}

}  // namespace
}  // namespace stencilref
