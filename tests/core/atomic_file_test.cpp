// Outputs written all or nothing (core/atomic_file.h): what each kind of target becomes, what a
// failed run leaves, and what an interrupted one leaves.

#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/support/temp_dir.h"

namespace stencilref {
namespace {

namespace fs = std::filesystem;

class OutputSetTest : public testing::TempDirTest {
protected:
    OutputSetTest() : TempDirTest("stencilref-atomic") {}

    static std::string read(const fs::path& path) {
        std::ifstream in(path, std::ios::binary);
        std::ostringstream text;
        text << in.rdbuf();
        return text.str();
    }
    static void put(const fs::path& path, const std::string& text) {
        std::ofstream(path, std::ios::binary) << text;
    }
    /// A writer that fills the temporary file with `text`.
    static auto writing(const std::string& text) {
        return [text](const fs::path& temporary) { put(temporary, text); };
    }
};

TEST_F(OutputSetTest, KindsOfTargets) {
    EXPECT_EQ(resolveOutput(dir() / "new.json").kind, OutputKind::NewFile);
    put(dir() / "old.json", "x");
    EXPECT_EQ(resolveOutput(dir() / "old.json").kind, OutputKind::ReplaceFile);
    EXPECT_EQ(resolveOutput("/dev/null").kind, OutputKind::WriteThrough);
    EXPECT_EQ(resolveOutput("/dev/stdout").kind, OutputKind::WriteThrough);
    EXPECT_THROW(resolveOutput(dir()), Error);                       // a folder
    EXPECT_THROW(resolveOutput(dir() / "no" / "such.json"), Error);  // no folder
}

TEST_F(OutputSetTest, ReplacesARegularFileAndLeavesNothingElse) {
    put(dir() / "a.txt", "old");
    writeFileAtomically(dir() / "a.txt", "new");
    writeFileAtomically(dir() / "b.txt", "fresh");
    EXPECT_EQ(read(dir() / "a.txt"), "new");
    EXPECT_EQ(read(dir() / "b.txt"), "fresh");
    EXPECT_EQ(listing(), (std::set<std::string>{"a.txt", "b.txt"}));
}

TEST_F(OutputSetTest, DevNullStaysTheDevice) {
    // Run as root, a rename over /dev/null would replace the system's device with a file.
    writeFileAtomically("/dev/null", "discarded");
    struct stat s {};
    ASSERT_EQ(::stat("/dev/null", &s), 0);
    EXPECT_TRUE(S_ISCHR(s.st_mode));
}

TEST_F(OutputSetTest, AFifoIsWrittenThrough) {
    const fs::path fifo = dir() / "pipe.json";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    std::string received;
    std::thread reader([&] { received = read(fifo); });
    writeFileAtomically(fifo, "through the pipe");
    reader.join();
    EXPECT_EQ(received, "through the pipe");
    EXPECT_TRUE(fs::is_fifo(fifo));
    EXPECT_EQ(listing(), (std::set<std::string>{"pipe.json"}));
}

TEST_F(OutputSetTest, ASymlinkKeepsItsLinkAndItsTargetIsReplaced) {
    fs::create_directory(dir() / "real");
    put(dir() / "real" / "out.json", "old");
    fs::create_symlink("real/out.json", dir() / "link.json");
    writeFileAtomically(dir() / "link.json", "new");
    EXPECT_TRUE(fs::is_symlink(dir() / "link.json"));
    EXPECT_EQ(read(dir() / "real" / "out.json"), "new");
    EXPECT_EQ(listing(), (std::set<std::string>{"link.json", "real"}));
    // A dangling link creates the file it points to.
    fs::create_symlink("real/later.json", dir() / "dangling.json");
    writeFileAtomically(dir() / "dangling.json", "made");
    EXPECT_TRUE(fs::is_symlink(dir() / "dangling.json"));
    EXPECT_EQ(read(dir() / "real" / "later.json"), "made");
}

TEST_F(OutputSetTest, AFailedRunLeavesEveryTargetAsItWas) {
    put(dir() / "image.exr", "old image");
    put(dir() / "result.json", "old json");
    {
        OutputSet outputs;
        outputs.add(dir() / "image.exr");
        outputs.add(dir() / "result.json");
        outputs.stage(dir() / "image.exr", writing("new image"));
        EXPECT_THROW(outputs.stage(dir() / "result.json",
                                   [](const fs::path&) { throw Error("x", "the work failed"); }),
                     Error);
        // No commit: the run exits 2.
    }
    EXPECT_EQ(read(dir() / "image.exr"), "old image");
    EXPECT_EQ(read(dir() / "result.json"), "old json");
    EXPECT_EQ(listing(), (std::set<std::string>{"image.exr", "result.json"}));
}

TEST_F(OutputSetTest, AllOutputsAreCheckedBeforeAnyIsWritten) {
    OutputSet outputs;
    outputs.add(dir() / "good.exr");
    EXPECT_THROW(outputs.add(dir() / "missing" / "bad.json"), Error);
    EXPECT_TRUE(listing().empty());
}

TEST_F(OutputSetTest, AnInputIsNeverAnOutputWhateverItsSpelling) {
    put(dir() / "scene.json", "{}");
    fs::create_hard_link(dir() / "scene.json", dir() / "alias.json");
    OutputSet outputs;
    outputs.protectInput(dir() / "scene.json");
    try {
        outputs.add(dir() / "." / "alias.json");
        ADD_FAILURE() << "a hard link to the input was accepted as an output";
    } catch (const Error& e) {
        EXPECT_NE(e.message().find("is also an input"), std::string::npos) << e.what();
    }
    EXPECT_EQ(read(dir() / "scene.json"), "{}");
}

TEST_F(OutputSetTest, TheSameOutputTwiceIsRefused) {
    OutputSet outputs;
    outputs.add(dir() / "a.json");
    EXPECT_THROW(outputs.add(dir() / "." / "a.json"), Error);
}

TEST_F(OutputSetTest, A249CharacterNameStillWorks) {
    // NAME_MAX is 255: the temporary name must not be built from the output's name.
    const std::string name = std::string(244, 'n') + ".json";
    ASSERT_EQ(name.size(), 249u);
    writeFileAtomically(dir() / name, "long");
    EXPECT_EQ(read(dir() / name), "long");
}

TEST_F(OutputSetTest, TemporaryFilesAreRemovedOnSigterm) {
    const fs::path target = dir() / "out.exr";
    EXPECT_EXIT(
        {
            OutputSet outputs;
            outputs.add(target);
            outputs.stage(target, [](const fs::path& temporary) {
                std::ofstream(temporary) << "half";
                std::raise(SIGTERM);
            });
        },
        ::testing::KilledBySignal(SIGTERM), "");
    EXPECT_TRUE(listing().empty()) << *listing().begin();
}

}  // namespace
}  // namespace stencilref
