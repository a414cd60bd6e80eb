#pragma once
/// The names both renderers and the comparison agree on: AOV channels and EXR metadata keys
/// (documented in docs/aov.md). One definition, so a renderer cannot misspell the contract.

#include <span>
#include <string>

#include <glm/glm.hpp>

namespace stencilref::aov {

// Channels beside R, G, B, A; all 32-bit float.
inline constexpr const char* kMirror = "mirror";  ///< 1 where the first visible surface is a mirror
inline constexpr const char* kBounces = "bounces";  ///< mirror reflections before the final surface
inline constexpr const char* kObjectId =
    "objectId";  ///< scene index + 1 of the final surface; 0 background
inline constexpr const char* kReceiver = "receiver";  ///< 1 where the final surface is a receiver
inline constexpr const char* kShadow = "shadow";      ///< 1 where that receiver point is in shadow
inline constexpr const char* kShadowLayers = "shadowLayers";  ///< caster surfaces towards the light
inline constexpr const char* kZ = "Z";  ///< positive view depth, unfolded; +inf background
inline constexpr const char* kStencil = "stencil";  ///< rasterizer only: final stencil value
/// `virtual<id>.R` etc.: the ray tracer's unmasked reflection of the mirror with objectId `id`.
std::string virtualChannel(int mirrorObjectId, char component);

// Metadata keys (EXR header attributes `stencilref:<key>`).
inline constexpr const char* kMetaRenderer = "renderer";      ///< "raytrace" or "raster"
inline constexpr const char* kMetaVariant = "variant";        ///< raster: "stencil" or "naive"
inline constexpr const char* kMetaToggles = "toggles";        ///< raster: protections turned off
inline constexpr const char* kMetaSpp = "spp";                ///< samples per pixel
inline constexpr const char* kMetaOffsets = "sampleOffsets";  ///< "x,y;x,y;..." in [0,1)²
inline constexpr const char* kMetaMaxDepth = "maxDepth";      ///< mirror levels
inline constexpr const char* kMetaLayers = "layers";          ///< "on" or "off"
inline constexpr const char* kMetaSceneFile = "sceneFile";
inline constexpr const char* kMetaSceneHash = "sceneHash";  ///< FNV-1a 64 of the scene file
inline constexpr const char* kMetaShadowAlpha = "shadowAlpha";
inline constexpr const char* kMetaToolVersion = "toolVersion";
inline constexpr const char* kMetaEmbreeVersion = "embreeVersion";
inline constexpr const char* kMetaMesaVersion = "mesaVersion";
inline constexpr const char* kMetaLlvmVersion = "llvmVersion";
inline constexpr const char* kMetaCpuIsa = "cpuIsa";
inline constexpr const char* kMetaGlRenderer = "glRenderer";
inline constexpr const char* kMetaGlVersion = "glVersion";

}  // namespace stencilref::aov

namespace stencilref {
/// The tool's version, e.g. "0.1.0".
const char* toolVersion();
/// The widest x86 vector ISA this CPU supports ("avx512", "avx2", "sse4.2", ...).
std::string cpuIsa();
/// "x,y;x,y;..." with 9 significant digits: the metadata form of sample offsets.
std::string formatOffsets(std::span<const glm::vec2> offsets);
}  // namespace stencilref
