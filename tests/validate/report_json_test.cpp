// report.json: the round trip, the errors of a bad file (located by JSON pointer), and merging
// shards (what is refused, what a good merge gives).

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/json.h"
#include "tests/support/temp_dir.h"
#include "tests/validate/sample_report.h"
#include "validate/report.h"

namespace stencilref::validate {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::sampleReport;

class ReportJsonTest : public stencilref::testing::TempDirTest {
protected:
    ReportJsonTest() : TempDirTest("stencilref-report-json") {}

    fs::path write(const std::string& text) const {
        const fs::path path = dir() / "report.json";
        std::ofstream(path, std::ios::binary) << text;
        return path;
    }
    /// The Error that reading `j` as report.json throws (fails the test when none is thrown).
    Error readError(const json& j) const {
        const fs::path path = write(j.dump(2));
        try {
            readReportJson(path);
        } catch (const Error& e) {
            EXPECT_EQ(e.file(), path.string());
            return e;
        }
        ADD_FAILURE() << "no error for " << j.dump();
        return Error({}, {});
    }
};

TEST_F(ReportJsonTest, RoundTripGivesTheSameReport) {
    const Report report = testing::sampleReport();
    const Report back = readReportJson(write(reportJson(report)));
    EXPECT_EQ(back, report);
    EXPECT_EQ(reportJson(back), reportJson(report));
}

TEST_F(ReportJsonTest, RoundTripKeepsHostileStrings) {
    const Report report = testing::hostileReport();
    EXPECT_EQ(readReportJson(write(reportJson(report))), report);
}

TEST_F(ReportJsonTest, KeysAreCamelCaseAndEmptyIsNull) {
    const json j = json::parse(reportJson(sampleReport()));
    EXPECT_EQ(j["schemaVersion"], kReportSchemaVersion);
    EXPECT_EQ(j["status"], "error");
    EXPECT_EQ(j["exitCode"], 2);
    EXPECT_TRUE(j["settings"]["shard"].is_null());
    const json& error = j["rows"][0];
    EXPECT_EQ(error["sceneFile"], "scenes/broken.json");
    EXPECT_TRUE(error["verdict"].is_null());
    EXPECT_TRUE(error["images"]["diff"].is_null());
    const json& pass = j["rows"][1];
    EXPECT_TRUE(pass["metrics"]["psnr"].is_null());
    EXPECT_EQ(pass["metrics"]["pixelsOverFail"], 61);
    EXPECT_EQ(j["environment"]["openImageIOVersion"], "2.4.7");
}

TEST_F(ReportJsonTest, MissingValueIsNamedByPointer) {
    json j = json::parse(reportJson(sampleReport()));
    j["rows"][2]["metrics"].erase("rmse");
    const Error e = readError(j);
    EXPECT_EQ(e.location(), "/rows/2/metrics/rmse");
    EXPECT_EQ(e.message(), "missing");
}

TEST_F(ReportJsonTest, WrongTypeIsNamedByPointer) {
    json j = json::parse(reportJson(sampleReport()));
    j["rows"][1]["classes"][0]["pixels"] = -3;
    EXPECT_EQ(readError(j).location(), "/rows/1/classes/0/pixels");
    j = json::parse(reportJson(sampleReport()));
    j["goldens"][1]["status"] = "maybe";
    EXPECT_EQ(readError(j).location(), "/goldens/1/status");
    j = json::parse(reportJson(sampleReport()));
    j["settings"]["scenes"][1] = 7;
    const Error e = readError(j);
    EXPECT_EQ(e.location(), "/settings/scenes/1");
    EXPECT_NE(e.message().find("expected a string, got 7"), std::string::npos) << e.message();
}

TEST_F(ReportJsonTest, OtherSchemaVersionIsRefused) {
    json j = json::parse(reportJson(sampleReport()));
    j["schemaVersion"] = kReportSchemaVersion + 1;
    const Error e = readError(j);
    EXPECT_EQ(e.location(), "/schemaVersion");
    EXPECT_NE(e.message().find("schema version 2"), std::string::npos) << e.message();
}

TEST_F(ReportJsonTest, NotAnObjectOrNotJsonIsRefused) {
    EXPECT_EQ(readError(json::array()).location(), "/");
    const fs::path path = write("{\n  \"schemaVersion\": 1,\n  oops\n}");
    try {
        readReportJson(path);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "line 3, column 3");
    }
    EXPECT_THROW(readReportJson(path.parent_path() / "none.json"), Error);
}

