// Hostile inputs to validate and merge (issue: hardening, round 2): names that are shell code,
// row folders that collide or climb out, outputs that are inputs, reports replaced whole, merge
// shards that name files outside themselves, name filters, golden checks and text that breaks
// its format. Each test fails on the code before its fix.

#include <fcntl.h>
#include <sys/file.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/aov.h"
#include "core/error.h"
#include "core/image.h"
#include "tests/support/run_cli.h"
#include "validate/detail/judge.h"
#include "validate/merge_files.h"
#include "validate/report_folder.h"
#include "validate/report_text.h"
#include "validate/row_folders.h"
#include "validate/selection.h"

namespace stencilref::validate {
namespace {
namespace fs = std::filesystem;
using testing::runCli;
using testing::shellWord;

fs::path scratch(const std::string& name) {
    const fs::path dir = testing::scratchPath("validate_hardening", name);
    fs::remove_all(dir);
    return dir;
}

void writeText(const fs::path& path, const std::string& text) {
    fs::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary) << text;
}

std::string readText(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

nlohmann::json readJson(const fs::path& path) { return nlohmann::json::parse(readText(path)); }

/// A 32 × 24 scene (fast to render) with a mirror, a receiver and a caster; `extra` goes into
/// the top-level object (an expect block, say).
std::string tinyScene(int width = 32, const std::string& extra = "", const std::string& mesh = "") {
    return R"({
  "camera": {"eye": [0, 2.5, -6], "target": [0, 0.8, 0.5], "width": )" +
           std::to_string(width) + R"(, "height": 24},
  "lights": [{"type": "point", "position": [2.5, 6, -3]}],
  "shadow": {"light": 0, "alpha": 0.5},
  "objects": [
    {"name": "ground", "mesh": {"type": "quad", "size": [10, 10]}, "receiver": true,
     "transform": {"rotate_deg": [-90, 0, 0]}},
    {"name": "mirror", "mesh": {"type": "quad", "size": [4, 3]},
     "transform": {"rotate_deg": [0, 180, 0], "translate": [0, 1.5, 3]}, "mirror": true},
    {"name": "crate", "mesh": )" +
           (mesh.empty() ? std::string(R"({"type": "box"})") : mesh) +
           R"(, "transform": {"translate": [0, 0.5, 0.5]}}
  ])" + (extra.empty() ? "" : ",\n  " + extra) +
           "\n}\n";
}

/// Every entry below `dir` (relative, sorted), links not followed.
std::set<std::string> tree(const fs::path& dir) {
    std::set<std::string> out;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
         it.increment(ec))
        out.insert(fs::relative(it->path(), dir).generic_string());
    return out;
}

/// Runs `command` with sh in `dir`, with the built stencilref first on PATH; its exit status.
int runShell(const fs::path& dir, const std::string& command) {
    const std::string bin = fs::path(STENCILREF_CLI).parent_path().string();
    const std::string line = "cd " + shellWord(dir.string()) + " && PATH=" + shellWord(bin) +
                             ":\"$PATH\" sh -c " + shellWord(command) + " >/dev/null 2>&1";
    const int raw = std::system(line.c_str());
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

// --- 1. The reproduce commands -----------------------------------------------------------

TEST(Reproduce, CommandsOfHostileNamesRunInAScratchFolderAndRemakeTheRowFiles) {
    const fs::path root = scratch("reproduce");
    const fs::path scenes = root / "scenes", out = root / "out", again = root / "again";
    // Shell code, a space, a leading dash, a newline, a quote and a dollar in the names.
    const std::vector<std::string> names = {"x;touch PWNED;#", "with space", "-dash", "new\nline",
                                            "it's $(touch PWNED2)"};
    // One scene also names a variant, for the raster command's toggles.
    for (const std::string& name : names)
        writeText(scenes / (name + ".json"),
                  tinyScene(32, name != names[0] ? ""
                                                 : R"("expect": {"stencil": "pass", )"
                                                   R"("no-clip-plane": "pass"})"));
    const auto r =
        runCli("validate " + shellWord(scenes.string()) + " -q --out " + shellWord(out.string()));
    ASSERT_NE(r.status, 2) << r.out;
    const nlohmann::json report = readJson(out / "report.json");
    ASSERT_EQ(report["rows"].size(), names.size() + 1);
    fs::create_directories(again);  // beside the report: the scene paths climb out alike
    for (const auto& row : report["rows"]) {
        for (const auto& command : row["commands"]) {
            const std::string text = command.get<std::string>();
            if (text.rfind("#", 0) == 0) continue;
            const int status = runShell(again, text);
            EXPECT_TRUE(status == 0 || (status == 1 && text.find("compare") != std::string::npos))
                << status << ": " << text;
        }
        for (const char* key : {"referenceExr", "testExr", "diff", "classes"}) {
            const std::string file = row["images"][key];
            ASSERT_TRUE(fs::exists(again / file)) << file;
            const Image made = readImage(again / file), shown = readImage(out / file);
            ASSERT_EQ(made.channelNames(), shown.channelNames()) << file;
            for (const std::string& channel : made.channelNames()) {
                // Bit for bit (a NaN of the reference equals itself).
                const auto a = made.channel(channel), b = shown.channel(channel);
                ASSERT_EQ(a.size(), b.size()) << file;
                EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])), 0)
                    << file << " " << channel;
            }
        }
    }
    for (const fs::path& dir : {root, scenes, out, again, fs::current_path()})
        for (const char* pwned : {"PWNED", "PWNED2"})
            EXPECT_FALSE(fs::exists(dir / pwned)) << (dir / pwned);
}

