// The built-in meshes, the Transform and the OBJ loader, checked against analytic areas and
// volumes, hand-computed transforms and the orientation convention: front faces CCW from outside.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <string>
#include <tuple>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <glm/gtc/matrix_transform.hpp>

#include "core/error.h"
#include "scenes/limits.h"
#include "scenes/meshes.h"

namespace stencilref::scenes {
namespace {

constexpr double kPi = std::numbers::pi;

glm::dvec3 corner(const Mesh& mesh, const glm::uvec3& t, int k) {
    return glm::dvec3(mesh.positions[t[k]]);
}

/// (b - a) x (c - a): twice the area, pointing to the CCW side.
glm::dvec3 doubleAreaVector(const Mesh& mesh, const glm::uvec3& t) {
    return glm::cross(corner(mesh, t, 1) - corner(mesh, t, 0),
                      corner(mesh, t, 2) - corner(mesh, t, 0));
}

double surfaceArea(const Mesh& mesh) {
    double sum = 0.0;
    for (const auto& t : mesh.triangles) sum += 0.5 * glm::length(doubleAreaVector(mesh, t));
    return sum;
}

/// The divergence theorem: positive for a closed mesh whose triangles are CCW seen from outside.
double signedVolume(const Mesh& mesh) {
    double sum = 0.0;
    for (const auto& t : mesh.triangles)
        sum += glm::dot(corner(mesh, t, 0), glm::cross(corner(mesh, t, 1), corner(mesh, t, 2)));
    return sum / 6.0;
}

void expectWellFormed(const Mesh& mesh) {
    ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
    ASSERT_EQ(mesh.uvs.size(), mesh.positions.size());
    for (const auto& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) ASSERT_LT(t[k], mesh.positions.size());
    for (const auto& n : mesh.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
}

/// Every triangle's winding normal agrees with its vertex normals and points away from `centre`.
void expectOutward(const Mesh& mesh, glm::dvec3 centre) {
    for (const auto& t : mesh.triangles) {
        const glm::dvec3 g = glm::normalize(doubleAreaVector(mesh, t));
        const glm::dvec3 centroid =
            (corner(mesh, t, 0) + corner(mesh, t, 1) + corner(mesh, t, 2)) / 3.0;
        ASSERT_GT(glm::dot(g, centroid - centre), 0.0);
        for (int k = 0; k < 3; ++k) ASSERT_GT(glm::dot(g, glm::dvec3(mesh.normals[t[k]])), 0.0);
    }
}

void expectVecNear(glm::vec3 actual, glm::vec3 expected, float tolerance) {
    EXPECT_NEAR(actual.x, expected.x, tolerance);
    EXPECT_NEAR(actual.y, expected.y, tolerance);
    EXPECT_NEAR(actual.z, expected.z, tolerance);
}

// ---------------------------------------------------------------------------------------------
// Box, quad, grid, sphere

TEST(Box, Has24VerticesAnd12Triangles) {
    const Mesh box = makeBox({1, 2, 3});
    expectWellFormed(box);
    EXPECT_EQ(box.vertexCount(), 24u);
    EXPECT_EQ(box.triangleCount(), 12u);
}

TEST(Box, AreaAndVolumeAreThoseOfTheBox) {
    const Mesh box = makeBox({1, 2, 3});
    EXPECT_NEAR(surfaceArea(box), 2.0 * (1 * 2 + 2 * 3 + 1 * 3), 1e-5);
    EXPECT_NEAR(signedVolume(box), 6.0, 1e-5);
}

TEST(Box, IsCentredWithNormalsOutward) {
    const Mesh box = makeBox({1, 2, 3});
    for (const auto& p : box.positions) expectVecNear(glm::abs(p), {0.5f, 1.0f, 1.5f}, 0.0f);
    expectOutward(box, glm::dvec3(0.0));
}

TEST(Box, EachFaceUvsSpanTheUnitSquare) {
    const Mesh box = makeBox({1, 2, 3});
    // Four vertices per face: uv (0,0), (1,0), (1,1), (0,1) in some order, each once.
    for (std::size_t face = 0; face < 6; ++face) {
        std::map<std::pair<float, float>, int> seen;
        for (std::size_t k = 0; k < 4; ++k) {
            const glm::vec2 uv = box.uvs[4 * face + k];
            ++seen[{uv.x, uv.y}];
        }
        EXPECT_EQ(seen.size(), 4u);
        for (const auto& [uv, count] : seen) {
            EXPECT_TRUE(uv.first == 0.0f || uv.first == 1.0f);
            EXPECT_TRUE(uv.second == 0.0f || uv.second == 1.0f);
        }
    }
}

TEST(Quad, LiesInXYPlaneWithFrontPlusZAndUvOriginBottomLeft) {
    const Mesh quad = makeQuad({4, 2});
    expectWellFormed(quad);
    EXPECT_EQ(quad.vertexCount(), 4u);
    EXPECT_EQ(quad.triangleCount(), 2u);
    EXPECT_NEAR(surfaceArea(quad), 8.0, 1e-6);
    for (const auto& t : quad.triangles) {
        const glm::dvec3 g = glm::normalize(doubleAreaVector(quad, t));
        EXPECT_NEAR(g.z, 1.0, 1e-12);
    }
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(quad.positions[i].z, 0.0f);
        expectVecNear(quad.normals[i], {0, 0, 1}, 0.0f);
        // uv = (x + w/2) / w, (y + h/2) / h
        EXPECT_FLOAT_EQ(quad.uvs[i].x, (quad.positions[i].x + 2.0f) / 4.0f);
        EXPECT_FLOAT_EQ(quad.uvs[i].y, (quad.positions[i].y + 1.0f) / 2.0f);
    }
}

TEST(Grid, HasOneVertexPerLatticePointAndTwoTrianglesPerCell) {
    const Mesh grid = makeGrid({6, 4}, {3, 2});
    expectWellFormed(grid);
    EXPECT_EQ(grid.vertexCount(), 4u * 3u);
    EXPECT_EQ(grid.triangleCount(), 2u * 3u * 2u);
    EXPECT_NEAR(surfaceArea(grid), 24.0, 1e-5);
}

TEST(Grid, FacesPlusYWithUvGrowingAlongPlusXAndMinusZ) {
    const Mesh grid = makeGrid({6, 4}, {3, 2});
    for (const auto& t : grid.triangles) {
        const glm::dvec3 g = glm::normalize(doubleAreaVector(grid, t));
        EXPECT_NEAR(g.y, 1.0, 1e-12);
    }
    for (std::size_t i = 0; i < grid.vertexCount(); ++i) {
        const glm::vec3 p = grid.positions[i];
        EXPECT_EQ(p.y, 0.0f);
        expectVecNear(grid.normals[i], {0, 1, 0}, 0.0f);
        // One uv unit per cell of 2 x 2: u = (x + 3) / 2, v = (2 - z) / 2.
        EXPECT_FLOAT_EQ(grid.uvs[i].x, (p.x + 3.0f) / 2.0f);
        EXPECT_FLOAT_EQ(grid.uvs[i].y, (2.0f - p.z) / 2.0f);
        EXPECT_GE(grid.uvs[i].x, 0.0f);
        EXPECT_LE(grid.uvs[i].x, 3.0f);
        EXPECT_GE(grid.uvs[i].y, 0.0f);
        EXPECT_LE(grid.uvs[i].y, 2.0f);
    }
}

TEST(Sphere, DropsOneTrianglePerPoleQuad) {
    // 16 longitudes, 8 latitude bands: (8 + 1) x (16 + 1) vertices with the seam repeated, two
    // triangles per quad except one per quad touching a pole.
    const Mesh sphere = makeSphere(1.0f, 16);
    expectWellFormed(sphere);
    EXPECT_EQ(sphere.vertexCount(), 9u * 17u);
    EXPECT_EQ(sphere.triangleCount(), 2u * 16u * 8u - 2u * 16u);
}

TEST(Sphere, AreaAndVolumeConvergeToTheAnalyticValuesFromBelow) {
    const double r = 2.0;
    const double area = 4.0 * kPi * r * r;
    const double volume = 4.0 / 3.0 * kPi * r * r * r;
    const Mesh coarse = makeSphere(float(r), 64);
    const Mesh fine = makeSphere(float(r), 128);
    // An inscribed polyhedron: a little smaller; the error is O(1/segments^2).
    EXPECT_LT(surfaceArea(coarse), area);
    EXPECT_GT(surfaceArea(coarse), 0.99 * area);
    EXPECT_LT(signedVolume(coarse), volume);
    EXPECT_GT(signedVolume(coarse), 0.985 * volume);
    EXPECT_LT(area - surfaceArea(fine), 0.3 * (area - surfaceArea(coarse)));
    EXPECT_LT(volume - signedVolume(fine), 0.3 * (volume - signedVolume(coarse)));
}

TEST(Sphere, NormalsAreRadialAndOutward) {
    const Mesh sphere = makeSphere(1.5f, 12);
    expectOutward(sphere, glm::dvec3(0.0));
    for (std::size_t i = 0; i < sphere.vertexCount(); ++i)
        expectVecNear(sphere.normals[i], sphere.positions[i] / 1.5f, 1e-6f);
}

TEST(Sphere, OddSegmentCountsWork) {
    const Mesh sphere = makeSphere(1.0f, 3);  // 3 longitudes, 2 bands: a triangular bipyramid
    expectWellFormed(sphere);
    EXPECT_EQ(sphere.triangleCount(), 6u);
    EXPECT_GT(signedVolume(sphere), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Transform and transformMesh

TEST(Transform, ScalesThenRotatesXYZThenTranslates) {
    Transform t;
    t.scale = {2, 3, 4};
    t.rotateDeg = {90, 90, 90};
    t.translate = {1, 2, 3};
    // (1,1,1) -S-> (2,3,4) -Rx90-> (2,-4,3) -Ry90-> (3,-4,-2) -Rz90-> (4,3,-2) -T-> (5,5,1)
    const glm::vec4 p = t.matrix() * glm::vec4(1, 1, 1, 1);
    expectVecNear(glm::vec3(p), {5, 5, 1}, 1e-5f);
    EXPECT_FLOAT_EQ(p.w, 1.0f);
}

TEST(Transform, DefaultIsTheIdentity) { EXPECT_EQ(Transform{}.matrix(), glm::mat4(1.0f)); }

TEST(TransformMesh, NegativeScaleFlipsWindingAndKeepsNormalsOutward) {
    Transform t;
    t.scale = {-1, 2, 1};
    t.translate = {0, 0, 0};
    const Mesh box = transformMesh(makeBox({1, 1, 1}), t.matrix());
    expectWellFormed(box);
    EXPECT_EQ(box.triangleCount(), 12u);
    EXPECT_NEAR(signedVolume(box), 2.0, 1e-5);
    expectOutward(box, glm::dvec3(0.0));
}

TEST(TransformMesh, NonUniformScaleMapsNormalsByTheInverseTranspose) {
    // One triangle of the plane x + y = 0, normal (1, 1, 0) / sqrt 2. Scaled by (2, 1, 1) the
    // plane is x / 2 + y = 0: normal (1, 2, 0) / sqrt 5, not the naive (2, 1, 0) / sqrt 5.
    Mesh mesh;
    mesh.positions = {{0, 0, 0}, {0, 0, 1}, {1, -1, 0}};
    const glm::vec3 n = glm::normalize(glm::vec3(1, 1, 0));
    mesh.normals = {n, n, n};
    mesh.uvs.assign(3, glm::vec2(0.0f));
    mesh.triangles = {{0, 1, 2}};
    const Mesh out = transformMesh(mesh, glm::scale(glm::mat4(1.0f), glm::vec3(2, 1, 1)));
    ASSERT_EQ(out.triangleCount(), 1u);
    const float s5 = std::sqrt(5.0f);
    for (const auto& normal : out.normals) expectVecNear(normal, {1 / s5, 2 / s5, 0}, 1e-6f);
    expectVecNear(out.positions[2], {2, -1, 0}, 0.0f);
}

TEST(TransformMesh, RotationAndTranslationKeepAreaAndVolume) {
    Transform t;
    t.rotateDeg = {30, -45, 60};
    t.translate = {5, -2, 1};
    const Mesh box = transformMesh(makeBox({1, 2, 3}), t.matrix());
    EXPECT_NEAR(surfaceArea(box), 22.0, 1e-4);
    EXPECT_NEAR(signedVolume(box), 6.0, 1e-4);
    expectOutward(box, glm::dvec3(5, -2, 1));
}

TEST(TransformMesh, FlatteningScaleDropsTheCollapsedFaces) {
    // Scale y by 0: only the +y and -y faces keep an area; every normal stays a unit vector.
    const Mesh flat =
        transformMesh(makeBox({1, 1, 1}), glm::scale(glm::mat4(1.0f), glm::vec3(1, 0, 1)));
    expectWellFormed(flat);
    EXPECT_EQ(flat.triangleCount(), 4u);
}

// ---------------------------------------------------------------------------------------------
// dropDegenerateTriangles

TEST(DropDegenerateTriangles, DropsZeroAreaAndNonFiniteTriangles) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    Mesh mesh;
    mesh.positions = {{0, 0, 0},   {1, 0, 0},   {0, 1, 0},        {2, 0, 0},
                      {nan, 0, 0}, {inf, 1, 0}, {0.5f, 1e-15f, 0}};
    mesh.normals.assign(mesh.positions.size(), glm::vec3(0, 0, 1));
    mesh.uvs.assign(mesh.positions.size(), glm::vec2(0));
    mesh.triangles = {
        {0, 1, 2},  // good
        {0, 1, 3},  // collinear
        {0, 0, 2},  // repeated corner
        {0, 1, 4},  // NaN
        {0, 5, 2},  // Inf
        {0, 1, 6},  // area 5e-16 in a mesh of diagonal ~2.2: below (1e-7 diagonal)^2
    };
    dropDegenerateTriangles(mesh);
    ASSERT_EQ(mesh.triangleCount(), 1u);
    EXPECT_EQ(mesh.triangles[0], glm::uvec3(0, 1, 2));
    EXPECT_EQ(mesh.vertexCount(), 7u);  // unused vertices stay
}

TEST(DropDegenerateTriangles, ReplacesZeroAndNonFiniteNormalsWithTheFaceNormal) {
    Mesh mesh;
    mesh.positions = {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}};  // CCW seen from -x
    mesh.normals = {{0, 0, 0}, {std::numeric_limits<float>::quiet_NaN(), 0, 0}, {0, 0, 3}};
    mesh.uvs.assign(3, glm::vec2(0));
    mesh.triangles = {{0, 1, 2}};
    dropDegenerateTriangles(mesh);
    expectVecNear(mesh.normals[0], {-1, 0, 0}, 1e-6f);
    expectVecNear(mesh.normals[1], {-1, 0, 0}, 1e-6f);
    expectVecNear(mesh.normals[2], {0, 0, 1}, 1e-6f);  // finite ones are only renormalised
}

TEST(DropDegenerateTriangles, ThresholdIsRelativeToTheMeshSize) {
    // A millimetre-sized box keeps all its triangles.
    const Mesh tiny =
        transformMesh(makeBox({1, 1, 1}), glm::scale(glm::mat4(1.0f), glm::vec3(1e-3f)));
    EXPECT_EQ(tiny.triangleCount(), 12u);
}

// ---------------------------------------------------------------------------------------------
// Teapot

constexpr int kTeapotPatches = 32;

TEST(Teapot, HasTwoTrianglesPerQuadExceptOneAtEachPoleQuad) {
    // 32 patches of s x s quads; the 8 patches with a pole (4 knob, 4 bottom) lose one
    // triangle in each of the s quads touching it.
    for (int s : {2, 5, 10}) {
        const Mesh teapot = makeTeapot(s);
        expectWellFormed(teapot);
        EXPECT_EQ(teapot.vertexCount(), std::size_t(kTeapotPatches * (s + 1) * (s + 1))) << s;
        EXPECT_EQ(teapot.triangleCount(), std::size_t(kTeapotPatches * 2 * s * s - 8 * s)) << s;
    }
    // With one quad per patch the spout tip's two quads lose both triangles as well: their
    // corners (control points 174, 177, 194, 197) lie on one line.
    EXPECT_EQ(makeTeapot(1).triangleCount(), std::size_t(kTeapotPatches * 2 - 8 - 4));
}

TEST(Teapot, StandsOnYZeroWithTheLidAt3_15AndTheSpoutTowardsPlusX) {
    const Mesh teapot = makeTeapot(16);
    glm::vec3 lo(1e30f), hi(-1e30f);
    glm::vec3 rightmost(-1e30f);
    for (const auto& p : teapot.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
        if (p.x > rightmost.x) rightmost = p;
    }
    EXPECT_NEAR(lo.y, 0.0f, 1e-6f);
    EXPECT_NEAR(hi.y, 3.15f, 1e-5f);
    // The body's widest circle has radius 2 (Newell's control points at r = 2, z = 0.9).
    EXPECT_NEAR(hi.z, 2.0f, 1e-5f);
    EXPECT_NEAR(lo.z, -2.0f, 1e-5f);
    // The spout reaches past x = 3.2 high up (its lip's control points reach 3.525); the
    // handle's outer corner is control point 136 at x = -3.
    EXPECT_GT(hi.x, 3.2f);
    EXPECT_LT(hi.x, 3.525f);
    EXPECT_GT(rightmost.y, 2.2f);
    EXPECT_NEAR(rightmost.z, 0.0f, 0.3f);
    EXPECT_NEAR(lo.x, -3.0f, 1e-5f);
}

/// The vertex (i, j) of patch p of a teapot tessellated with s subdivisions.
std::size_t teapotVertex(int s, int p, int i, int j) {
    return std::size_t(p * (s + 1) * (s + 1) + i * (s + 1) + j);
}

TEST(Teapot, WindingAgreesWithTheVertexNormalsInEveryPatch) {
    const int s = 12;
    const Mesh teapot = makeTeapot(s);
    std::vector<int> total(kTeapotPatches), disagreeing(kTeapotPatches);
    for (const auto& t : teapot.triangles) {
        const int patch = int(t.x / std::size_t((s + 1) * (s + 1)));
        const glm::dvec3 g = glm::normalize(doubleAreaVector(teapot, t));
        ++total[patch];
        for (int k = 0; k < 3; ++k)
            if (glm::dot(g, glm::dvec3(teapot.normals[t[k]])) <= 0.0) {
                ++disagreeing[patch];
                break;
            }
    }
    for (int p = 0; p < kTeapotPatches; ++p) {
        EXPECT_GT(total[p], 0) << "patch " << p;
        EXPECT_LE(disagreeing[p], total[p] / 1000) << "patch " << p;
    }
}

TEST(Teapot, NeighbouringPatchesTraverseTheirSharedEdgesOppositely) {
    // Weld positions on a 1e-4 lattice; a consistently oriented surface uses each directed edge
    // at most once (its neighbour uses it the other way round).
    const Mesh teapot = makeTeapot(8);
    const auto key = [&](std::uint32_t v) {
        const glm::dvec3 p = glm::round(glm::dvec3(teapot.positions[v]) * 1e4);
        return std::tuple(std::llround(p.x), std::llround(p.y), std::llround(p.z));
    };
    std::map<std::pair<decltype(key(0)), decltype(key(0))>, int> directed;
    for (const auto& t : teapot.triangles)
        for (int k = 0; k < 3; ++k) ++directed[{key(t[k]), key(t[(k + 1) % 3])}];
    int reversed = 0;
    for (const auto& [edge, count] : directed) {
        EXPECT_EQ(count, 1);
        if (directed.count({edge.second, edge.first})) ++reversed;
    }
    // Most edges are shared inside a patch or across a seam; the open ones are the rims of the
    // pot, the lid and the spout, and the handle's and spout's ends on the body.
    EXPECT_GT(reversed, int(directed.size() * 9 / 10));
}

TEST(Teapot, NormalsPointOutward) {
    const int s = 12;
    const Mesh teapot = makeTeapot(s);
    const auto position = [&](int p, int i, int j) {
        return glm::dvec3(teapot.positions[teapotVertex(s, p, i, j)]);
    };
    const auto normal = [&](int p, int i, int j) {
        return glm::dvec3(teapot.normals[teapotVertex(s, p, i, j)]);
    };
    for (int i = 0; i <= s; ++i) {
        for (int j = 0; j <= s; ++j) {
            // Rim (patches 0-3): its crest faces up.
            for (int p = 0; p < 4; ++p)
                if (i == s / 2) {
                    EXPECT_GT(normal(p, i, j).y, 0.5) << p;
                }
            // Body (4-11): away from the vertical axis everywhere.
            for (int p = 4; p < 12; ++p) {
                const glm::dvec3 x = position(p, i, j);
                EXPECT_GT(glm::dot(normal(p, i, j), glm::dvec3(x.x, 0, x.z)), 0.0) << p;
            }
            // Handle (12-15) and spout (16-19): away from the tube's centre, the midpoint of
            // the cross-section's ends v = 0 and v = 1 (the spout's lip curls inwards from
            // about u = 1/2 of patches 18 and 19 on).
            for (int p = 12; p < 20; ++p) {
                if (j == 0 || j == s || (p >= 18 && i > s / 3)) continue;
                const glm::dvec3 centre = 0.5 * (position(p, i, 0) + position(p, i, s));
                EXPECT_GT(glm::dot(normal(p, i, j), position(p, i, j) - centre), 0.0)
                    << p << " " << i << " " << j;
            }
            // Knob (20-23) near its top and lid (24-27) on its inner half: up.
            for (int p = 20; p < 28; ++p)
                if (i <= s / 4 || (p >= 24 && i <= s / 2)) {
                    EXPECT_GT(normal(p, i, j).y, 0.0) << p;
                }
            // Bottom (28-31): down, inside the rounded edge.
            for (int p = 28; p < 32; ++p) {
                const glm::dvec3 x = position(p, i, j);
                if (x.x * x.x + x.z * x.z < 1.3 * 1.3) {
                    EXPECT_LT(normal(p, i, j).y, -0.9) << p;
                }
            }
        }
    }
    // The poles' normals are the limits there: straight up on the knob, straight down below.
    for (int p = 20; p < 24; ++p)
        for (int j = 0; j <= s; ++j) expectVecNear(glm::vec3(normal(p, 0, j)), {0, 1, 0}, 1e-3f);
    for (int p = 28; p < 32; ++p)
        for (int j = 0; j <= s; ++j) expectVecNear(glm::vec3(normal(p, 0, j)), {0, -1, 0}, 1e-3f);
}

TEST(Teapot, UvsAreThePatchParameters) {
    const int s = 4;
    const Mesh teapot = makeTeapot(s);
    for (int p = 0; p < kTeapotPatches; ++p)
        for (int i = 0; i <= s; ++i)
            for (int j = 0; j <= s; ++j) {
                const glm::vec2 uv = teapot.uvs[teapotVertex(s, p, i, j)];
                EXPECT_FLOAT_EQ(uv.x, float(i) / float(s));
                EXPECT_FLOAT_EQ(uv.y, float(j) / float(s));
            }
}

// ---------------------------------------------------------------------------------------------
// OBJ

class LoadObj : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        m_dir = std::filesystem::temp_directory_path() /
                ("stencilref_obj_" + std::to_string(::getpid()) + "_" + info->name());
        std::filesystem::create_directories(m_dir);
    }
    void TearDown() override { std::filesystem::remove_all(m_dir); }

