/// The built-in meshes (box, quad, grid, sphere), the scene Transform and the clean-up every mesh
/// goes through before a renderer sees it. Object space is right-handed, y up; front faces are
/// counter-clockwise seen from outside, so each triangle's (b - a) x (c - a) points out.

#include "scenes/meshes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "core/error.h"

namespace stencilref::scenes {
namespace {

/// Appends the two counter-clockwise triangles of the quad a, b, c, d (listed counter-clockwise
/// seen from its front).
void addQuad(Mesh& mesh, std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    mesh.triangles.emplace_back(a, b, c);
    mesh.triangles.emplace_back(a, c, d);
}

std::uint32_t nextIndex(const Mesh& mesh) {
    return static_cast<std::uint32_t>(mesh.positions.size());
}

glm::dvec3 toDouble(const glm::vec3& v) { return glm::dvec3(v); }

bool isFinite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

Mesh makeBox(glm::vec3 size) {
    struct Face {
        glm::vec3 normal;
        glm::vec3 tangent;    // uv's u axis
        glm::vec3 bitangent;  // uv's v axis; tangent x bitangent = normal, so corners run CCW
    };
    static constexpr Face kFaces[] = {
        {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}}, {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
        {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}}, {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
        {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}},
    };
    static constexpr glm::vec2 kCorners[] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};

    const glm::vec3 half = 0.5f * size;
    Mesh mesh;
    for (const Face& face : kFaces) {
        const std::uint32_t first = nextIndex(mesh);
        for (const glm::vec2& uv : kCorners) {
            const glm::vec3 unit = face.normal + (2.0f * uv.x - 1.0f) * face.tangent +
                                   (2.0f * uv.y - 1.0f) * face.bitangent;
            mesh.positions.push_back(unit * half);
            mesh.normals.push_back(face.normal);
            mesh.uvs.push_back(uv);
        }
        addQuad(mesh, first, first + 1, first + 2, first + 3);
    }
    return mesh;
}

Mesh makeQuad(glm::vec2 size) {
    Mesh mesh;
    static constexpr glm::vec2 kCorners[] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    for (const glm::vec2& uv : kCorners) {
        mesh.positions.emplace_back((uv - 0.5f) * size, 0.0f);
        mesh.normals.emplace_back(0.0f, 0.0f, 1.0f);
        mesh.uvs.push_back(uv);
    }
    addQuad(mesh, 0, 1, 2, 3);
    return mesh;
}

Mesh makeGrid(glm::vec2 size, glm::ivec2 divisions) {
    STENCILREF_CHECK_LE(1, divisions.x);
    STENCILREF_CHECK_LE(1, divisions.y);
    const int nx = divisions.x;
    const int nz = divisions.y;
    Mesh mesh;
    // Row k runs along -z from z = +depth/2, so that uv = (i, k) grows along +x and -z.
    for (int k = 0; k <= nz; ++k) {
        for (int i = 0; i <= nx; ++i) {
            const float fx = static_cast<float>(i) / static_cast<float>(nx);
            const float fz = static_cast<float>(k) / static_cast<float>(nz);
            mesh.positions.emplace_back((fx - 0.5f) * size.x, 0.0f, (0.5f - fz) * size.y);
            mesh.normals.emplace_back(0.0f, 1.0f, 0.0f);
            mesh.uvs.emplace_back(static_cast<float>(i), static_cast<float>(k));
        }
    }
    const auto index = [nx](int i, int k) { return static_cast<std::uint32_t>(k * (nx + 1) + i); };
    // +x cross -z = +y: corners (i, k), (i+1, k), (i+1, k+1), (i, k+1) are CCW seen from above.
    for (int k = 0; k < nz; ++k)
        for (int i = 0; i < nx; ++i)
            addQuad(mesh, index(i, k), index(i + 1, k), index(i + 1, k + 1), index(i, k + 1));
    return mesh;
}

Mesh makeSphere(float radius, int segments) {
    STENCILREF_CHECK_LE(3, segments);
    // At least two latitude bands: with one, every triangle would touch both poles.
    const int rings = std::max(2, segments / 2);
    Mesh mesh;
    // Vertex (i, j): polar angle theta = pi i / rings from +y, longitude phi = 2 pi j / segments
    // from +x towards -z. The seam column j = segments repeats j = 0 with u = 1.
    for (int i = 0; i <= rings; ++i) {
        const double theta = std::numbers::pi * i / rings;
        // Exact poles, so that the pole triangles dropped below are exactly the degenerate ones.
        const double sinTheta = (i == 0 || i == rings) ? 0.0 : std::sin(theta);
        const double cosTheta = i == 0 ? 1.0 : i == rings ? -1.0 : std::cos(theta);
        for (int j = 0; j <= segments; ++j) {
            const double phi = 2.0 * std::numbers::pi * (j % segments) / segments;
            const glm::vec3 n(
                glm::dvec3(sinTheta * std::cos(phi), cosTheta, -sinTheta * std::sin(phi)));
            mesh.positions.push_back(radius * n);
            mesh.normals.push_back(n);
            mesh.uvs.emplace_back(static_cast<float>(j) / static_cast<float>(segments),
                                  1.0f - static_cast<float>(i) / static_cast<float>(rings));
        }
    }
    const auto index = [segments](int i, int j) {
        return static_cast<std::uint32_t>(i * (segments + 1) + j);
    };
    // d(theta) x d(phi) points outwards, so (i, j), (i+1, j), (i+1, j+1), (i, j+1) is CCW seen
    // from outside. Its first triangle collapses at the south pole, its second at the north pole.
    for (int i = 0; i < rings; ++i) {
        for (int j = 0; j < segments; ++j) {
            const std::uint32_t a = index(i, j), b = index(i + 1, j), c = index(i + 1, j + 1),
                                d = index(i, j + 1);
            if (i + 1 < rings) mesh.triangles.emplace_back(a, b, c);
            if (i > 0) mesh.triangles.emplace_back(a, c, d);
        }
    }
    return mesh;
}

