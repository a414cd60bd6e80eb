// The fuzzers' findings, kept: every file in fuzz/regressions/<target>/ goes through the harness
// the fuzzer ran it with (fuzz/harness.h). A harness catches stencilref::Error, the readers' way
// of refusing input; any other exception fails the test, and a crash or sanitizer report (asan
// build) ends it. scripts/fuzz.sh copies new findings there.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
#include <string>
#include <vector>

#include "fuzz/harness.h"

namespace fs = std::filesystem;
using stencilref::fuzz::Harness;

namespace stencilref::fuzz {
/// A harness is shown by its target's name in test names and messages.
void PrintTo(const Harness& harness, std::ostream* out) { *out << harness.target; }
}  // namespace stencilref::fuzz

namespace {

const fs::path kFuzzDir = fs::path(STENCILREF_SOURCE_DIR) / "fuzz";

std::vector<std::uint8_t> readBytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The regular files in `dir` (none when it does not exist), sorted.
std::vector<fs::path> filesIn(const fs::path& dir) {
    std::vector<fs::path> files;
    if (fs::is_directory(dir))
        for (const fs::directory_entry& entry : fs::directory_iterator(dir))
            if (entry.is_regular_file()) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
}

class FuzzRegressionTest : public testing::TestWithParam<Harness> {};

TEST_P(FuzzRegressionTest, EveryKeptFindingIsReadOrRefusedWithAnError) {
    const Harness harness = GetParam();
    const std::vector<fs::path> files = filesIn(kFuzzDir / "regressions" / harness.target);
    // Every target keeps at least one input that once broke a reader or sits at one of its
    // limits, so that this test runs its harness on something.
    EXPECT_FALSE(files.empty()) << "fuzz/regressions/" << harness.target << " is empty";
    for (const fs::path& file : files) {
        SCOPED_TRACE(file.string());
        const std::vector<std::uint8_t> bytes = readBytes(file);
        EXPECT_NO_THROW(harness.run(bytes));
    }
}

TEST_P(FuzzRegressionTest, TheTargetHasASeedCorpusInTheRepository) {
    // CI's fuzz run (scripts/fuzz.sh --ci) starts from fuzz/corpus/<target>/ alone.
    EXPECT_FALSE(filesIn(kFuzzDir / "corpus" / GetParam().target).empty());
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzRegressionTest,
                         testing::ValuesIn(stencilref::fuzz::harnesses().begin(),
                                           stencilref::fuzz::harnesses().end()),
                         [](const testing::TestParamInfo<Harness>& param) {
                             return std::string(param.param.target);
                         });

TEST(FuzzHarnesses, TheTargetsAreTheSevenOfFuzzSh) {
    std::vector<std::string> targets;
    for (const Harness& harness : stencilref::fuzz::harnesses()) targets.push_back(harness.target);
    EXPECT_EQ(targets, (std::vector<std::string>{"scene", "obj", "image", "report", "compare",
                                                 "merge", "glob"}));
}

}  // namespace
