// Image files through OpenEXR and libpng directly against OpenImageIO, the library that wrote
// and read them before: the same bytes written, the same values and metadata read. Formats
// other than EXR and PNG, and PNGs the direct reader leaves alone, go through the OpenImageIO
// plugin. And the executable loads neither OpenImageIO nor OSMesa at start-up.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "core/detail/exr_file.h"
#include "core/detail/png_file.h"
#include "core/error.h"
#include "core/image.h"
#include "tests/support/run_cli.h"

namespace stencilref {
namespace {

namespace fs = std::filesystem;

class ImageBackendTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        m_dir = fs::temp_directory_path() /
                ("stencilref-backend-test-" + std::to_string(::getpid()) + "-" + info->name());
        fs::remove_all(m_dir);
        fs::create_directories(m_dir);
    }
    void TearDown() override { fs::remove_all(m_dir); }
    const fs::path& dir() const { return m_dir; }

private:
    fs::path m_dir;
};

std::vector<unsigned char> readBytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// An image whose values cover the sRGB levels, over-bright and negative values, NaN, and an AOV.
Image sampleImage(int width, int height) {
    Image image(width, height);
    image.addChannel("objectId");
    image.addChannel("Z");
    for (std::size_t c = 0; c < image.channelNames().size(); ++c)
        for (std::size_t i = 0; i < image.pixelCount(); ++i)
            image.channel(c)[i] = float(std::sin(double(i) * 0.37 + double(c))) * 1.2f;
    image.channel(0)[0] = std::nanf("");
    image.metadata()["spp"] = "4";
    image.metadata()["scene"] = "demo.json";
    image.metadata()["empty"] = "";
    return image;
}

/// The EXR OpenImageIO wrote for `image` (the spec stencilref gave it).
void writeExrWithOiio(const Image& image, const fs::path& path) {
    const std::size_t channels = image.channelNames().size();
    OIIO::ImageSpec spec(image.width(), image.height(), int(channels), OIIO::TypeDesc::FLOAT);
    spec.channelnames = image.channelNames();
    spec.alpha_channel = 3;
    spec.z_channel = -1;
    spec.attribute("compression", "zip");
    spec.attribute("DateTime", "");
    for (const auto& [key, value] : image.metadata())
        if (!value.empty()) spec.attribute("stencilref:" + key, value);
    std::vector<float> pixels(image.pixelCount() * channels);
    for (std::size_t c = 0; c < channels; ++c)
        for (std::size_t i = 0; i < image.pixelCount(); ++i)
            pixels[i * channels + c] = image.channel(c)[i];
    const std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out && out->open(path.string(), spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
    ASSERT_TRUE(out->close());
}

/// The PNG OpenImageIO wrote for 8-bit RGB `bytes`.
void writePngWithOiio(int width, int height, const std::vector<unsigned char>& bytes,
                      const fs::path& path) {
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    const std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out && out->open(path.string(), spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, bytes.data()));
    ASSERT_TRUE(out->close());
}

TEST_F(ImageBackendTest, ExrBytesAreOpenImageIOs) {
    for (const auto& [w, h] : {std::pair{37, 21}, std::pair{1, 1}, std::pair{300, 70}}) {
        const Image image = sampleImage(w, h);
        writeImage(image, dir() / "ours.exr");
        writeExrWithOiio(image, dir() / "oiio.exr");
        EXPECT_EQ(readBytes(dir() / "ours.exr"), readBytes(dir() / "oiio.exr")) << w << "×" << h;
    }
}

TEST_F(ImageBackendTest, PngBytesAreOpenImageIOs) {
    for (const auto& [w, h] : {std::pair{37, 21}, std::pair{1, 1}, std::pair{320, 240}}) {
        const Image image = sampleImage(w, h);
        writeImage(image, dir() / "ours.png");
        // The levels by the definition: sRGB-encoded, clamped, rounded, NaN as 0.
        std::vector<unsigned char> bytes(image.pixelCount() * 3);
        for (std::size_t i = 0; i < image.pixelCount(); ++i)
            for (std::size_t c = 0; c < 3; ++c) {
                const float v = image.channel(c)[i];
                const float clamped = std::isnan(v) ? 0.0f : std::clamp(v, 0.0f, 1.0f);
                bytes[3 * i + c] = (unsigned char)std::lround(linearToSrgb(clamped) * 255.0f);
            }
        writePngWithOiio(w, h, bytes, dir() / "oiio.png");
        EXPECT_EQ(readBytes(dir() / "ours.png"), readBytes(dir() / "oiio.png")) << w << "×" << h;

        DisplayImage picture(w, h);
        for (std::size_t i = 0; i < picture.pixelCount(); ++i)
            picture.set(i, {bytes[3 * i], bytes[3 * i + 1], bytes[3 * i + 2]});
        writeImage(picture, dir() / "picture.png");
        EXPECT_EQ(readBytes(dir() / "picture.png"), readBytes(dir() / "oiio.png"));
    }
}