// --- 2, 3. Row folders and paths that leave the report -----------------------------------

TEST(RowFolders, SafeAndUniqueForAnyNames) {
    const std::vector<fs::path> scenes = {"a/scene.json",    "b/scene.json",    "c/...json",
                                          "c/.json",         "index.html.json", "Scene.json",
                                          "x;rm -rf ~.json", "-n.json",         "scene-2.json"};
    const auto folders = rowFolders(scenes);
    std::set<std::string> seen;
    for (const auto& [scene, folder] : folders) {
        EXPECT_TRUE(seen.insert(folder).second) << folder;
        EXPECT_NE(folder[0], '.') << folder;
        EXPECT_NE(folder[0], '-') << folder;
        EXPECT_EQ(folder.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                           "0123456789._-"),
                  std::string::npos)
            << folder;
        for (const char* file : kReportFiles) EXPECT_NE(folder, file);
    }
    EXPECT_EQ(folders.at("a/scene.json"), "scene");
    EXPECT_EQ(folders.at("b/scene.json"), "scene-2");
    EXPECT_EQ(folders.at("Scene.json"), "Scene-3");  // no two folders differ only by case
    EXPECT_EQ(folders.at("c/...json"), "_..");
    EXPECT_EQ(folders.at("x;rm -rf ~.json"), "x_rm_-rf__");
    EXPECT_EQ(folders.at("scene-2.json"), "scene-2-2");
    EXPECT_EQ(folders.at("index.html.json"), "index.html-2");
    // Every shard gets the same folders: they come from the whole sorted list.
    EXPECT_EQ(rowFolders(scenes), folders);
}

TEST(RowFolders, SameNamesDotDotAndReportNamesStayInTheirOwnFolders) {
    const fs::path root = scratch("folders");
    const fs::path out = root / "reports" / "out";
    writeText(root / "a" / "scene.json", tinyScene(32));
    writeText(root / "b" / "scene.json", tinyScene(24));
    writeText(root / "c" / "...json", tinyScene(32));
    writeText(root / "c" / "index.html.json", tinyScene(32));
    fs::create_directories(out.parent_path());
    const auto r = runCli(
        "validate " + shellWord((root / "a").string()) + " " + shellWord((root / "b").string()) +
        " " + shellWord((root / "c").string()) + " -q --out " + shellWord(out.string()));
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_TRUE(fs::is_regular_file(out / "index.html"));
    const nlohmann::json report = readJson(out / "report.json");
    std::set<std::string> references;
    for (const auto& row : report["rows"]) {
        const std::string png = row["images"]["reference"];
        EXPECT_TRUE(references.insert(png).second) << png;
        EXPECT_NE(*fs::path(png).lexically_normal().begin(), "..") << png;
        EXPECT_TRUE(fs::exists(out / png)) << png;
    }
    EXPECT_EQ(references.size(), 4u);
    // The two scene.json rows show their own images (32 and 24 pixels wide).
    EXPECT_EQ(readImage(out / "scene/0/reference.png").width(), 32);
    EXPECT_EQ(readImage(out / "scene-2/0/reference.png").width(), 24);
    // Nothing was written beside the report but its lock.
    EXPECT_EQ(tree(out.parent_path()).count("reference.exr"), 0u);
    for (const std::string& entry : tree(out.parent_path()))
        EXPECT_TRUE(entry.rfind("out", 0) == 0 || entry == ".out.lock") << entry;
}

/// A one-scene report made by validate in `dir`.
void makeShard(const fs::path& scenes, const fs::path& dir) {
    const auto r =
        runCli("validate " + shellWord(scenes.string()) + " -q --out " + shellWord(dir.string()));
    ASSERT_EQ(r.status, 0) << r.out;
}

