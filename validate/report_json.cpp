// report.json: written and read back through one table of its fields, every value read checked
// and located by its JSON pointer (core/json.h); and the merge of shard reports.

#include <algorithm>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>
#include <type_traits>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "compare/compare.h"
#include "core/error.h"
#include "core/json.h"
#include "validate/report.h"

namespace stencilref::validate {

using nlohmann::json;

namespace {

// Every key of report.json is spelled once, in the field tables below; the writer and the
// reader walk the same table. A string field marked nullable is null in the file when empty; a
// field marked later was added to schema 1 after its first release, so a reader takes a file
// without it (the member keeps its default).

template <class S, class T>
struct Field {
    const char* key;
    T S::*member;
    bool nullable = false;
    bool later = false;
};

template <class S, class T>
constexpr Field<S, T> field(const char* key, T S::*member) {
    return {key, member, false, false};
}
template <class S>
constexpr Field<S, std::string> nullable(const char* key, std::string S::*member) {
    return {key, member, true, false};
}
template <class S, class T>
constexpr Field<S, T> later(const char* key, T S::*member) {
    return {key, member, false, true};
}
template <class S>
constexpr Field<S, std::string> laterNullable(const char* key, std::string S::*member) {
    return {key, member, true, true};
}

constexpr auto fieldsOf(const PixelBox*) {
    return std::tuple{field("x0", &PixelBox::x0), field("y0", &PixelBox::y0),
                      field("x1", &PixelBox::x1), field("y1", &PixelBox::y1)};
}

constexpr auto fieldsOf(const ClassCount*) {
    return std::tuple{field("name", &ClassCount::name), field("pixels", &ClassCount::pixels),
                      field("fails", &ClassCount::fails), field("expected", &ClassCount::expected),
                      later("box", &ClassCount::box)};
}

constexpr auto fieldsOf(const ImageCopies*) {
    return std::tuple{nullable("reference", &ImageCopies::reference),
                      nullable("test", &ImageCopies::test), nullable("diff", &ImageCopies::diff),
                      nullable("classes", &ImageCopies::classes)};
}

constexpr auto fieldsOf(const RowMetrics*) {
    return std::tuple{field("meanError", &RowMetrics::meanError),
                      field("maxError", &RowMetrics::maxError),
                      field("maxX", &RowMetrics::maxX),
                      field("maxY", &RowMetrics::maxY),
                      field("rmse", &RowMetrics::rmse),
                      field("psnr", &RowMetrics::psnr),
                      field("p99", &RowMetrics::p99),
                      field("pixels", &RowMetrics::pixels),
                      field("pixelsOverWarn", &RowMetrics::pixelsOverWarn),
                      field("pixelsOverFail", &RowMetrics::pixelsOverFail)};
}

constexpr auto fieldsOf(const RowImages*) {
    return std::tuple{nullable("reference", &RowImages::reference),
                      nullable("test", &RowImages::test),
                      nullable("diff", &RowImages::diff),
                      nullable("classes", &RowImages::classes),
                      nullable("referenceExr", &RowImages::referenceExr),
                      nullable("testExr", &RowImages::testExr),
                      later("thumbnails", &RowImages::thumbnails),
                      later("previews", &RowImages::previews),
                      later("width", &RowImages::width),
                      later("height", &RowImages::height),
                      later("diffScale", &RowImages::diffScale)};
}

constexpr auto fieldsOf(const Row*) {
    return std::tuple{field("scene", &Row::scene),      field("sceneFile", &Row::sceneFile),
                      field("set", &Row::set),          field("reference", &Row::reference),
                      field("variant", &Row::variant),  field("expected", &Row::expected),
                      field("status", &Row::status),    nullable("verdict", &Row::verdict),
                      nullable("reason", &Row::reason), nullable("message", &Row::message),
                      field("classes", &Row::classes),  field("metrics", &Row::metrics),
                      field("images", &Row::images),    field("commands", &Row::commands),
                      field("seconds", &Row::seconds)};
}

constexpr auto fieldsOf(const GoldenCheck*) {
    return std::tuple{
        field("scene", &GoldenCheck::scene),    field("set", &GoldenCheck::set),
        field("exact", &GoldenCheck::exact),    nullable("why", &GoldenCheck::why),
        field("status", &GoldenCheck::status),  nullable("message", &GoldenCheck::message),
        later("seconds", &GoldenCheck::seconds)};
}

constexpr auto fieldsOf(const ReportSettings*) {
    return std::tuple{
        field("toolVersion", &ReportSettings::toolVersion), field("spp", &ReportSettings::spp),
        field("testMode", &ReportSettings::testMode), nullable("shard", &ReportSettings::shard),
        field("scenes", &ReportSettings::scenes)};
}

constexpr auto fieldsOf(const Environment*) {
    return std::tuple{field("cpu", &Environment::cpu),
                      field("isa", &Environment::isa),
                      field("embreeVersion", &Environment::embreeVersion),
                      field("mesaVersion", &Environment::mesaVersion),
                      field("llvmVersion", &Environment::llvmVersion),
                      field("glRenderer", &Environment::glRenderer),
                      field("openImageIOVersion", &Environment::openImageIOVersion),
                      laterNullable("hostname", &Environment::hostname)};
}

/// Report's stored fields; "status" and "exitCode" are written from them and never read.
constexpr auto fieldsOf(const Report*) {
    return std::tuple{field("schemaVersion", &Report::schemaVersion),
                      field("settings", &Report::settings),
                      field("environment", &Report::environment),
                      field("rows", &Report::rows),
                      field("goldens", &Report::goldens),
                      field("goldensUpdated", &Report::goldensUpdated),
                      laterNullable("startedAt", &Report::startedAt),
                      field("totalSeconds", &Report::totalSeconds),
                      field("cpuSeconds", &Report::cpuSeconds),
                      nullable("slowestScene", &Report::slowestScene),
                      field("slowestSeconds", &Report::slowestSeconds)};
}

template <class T>
concept Tabled = requires {
    fieldsOf(static_cast<const T*>(nullptr));
};

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

template <class T>
json toJson(const T& value);

template <class T>
json fieldJson(const T& value, bool nullable) {
    if constexpr (std::is_same_v<T, std::string>)
        if (nullable && value.empty()) return nullptr;
    return toJson(value);
}

template <class T>
json toJson(const T& value) {
    if constexpr (Tabled<T>) {
        json j = json::object();
        std::apply(
            [&](const auto&... f) { ((j[f.key] = fieldJson(value.*f.member, f.nullable)), ...); },
            fieldsOf(&value));
        return j;
    } else if constexpr (std::is_same_v<T, RowStatus>) {
        return rowStatusName(value);
    } else if constexpr (IsOptional<T>::value) {
        return value ? toJson(*value) : json(nullptr);
    } else if constexpr (requires { value.begin(); } && !std::is_same_v<T, std::string>) {
        json j = json::array();
        for (const auto& item : value) j.push_back(toJson(item));
        return j;
    } else {
        return value;
    }
}

/// A JSON value being read and where it is: its file and JSON pointer. Every accessor throws
/// stencilref::Error naming both when the value is missing or of the wrong type.
class Node {
public:
    Node(const Json& value, const std::string& file, std::string pointer)
        : m_value(value), m_file(file), m_pointer(std::move(pointer)) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw Error(m_file, m_pointer.empty() ? "/" : m_pointer, what);
    }
    Node operator[](const char* key) const {
        if (!m_value.is_object()) fail("expected an object, got " + shown());
        const auto it = m_value.find(key);
        const std::string pointer = jsonPointer(m_pointer, key);
        if (it == m_value.end()) throw Error(m_file, pointer, "missing");
        return Node(*it, m_file, pointer);
    }
    std::vector<Node> items() const {
        if (!m_value.is_array()) fail("expected an array, got " + shown());
        std::vector<Node> out;
        for (std::size_t i = 0; i < m_value.size(); ++i)
            out.emplace_back(m_value[i], m_file, jsonPointer(m_pointer, i));
        return out;
    }
    bool isNull() const { return m_value.is_null(); }

