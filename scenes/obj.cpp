/// Wavefront OBJ meshes through tinyobjloader. tinyobjloader reads numbers it cannot parse
/// ("nan") as 0 and only warns about face indices out of range (and then reads past its arrays
/// while triangulating), so a first pass of our own checks the numbers and the indices, with
/// line numbers, before tinyobjloader parses and triangulates the text.

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include <tiny_obj_loader.h>

#include "core/error.h"
#include "scenes/limits.h"
#include "scenes/meshes.h"

namespace stencilref::scenes {
namespace {

/// An input problem at a 1-based line of the OBJ file (0: the file as a whole).
struct ObjProblem {
    std::size_t line = 0;
    std::string message;
};

/// Token separators, exactly tinyobjloader's: a character it would read as part of a number
/// ('\f', '\v', ...) must fail our check rather than be skipped by it.
bool isSpace(char c) { return c == ' ' || c == '\t'; }

/// Splits a line into whitespace-separated tokens, ending at a '#' comment.
std::vector<std::string_view> tokenize(std::string_view line) {
    if (const auto hash = line.find('#'); hash != std::string_view::npos)
        line = line.substr(0, hash);
    std::vector<std::string_view> tokens;
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && isSpace(line[i])) ++i;
        const std::size_t start = i;
        while (i < line.size() && !isSpace(line[i])) ++i;
        if (i > start) tokens.push_back(line.substr(start, i - start));
    }
    return tokens;
}

/// Calls f(lineNumber, tokens) for each non-empty line of `text`. Lines end as tinyobjloader
/// ends them: at "\n", "\r\n" or a lone "\r", so that both passes see the same lines.
template <typename F>
void forEachLine(std::string_view text, F&& f) {
    std::size_t lineNumber = 0;
    std::size_t start = 0;
    while (start <= text.size()) {
        std::size_t end = text.find_first_of("\r\n", start);
        if (end == std::string_view::npos) end = text.size();
        ++lineNumber;
        const auto tokens = tokenize(text.substr(start, end - start));
        if (!tokens.empty()) f(lineNumber, tokens);
        start = end + (text.substr(end, 2) == "\r\n" ? 2 : 1);
    }
}

/// Parses a whole token as a number; nullopt when it is not one. "nan" and "inf" parse (so that
/// they can be reported as such).
std::optional<double> parseNumber(std::string_view token) {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    double value = 0.0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (end != token.data() + token.size()) return std::nullopt;
    if (ec == std::errc::result_out_of_range) return std::numeric_limits<double>::infinity();
    if (ec != std::errc()) return std::nullopt;
    return value;
}

std::optional<long long> parseIndex(std::string_view token) {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    long long value = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
    return value;
}

struct Counts {
    long long positions = 0;
    long long texcoords = 0;
    long long normals = 0;
};

/// Checks one OBJ index: 1..total, or -1..-soFar relative to the elements read so far.
std::optional<std::string> checkIndex(std::string_view token, const char* what, const char* plural,
                                      long long soFar, long long total) {
    const auto index = parseIndex(token);
    if (!index) return fmt::format("{} index '{}' is not an integer", what, token);
    if (*index == 0) return fmt::format("{} index 0 is not valid (OBJ indices start at 1)", what);
    if (*index > total)
        return fmt::format("{} index {} is out of range (the file has {} {})", what, *index, total,
                           total == 1 ? what : plural);
    if (*index < -soFar)  // not -*index > soFar: -LLONG_MIN overflows
        return fmt::format("relative {} index {} is out of range ({} {} before this line)", what,
                           *index, soFar, soFar == 1 ? what : plural);
    return std::nullopt;
}