TEST(Merge, RefusesPathsOutsideTheShardLinksAndSpecialFiles) {
    const fs::path root = scratch("merge");
    writeText(root / "scenes" / "tiny.json", tinyScene());
    const fs::path shard = root / "shard", merged = root / "merged";
    makeShard(root / "scenes", shard);
    ASSERT_EQ(
        runCli("merge " + shellWord(shard.string()) + " -q --out " + shellWord(merged.string()))
            .status,
        0);
    const std::string original = readText(shard / "report.json");
    writeText(root / "secret.txt", "secret");
    const auto tamper = [&](const std::string& file) {
        nlohmann::json report = nlohmann::json::parse(original);
        report["rows"][0]["images"]["reference"] = file;
        writeText(shard / "report.json", report.dump());
    };
    const auto mergeFails = [&](const std::string& what) {
        const auto r = runCli("merge " + shellWord(shard.string()) + " -q --out " +
                              shellWord(merged.string()));
        EXPECT_EQ(r.status, 2) << what << ": " << r.out;
        EXPECT_FALSE(fs::exists(merged / "secret.txt")) << what;
        EXPECT_FALSE(fs::exists(root / "merged-secret")) << what;
        return r.out;
    };
    tamper("../secret.txt");
    EXPECT_NE(mergeFails("..").find("'..'"), std::string::npos);
    tamper((root / "secret.txt").string());
    EXPECT_NE(mergeFails("absolute").find("absolute"), std::string::npos);
    tamper("tiny/0/../../../merged-secret");
    mergeFails("climbing");
    tamper("report.json");
    mergeFails("the report's own file");
    // A link inside the shard, to a file outside it.
    tamper("tiny/0/link.png");
    fs::create_symlink(root / "secret.txt", shard / "tiny" / "0" / "link.png");
    EXPECT_NE(mergeFails("link").find("symbolic link"), std::string::npos);
    // A folder on the way that is a link.
    fs::create_directories(root / "elsewhere");
    writeText(root / "elsewhere" / "x.png", "x");
    fs::create_directory_symlink(root / "elsewhere", shard / "tiny" / "via");
    tamper("tiny/via/x.png");
    mergeFails("linked folder");
    // Rows not in the suite, and the same row twice.
    nlohmann::json report = nlohmann::json::parse(original);
    report["rows"][0]["sceneFile"] = "elsewhere/other.json";
    writeText(shard / "report.json", report.dump());
    mergeFails("not in the suite");
    report = nlohmann::json::parse(original);
    report["rows"].push_back(report["rows"][0]);
    writeText(shard / "report.json", report.dump());
    EXPECT_NE(mergeFails("twice").find("twice"), std::string::npos);
    // report.json as a FIFO (merge must not wait on it), a link to /dev/zero, a folder.
    fs::remove(shard / "report.json");
    ASSERT_EQ(::mkfifo((shard / "report.json").c_str(), 0644), 0);
    const auto start = std::chrono::steady_clock::now();
    mergeFails("fifo");
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20));
    fs::remove(shard / "report.json");
    fs::create_symlink("/dev/zero", shard / "report.json");
    mergeFails("/dev/zero");
    fs::remove(shard / "report.json");
    fs::create_directory(shard / "report.json");
    EXPECT_NE(mergeFails("folder").find("is a folder"), std::string::npos);
}

TEST(Merge, ChecksReportPathsPartByPart) {
    const fs::path shard = "shard";
    for (const char* bad : {"", "/etc/passwd", "a/../b", "..", "a//b", "./a", "a/.", "a/",
                            "index.html", "report.json/x"})
        EXPECT_THROW(checkReportPath(shard, bad), Error) << bad;
    for (const char* good : {"demo/0/reference.png", "_../0/x.exr", "a.b/c"})
        EXPECT_NO_THROW(checkReportPath(shard, good)) << good;
}

// --- 3. Outputs that are inputs ----------------------------------------------------------

TEST(Outputs, NoInputIsOverwritten) {
    const fs::path root = scratch("inputs");
    const fs::path scenes = root / "scenes";
    writeText(scenes / "tiny.json", tinyScene());
    writeText(scenes / "notes.txt", "the user's notes");
    const std::string sceneText = readText(scenes / "tiny.json");
    const std::set<std::string> before = tree(scenes);

    // --out is the scene folder.
    auto r = runCli("validate " + shellWord(scenes.string()) + " -q --out " +
                    shellWord(scenes.string()));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_EQ(tree(scenes), before);
    // --json is the scene file.
    const fs::path out = root / "out";
    r = runCli("validate " + shellWord(scenes.string()) + " -q --out " + shellWord(out.string()) +
               " --json " + shellWord((scenes / "tiny.json").string()));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("input"), std::string::npos) << r.out;
    EXPECT_EQ(readText(scenes / "tiny.json"), sceneText);
    // A folder that holds something else than a report.
    const fs::path other = root / "other";
    writeText(other / "keep.txt", "keep");
    r = runCli("validate " + shellWord(scenes.string()) + " -q --out " + shellWord(other.string()));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_EQ(readText(other / "keep.txt"), "keep");
    // merge s1 s2 --out s1.
    makeShard(scenes, out);
    const std::string shardReport = readText(out / "report.json");
    r = runCli("merge " + shellWord(out.string()) + " -q --out " + shellWord(out.string()));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_EQ(readText(out / "report.json"), shardReport);
}

// --- 4. A report is all or nothing -------------------------------------------------------