    void read(std::string& out) const {
        if (!m_value.is_string()) fail("expected a string, got " + shown());
        out = m_value.get<std::string>();
    }
    void read(bool& out) const {
        if (!m_value.is_boolean()) fail("expected true or false, got " + shown());
        out = m_value.get<bool>();
    }
    void read(double& out) const {
        if (!m_value.is_number()) fail("expected a number, got " + shown());
        out = m_value.get<double>();
    }
    template <class T>
    void read(std::optional<T>& out) const {
        if (m_value.is_null()) return out.reset();
        read(out.emplace());
    }
    void read(int& out) const {
        if (!m_value.is_number_integer()) fail("expected an integer, got " + shown());
        const auto v = m_value.get<long long>();
        if (v < -2147483647LL || v > 2147483647LL) fail("integer out of range: " + shown());
        out = static_cast<int>(v);
    }
    void read(std::size_t& out) const {
        if (!m_value.is_number_unsigned()) fail("expected a non-negative integer, got " + shown());
        out = m_value.get<std::size_t>();
    }
    void read(RowStatus& out) const {
        std::string name;
        read(name);
        for (const RowStatus s :
             {RowStatus::Pass, RowStatus::Skip, RowStatus::Fail, RowStatus::Error})
            if (name == rowStatusName(s)) return void(out = s);
        fail(fmt::format("expected \"pass\", \"skip\", \"fail\" or \"error\", got {}", shown()));
    }
    template <class T>
    void read(std::vector<T>& out) const {
        out.clear();
        for (const Node& item : items()) item.read(out.emplace_back());
    }
    template <Tabled T>
    void read(T& out) const {
        std::apply([&](const auto&... f) { (readKey(f, out.*f.member), ...); }, fieldsOf(&out));
    }

private:
    template <class F, class T>
    void readKey(const F& f, T& out) const {
        if (f.later && m_value.is_object() && !m_value.contains(f.key)) return;
        (*this)[f.key].readField(out, f.nullable);
    }
    template <class T>
    void readField(T& out, bool nullable) const {
        if constexpr (std::is_same_v<T, std::string>)
            if (nullable && m_value.is_null()) return out.clear();
        read(out);
    }