/// What readImage gave through OpenImageIO: its floats (sRGB-decoded for 8- and 16-bit files).
std::vector<std::vector<float>> readWithOiio(const fs::path& path) {
    const std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path.string());
    EXPECT_TRUE(in);
    if (!in) return {};
    const OIIO::ImageSpec& spec = in->spec();
    std::vector<float> pixels(spec.image_pixels() * std::size_t(spec.nchannels));
    std::vector<unsigned char> native(pixels.size() * spec.format.size());
    EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, spec.format, native.data()));
    EXPECT_TRUE(OIIO::convert_pixel_values(spec.format, native.data(), OIIO::TypeDesc::FLOAT,
                                           pixels.data(), int(pixels.size())));
    std::vector<std::vector<float>> planes(std::size_t(spec.nchannels));
    for (std::size_t c = 0; c < planes.size(); ++c)
        for (std::size_t i = 0; i < spec.image_pixels(); ++i) {
            const float v = pixels[i * planes.size() + c];
            planes[c].push_back(c < 3 ? srgbToLinear(v) : v);
        }
    return planes;
}

/// A PNG of every level in every channel (`channels` 1 or 3, 8 or 16 bits), written by
/// OpenImageIO.
void writeLevels(const fs::path& path, int channels, OIIO::TypeDesc type) {
    const int levels = type == OIIO::TypeDesc::UINT8 ? 256 : 65536;
    const int width = 256, height = levels / 256;
    std::vector<std::uint16_t> values(std::size_t(width * height * channels));
    for (std::size_t i = 0; i < values.size(); ++i)
        values[i] = std::uint16_t((i * 7919 + i / std::size_t(channels)) % std::size_t(levels));
    std::vector<unsigned char> bytes;
    const std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out && out->open(path.string(), OIIO::ImageSpec(width, height, channels, type)));
    if (type == OIIO::TypeDesc::UINT8) {
        std::vector<unsigned char> narrow(values.begin(), values.end());
        ASSERT_TRUE(out->write_image(type, narrow.data()));
    } else {
        ASSERT_TRUE(out->write_image(type, values.data()));
    }
    ASSERT_TRUE(out->close());
}

TEST_F(ImageBackendTest, PngValuesAreOpenImageIOs) {
    for (const int channels : {1, 3})
        for (const OIIO::TypeDesc type : {OIIO::TypeDesc::UINT8, OIIO::TypeDesc::UINT16}) {
            const fs::path path = dir() / "levels.png";
            writeLevels(path, channels, type);
            const std::vector<std::vector<float>> expected = readWithOiio(path);
            const Image image = readImage(path);
            ASSERT_EQ(image.channelNames().size(), 4u);
            for (std::size_t c = 0; c < 3; ++c) {
                const std::vector<float>& plane = expected[channels == 1 ? 0 : c];
                for (std::size_t i = 0; i < plane.size(); ++i)
                    ASSERT_EQ(image.channel(c)[i], plane[i])
                        << channels << " channels, " << type << ", channel " << c << ", " << i;
            }
            for (const float a : image.channel(3)) ASSERT_EQ(a, 1.0f);
        }
}

TEST_F(ImageBackendTest, ExrValuesAndMetadataReadBackAsWritten) {
    const Image image = sampleImage(19, 7);
    writeExrWithOiio(image, dir() / "oiio.exr");
    const Image back = readImage(dir() / "oiio.exr");
    ASSERT_EQ(back.channelNames(), (std::vector<std::string>{"R", "G", "B", "A", "Z", "objectId"}));
    for (const std::string& name : image.channelNames())
        for (std::size_t i = 0; i < image.pixelCount(); ++i) {
            const float a = image.channel(name)[i], b = back.channel(name)[i];
            ASSERT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << name << " " << i;
        }
    EXPECT_EQ(back.metadata(),
              (std::map<std::string, std::string>{{"scene", "demo.json"}, {"spp", "4"}}));
}

TEST_F(ImageBackendTest, OtherFormatsAndAlphaPngsAreReadThroughOpenImageIO) {
    // A TIFF (8-bit sRGB, as PNGs are taken) and an RGBA PNG, whose alpha OpenImageIO associates:
    // readImage gives OpenImageIO's values for both.
    const int width = 16, height = 8;
    std::vector<unsigned char> bytes(std::size_t(width * height * 4));
    for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = (unsigned char)(i * 37 % 256);
    for (const char* name : {"picture.tif", "alpha.png"}) {
        const fs::path path = dir() / name;
        const std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path.string());
        ASSERT_TRUE(out && out->open(path.string(),
                                     OIIO::ImageSpec(width, height, 4, OIIO::TypeDesc::UINT8)));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, bytes.data()));
        ASSERT_TRUE(out->close());
        const std::vector<std::vector<float>> expected = readWithOiio(path);
        const Image image = readImage(path);
        ASSERT_EQ(image.width(), width);
        ASSERT_EQ(expected.size(), 4u);
        for (std::size_t c = 0; c < 4; ++c)
            for (std::size_t i = 0; i < expected[c].size(); ++i)
                ASSERT_EQ(image.channel(c)[i], expected[c][i]) << name << " " << c << " " << i;
    }
}

