// core under hostile input: deadlines, metadata of other types than text, data windows that are
// not the display window.

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfVecAttribute.h>
#include <gtest/gtest.h>

#include "core/deadline.h"
#include "core/error.h"
#include "core/image.h"
#include "tests/support/temp_dir.h"

namespace stencilref {
namespace {

namespace fs = std::filesystem;

TEST(Deadline, NoneNeverPassesAPassedOneThrowsItsLimitAboutTheFile) {
    EXPECT_FALSE(Deadline().limited());
    EXPECT_NO_THROW(Deadline().check("f"));
    EXPECT_FALSE(Deadline::after(0.0).limited());
    EXPECT_FALSE(Deadline::after(1e300).limited());  // past any clock: no limit, no overflow
    EXPECT_TRUE(Deadline::after(60.0).limited());
    EXPECT_NO_THROW(Deadline::after(60.0).check("f"));
    const Deadline passed(Deadline::Clock::now() - std::chrono::milliseconds(1), 1.5);
    EXPECT_TRUE(passed.passed());
    try {
        passed.check("scene.json");
        FAIL() << "a passed deadline did not throw";
    } catch (const OverTimeError& e) {
        EXPECT_EQ(e.file(), "scene.json");
        EXPECT_EQ(e.message(), "over the time limit of 1.5 s");
    }
}

class ExrHeaderTest : public testing::TempDirTest {
protected:
    ExrHeaderTest() : TempDirTest("stencilref-core-exr-header-test") {}

    /// Writes an EXR of R, G, B through OpenEXR: pixel (x, y) of the data window holds
    /// R = x, G = y, B = 1; `header` gives the windows and attributes.
    fs::path write(const std::string& name, Imf::Header header) {
        const Imath::Box2i& data = header.dataWindow();
        const int w = data.max.x - data.min.x + 1, h = data.max.y - data.min.y + 1;
        std::vector<float> planes[3];
        for (auto& p : planes) p.resize(std::size_t(w) * std::size_t(h));
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
                planes[0][i] = float(data.min.x + x);
                planes[1][i] = float(data.min.y + y);
                planes[2][i] = 1.0f;
            }
        Imf::FrameBuffer frame;
        const char* names[3] = {"R", "G", "B"};
        for (int c = 0; c < 3; ++c) {
            header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
            frame.insert(names[c], Imf::Slice::Make(Imf::FLOAT, planes[c].data(), data.min, w, h,
                                                    sizeof(float), std::size_t(w) * sizeof(float)));
        }
        const fs::path path = dir() / name;
        Imf::OutputFile out(path.c_str(), header);
        out.setFrameBuffer(frame);
        out.writePixels(h);
        return path;
    }
};

TEST_F(ExrHeaderTest, NumbersAreReadAsTextAndOtherTypesRefused) {
    Imf::Header header(8, 4);
    header.insert("stencilref:maxDepth", Imf::IntAttribute(3));
    header.insert("stencilref:shadowAlpha", Imf::FloatAttribute(0.25f));
    header.insert("stencilref:sceneFile", Imf::StringAttribute("s.json"));
    header.insert("other:count", Imf::V3fAttribute(Imath::V3f(1, 2, 3)));  // not ours: ignored
    const Image image = readImage(write("numbers.exr", header));
    EXPECT_EQ(image.metadata(),
              (std::map<std::string, std::string>{
                  {"maxDepth", "3"}, {"sceneFile", "s.json"}, {"shadowAlpha", "0.25"}}));

    header.insert("stencilref:sceneHash", Imf::V3fAttribute(Imath::V3f(1, 2, 3)));
    const fs::path path = write("vector.exr", header);
    try {
        (void)readImage(path);
        FAIL() << "a metadata attribute of type v3f was dropped";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), path.string());
        EXPECT_EQ(e.message(),
                  "cannot read image: its metadata attribute 'stencilref:sceneHash' is of type "
                  "v3f, neither text nor a number");
    }
}

TEST_F(ExrHeaderTest, ADataWindowThatIsNotTheDisplayWindowIsRefusedNamingBoth) {
    Imf::Header header(16, 12);  // display window (0, 0)..(15, 11)
    header.dataWindow() = Imath::Box2i(Imath::V2i(2, 3), Imath::V2i(9, 8));
    const fs::path path = write("crop.exr", header);
    for (const bool header_only : {true, false}) {
        try {
            if (header_only)
                ImageReader reader(path);
            else
                (void)readImage(path);
            FAIL() << "a crop of the display window was read as the whole image";
        } catch (const Error& e) {
            EXPECT_EQ(e.file(), path.string());
            EXPECT_EQ(e.message(),
                      "cannot read image: its data window (2, 3)..(9, 8) is not its display "
                      "window (0, 0)..(15, 11): only files whose pixels cover the display window "
                      "exactly are read");
        }
    }
}

TEST_F(ExrHeaderTest, EqualWindowsAtAnyOriginAreTheWholeImage) {
    const Imath::Box2i window(Imath::V2i(5, -3), Imath::V2i(12, 4));
    const Image image = readImage(write("moved.exr", Imf::Header(window, window)));
    ASSERT_EQ(image.width(), 8);
    ASSERT_EQ(image.height(), 8);
    // Row 0, column 0 of the image is the window's first pixel, (5, -3).
    EXPECT_EQ(image.at(0, 0, 0), 5.0f);
    EXPECT_EQ(image.at(1, 0, 0), -3.0f);
    EXPECT_EQ(image.at(0, 7, 7), 12.0f);
    EXPECT_EQ(image.at(1, 7, 7), 4.0f);
}

}  // namespace
}  // namespace stencilref
