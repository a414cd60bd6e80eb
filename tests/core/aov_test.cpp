// The AOV and metadata contract (core/aov.h): one table, one spelling, and docs/aov.md agrees.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/aov.h"
#include "core/tool.h"

namespace stencilref {
namespace {

using aov::Aov;

TEST(Aov, VirtualChannelNames) {
    EXPECT_EQ(aov::virtualChannel(3, 'R'), "virtual3.R");
    EXPECT_EQ(aov::virtualChannel(12, 'B'), "virtual12.B");
}

TEST(Aov, TableNamesTheChannelsOfTheContract) {
    EXPECT_STREQ(aov::channelName(Aov::Mirror), "mirror");
    EXPECT_STREQ(aov::channelName(Aov::Bounces), "bounces");
    EXPECT_STREQ(aov::channelName(Aov::ObjectId), "objectId");
    EXPECT_STREQ(aov::channelName(Aov::Receiver), "receiver");
    EXPECT_STREQ(aov::channelName(Aov::Shadow), "shadow");
    EXPECT_STREQ(aov::channelName(Aov::ShadowLayers), "shadowLayers");
    EXPECT_STREQ(aov::channelName(Aov::Z), "Z");
    EXPECT_STREQ(aov::channelName(Aov::Stencil), "stencil");
    std::set<std::string> names;
    for (const aov::AovChannel& c : aov::kAovTable) names.insert(c.name);
    EXPECT_EQ(names.size(), std::size_t(aov::kAovCount));
}

TEST(Aov, BackgroundIsZeroExceptInfiniteDepth) {
    for (const aov::AovChannel& c : aov::kAovTable) {
        if (c.aov == Aov::Z)
            EXPECT_EQ(c.fill, std::numeric_limits<float>::infinity());
        else
            EXPECT_EQ(c.fill, 0.0f) << c.name;
    }
}

TEST(Aov, ToolVersionIsSemantic) {
    // MAJOR.MINOR.PATCH, digits only (checked by hand: std::regex trips GCC 12's
    // -Wmaybe-uninitialized under the sanitizers).
    const std::string version = toolVersion();
    int dots = 0;
    bool digitBeforeEachDot = true;
    for (std::size_t i = 0; i < version.size(); ++i) {
        if (version[i] == '.') {
            ++dots;
            digitBeforeEachDot = digitBeforeEachDot && i > 0 && version[i - 1] != '.';
        } else {
            EXPECT_TRUE(version[i] >= '0' && version[i] <= '9') << version;
        }
    }
    EXPECT_EQ(dots, 2) << version;
    EXPECT_TRUE(digitBeforeEachDot && !version.empty() && version.back() != '.') << version;
}

TEST(Aov, CpuIsaIsOneOfTheKnownNames) {
    const std::set<std::string> known = {"avx512", "avx2", "avx", "sse4.2", "sse2", "generic"};
    EXPECT_TRUE(known.contains(cpuIsa())) << cpuIsa();
    EXPECT_EQ(cpuIsa(), cpuIsa());
}

TEST(Metadata, FloatsAreTheShortestDecimalThatReadsBack) {
    EXPECT_EQ(aov::formatFloat(0.3f), "0.3");
    EXPECT_EQ(aov::formatFloat(0.5f), "0.5");
    EXPECT_EQ(aov::formatFloat(1.0f / 3.0f), "0.33333334");
    EXPECT_EQ(aov::formatFloat(0.0f), "0");
    std::mt19937 random(7);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (int i = 0; i < 10000; ++i) {
        const float value = i % 2 ? unit(random) : std::ldexp(unit(random), i % 61 - 30);
        const std::string text = aov::formatFloat(value);
        ASSERT_EQ(std::strtof(text.c_str(), nullptr), value) << text;
    }
}

TEST(Metadata, OffsetsAreWrittenAsPairsOfFloats) {
    EXPECT_EQ(aov::formatOffsets({}), "");
    const std::vector<glm::vec2> one = {{0.5f, 0.5f}};
    EXPECT_EQ(aov::formatOffsets(one), "0.5,0.5");
    const std::vector<glm::vec2> several = {{0.125f, 0.1f}, {1.0f / 3.0f, 0.0f}, {0.875f, 0.625f}};
    EXPECT_EQ(aov::formatOffsets(several), "0.125,0.1;0.33333334,0;0.875,0.625");
}

TEST(Metadata, CommonKeysHaveOneSpellingWhoeverWritesThem) {
    const std::vector<glm::vec2> offsets = {{0.5f, 0.5f}, {0.25f, 0.75f}};
    aov::Provenance p;
    p.renderer = "raster";
    p.spp = 2;
    p.sampleOffsets = offsets;
    p.maxDepth = 1;
    p.layers = true;
    p.sceneFile = "scenes/demo.json";
    p.sceneHash = "0123456789abcdef";
    p.shadowAlpha = 0.3f;
    std::map<std::string, std::string> m;
    aov::writeCommonMetadata(m, p);
    EXPECT_EQ(m.at(aov::kMetaRenderer), "raster");
    EXPECT_EQ(m.at(aov::kMetaSpp), "2");
    EXPECT_EQ(m.at(aov::kMetaOffsets), "0.5,0.5;0.25,0.75");
    EXPECT_EQ(m.at(aov::kMetaMaxDepth), "1");
    EXPECT_EQ(m.at(aov::kMetaLayers), "on");
    EXPECT_EQ(m.at(aov::kMetaSceneFile), "scenes/demo.json");
    EXPECT_EQ(m.at(aov::kMetaSceneHash), "0123456789abcdef");
    EXPECT_EQ(m.at(aov::kMetaShadowAlpha), "0.3");
    EXPECT_EQ(m.at(aov::kMetaToolVersion), toolVersion());
    EXPECT_EQ(m.at(aov::kMetaCpuIsa), cpuIsa());

    p.shadowAlpha.reset();
    p.layers = false;
    aov::writeCommonMetadata(m, p);
    EXPECT_EQ(m.at(aov::kMetaShadowAlpha), "none");
    EXPECT_EQ(m.at(aov::kMetaLayers), "off");
}

/// The rows of the Markdown table under `heading` in docs/aov.md, as cells without the
/// surrounding spaces (header and separator rows dropped).
std::vector<std::vector<std::string>> docTable(const std::string& heading) {
    std::ifstream in(std::filesystem::path(STENCILREF_SOURCE_DIR) / "docs" / "aov.md");
    EXPECT_TRUE(in) << "docs/aov.md";
    std::vector<std::vector<std::string>> rows;
    std::string line;
    bool inSection = false;
    int tableLine = 0;
    while (std::getline(in, line)) {
        if (line.rfind("## ", 0) == 0) {
            inSection = line == "## " + heading;
            tableLine = 0;
            continue;
        }
        if (!inSection || line.empty() || line[0] != '|') continue;
        if (++tableLine <= 2) continue;  // header and |---|
        std::vector<std::string> cells;
        std::stringstream cellsIn(line.substr(1));
        std::string cell;
        while (std::getline(cellsIn, cell, '|')) {
            const auto b = cell.find_first_not_of(' ');
            const auto e = cell.find_last_not_of(' ');
            cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
        }
        rows.push_back(cells);
    }
    return rows;
}

TEST(AovDoc, ChannelTableIsTheContractsTable) {
    // docs/aov.md lists the channels of kAovTable, in its order, with its fill values; then
    // the virtual images, which are per mirror.
    const auto rows = docTable("Channels");
    ASSERT_EQ(rows.size(), std::size_t(aov::kAovCount) + 1);
    for (std::size_t i = 0; i < aov::kAovTable.size(); ++i) {
        const aov::AovChannel& c = aov::kAovTable[i];
        ASSERT_GE(rows[i].size(), 3u);
        EXPECT_EQ(rows[i][0], fmt::format("`{}`", c.name));
        EXPECT_EQ(rows[i][1], std::isinf(c.fill) ? "+inf" : fmt::format("{}", c.fill)) << c.name;
    }
    EXPECT_EQ(rows.back()[0], "`virtual<id>.R/G/B`");
}

TEST(AovDoc, MetadataTableNamesEveryKey) {
    std::set<std::string> documented;
    for (const auto& row : docTable("Metadata")) {
        ASSERT_FALSE(row.empty());
        std::stringstream keys(row[0]);
        std::string key;
        while (std::getline(keys, key, ',')) {
            const auto b = key.find('`'), e = key.rfind('`');
            ASSERT_TRUE(b != std::string::npos && e > b) << row[0];
            documented.insert(key.substr(b + 1, e - b - 1));
        }
    }
    std::set<std::string> keys(aov::kMetadataKeys.begin(), aov::kMetadataKeys.end());
    EXPECT_EQ(documented, keys);
}

TEST(AovNames, AVirtualChannelNameReadsBackAsItsMirrorAndComponent) {
    for (const int id : {1, 7, 12, 1000})
        for (const char c : {'R', 'G', 'B'}) {
            const auto parsed = aov::parseVirtualChannel(aov::virtualChannel(id, c));
            ASSERT_TRUE(parsed) << id << c;
            EXPECT_EQ(parsed->mirrorObjectId, id);
            EXPECT_EQ(parsed->component, c);
        }
    EXPECT_EQ(aov::virtualChannel(12, 'G'), "virtual12.G");
    for (const char* bad : {"virtual0.R", "virtual-1.R", "virtual1.A", "virtual.R", "virtual1.RG",
                            "virtualx.R", "virtual1", "virtual1.", "virtual 1.R", "Virtual1.R"})
        EXPECT_FALSE(aov::parseVirtualChannel(bad)) << bad;
    EXPECT_TRUE(aov::looksLikeVirtualChannel("virtual1.A"));
    EXPECT_FALSE(aov::looksLikeVirtualChannel("objectId"));
}

TEST(AovNames, SampleOffsetsReadBackAsWritten) {
    const std::vector<glm::vec2> offsets = {{0.5f, 0.5f}, {0.25f, 0.75f}, {0.0f, 0.999f}};
    EXPECT_EQ(aov::formatOffsets(offsets), "0.5,0.5;0.25,0.75;0,0.999");
    EXPECT_EQ(aov::parseOffsets("0.5,0.5;0.25,0.75;0,0.999"), offsets);
    std::string bad;
    for (const char* text :
         {"", "0.5", "0.5,0.5;", "1,0.5", "0.5,-0.1", "a,b", "0.5,0.5,0.5", "0.5;0.5", "nan,0.5"}) {
        EXPECT_FALSE(aov::parseOffsets(text, &bad)) << text;
    }
    EXPECT_FALSE(aov::parseOffsets("0.5,0.5;1,0", &bad));
    EXPECT_EQ(bad, "1,0");
}

TEST(AovStencil, TheBitsSplitTheByteAsTheTableSays) {
    // docs/architecture.md: bits 0-2 the mirror id, 3-6 the receiver id, 7 accept-once.
    EXPECT_EQ(aov::kStencilMirrorMask, 0b0000'0111);
    EXPECT_EQ(aov::kStencilReceiverMask, 0b0111'1000);
    EXPECT_EQ(aov::kStencilAcceptOnceBit, 0b1000'0000);
    EXPECT_EQ(aov::kStencilMaxMirrors, 7);
    EXPECT_EQ(aov::kStencilMaxReceivers, 15);
    EXPECT_EQ(15 << aov::kStencilReceiverShift, aov::kStencilReceiverMask);
}

}  // namespace
}  // namespace stencilref