/// The first pass: finite numbers on v, vt and vn lines, faces of at least three corners whose
/// indices all exist. Returns the first problem found.
std::optional<ObjProblem> checkObjText(std::string_view text) {
    Counts totals;
    forEachLine(text, [&](std::size_t, const std::vector<std::string_view>& tokens) {
        if (tokens[0] == "v")
            ++totals.positions;
        else if (tokens[0] == "vt")
            ++totals.texcoords;
        else if (tokens[0] == "vn")
            ++totals.normals;
    });

    std::optional<ObjProblem> problem;
    Counts soFar;
    forEachLine(text, [&](std::size_t line, const std::vector<std::string_view>& tokens) {
        if (problem) return;
        const std::string_view keyword = tokens[0];
        const auto fail = [&](std::string message) {
            problem = ObjProblem{line, std::move(message)};
        };
        if (keyword == "v" || keyword == "vt" || keyword == "vn") {
            const std::size_t needed = keyword == "vt" ? 1 : 3;
            if (tokens.size() < needed + 1) {
                fail(fmt::format("'{}' needs at least {} numbers", keyword, needed));
                return;
            }
            for (std::size_t i = 1; i < tokens.size(); ++i) {
                const auto value = parseNumber(tokens[i]);
                if (!value) {
                    fail(fmt::format("'{}' is not a number", tokens[i]));
                    return;
                }
                if (!std::isfinite(*value)) {
                    fail(fmt::format("coordinate '{}' is not a finite number", tokens[i]));
                    return;
                }
                // The scene file's bound on coordinates holds for mesh files too.
                if (std::abs(*value) > kMaxCoordinate) {
                    fail(fmt::format("coordinate '{}' is beyond the limit of magnitude {}",
                                     tokens[i], formatNumber(kMaxCoordinate)));
                    return;
                }
            }
            if (keyword == "v")
                ++soFar.positions;
            else if (keyword == "vt")
                ++soFar.texcoords;
            else
                ++soFar.normals;
        } else if (keyword == "f") {
            if (tokens.size() < 4) {
                fail(fmt::format("a face needs at least 3 corners, got {}", tokens.size() - 1));
                return;
            }
            // tinyobjloader's triangulation takes time quadratic in the corners of a face.
            if (tokens.size() - 1 > kMaxFaceCorners) {
                fail(fmt::format("a face has {} corners, at most {} are allowed", tokens.size() - 1,
                                 kMaxFaceCorners));
                return;
            }
            for (std::size_t i = 1; i < tokens.size(); ++i) {
                // v, v/vt, v//vn or v/vt/vn
                std::array<std::string_view, 3> parts;
                std::string_view rest = tokens[i];
                std::size_t count = 0;
                while (count < 3) {
                    const auto slash = rest.find('/');
                    parts[count++] = rest.substr(0, slash);
                    if (slash == std::string_view::npos) break;
                    rest.remove_prefix(slash + 1);
                    if (count == 3) {
                        fail(fmt::format("face corner '{}' has too many '/'", tokens[i]));
                        return;
                    }
                }
                std::optional<std::string> bad =
                    checkIndex(parts[0], "vertex", "vertices", soFar.positions, totals.positions);
                if (!bad && count > 1 && !parts[1].empty())
                    bad = checkIndex(parts[1], "texcoord", "texcoords", soFar.texcoords,
                                     totals.texcoords);
                if (!bad && count > 2 && !parts[2].empty())
                    bad = checkIndex(parts[2], "normal", "normals", soFar.normals, totals.normals);
                if (bad) {
                    fail(std::move(*bad));
                    return;
                }
            }
        }
    });
    return problem;
}

std::string trimmed(std::string s) {
    while (!s.empty() && (s.back() == '\n' || isSpace(s.back()))) s.pop_back();
    for (char& c : s)
        if (c == '\n') c = ' ';
    return s;
}

struct CornerKey {
    int position, texcoord, normal;
    bool operator==(const CornerKey&) const = default;
};

struct CornerKeyHash {
    std::size_t operator()(const CornerKey& k) const {
        std::size_t h = std::hash<int>()(k.position);
        h = h * 1000003u ^ std::hash<int>()(k.texcoord);
        return h * 1000003u ^ std::hash<int>()(k.normal);
    }
};

}  // namespace

