#pragma once
/// glTF 2.0 and OBJ copies of a scene for other engines (`stencilref export`), and glTF meshes
/// in scene files (`"mesh": {"type": "gltf", ...}`). docs/engines.md describes what an export
/// holds; scenes/README.md the mesh type.
///
/// An export holds the exact world-space triangles both renderers draw, one glTF mesh and node
/// per object, in the scene's order, every node's transform the identity. The texture
/// coordinates follow glTF (v = 0 at the image's top): TEXCOORD_0 = (u, 1 - v) of the scene's
/// (u, v); the attribute _STENCILREF_UV keeps (u, v) itself, bit for bit, so that a re-import
/// gives the scene's own floats.

#include <filesystem>
#include <string>
#include <string_view>

#include "scenes/scenes.h"

namespace stencilref::scenes {

/// The file formats of an export.
enum class ExportFormat {
    Gltf,  ///< .gltf: JSON with the buffer embedded as a base64 data URI (one file)
    Glb,   ///< .glb: binary glTF, the JSON and the buffer in one file
    Obj,   ///< .obj: Wavefront OBJ, triangles only (materials, camera and lights are comments)
};

/// The format a file name asks for by its extension (any case). Throws stencilref::Error naming
/// the file when the extension is none of .gltf, .glb, .obj.
ExportFormat exportFormatFor(const std::filesystem::path& path);

/// The bytes of `scene` in `format`. Textures are embedded as the bytes of their files (PNG or
/// JPEG; any other texture file is refused with a stencilref::Error naming it). Deterministic.
std::string exportScene(const Scene& scene, ExportFormat format);

/// Which mesh of a glTF file an object takes.
struct GltfMeshSelector {
    std::string name;  ///< the mesh's name; empty: the file's only mesh
};

/// Reads one mesh of a glTF file (.gltf with embedded or relative buffers, or .glb): the
/// triangles of all its primitives, positions as stored (node transforms are not applied),
/// NORMAL (else flat face normals), _STENCILREF_UV or else TEXCOORD_0 turned to the scene's
/// convention (v = 1 - v_gltf). Throws stencilref::Error at `pointer` of `sceneFile` for a
/// missing or malformed file, a missing mesh, or a primitive it cannot take (not triangles,
/// sparse or non-float attributes, indices out of range, non-finite values).
Mesh loadGltfMesh(const std::filesystem::path& path, const GltfMeshSelector& selector,
                  const std::string& sceneFile, const std::string& pointer);

}  // namespace stencilref::scenes