glm::mat4 Transform::matrix() const {
    const glm::mat4 identity(1.0f);
    const glm::mat4 t = glm::translate(identity, translate);
    const glm::mat4 rx = glm::rotate(identity, glm::radians(rotateDeg.x), glm::vec3(1, 0, 0));
    const glm::mat4 ry = glm::rotate(identity, glm::radians(rotateDeg.y), glm::vec3(0, 1, 0));
    const glm::mat4 rz = glm::rotate(identity, glm::radians(rotateDeg.z), glm::vec3(0, 0, 1));
    const glm::mat4 s = glm::scale(identity, scale);
    return t * rz * ry * rx * s;
}

Mesh transformMesh(const Mesh& mesh, const glm::mat4& m) {
    const glm::dmat3 linear{glm::dmat4(m)};
    const double det = glm::determinant(linear);
    // The cofactor matrix is det(M) M^-T: the inverse transpose up to a positive factor once
    // multiplied by sign(det), and still defined for a singular M (where the affected normals
    // come out zero and are replaced by face normals below).
    const glm::dmat3 cofactor(glm::cross(linear[1], linear[2]), glm::cross(linear[2], linear[0]),
                              glm::cross(linear[0], linear[1]));
    const double sign = det < 0.0 ? -1.0 : 1.0;

    Mesh out;
    out.positions.reserve(mesh.positions.size());
    out.normals.reserve(mesh.normals.size());
    out.uvs = mesh.uvs;
    out.triangles = mesh.triangles;
    for (const glm::vec3& p : mesh.positions) out.positions.emplace_back(m * glm::vec4(p, 1.0f));
    for (const glm::vec3& n : mesh.normals) {
        const glm::dvec3 transformed = sign * (cofactor * toDouble(n));
        const double length = glm::length(transformed);
        out.normals.emplace_back(length > 0.0 ? transformed / length : glm::dvec3(0.0));
    }
    // A mirroring transform turns counter-clockwise into clockwise; swapping two corners restores
    // CCW seen from outside (the normals above already point outside).
    if (det < 0.0)
        for (glm::uvec3& t : out.triangles) std::swap(t.y, t.z);
    dropDegenerateTriangles(out);
    return out;
}

void dropDegenerateTriangles(Mesh& mesh) {
    const std::size_t vertexCount = mesh.positions.size();
    mesh.normals.resize(vertexCount, glm::vec3(0.0f));
    mesh.uvs.resize(vertexCount, glm::vec2(0.0f));

    // Zero area is relative to the mesh's size: area <= (1e-7 * bounding-box diagonal)^2, the
    // area of a triangle whose sides are about one float ulp of the mesh's extent (1e-7 of its
    // diagonal), or of a sliver as thin; there the face normal is rounding noise. Computed in
    // double from the float positions.
    glm::dvec3 lo(std::numeric_limits<double>::infinity());
    glm::dvec3 hi(-std::numeric_limits<double>::infinity());
    for (const glm::vec3& p : mesh.positions) {
        if (!isFinite(p)) continue;
        lo = glm::min(lo, toDouble(p));
        hi = glm::max(hi, toDouble(p));
    }
    const double diagonal = lo.x <= hi.x ? glm::length(hi - lo) : 0.0;
    const double minDoubleArea = 2.0 * (1e-7 * diagonal) * (1e-7 * diagonal);

    // Kept triangles, and per vertex the sum of its faces' area-weighted normals, the stand-in
    // for vertex normals that are missing, zero or not finite.
    std::vector<glm::uvec3> kept;
    kept.reserve(mesh.triangles.size());
    std::vector<glm::dvec3> faceNormalSum(vertexCount, glm::dvec3(0.0));
    for (const glm::uvec3& t : mesh.triangles) {
        STENCILREF_CHECK_LT(std::size_t(std::max({t.x, t.y, t.z})), vertexCount);
        const glm::vec3& a = mesh.positions[t.x];
        const glm::vec3& b = mesh.positions[t.y];
        const glm::vec3& c = mesh.positions[t.z];
        if (!isFinite(a) || !isFinite(b) || !isFinite(c)) continue;
        const glm::dvec3 cross = glm::cross(toDouble(b) - toDouble(a), toDouble(c) - toDouble(a));
        const double doubleArea = glm::length(cross);
        if (!(doubleArea > minDoubleArea)) continue;
        kept.push_back(t);
        for (std::uint32_t v : {t.x, t.y, t.z}) faceNormalSum[v] += cross;
    }
    mesh.triangles = std::move(kept);

    for (std::size_t v = 0; v < vertexCount; ++v) {
        glm::vec3& n = mesh.normals[v];
        const float length = isFinite(n) ? glm::length(n) : 0.0f;
        if (std::isfinite(length) && length > 0.0f) {
            // Renormalise only what is visibly off, so exact unit normals keep their bits.
            if (std::abs(length - 1.0f) > 1e-5f) n /= length;
            continue;
        }
        const double sumLength = glm::length(faceNormalSum[v]);
        // A vertex no kept triangle uses keeps an arbitrary unit normal: nothing shades it.
        n = sumLength > 0.0 ? glm::vec3(faceNormalSum[v] / sumLength) : glm::vec3(0, 0, 1);
    }
}

}  // namespace stencilref::scenes