// Found by the report fuzzer (fuzz/harness.cpp): a value nested thousands of levels deep overflowed
// the stack when the error message dumped it.
TEST_F(ReportJsonTest, DeepNestingIsRefusedWithoutRecursion) {
    const std::size_t depth = 100000;
    const std::string deep = std::string(depth, '[') + std::string(depth, ']');
    for (const std::string& text : {deep, "{\"schemaVersion\": " + deep + "}"}) {
        try {
            readReportJson(write(text));
            FAIL() << "no error";
        } catch (const Error& e) {
            EXPECT_NE(e.message().find("nested deeper than 64 levels"), std::string::npos)
                << e.message();
        }
    }
    // As deep as the limit is still read (and refused for what it holds, not for its depth).
    const std::string limit = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
    try {
        readReportJson(write(limit));
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.message().find("nested"), std::string::npos) << e.message();
    }
}

/// sampleReport() cut into shard `i` of 2: broken+demo, then teapot.
Report shard(int i) {
    Report report = sampleReport();
    report.settings.shard = fmt::format("{}/2", i + 1);
    if (i == 0) {
        report.rows.pop_back();
        report.goldens.pop_back();
        report.totalSeconds = 1.2, report.cpuSeconds = 2.0;
        report.startedAt = "2026-12-18T09:30:07";
        report.slowestScene = "demo", report.slowestSeconds = 1.05;
    } else {
        report.rows.erase(report.rows.begin(), report.rows.begin() + 2);
        report.goldens.erase(report.goldens.begin());
        report.totalSeconds = 2.5, report.cpuSeconds = 4.2;
        report.slowestScene = "teapot", report.slowestSeconds = 2.41;
    }
    return report;
}

std::string mergeError(const std::vector<Report>& shards) {
    try {
        mergeReports(shards);
    } catch (const Error& e) {
        return e.message();
    }
    return "no error";
}

TEST(MergeReports, JoinsShardsInOrder) {
    const Report merged = mergeReports({shard(1), shard(0)});
    Report expected = sampleReport();
    expected.totalSeconds = 2.5;  // the longest shard: they ran side by side
    expected.cpuSeconds = 6.2;    // summed
    // startedAt: the earlier shard's, shard(1)'s 09:30:05 (sampleReport's), not 09:30:07.
    EXPECT_EQ(merged, expected);
    EXPECT_TRUE(merged.settings.shard.empty());
}

TEST(MergeReports, RefusesAnotherToolVersion) {
    Report other = shard(1);
    other.settings.toolVersion = "0.2.0";
    EXPECT_EQ(mergeError({shard(0), other}),
              "merge: shard 2/2 has tool version 0.2.0, shard 1/2 has 0.1.0");
}

TEST(MergeReports, RefusesOtherSettings) {
    Report other = shard(1);
    other.settings.spp = 4;
    EXPECT_NE(mergeError({shard(0), other}).find("spp 4"), std::string::npos);
    other = shard(1);
    other.settings.testMode = true;
    EXPECT_NE(mergeError({shard(0), other}).find("--test"), std::string::npos);
    other = shard(1);
    other.settings.scenes.pop_back();
    EXPECT_NE(mergeError({shard(0), other}).find("another suite"), std::string::npos);
}

TEST(MergeReports, RefusesASceneInTwoShards) {
    Report other = shard(1);
    other.rows.push_back(testing::passingRow());
    EXPECT_EQ(mergeError({shard(0), other}),
              "merge: scene scenes/demo.json is in both shard 1/2 and shard 2/2");
}

TEST(MergeReports, RefusesASceneInNoShard) {
    EXPECT_EQ(mergeError({shard(0)}),
              "merge: scene scenes/teapot.json of the suite is in no shard");
    EXPECT_EQ(mergeError({}), "merge: no reports to merge");
}

}  // namespace
}  // namespace stencilref::validate