    std::filesystem::path write(const std::string& name, const std::string& text) {
        const auto path = m_dir / name;
        std::ofstream(path) << text;
        return path;
    }

    /// Loads `path` expecting an Error at scene.json's /objects/0/mesh whose message names the
    /// file and contains `fragment`.
    void expectError(const std::filesystem::path& path, const std::string& fragment) {
        try {
            loadObj(path, "scene.json", "/objects/0/mesh");
            ADD_FAILURE() << "no error for " << path;
        } catch (const Error& e) {
            EXPECT_EQ(e.file(), "scene.json");
            EXPECT_EQ(e.location(), "/objects/0/mesh");
            EXPECT_NE(e.message().find(path.string()), std::string::npos) << e.message();
            EXPECT_NE(e.message().find(fragment), std::string::npos) << e.message();
        }
    }

    std::filesystem::path m_dir;
};

const char* const kUnitSquare = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

TEST_F(LoadObj, TriangulatesAQuadAndGivesFlatFaceNormalsWhenTheFileHasNone) {
    const Mesh mesh =
        loadObj(write("quad.obj", std::string(kUnitSquare) + "f 1 2 3 4\n"), "s", "/");
    expectWellFormed(mesh);
    EXPECT_EQ(mesh.triangleCount(), 2u);
    EXPECT_EQ(mesh.vertexCount(), 6u);  // flat: three vertices of its own per triangle
    EXPECT_NEAR(surfaceArea(mesh), 1.0, 1e-6);
    for (const auto& n : mesh.normals) expectVecNear(n, {0, 0, 1}, 0.0f);
    for (const auto& uv : mesh.uvs) EXPECT_EQ(uv, glm::vec2(0.0f));
}