    std::string shown() const { return showJson(m_value); }

    const Json& m_value;
    const std::string& m_file;
    std::string m_pointer;
};

/// Compare's classes in order with their class-map colours ("#rrggbb"), for the page: derived,
/// so written and never read.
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

std::string readText(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path.string(), "cannot open");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw Error(path.string(), "cannot read");
    return text.str();
}

}  // namespace

std::string reportJson(const Report& report) {
    json j = toJson(report);
    j["status"] = rowStatusName(report.status());
    j["exitCode"] = report.exitCode();
    j["legend"] = legendJson();
    return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

Report readReportJson(const std::filesystem::path& path) {
    const std::string file = path.string();
    const JsonDocument document = parseJson(readText(path), file);
    const Node root(document.value, file, "");
    Report report;
    root["schemaVersion"].read(report.schemaVersion);
    if (report.schemaVersion != kReportSchemaVersion)
        root["schemaVersion"].fail(
            fmt::format("schema version {}, this stencilref reads version {}", report.schemaVersion,
                        kReportSchemaVersion));
    root.read(report);
    return report;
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

/// Every scene file of the suite, in exactly one shard; no row of a scene outside the suite, and
/// no row twice.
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
        // The earliest start (the fixed-width UTC form sorts as text); unknown ones aside.
        if (!shard.startedAt.empty() &&
            (merged.startedAt.empty() || shard.startedAt < merged.startedAt))
            merged.startedAt = shard.startedAt;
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