TEST(ReportFolder, ARerunReplacesTheReportWhole) {
    const fs::path root = scratch("whole");
    writeText(root / "scenes" / "a.json", tinyScene());
    writeText(root / "scenes" / "b.json", tinyScene());
    const fs::path out = root / "out";
    const std::string run = "validate " + shellWord((root / "scenes").string()) + " -q --out " +
                            shellWord(out.string());
    ASSERT_EQ(runCli(run).status, 0);
    ASSERT_TRUE(fs::exists(out / "b" / "0" / "reference.png"));
    ASSERT_EQ(runCli(run + " --only a").status, 0);
    // The new report has only a's rows, and only a's files: nothing of the old one is left.
    EXPECT_FALSE(fs::exists(out / "b"));
    EXPECT_TRUE(fs::exists(out / "a" / "0" / "reference.png"));
    for (const std::string& entry : tree(root))
        EXPECT_EQ(entry.find("partial"), std::string::npos) << entry;
}

TEST(ReportFolder, AFailedRunLeavesTheOldReportAsItWas) {
    const fs::path root = scratch("failed");
    const fs::path out = root / "out";
    writeText(root / "scenes" / "tiny.json", tinyScene());
    makeShard(root / "scenes", out);
    const std::string page = readText(out / "index.html");
    const std::set<std::string> files = tree(out);
    // The user keeps a mesh in the report folder, and a scene uses it: found only once the
    // scene is loaded, late in the run; the run refuses and the old report stays.
    fs::copy_file(fs::path(STENCILREF_SOURCE_DIR) / "scenes" / "meshes" / "pyramid.obj",
                  out / "pyramid.obj");
    writeText(root / "scenes2" / "uses.json",
              tinyScene(32, "", R"({"type": "obj", "path": "../out/pyramid.obj"})"));
    const auto r = runCli("validate " + shellWord((root / "scenes2").string()) + " -q --out " +
                          shellWord(out.string()));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("pyramid.obj"), std::string::npos) << r.out;
    EXPECT_EQ(readText(out / "index.html"), page);
    std::set<std::string> now = tree(out);
    now.erase("pyramid.obj");
    EXPECT_EQ(now, files);
}

TEST(ReportFolder, ASecondRunIntoTheSameFolderRefuses) {
    const fs::path root = scratch("lock");
    writeText(root / "scenes" / "tiny.json", tinyScene());
    fs::create_directories(root);
    // Another run holds the report's lock.
    const int fd = ::open((root / ".out.lock").c_str(), O_RDWR | O_CREAT, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    const auto r = runCli("validate " + shellWord((root / "scenes").string()) + " -q --out " +
                          shellWord((root / "out").string()));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("another run"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(root / "out"));
    ::close(fd);
    EXPECT_EQ(runCli("validate " + shellWord((root / "scenes").string()) + " -q --out " +
                     shellWord((root / "out").string()))
                  .status,
              0);
}

TEST(ReportFolder, CommitExchangesAndALeftPartialIsRemoved) {
    const fs::path root = scratch("folder-unit");
    const fs::path out = root / "out";
    {
        ReportFolder folder(out);
        writeText(folder.partial() / "report.json", "{}");
        writeText(folder.partial() / "old-row", "1");
        EXPECT_THROW(ReportFolder{out}, Error);  // locked
        EXPECT_THROW(folder.protectInput(out / "x" / "texture.png"), Error);
        EXPECT_THROW(folder.protectInput(out), Error);
        EXPECT_NO_THROW(folder.protectInput(root / "scenes"));
        EXPECT_NO_THROW(folder.protectInput(root / "out2"));
        folder.commit();
    }
    EXPECT_TRUE(fs::exists(out / "old-row"));
    // An interrupted run's partial folder is removed by the next run.
    fs::create_directories(root / ".out.partial-999999");
    {
        ReportFolder folder(out);
        writeText(folder.partial() / "report.json", "{}");
        folder.commit();
    }
    EXPECT_FALSE(fs::exists(out / "old-row"));
    EXPECT_TRUE(fs::exists(out / "report.json"));
    EXPECT_FALSE(fs::exists(root / ".out.partial-999999"));
    // A run that never commits leaves nothing.
    { ReportFolder folder(out); }
    EXPECT_TRUE(fs::exists(out / "report.json"));
    for (const std::string& entry : tree(root))
        EXPECT_EQ(entry.find("partial"), std::string::npos) << entry;
}

// A folder is replaced only when its report wrote everything in it: a report.json of the user's
// beside their own files, or a file added to a real report, is no licence to delete them.
TEST(ReportFolder, AFolderWithFilesItsReportDidNotWriteIsRefusedAndKept) {
    const fs::path root = scratch("foreign");
    writeText(root / "scenes" / "a.json", tinyScene());
    const fs::path project = root / "proj";
    writeText(project / "report.json", "{}");
    writeText(project / "thesis.tex", "x");
    const std::string scenes = shellWord((root / "scenes").string());
    auto r = runCli("validate " + scenes + " -q --out " + shellWord(project.string()));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("proj"), std::string::npos) << r.out;
    EXPECT_EQ(readText(project / "thesis.tex"), "x");
    // A real report, with a file of the user's added later inside a row folder.
    const fs::path out = root / "out";
    ASSERT_EQ(runCli("validate " + scenes + " -q --out " + shellWord(out.string())).status, 0);
    ASSERT_TRUE(fs::exists(out / kReportManifest));
    writeText(out / "a" / "notes.txt", "mine");
    r = runCli("validate " + scenes + " -q --out " + shellWord(out.string()));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("a/notes.txt"), std::string::npos) << r.out;
    EXPECT_EQ(readText(out / "a" / "notes.txt"), "mine");
    fs::remove(out / "a" / "notes.txt");
    EXPECT_EQ(runCli("validate " + scenes + " -q --out " + shellWord(out.string())).status, 0);
}