TEST_F(LoadObj, UsesTheFileNormalsAndUvs) {
    const std::string text = std::string(kUnitSquare) +
                             "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                             "vn 0 0 2\n"  // not unit in the file
                             "f 1/1/1 2/2/1 3/3/1 4/4/1\n";
    const Mesh mesh = loadObj(write("quad_uv.obj", text), "s", "/");
    expectWellFormed(mesh);
    EXPECT_EQ(mesh.triangleCount(), 2u);
    EXPECT_EQ(mesh.vertexCount(), 4u);  // corners shared by their (v, vt, vn)
    for (std::size_t i = 0; i < mesh.vertexCount(); ++i) {
        expectVecNear(mesh.normals[i], {0, 0, 1}, 1e-6f);
        EXPECT_EQ(mesh.uvs[i], glm::vec2(mesh.positions[i]));  // the uv is (x, y) here
    }
    for (const auto& t : mesh.triangles)
        EXPECT_GT(glm::normalize(doubleAreaVector(mesh, t)).z, 0.99);
}

TEST_F(LoadObj, AcceptsRelativeIndices) {
    const Mesh mesh =
        loadObj(write("rel.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"), "s", "/");
    EXPECT_EQ(mesh.triangleCount(), 1u);
    EXPECT_NEAR(surfaceArea(mesh), 0.5, 1e-7);
}

