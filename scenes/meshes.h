#pragma once
/// The built-in meshes, in object space, front faces counter-clockwise seen from outside, with
/// unit normals and uvs on every vertex. Scenes place them with a Transform.

#include <filesystem>
#include <string>

#include <glm/glm.hpp>

#include "scenes/scenes.h"

namespace stencilref::scenes {

/// An axis-aligned box of `size`, centred on the origin; 24 vertices (flat faces), each face's
/// uvs span [0, 1]².
Mesh makeBox(glm::vec3 size);
/// A rectangle in the XY plane, centred, front face +Z; uv (0,0) at (-w/2, -h/2).
Mesh makeQuad(glm::vec2 size);
/// A rectangle in the XZ plane, centred, front face +Y, split into nx × nz cells of two
/// triangles; uv runs from 0 to nx along +x and from 0 to nz along -z (one texture tile per cell).
Mesh makeGrid(glm::vec2 size, glm::ivec2 divisions);
/// A UV sphere of `radius` centred on the origin with `segments` longitudes and segments / 2
/// latitudes (segments >= 3); smooth normals; pole triangles that would be degenerate dropped.
Mesh makeSphere(float radius, int segments);
/// Newell's Utah teapot from its 32 bicubic Bezier patches, each tessellated to subdivisions ×
/// subdivisions quads (subdivisions >= 1), in Newell's own units (about 6.4 wide, 3.15 tall)
/// turned to y up and standing on y = 0, spout towards +x; smooth normals from the patch
/// derivatives, degenerate triangles at the poles dropped.
Mesh makeTeapot(int subdivisions);
/// A Wavefront OBJ through tinyobjloader: its normals and uvs when present, else flat face
/// normals. Throws stencilref::Error (at `pointer` of `sceneFile`) when the file is missing,
/// unreadable or malformed (face index out of range, NaN coordinates).
Mesh loadObj(const std::filesystem::path& path, const std::string& sceneFile,
             const std::string& pointer);

/// A scene transform: scale, then rotate about X, then Y, then Z (degrees), then translate.
struct Transform {
    glm::vec3 scale{1.0f};
    glm::vec3 rotateDeg{0.0f};
    glm::vec3 translate{0.0f};

    /// The column-vector matrix T * Rz * Ry * Rx * S.
    glm::mat4 matrix() const;
};

/// Applies `m` to a mesh: positions by m, normals by the inverse transpose (renormalised),
/// winding flipped when det(m) < 0; then drops degenerate triangles. Returns the new mesh.
Mesh transformMesh(const Mesh& mesh, const glm::mat4& m);

/// Drops triangles whose area is zero (relative to the mesh's size) or whose positions are not
/// finite, and replaces non-finite or zero normals with the face normal. Unused vertices stay.
void dropDegenerateTriangles(Mesh& mesh);

}  // namespace stencilref::scenes
