// report.json: written with nlohmann's to_json, read back with every value checked and located
// by its JSON pointer; and the merge of shard reports.

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "compare/compare.h"
#include "core/error.h"
#include "validate/report.h"

namespace stencilref::validate {

using nlohmann::json;

namespace {

/// A value that does not apply (an empty string) is null.
json nullIfEmpty(const std::string& text) { return text.empty() ? json(nullptr) : json(text); }

/// Compare's classes in order with their class-map colours ("#rrggbb").
json legendJson() {
    json legend = json::array();
    for (int i = 1; i <= compare::kClassCount; ++i) {
        const auto cls = static_cast<compare::ArtifactClass>(i);
        const auto c = compare::classColour(cls);
        legend.push_back({{"name", compare::className(cls)},
                          {"colour", fmt::format("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])}});
    }
    return legend;
}

}  // namespace

void to_json(json& j, const ClassCount& c) {
    j = {{"name", c.name}, {"pixels", c.pixels}, {"fails", c.fails}, {"expected", c.expected}};
    j["box"] =
        c.box ? json{{"x0", c.box->x0}, {"y0", c.box->y0}, {"x1", c.box->x1}, {"y1", c.box->y1}}
              : json(nullptr);
}

void to_json(json& j, const RowMetrics& m) {
    j = {{"meanError", m.meanError},
         {"maxError", m.maxError},
         {"maxX", m.maxX},
         {"maxY", m.maxY},
         {"rmse", m.rmse},
         {"psnr", m.psnr ? json(*m.psnr) : json(nullptr)},
         {"p99", m.p99},
         {"pixels", m.pixels},
         {"pixelsOverWarn", m.pixelsOverWarn},
         {"pixelsOverFail", m.pixelsOverFail}};
}

void to_json(json& j, const RowImages& i) {
    j = {{"reference", nullIfEmpty(i.reference)},
         {"test", nullIfEmpty(i.test)},
         {"diff", nullIfEmpty(i.diff)},
         {"classes", nullIfEmpty(i.classes)},
         {"referenceExr", nullIfEmpty(i.referenceExr)},
         {"testExr", nullIfEmpty(i.testExr)},
         {"thumbnails",
          {{"reference", nullIfEmpty(i.referenceThumb)},
           {"test", nullIfEmpty(i.testThumb)},
           {"diff", nullIfEmpty(i.diffThumb)},
           {"classes", nullIfEmpty(i.classesThumb)}}},
         {"previews",
          {{"reference", nullIfEmpty(i.referencePreview)},
           {"test", nullIfEmpty(i.testPreview)},
           {"diff", nullIfEmpty(i.diffPreview)},
           {"classes", nullIfEmpty(i.classesPreview)}}},
         {"width", i.width},
         {"height", i.height},
         {"diffScale", i.diffScale}};
}

void to_json(json& j, const Row& r) {
    j = {{"scene", r.scene},
         {"sceneFile", r.sceneFile},
         {"set", r.set},
         {"reference", r.reference},
         {"variant", r.variant},
         {"expected", r.expected},
         {"status", rowStatusName(r.status)},
         {"verdict", nullIfEmpty(r.verdict)},
         {"reason", nullIfEmpty(r.reason)},
         {"message", nullIfEmpty(r.message)},
         {"classes", r.classes},
         {"metrics", r.metrics},
         {"images", r.images},
         {"commands", r.commands},
         {"seconds", r.seconds}};
}

void to_json(json& j, const GoldenCheck& g) {
    j = {{"scene", g.scene},
         {"set", g.set},
         {"exact", g.exact},
         {"why", nullIfEmpty(g.why)},
         {"status", rowStatusName(g.status)},
         {"message", nullIfEmpty(g.message)}};
}

void to_json(json& j, const ReportSettings& s) {
    j = {{"toolVersion", s.toolVersion},
         {"spp", s.spp},
         {"testMode", s.testMode},
         {"shard", nullIfEmpty(s.shard)},
         {"scenes", s.scenes}};
}

void to_json(json& j, const Environment& e) {
    j = {{"cpu", e.cpu},
         {"isa", e.isa},
         {"embreeVersion", e.embreeVersion},
         {"mesaVersion", e.mesaVersion},
         {"llvmVersion", e.llvmVersion},
         {"glRenderer", e.glRenderer},
         {"openImageIOVersion", e.openImageIOVersion}};
}

void to_json(json& j, const Report& r) {
    j = {{"schemaVersion", r.schemaVersion},
         {"status", rowStatusName(r.status())},
         {"exitCode", r.exitCode()},
         {"settings", r.settings},
         {"environment", r.environment},
         {"rows", r.rows},
         {"goldens", r.goldens},
         {"goldensUpdated", r.goldensUpdated},
         {"totalSeconds", r.totalSeconds},
         {"cpuSeconds", r.cpuSeconds},
         {"slowestScene", nullIfEmpty(r.slowestScene)},
         {"slowestSeconds", r.slowestSeconds},
         {"legend", legendJson()}};
}

std::string reportJson(const Report& report) {
    return json(report).dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

namespace {

/// A JSON value being read and where it is: its file and JSON pointer. Every accessor throws
/// stencilref::Error naming both when the value is missing or of the wrong type.
class Node {
public:
    Node(const json& value, const std::string& file, std::string pointer)
        : m_value(value), m_file(file), m_pointer(std::move(pointer)) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw Error(m_file, m_pointer.empty() ? "/" : m_pointer, what);
    }
    /// Whether the object has `key` (for the keys added to schema 1 after its first release,
    /// which older files lack).
    bool has(const char* key) const { return m_value.is_object() && m_value.contains(key); }
    Node operator[](const char* key) const {
        if (!m_value.is_object()) fail("expected an object, got " + shown());
        const auto it = m_value.find(key);
        const std::string pointer = m_pointer + "/" + key;
        if (it == m_value.end()) throw Error(m_file, pointer, "missing");
        return Node(*it, m_file, pointer);
    }
    std::vector<Node> items() const {
        if (!m_value.is_array()) fail("expected an array, got " + shown());
        std::vector<Node> out;
        for (std::size_t i = 0; i < m_value.size(); ++i)
            out.emplace_back(m_value[i], m_file, fmt::format("{}/{}", m_pointer, i));
        return out;
    }
    std::string text() const {
        if (!m_value.is_string()) fail("expected a string, got " + shown());
        return m_value.get<std::string>();
    }
    bool isNull() const { return m_value.is_null(); }
    /// A string, or null for empty.
    std::string textOrNull() const { return m_value.is_null() ? std::string() : text(); }
    bool flag() const {
        if (!m_value.is_boolean()) fail("expected true or false, got " + shown());
        return m_value.get<bool>();
    }
    double number() const {
        if (!m_value.is_number()) fail("expected a number, got " + shown());
        return m_value.get<double>();
    }
    std::optional<double> numberOrNull() const {
        return m_value.is_null() ? std::nullopt : std::optional<double>(number());
    }
    int integer() const {
        if (!m_value.is_number_integer()) fail("expected an integer, got " + shown());
        const auto v = m_value.get<long long>();
        if (v < -2147483647LL || v > 2147483647LL) fail("integer out of range: " + shown());
        return static_cast<int>(v);
    }
    std::size_t count() const {
        if (!m_value.is_number_unsigned()) fail("expected a non-negative integer, got " + shown());
        return m_value.get<std::size_t>();
    }
    RowStatus status() const {
        const std::string name = text();
        for (const RowStatus s :
             {RowStatus::Pass, RowStatus::Skip, RowStatus::Fail, RowStatus::Error})
            if (name == rowStatusName(s)) return s;
        fail(fmt::format("expected \"pass\", \"fail\" or \"error\", got {}", shown()));
    }
    std::vector<std::string> texts() const {
        std::vector<std::string> out;
        for (const Node& item : items()) out.push_back(item.text());
        return out;
    }

private:
    std::string shown() const {
        std::string dump = m_value.dump(-1, ' ', false, json::error_handler_t::replace);
        return dump.size() > 60 ? dump.substr(0, 57) + "..." : dump;
    }

    const json& m_value;
    const std::string& m_file;
    std::string m_pointer;
};

ClassCount readClass(const Node& n) {
    ClassCount c{n["name"].text(), n["pixels"].count(), n["fails"].flag(), n["expected"].flag(),
                 std::nullopt};
    if (n.has("box") && !n["box"].isNull()) {
        const Node box = n["box"];
        c.box = PixelBox{box["x0"].integer(), box["y0"].integer(), box["x1"].integer(),
                         box["y1"].integer()};
    }
    return c;
}

RowMetrics readMetrics(const Node& n) {
    RowMetrics m;
    m.meanError = n["meanError"].number();
    m.maxError = n["maxError"].number();
    m.maxX = n["maxX"].integer();
    m.maxY = n["maxY"].integer();
    m.rmse = n["rmse"].number();
    m.psnr = n["psnr"].numberOrNull();
    m.p99 = n["p99"].number();
    m.pixels = n["pixels"].count();
    m.pixelsOverWarn = n["pixelsOverWarn"].count();
    m.pixelsOverFail = n["pixelsOverFail"].count();
    return m;
}

RowImages readImages(const Node& n) {
    RowImages i;
    i.reference = n["reference"].textOrNull();
    i.test = n["test"].textOrNull();
    i.diff = n["diff"].textOrNull();
    i.classes = n["classes"].textOrNull();
    i.referenceExr = n["referenceExr"].textOrNull();
    i.testExr = n["testExr"].textOrNull();
    if (n.has("thumbnails")) {
        const Node t = n["thumbnails"];
        i.referenceThumb = t["reference"].textOrNull();
        i.testThumb = t["test"].textOrNull();
        i.diffThumb = t["diff"].textOrNull();
        i.classesThumb = t["classes"].textOrNull();
    }
    if (n.has("previews")) {
        const Node p = n["previews"];
        i.referencePreview = p["reference"].textOrNull();
        i.testPreview = p["test"].textOrNull();
        i.diffPreview = p["diff"].textOrNull();
        i.classesPreview = p["classes"].textOrNull();
    }
    if (n.has("width")) i.width = n["width"].integer();
    if (n.has("height")) i.height = n["height"].integer();
    if (n.has("diffScale")) i.diffScale = n["diffScale"].number();
    return i;
}

Row readRow(const Node& n) {
    Row r;
    r.scene = n["scene"].text();
    r.sceneFile = n["sceneFile"].text();
    r.set = n["set"].integer();
    r.reference = n["reference"].text();
    r.variant = n["variant"].text();
    r.expected = n["expected"].text();
    r.status = n["status"].status();
    r.verdict = n["verdict"].textOrNull();
    r.reason = n["reason"].textOrNull();
    r.message = n["message"].textOrNull();
    for (const Node& c : n["classes"].items()) r.classes.push_back(readClass(c));
    r.metrics = readMetrics(n["metrics"]);
    r.images = readImages(n["images"]);
    r.commands = n["commands"].texts();
    r.seconds = n["seconds"].number();
    return r;
}

GoldenCheck readGolden(const Node& n) {
    return {n["scene"].text(),     n["set"].integer(),   n["exact"].flag(),
            n["why"].textOrNull(), n["status"].status(), n["message"].textOrNull()};
}

ReportSettings readSettings(const Node& n) {
    return {n["toolVersion"].text(), n["spp"].integer(), n["testMode"].flag(),
            n["shard"].textOrNull(), n["scenes"].texts()};
}

Environment readEnvironment(const Node& n) {
    return {n["cpu"].text(),
            n["isa"].text(),
            n["embreeVersion"].text(),
            n["mesaVersion"].text(),
            n["llvmVersion"].text(),
            n["glRenderer"].text(),
            n["openImageIOVersion"].text()};
}

Report readReport(const Node& n) {
    Report r;
    r.schemaVersion = n["schemaVersion"].integer();
    if (r.schemaVersion != kReportSchemaVersion)
        n["schemaVersion"].fail(fmt::format("schema version {}, this stencilref reads version {}",
                                            r.schemaVersion, kReportSchemaVersion));
    r.settings = readSettings(n["settings"]);
    r.environment = readEnvironment(n["environment"]);
    for (const Node& row : n["rows"].items()) r.rows.push_back(readRow(row));
    for (const Node& golden : n["goldens"].items()) r.goldens.push_back(readGolden(golden));
    r.goldensUpdated = n["goldensUpdated"].flag();
    r.totalSeconds = n["totalSeconds"].number();
    r.cpuSeconds = n["cpuSeconds"].number();
    r.slowestScene = n["slowestScene"].textOrNull();
    r.slowestSeconds = n["slowestSeconds"].number();
    return r;
}

std::string readText(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path.string(), "cannot open");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw Error(path.string(), "cannot read");
    return text.str();
}

/// The line and column of byte `offset` (1-based) of `text`.
std::string lineColumn(const std::string& text, std::size_t offset) {
    offset = std::min(offset, text.size());
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i + 1 < offset; ++i) {
        if (text[i] == '\n')
            ++line, column = 1;
        else
            ++column;
    }
    return fmt::format("line {}, column {}", line, column);
}

}  // namespace

Report readReportJson(const std::filesystem::path& path) {
    const std::string file = path.string();
    const std::string text = readText(path);
    json root;
    try {
        // Every later walk over the document (the values that errors show are dumped
        // recursively) goes as deep as the file nests: refuse nesting no report has while
        // parsing, which nlohmann does without recursion.
        root = json::parse(text, [&](int depth, json::parse_event_t event, json&) {
            if ((event == json::parse_event_t::object_start ||
                 event == json::parse_event_t::array_start) &&
                depth >= kMaxReportJsonDepth)
                throw Error(file,
                            fmt::format("JSON nested deeper than {} levels", kMaxReportJsonDepth));
            return true;
        });
    } catch (const json::parse_error& e) {
        throw Error(file, lineColumn(text, e.byte), "not valid JSON");
    } catch (const json::exception& e) {
        throw Error(file, std::string("not valid JSON: ") + e.what());
    }
    return readReport(Node(root, file, ""));
}

namespace {

/// A shard's name in messages: its "i/n", or its place in the list.
std::string shardName(const Report& shard, std::size_t index) {
    return shard.settings.shard.empty() ? fmt::format("report {}", index + 1)
                                        : "shard " + shard.settings.shard;
}

void checkSameSettings(const std::vector<Report>& shards) {
    const ReportSettings& first = shards.front().settings;
    for (std::size_t i = 1; i < shards.size(); ++i) {
        const ReportSettings& s = shards[i].settings;
        const auto differs = [&](const char* what, const std::string& a, const std::string& b) {
            throw Error({}, fmt::format("merge: {} has {} {}, {} has {}", shardName(shards[i], i),
                                        what, b, shardName(shards.front(), 0), a));
        };
        if (s.toolVersion != first.toolVersion)
            differs("tool version", first.toolVersion, s.toolVersion);
        if (s.spp != first.spp) differs("spp", std::to_string(first.spp), std::to_string(s.spp));
        if (s.testMode != first.testMode)
            differs("--test", first.testMode ? "on" : "off", s.testMode ? "on" : "off");
        if (s.scenes != first.scenes)
            differs("another suite:", fmt::format("{} scenes", first.scenes.size()),
                    fmt::format("{} scenes", s.scenes.size()));
    }
}

/// Every scene file of the suite, in exactly one shard.
void checkCoverage(const std::vector<Report>& shards) {
    std::map<std::string, std::size_t> owner;
    const std::vector<std::string>& suite = shards.front().settings.scenes;
    for (std::size_t i = 0; i < shards.size(); ++i) {
        std::set<std::string> mine;
        std::set<std::tuple<std::string, int, std::string>> rows;
        for (const Row& row : shards[i].rows) {
            if (std::find(suite.begin(), suite.end(), row.sceneFile) == suite.end())
                throw Error({}, fmt::format("merge: {} has a row of scene {}, which is not in the "
                                            "suite",
                                            shardName(shards[i], i), row.sceneFile));
            if (!rows.emplace(row.sceneFile, row.set, row.variant).second)
                throw Error(
                    {}, fmt::format("merge: {} has the row {} [{}] {} twice",
                                    shardName(shards[i], i), row.sceneFile, row.set, row.variant));
            mine.insert(row.sceneFile);
        }
        for (const std::string& scene : mine) {
            const auto [it, fresh] = owner.emplace(scene, i);
            if (!fresh)
                throw Error({}, fmt::format("merge: scene {} is in both {} and {}", scene,
                                            shardName(shards[it->second], it->second),
                                            shardName(shards[i], i)));
        }
    }
    for (const std::string& scene : shards.front().settings.scenes)
        if (!owner.count(scene))
            throw Error({}, fmt::format("merge: scene {} of the suite is in no shard", scene));
}

}  // namespace

Report mergeReports(const std::vector<Report>& shards) {
    if (shards.empty()) throw Error({}, "merge: no reports to merge");
    checkSameSettings(shards);
    checkCoverage(shards);
    Report merged;
    merged.settings = shards.front().settings;
    merged.settings.shard.clear();
    merged.environment = shards.front().environment;
    for (const Report& shard : shards) {
        merged.rows.insert(merged.rows.end(), shard.rows.begin(), shard.rows.end());
        merged.goldens.insert(merged.goldens.end(), shard.goldens.begin(), shard.goldens.end());
        merged.goldensUpdated = merged.goldensUpdated || shard.goldensUpdated;
        // The shards ran side by side: the wall time is the longest shard's, the CPU time adds.
        merged.totalSeconds = std::max(merged.totalSeconds, shard.totalSeconds);
        merged.cpuSeconds += shard.cpuSeconds;
        const bool slower =
            merged.slowestScene.empty() || shard.slowestSeconds > merged.slowestSeconds;
        if (!shard.slowestScene.empty() && slower) {
            merged.slowestScene = shard.slowestScene;
            merged.slowestSeconds = shard.slowestSeconds;
        }
    }
    std::stable_sort(merged.rows.begin(), merged.rows.end(), [](const Row& a, const Row& b) {
        return std::tie(a.sceneFile, a.set, a.variant) < std::tie(b.sceneFile, b.set, b.variant);
    });
    std::stable_sort(merged.goldens.begin(), merged.goldens.end(),
                     [](const GoldenCheck& a, const GoldenCheck& b) {
                         return std::tie(a.scene, a.set) < std::tie(b.scene, b.set);
                     });
    return merged;
}

}  // namespace stencilref::validate