TEST_F(LoadObj, MissingFileIsAnErrorNamingIt) {
    expectError(m_dir / "nowhere.obj", "no such file");
}

TEST_F(LoadObj, FaceIndexOutOfRangeIsAnErrorWithItsLine) {
    expectError(write("bad_index.obj", std::string(kUnitSquare) + "f 1 2 9\n"),
                "line 5: vertex index 9 is out of range (the file has 4 vertices)");
    expectError(write("bad_rel.obj", std::string(kUnitSquare) + "f 1 2 -5\n"),
                "line 5: relative vertex index -5 is out of range");
    expectError(write("bad_vn.obj", std::string(kUnitSquare) + "vn 0 0 1\nf 1//1 2//1 3//2\n"),
                "line 6: normal index 2 is out of range");
    expectError(write("zero.obj", std::string(kUnitSquare) + "f 0 1 2\n"),
                "line 5: vertex index 0 is not valid");
}

TEST_F(LoadObj, EveryLineEndingAndEveryIntegerIsChecked) {
    // A lone \r ends a line for tinyobjloader, so it must for the check too.
    expectError(write("cr.obj", "v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 9\r"),
                "line 4: vertex index 9 is out of range (the file has 3 vertices)");
    expectError(write("crlf.obj", "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 9\r\n"),
                "line 4: vertex index 9 is out of range");
    // tinyobjloader separates tokens by spaces and tabs only: it would read "3\f99" as 3.
    expectError(write("ff.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\f99\n"),
                "line 4: vertex index '3\f99' is not an integer");
    // The most negative integer has no positive counterpart: no overflow, a plain refusal.
    expectError(write("min.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -9223372036854775808\n"),
                "line 4: relative vertex index -9223372036854775808 is out of range");
    expectError(write("max.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9223372036854775807\n"),
                "line 4: vertex index 9223372036854775807 is out of range");
    expectError(write("over.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9223372036854775808\n"),
                "line 4: vertex index '9223372036854775808' is not an integer");
}