Mesh loadObj(const std::filesystem::path& path, const std::string& sceneFile,
             const std::string& pointer) {
    const auto error = [&](std::size_t line, const std::string& message) {
        return Error(sceneFile, pointer,
                     line > 0
                         ? fmt::format("OBJ file '{}': line {}: {}", path.string(), line, message)
                         : fmt::format("OBJ file '{}': {}", path.string(), message));
    };

    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw error(0, "no such file");
    if (std::filesystem::is_directory(path, ec)) throw error(0, "is a folder, not a file");
    if (!std::filesystem::is_regular_file(path, ec))
        throw error(0, "not a regular file (a mesh must be a file, not a device or a pipe)");
    const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
    if (ec) throw error(0, "cannot read the file's size: " + ec.message());
    if (bytes > kMaxObjFileBytes)
        throw error(0, fmt::format("{} bytes, at most {} are read", bytes, kMaxObjFileBytes));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw error(0, "cannot open the file for reading");
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (in.bad()) throw error(0, "cannot read the file");
    const std::string text = buffer.str();

    if (const auto problem = checkObjText(text)) throw error(problem->line, problem->message);

    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    tinyobj::ObjReader reader;
    // Materials are the scene file's business: no .mtl is read.
    if (!reader.ParseFromString(text, std::string(), config))
        throw error(0, fmt::format("cannot parse: {}", trimmed(reader.Error())));

    const tinyobj::attrib_t& attrib = reader.GetAttrib();
    const auto positionCount = static_cast<int>(attrib.vertices.size() / 3);
    const auto normalCount = static_cast<int>(attrib.normals.size() / 3);
    const auto texcoordCount = static_cast<int>(attrib.texcoords.size() / 2);
    const auto position = [&](int i) {
        return glm::vec3(glm::dvec3(attrib.vertices[3 * std::size_t(i)],
                                    attrib.vertices[3 * std::size_t(i) + 1],
                                    attrib.vertices[3 * std::size_t(i) + 2]));
    };
    // OBJ's uv convention is ours (v up, (0, 0) the bottom left of the image); none gives (0, 0).
    const auto texcoord = [&](int i) {
        if (i < 0) return glm::vec2(0.0f);
        return glm::vec2(glm::dvec2(attrib.texcoords[2 * std::size_t(i)],
                                    attrib.texcoords[2 * std::size_t(i) + 1]));
    };

    Mesh mesh;
    // Corners with a file normal are shared between faces by their (v, vt, vn) triple; faces
    // without normals get three vertices of their own carrying the flat face normal.
    std::unordered_map<CornerKey, std::uint32_t, CornerKeyHash> shared;
    std::size_t faceCount = 0;
    for (const tinyobj::shape_t& shape : reader.GetShapes()) {
        const auto& indices = shape.mesh.indices;
        std::size_t offset = 0;
        for (const auto cornerCount : shape.mesh.num_face_vertices) {
            const std::size_t begin = offset;
            offset += cornerCount;
            if (cornerCount != 3) continue;  // triangulation leaves none; nothing to draw if it did
            ++faceCount;
            std::array<tinyobj::index_t, 3> corners{indices[begin], indices[begin + 1],
                                                    indices[begin + 2]};
            bool haveNormals = true;
            for (const auto& c : corners) {
                // Our first pass rejected these already; tinyobjloader itself would not.
                if (c.vertex_index < 0 || c.vertex_index >= positionCount ||
                    c.normal_index >= normalCount || c.texcoord_index >= texcoordCount)
                    throw error(0, fmt::format("face {} has an index out of range", faceCount));
                haveNormals = haveNormals && c.normal_index >= 0;
            }
            glm::uvec3 triangle;
            if (haveNormals) {
                for (std::size_t k = 0; k < 3; ++k) {
                    const auto& c = corners[k];
                    const CornerKey key{c.vertex_index, c.texcoord_index, c.normal_index};
                    const auto [it, inserted] = shared.try_emplace(key, mesh.positions.size());
                    if (inserted) {
                        const std::size_t n = 3 * std::size_t(c.normal_index);
                        mesh.positions.push_back(position(c.vertex_index));
                        mesh.normals.emplace_back(glm::dvec3(
                            attrib.normals[n], attrib.normals[n + 1], attrib.normals[n + 2]));
                        mesh.uvs.push_back(texcoord(c.texcoord_index));
                    }
                    triangle[int(k)] = it->second;
                }
            } else {
                const glm::dvec3 a(position(corners[0].vertex_index));
                const glm::dvec3 b(position(corners[1].vertex_index));
                const glm::dvec3 c(position(corners[2].vertex_index));
                const glm::dvec3 cross = glm::cross(b - a, c - a);
                const double length = glm::length(cross);
                // A zero-area face gets a zero normal and is dropped below.
                const glm::vec3 faceNormal(length > 0.0 ? cross / length : glm::dvec3(0.0));
                for (std::size_t k = 0; k < 3; ++k) {
                    const auto& corner = corners[k];
                    triangle[int(k)] = static_cast<std::uint32_t>(mesh.positions.size());
                    mesh.positions.push_back(position(corner.vertex_index));
                    mesh.normals.push_back(faceNormal);
                    mesh.uvs.push_back(texcoord(corner.texcoord_index));
                }
            }
            mesh.triangles.push_back(triangle);
        }
    }

    if (faceCount == 0) throw error(0, "has no faces");
    dropDegenerateTriangles(mesh);
    if (mesh.triangles.empty())
        throw error(0, fmt::format("all {} faces have zero area", faceCount));
    return mesh;
}

}  // namespace stencilref::scenes