// Only the partial folders of runs (`.NAME.partial-PID`) are removed, and a refused --out leaves
// no lock file beside it.
TEST(ReportFolder, OnlyPartialFoldersAreRemovedAndARefusalLeavesNoLock) {
    const fs::path root = scratch("partial-names");
    writeText(root / ".out.partial-backup" / "notes.txt", "x");
    writeText(root / ".out.partial-12.old" / "x", "old");
    { ReportFolder folder(root / "out"); }
    EXPECT_EQ(readText(root / ".out.partial-backup" / "notes.txt"), "x");
    EXPECT_FALSE(fs::exists(root / ".out.partial-12.old"));
    writeText(root / "scene.json", tinyScene());
    EXPECT_THROW(ReportFolder{root / "scene.json"}, Error);
    EXPECT_FALSE(fs::exists(root / ".scene.json.lock"));
}

// A report writer's error names the user's folder, not the partial one it writes into.
TEST(ReportFolder, ErrorsNameTheReportFolderNotThePartialOne) {
    const fs::path root = scratch("located");
    ReportFolder folder(root / "out");
    const Error e = folder.located(
        Error((folder.partial() / "a" / "report.json").string(), "/rows", "cannot write the file"));
    EXPECT_EQ(e.file(), (root / "out" / "a" / "report.json").string());
    EXPECT_EQ(e.location(), "/rows");
    const Error other = folder.located(Error("scene.json", "bad"));
    EXPECT_EQ(other.file(), "scene.json");
}

// --- 5. Full disks -----------------------------------------------------------------------

/// A 64 KiB tmpfs at `dir`, unmounted at the end; skips the test where mounting is not allowed.
class SmallDisk {
public:
    explicit SmallDisk(const fs::path& dir) : m_dir(dir) {
        fs::create_directories(dir);
        m_mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=64k") == 0;
    }
    ~SmallDisk() {
        if (m_mounted) ::umount(m_dir.c_str());
    }
    bool mounted() const { return m_mounted; }

private:
    fs::path m_dir;
    bool m_mounted = false;
};

// A full disk: trace and raster must fail with the OS's reason, naming the user's file, and keep
// the previous one (the PNG writer checks every libpng and stdio call). Needs root to mount the
// small tmpfs; skipped elsewhere.
TEST(FullDisk, PngOutputsSayNoSpaceAndKeepThePreviousFile) {
    const fs::path root = scratch("full");
    const SmallDisk disk(root / "disk");
    if (!disk.mounted()) GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
    const fs::path scene = root / "big.json";
    writeText(scene, tinyScene(400));
    // The previous output, then the disk filled to the last block.
    writeText(root / "disk" / "old.png", "previous");
    {
        std::ofstream fill(root / "disk" / "fill", std::ios::binary);
        const std::string block(4096, 'x');
        for (int k = 0; k < 64 && fill; ++k) fill << block;
    }
    for (const char* command : {"trace", "raster"}) {
        const auto r = runCli(std::string(command) + " " + shellWord(scene.string()) + " -o " +
                              shellWord((root / "disk" / "old.png").string()));
        EXPECT_EQ(r.status, 2) << command << ": " << r.out;
        EXPECT_NE(r.out.find("No space left on device"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("old.png"), std::string::npos) << r.out;
        EXPECT_EQ(readText(root / "disk" / "old.png"), "previous") << command;
    }
}

// Text outputs (--json, export) on a full disk say why, naming the user's file.
TEST(FullDisk, TextOutputsSayNoSpace) {
    const fs::path root = scratch("full-text");
    const SmallDisk disk(root / "disk");
    if (!disk.mounted()) GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
    const fs::path scene = root / "s.json";
    writeText(scene, tinyScene());
    {
        std::ofstream fill(root / "disk" / "fill", std::ios::binary);
        const std::string block(4096, 'x');
        for (int k = 0; k < 64 && fill; ++k) fill << block;
    }
    for (const std::string& command : {"info " + shellWord(scene.string()) + " --json " +
                                           shellWord((root / "disk" / "i.json").string()),
                                       "export " + shellWord(scene.string()) + " -o " +
                                           shellWord((root / "disk" / "e.gltf").string())}) {
        const auto r = runCli(command);
        EXPECT_EQ(r.status, 2) << command << ": " << r.out;
        EXPECT_NE(r.out.find("No space left on device"), std::string::npos) << r.out;
        EXPECT_EQ(r.out.find(".stencilref-"), std::string::npos) << r.out;
    }
}

TEST(FullDisk, JsonToAFullStdoutIsAnError) {
    const fs::path root = scratch("full-stdout");
    writeText(root / "scenes" / "tiny.json", tinyScene());
    const auto r =
        testing::runCliStreams("validate " + shellWord((root / "scenes").string()) + " --out " +
                               shellWord((root / "out").string()) + " --json - >/dev/full");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("stdout: cannot write: No space left on device"), std::string::npos)
        << r.err;
}