TEST_F(ImageBackendTest, ACorruptPngGivesOpenImageIOsMessage) {
    // A byte of the compressed pixels flipped: libpng fails on it, and the error is the one
    // OpenImageIO's PNG reader gives ("PNG read error: ..."), as before.
    const fs::path path = dir() / "corrupt.png";
    writeImage(sampleImage(16, 16), path);
    std::vector<unsigned char> bytes = readBytes(path);
    const std::string idat = "IDAT";
    const auto at = std::search(bytes.begin(), bytes.end(), idat.begin(), idat.end());
    ASSERT_NE(at, bytes.end());
    at[6] ^= 0xff;  // inside the compressed data
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    try {
        (void)readImage(path);
        FAIL() << "a corrupt PNG was read";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), path.string());
        EXPECT_EQ(e.message().rfind("cannot read image: ", 0), 0u) << e.message();
        EXPECT_NE(e.message().find("PNG read error"), std::string::npos) << e.message();
    }
}

TEST(FullDisk, TheWritersSayTheDiskIsFullAndNameTheUsersFile) {
    // /dev/full fails every write with ENOSPC: as a full disk would, after the buffered bytes.
    const Image image = sampleImage(64, 64);
    try {
        detail::writePng("/dev/full", "picture.png", 64, 64,
                         [](int, std::uint8_t* row) { std::fill_n(row, 64 * 3, 7); });
        FAIL() << "a PNG was written to /dev/full";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "picture.png");
        EXPECT_EQ(e.message(), "cannot write PNG: No space left on device");
    }
    try {
        detail::writeExr(image, "/dev/full", "image.exr");
        FAIL() << "an EXR was written to /dev/full";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "image.exr");
        EXPECT_EQ(e.message(), "cannot write EXR: No space left on device");
    }
}

TEST(StartUp, TheExecutableLinksNeitherOpenImageIONorOSMesa) {
    // The dynamic loader's own list of what it would load (what ldd prints).
    const std::string command = std::string("LD_TRACE_LOADED_OBJECTS=1 '") + STENCILREF_CLI + "'";
    FILE* pipe = popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string listing;
    std::array<char, 4096> buffer{};
    while (std::fgets(buffer.data(), int(buffer.size()), pipe)) listing += buffer.data();
    pclose(pipe);
    EXPECT_NE(listing.find("libOpenEXR"), std::string::npos) << listing;  // the list is real
    EXPECT_EQ(listing.find("libOpenImageIO"), std::string::npos) << listing;
    EXPECT_EQ(listing.find("libOSMesa"), std::string::npos) << listing;
}

TEST_F(ImageBackendTest, AMissingPluginIsOneLineNamingTheVariable) {
    // A TIFF needs the plugin; with the plugin folder pointing at an empty folder the error
    // names the file looked for and how to point at it.
    const fs::path path = dir() / "picture.tif";
    const std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out && out->open(path.string(), OIIO::ImageSpec(4, 4, 3, OIIO::TypeDesc::UINT8)));
    const std::vector<unsigned char> bytes(48, 100);
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, bytes.data()));
    ASSERT_TRUE(out->close());
    const testing::CliRun run = testing::runCli("compare " + testing::shellWord(path.string()) +
                                                " " + testing::shellWord(path.string()));
    EXPECT_EQ(run.status, 0) << run.out;
    const std::string empty = (dir() / "empty").string();
    fs::create_directories(dir() / "empty");
    const std::string command = "STENCILREF_PLUGIN_DIR=" + testing::shellWord(empty) + " '" +
                                STENCILREF_CLI + "' compare " + testing::shellWord(path.string()) +
                                " " + testing::shellWord(path.string()) + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string text;
    std::array<char, 4096> buffer{};
    while (std::fgets(buffer.data(), int(buffer.size()), pipe)) text += buffer.data();
    const int status = pclose(pipe);
    EXPECT_EQ(WEXITSTATUS(status), 2) << text;
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
    EXPECT_EQ(text.rfind("stencilref: error: stencilref_oiio.so: cannot find", 0), 0u) << text;
    EXPECT_NE(text.find("STENCILREF_PLUGIN_DIR"), std::string::npos) << text;
}

}  // namespace
}  // namespace stencilref