TEST_F(LoadObj, FacesWithTooManyCornersAreRefused) {
    std::string text;
    std::string face = "f";
    for (std::size_t i = 0; i <= kMaxFaceCorners; ++i) {
        const double angle = 2.0 * 3.14159265358979 * double(i) / double(kMaxFaceCorners + 1);
        text += fmt::format("v {} {} 0\n", std::cos(angle), std::sin(angle));
        face += fmt::format(" {}", i + 1);
    }
    expectError(write("many.obj", text + face + "\n"),
                fmt::format("a face has {} corners, at most {} are allowed", kMaxFaceCorners + 1,
                            kMaxFaceCorners));
}

TEST_F(LoadObj, OnlyRegularFilesAreRead) {
    expectError("/dev/null", "not a regular file (a mesh must be a file, not a device or a pipe)");
}

TEST_F(LoadObj, NonFiniteCoordinateIsAnErrorWithItsLine) {
    expectError(write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"),
                "line 2: coordinate 'nan' is not a finite number");
    expectError(write("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1e999 0\nf 1 2 3\n"),
                "line 3: coordinate '1e999' is not a finite number");
    expectError(write("huge.obj", "v 0 0 0\nv 1e300 0 0\nv 0 1 0\nf 1 2 3\n"),
                "line 2: coordinate '1e300' is beyond the limit of magnitude 1e6");
    expectError(write("big.obj", "v 0 0 0\nv 1 0 0\nv 0 1000001 0\nf 1 2 3\n"),
                "line 3: coordinate '1000001' is beyond the limit of magnitude 1e6");
    expectError(write("word.obj", "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n"),
                "line 2: 'zero' is not a number");
}

TEST_F(LoadObj, FileWithoutTrianglesIsAnError) {
    expectError(write("points.obj", kUnitSquare), "has no faces");
    expectError(write("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"),
                "all 1 faces have zero area");
}

TEST_F(LoadObj, FolderIsAnError) {
    std::filesystem::create_directories(m_dir / "folder.obj");
    expectError(m_dir / "folder.obj", "is a folder");
}

}  // namespace
}  // namespace stencilref::scenes