// --- 6. False passes and wrong verdicts --------------------------------------------------

TEST(NameFilter, OnlyThatKeepsNothingIsAnErrorAndSeveralGlobsWork) {
    const fs::path root = scratch("only");
    writeText(root / "scenes" / "alpha.json", tinyScene());
    writeText(root / "scenes" / "beta.json", tinyScene());
    writeText(root / "scenes" / "gamma.json", tinyScene());
    const std::string run = "validate " + shellWord((root / "scenes").string()) + " -q --out " +
                            shellWord((root / "out").string());
    for (const char* only : {"''", "nomatch", "alpha.json", "Alpha"}) {
        const auto r = runCli(run + " --only " + only);
        EXPECT_EQ(r.status, 2) << only << ": " << r.out;
    }
    const auto rows = [&](const std::string& args) {
        const auto r = runCli(run + " " + args);
        EXPECT_EQ(r.status, 0) << args << ": " << r.out;
        std::set<std::string> names;
        const nlohmann::json report = readJson(root / "out" / "report.json");
        for (const auto& row : report["rows"]) names.insert(row["scene"].get<std::string>());
        return names;
    };
    EXPECT_EQ(rows("--only alpha --only 'g*'"), (std::set<std::string>{"alpha", "gamma"}));
    EXPECT_EQ(rows("--exclude alpha --exclude gamma"), std::set<std::string>{"beta"});
    EXPECT_EQ(rows("--only '*a' --exclude beta"), (std::set<std::string>{"alpha", "gamma"}));
    // Every scene excluded: nothing to run is an error too.
    EXPECT_EQ(runCli(run + " --exclude '*'").status, 2);
}

TEST(Judge, ARowCompareFailsOnTheSharedBudgetCannotPass) {
    // 10000 pixels, fail percentage 1 % = 100 pixels: reflection_mismatch 60 and other 60 are
    // each within it, together over it; compare's verdict fails.
    compare::CompareResult result;
    result.metrics.pixels = 10000;
    result.diagnosis.ran = true;
    for (int k = 1; k <= compare::kClassCount; ++k)
        result.diagnosis.classes[k - 1].cls = compare::ArtifactClass(k);
    const auto set = [&](compare::ArtifactClass cls, std::size_t n) {
        result.diagnosis.classes[std::size_t(cls) - 1].pixels = n;
    };
    set(compare::ArtifactClass::MirrorLeak, 5);
    set(compare::ArtifactClass::ReflectionMismatch, 60);
    set(compare::ArtifactClass::Other, 60);
    result.status = compare::Status::Fail;
    compare::CompareConfig config;
    config.failPercent = 1.0;
    ASSERT_TRUE(compare::sharedBudgetFails(result, config));

    VariantExpectation leak;
    leak.variant = "naive";
    leak.classes = {"mirror_leak"};
    Row row;
    row.classes = detail::classCounts(result, config, leak);
    detail::judge(row, leak, result, config);
    EXPECT_EQ(row.status, RowStatus::Fail);
    EXPECT_NE(row.message.find("together"), std::string::npos) << row.message;
    // It names the two classes that have pixels, not missing_shadow, which has none.
    EXPECT_NE(row.message.find("reflection_mismatch (60) and other (60) together (120 px, over "
                               "their shared budget)"),
              std::string::npos)
        << row.message;
    EXPECT_EQ(row.message.find("missing_shadow"), std::string::npos) << row.message;

    // Listing one of the three accounts for the shared budget.
    VariantExpectation both = leak;
    both.classes = {"mirror_leak", "reflection_mismatch"};
    set(compare::ArtifactClass::ReflectionMismatch, 200);
    Row listed;
    listed.classes = detail::classCounts(result, config, both);
    detail::judge(listed, both, result, config);
    EXPECT_EQ(listed.status, RowStatus::Pass) << listed.message;

    // Within the shared budget, nothing changes: mirror_leak alone is caught.
    set(compare::ArtifactClass::ReflectionMismatch, 10);
    set(compare::ArtifactClass::Other, 10);
    Row within;
    within.classes = detail::classCounts(result, config, leak);
    detail::judge(within, leak, result, config);
    EXPECT_EQ(within.status, RowStatus::Pass) << within.message;
}

TEST(Goldens, AnUnreadableGoldenIsAnErrorAndAnUpdateThatWroteNothingToo) {
    const fs::path root = scratch("goldens");
    writeText(root / "scenes" / "tiny.json", tinyScene());
    writeText(root / "goldens" / "tiny.0.exr", "not an EXR");
    const std::string run = "validate " + shellWord((root / "scenes").string()) + " --out " +
                            shellWord((root / "out").string()) + " --goldens " +
                            shellWord((root / "goldens").string());
    auto r = runCli(run + " --check-goldens");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("0 exact, 0 tolerant, 1 error"), std::string::npos) << r.out;
    // A scene that cannot be loaded renders no reference: no golden is written.
    writeText(root / "broken" / "tiny.json", "{\"camera\": 1}");
    r = runCli("validate " + shellWord((root / "broken").string()) + " --out " +
               shellWord((root / "out").string()) + " --goldens " +
               shellWord((root / "goldens").string()) + " --update-goldens");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_EQ(r.out.find("goldens updated"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("no golden was written"), std::string::npos) << r.out;
    EXPECT_EQ(readText(root / "goldens" / "tiny.0.exr"), "not an EXR");
}

// --- 7. Crashes and hangs ----------------------------------------------------------------

TEST(Glob, LongAndStarryPatternsNeitherOverflowNorBacktrack) {
    EXPECT_FALSE(globMatch(std::string(100000, '*'), "demo"));  // over the limit: no match
    EXPECT_THROW(checkGlob("--only", std::string(100000, '*')), Error);
    EXPECT_THROW(checkGlob("--only", ""), Error);
    EXPECT_NO_THROW(checkGlob("--only", std::string(kMaxGlobLength, '*')));
    EXPECT_TRUE(globMatch(std::string(kMaxGlobLength, '*'), "demo"));
    std::string starry;
    for (int k = 0; k < 30; ++k) starry += "*a";
    starry += "*b";
    const auto start = std::chrono::steady_clock::now();
    EXPECT_FALSE(globMatch(starry, std::string(255, 'a')));
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
    EXPECT_TRUE(globMatch("\\*", "*"));  // fnmatch's quoting
    EXPECT_FALSE(globMatch("\\*", "x"));
}

// --- 8. Text that breaks its format ------------------------------------------------------

TEST(Text, NoncharactersLeaveXmlAndEscapesAndLinksLeaveMarkdown) {
    const std::string xml = detail::xmlEscape(
        "a\xEF\xBF\xBE"
        "b\xEF\xBF\xBF"
        "c");
    EXPECT_EQ(xml,
              "a\xEF\xBF\xBD"
              "b\xEF\xBF\xBD"
              "c");
    const std::string md = detail::markdownCell(
        "\x1b[31mred ![img](http://x/y.png) [link](https://z) www.w.org a@b.c");
    EXPECT_EQ(md.find('\x1b'), std::string::npos) << md;
    EXPECT_NE(md.find("\\x1b"), std::string::npos) << md;
    EXPECT_EQ(md.find("!["), std::string::npos) << md;
    EXPECT_EQ(md.find(" [link"), std::string::npos) << md;
    EXPECT_EQ(md.find("://"), std::string::npos) << md;
    EXPECT_EQ(md.find("www."), std::string::npos) << md;
}

TEST(Text, TheSummaryLineEscapesTheSlowestScenesName) {
    const fs::path root = scratch("summary");
    writeText(root / "scenes" / "evil\x1b]0;title\x07\n.json", tinyScene());
    const auto r = runCli("validate " + shellWord((root / "scenes").string()) + " --out " +
                          shellWord((root / "out").string()));
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find('\x07'), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("slowest scene evil\\x1b]0;title\\x07\\n"), std::string::npos) << r.out;
    EXPECT_EQ(readText(root / "out" / "summary.md").find('\x1b'), std::string::npos);
}

TEST(Text, NonUtf8FileNamesKeepJsonOutputsAndMergeWorking) {
    const fs::path root = scratch("latin1");
    const fs::path scene = root / "scenes" / "caf\xe9.json";  // Latin-1, not UTF-8
    const std::string refName = std::string("r\xe9") + "f.exr";
    writeText(scene, tinyScene());
    auto r = runCli("info " + shellWord(scene.string()) + " --json -");
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_TRUE(nlohmann::json::accept(r.out)) << r.out;
    r = runCli("raster " + shellWord(scene.string()) + " -o " +
               shellWord((root / "t\xe9st.exr").string()) + " --json -");
    EXPECT_EQ(r.status, 0) << r.out;
    r = runCli("trace " + shellWord(scene.string()) + " -o " +
               shellWord((root / refName).string()) + " --json -");
    EXPECT_EQ(r.status, 0) << r.out;
    r = runCli("compare " + shellWord((root / refName).string()) + " " +
               shellWord((root / "t\xe9st.exr").string()) + " --json -");
    EXPECT_NE(r.status, 2) << r.out;
    r = runCli("validate " + shellWord((root / "scenes").string()) + " -q --out " +
               shellWord((root / "out").string()));
    EXPECT_EQ(r.status, 0) << r.out;
    r = runCli("merge " + shellWord((root / "out").string()) + " -q --out " +
               shellWord((root / "merged").string()));
    EXPECT_EQ(r.status, 0) << r.out;
}

// --- validate --test DIR that guides ---------------------------------------------------------

TEST(TestImages, UnusedFilesAreNamedMissingScenesCanBeSkippedAndRowsNameTheirFile) {
    const fs::path root = scratch("test-dir");
    const fs::path scenes = root / "scenes", images = root / "images", out = root / "out";
    writeText(scenes / "drawn.json", tinyScene());
    writeText(scenes / "undrawn.json", tinyScene());
    fs::create_directories(images);
    ASSERT_EQ(runCli("raster " + shellWord((scenes / "drawn.json").string()) + " -o " +
                     shellWord((images / "drawn.png").string()))
                  .status,
              0);
    writeText(images / "drawn.naiv.png", "a misspelled variant");
    writeText(images / "notes.txt", "not an image of any scene");
    const std::string run = "validate " + shellWord(scenes.string()) + " -q --test " +
                            shellWord(images.string()) + " --out " + shellWord(out.string());
    auto r = runCli(run);
    EXPECT_EQ(r.status, 2) << r.out;  // undrawn has no image
    r = runCli(run + " --missing skip");
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("drawn.naiv.png: matches no scene"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("notes.txt: matches no scene"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("drawn.png:"), std::string::npos) << r.out;
    const nlohmann::json report = readJson(out / "report.json");
    ASSERT_EQ(report["rows"].size(), 2u);
    std::map<std::string, nlohmann::json> rows;
    for (const auto& row : report["rows"]) rows[row["scene"]] = row;
    EXPECT_EQ(rows["undrawn"]["status"], "skip");
    EXPECT_EQ(rows["drawn"]["status"], "pass");
    // The row names the file it judged, relative to the report.
    bool named = false;
    for (const auto& command : rows["drawn"]["commands"])
        named =
            named || command.get<std::string>() == "# the image under test: ../images/drawn.png";
    EXPECT_TRUE(named) << rows["drawn"]["commands"].dump();
    const std::string junit = readText(out / "junit.xml");
    EXPECT_NE(junit.find("skipped=\"1\""), std::string::npos) << junit;
    EXPECT_NE(junit.find("<skipped message="), std::string::npos) << junit;
    // A merge of the report keeps the skipped row.
    r = runCli("merge " + shellWord(out.string()) + " -q --out " +
               shellWord((root / "merged").string()));
    EXPECT_EQ(r.status, 0) << r.out;
}

// An image under test is read as compare reads a file: only the channels the comparison uses,
// so that a file of many extra channels costs what its compared ones cost. The report's copy of
// it shows what was read.
TEST(TestImages, OnlyTheChannelsTheComparisonUsesAreRead) {
    const fs::path root = scratch("test-channels");
    const fs::path scenes = root / "scenes", images = root / "images", out = root / "out";
    writeText(scenes / "s.json", tinyScene());
    fs::create_directories(images);
    ASSERT_EQ(runCli("raster " + shellWord((scenes / "s.json").string()) + " -o " +
                     shellWord((images / "s.exr").string()))
                  .status,
              0);
    Image image = readImage(images / "s.exr");
    for (int k = 0; k < 3; ++k) image.addChannel("extra" + std::to_string(k));
    writeImage(image, images / "s.exr");
    const auto r = runCli("validate " + shellWord(scenes.string()) + " -q --test " +
                          shellWord(images.string()) + " --out " + shellWord(out.string()));
    EXPECT_EQ(r.status, 0) << r.out;
    const std::vector<std::string> copied =
        readImage(out / "s" / "0" / "test.stencil.exr").channelNames();
    EXPECT_EQ(std::count(copied.begin(), copied.end(), "extra0"), 0);
    EXPECT_EQ(std::count(copied.begin(), copied.end(), aov::kShadow), 1);
}

// --- Also: --quiet everywhere ------------------------------------------------------------

TEST(Quiet, EverySubcommandThatPrintsASummaryTakesQ) {
    const fs::path root = scratch("quiet");
    writeText(root / "scenes" / "tiny.json", tinyScene());
    const std::string scene = shellWord((root / "scenes" / "tiny.json").string());
    auto r = runCli("trace " + scene + " -q -o " + shellWord((root / "ref.exr").string()));
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(r.out, "");
    r = runCli("raster " + scene + " -q -o " + shellWord((root / "test.exr").string()));
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(r.out, "");
    r = runCli("compare " + shellWord((root / "ref.exr").string()) + " " +
               shellWord((root / "test.exr").string()) + " -q");
    EXPECT_NE(r.status, 2) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    r = runCli("validate " + shellWord((root / "scenes").string()) + " -q --out " +
               shellWord((root / "out").string()));
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(r.out, "");
    r = runCli("merge " + shellWord((root / "out").string()) + " -q --out " +
               shellWord((root / "merged").string()));
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(r.out, "");
}

// --- Also: subfolders ----------------------------------------------------------------------

TEST(Scenes, SubfoldersAreSearchedWithRecursiveAndNamedWithout) {
    const fs::path root = scratch("recursive");
    writeText(root / "scenes" / "sub" / "deeper" / "tiny.json", tinyScene());
    try {
        listScenes({root / "scenes"});
        ADD_FAILURE() << "no scene found should throw";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("--recursive"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("sub"), std::string::npos) << e.what();
    }
    const auto scenes = listScenes({root / "scenes"}, true);
    ASSERT_EQ(scenes.size(), 1u);
    EXPECT_EQ(scenes[0].filename(), "tiny.json");
}

}  // namespace
}  // namespace stencilref::validate
