#pragma once
/// The contract every renderer writes and the comparison reads (docs/aov.md): the AOV channels
/// with their fill values, and the EXR metadata with one spelling for every value. Defined once
/// here, so that no renderer can write its own version of it.

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace stencilref::aov {

/// The AOV channels, in the order renderers keep their planes (the rasterizer's attachments
/// 1..7 and the ray tracer's tile planes follow Mirror..Z). All are 32-bit float.
enum class Aov {
    Mirror,        ///< 1 where the first visible surface is a mirror
    Bounces,       ///< mirror reflections before the final surface (0 direct)
    ObjectId,      ///< scene index + 1 of the final surface; 0 the background
    Receiver,      ///< 1 where the final surface is a shadow receiver
    Shadow,        ///< 1 where that receiver point is in shadow
    ShadowLayers,  ///< caster surfaces between that point and the shadow light
    Z,             ///< positive view depth of the final point, unfolded; +inf the background
    Stencil,       ///< the rasterizer's final 8-bit stencil value (the rasterizer only)
};
/// Every channel of Aov.
inline constexpr int kAovCount = 8;
/// Mirror..Z: the channels both renderers write (Stencil is the rasterizer's alone).
inline constexpr int kSharedAovCount = 7;

/// One row of the channel table.
struct AovChannel {
    Aov aov;
    const char* name;  ///< the EXR channel name
    float fill;        ///< the value where nothing is drawn: a pixel that shows the background
};

/// The channel table, in Aov order. docs/aov.md is checked against it by a test.
inline constexpr std::array<AovChannel, kAovCount> kAovTable = {{
    {Aov::Mirror, "mirror", 0.0f},
    {Aov::Bounces, "bounces", 0.0f},
    {Aov::ObjectId, "objectId", 0.0f},
    {Aov::Receiver, "receiver", 0.0f},
    {Aov::Shadow, "shadow", 0.0f},
    {Aov::ShadowLayers, "shadowLayers", 0.0f},
    {Aov::Z, "Z", std::numeric_limits<float>::infinity()},
    {Aov::Stencil, "stencil", 0.0f},
}};

/// The row of `a`.
constexpr const AovChannel& channelInfo(Aov a) { return kAovTable[std::size_t(a)]; }
/// The EXR channel name of `a`.
constexpr const char* channelName(Aov a) { return channelInfo(a).name; }
/// The value of `a` where nothing is drawn.
constexpr float fillValue(Aov a) { return channelInfo(a).fill; }

// The channel names as constants, for code and tests that name one channel.
inline constexpr const char* kMirror = channelName(Aov::Mirror);
inline constexpr const char* kBounces = channelName(Aov::Bounces);
inline constexpr const char* kObjectId = channelName(Aov::ObjectId);
inline constexpr const char* kReceiver = channelName(Aov::Receiver);
inline constexpr const char* kShadow = channelName(Aov::Shadow);
inline constexpr const char* kShadowLayers = channelName(Aov::ShadowLayers);
inline constexpr const char* kZ = channelName(Aov::Z);
inline constexpr const char* kStencil = channelName(Aov::Stencil);

// The bits of the `stencil` channel, the rasterizer's 8-bit stencil value (docs/architecture.md,
// "The 8 stencil bits"): the rasterizer draws with them, the comparison reads them.
/// Mask of the mirror-id bits (ids 1..kStencilMaxMirrors).
inline constexpr std::uint8_t kStencilMirrorMask = 0x07;
/// Mask of the receiver-id bits (the id is shifted left by kStencilReceiverShift).
inline constexpr std::uint8_t kStencilReceiverMask = 0x78;
/// Where the receiver id starts in the stencil value.
inline constexpr int kStencilReceiverShift = 3;
/// The accept-once bit of the shadow passes.
inline constexpr std::uint8_t kStencilAcceptOnceBit = 0x80;
/// The most mirror ids the mirror bits hold (3 bits).
inline constexpr int kStencilMaxMirrors = kStencilMirrorMask;
/// The most receiver ids the receiver bits hold (4 bits).
inline constexpr int kStencilMaxReceivers = kStencilReceiverMask >> kStencilReceiverShift;
static_assert((kStencilMirrorMask & kStencilReceiverMask) == 0 &&
              ((kStencilMirrorMask | kStencilReceiverMask) & kStencilAcceptOnceBit) == 0 &&
              (kStencilMirrorMask | kStencilReceiverMask | kStencilAcceptOnceBit) == 0xff);

/// `virtual<id>.R` etc.: the ray tracer's unmasked reflection of the mirror with objectId `id`.
std::string virtualChannel(int mirrorObjectId, char component);
/// Whether `name` claims to be a virtual image's channel (it starts with `virtual`).
bool looksLikeVirtualChannel(std::string_view name);
/// A virtual image's channel, parsed.
struct VirtualChannel {
    int mirrorObjectId = 0;  ///< positive
    char component = 'R';    ///< 'R', 'G' or 'B'
};
/// The mirror id and component of `name` when it is `virtual<id>.<R|G|B>` with a positive id
/// (exactly as virtualChannel writes it); nullopt otherwise.
std::optional<VirtualChannel> parseVirtualChannel(std::string_view name);

/// The prefix of the image file attributes (EXR header attributes, PNG text) that hold an
/// Image's metadata: `stencilref:<key>`, the keys below.
inline constexpr std::string_view kMetadataPrefix = "stencilref:";

// Metadata keys (EXR header attributes `stencilref:<key>`).
inline constexpr const char* kMetaRenderer = "renderer";      ///< "raytrace" or "raster"
inline constexpr const char* kMetaVariant = "variant";        ///< raster: the variant's name
inline constexpr const char* kMetaToggles = "toggles";        ///< raster: protections turned off
inline constexpr const char* kMetaSpp = "spp";                ///< samples per pixel
inline constexpr const char* kMetaOffsets = "sampleOffsets";  ///< "x,y;x,y;..." in [0,1)²
inline constexpr const char* kMetaMaxDepth = "maxDepth";      ///< mirror levels
inline constexpr const char* kMetaLayers = "layers";          ///< "on" or "off"
inline constexpr const char* kMetaSceneFile = "sceneFile";
inline constexpr const char* kMetaSceneHash = "sceneHash";      ///< FNV-1a 64 of the scene file
inline constexpr const char* kMetaShadowAlpha = "shadowAlpha";  ///< a number, or kNoShadow
inline constexpr const char* kMetaToolVersion = "toolVersion";
inline constexpr const char* kMetaEmbreeVersion = "embreeVersion";
inline constexpr const char* kMetaMesaVersion = "mesaVersion";
inline constexpr const char* kMetaLlvmVersion = "llvmVersion";
inline constexpr const char* kMetaCpuIsa = "cpuIsa";
inline constexpr const char* kMetaGlRenderer = "glRenderer";
inline constexpr const char* kMetaGlVersion = "glVersion";
/// raster: the sub-pixel bits it snapped vertices to (RasterConfig::subpixelBits); absent where
/// it kept the driver's own precision. compare takes it as the test's declared precision.
inline constexpr const char* kMetaSubpixelBits = "subpixelBits";

/// Every metadata key above.
inline constexpr std::array<const char*, 18> kMetadataKeys = {
    kMetaRenderer,    kMetaVariant,       kMetaToggles,     kMetaSpp,         kMetaOffsets,
    kMetaMaxDepth,    kMetaLayers,        kMetaSceneFile,   kMetaSceneHash,   kMetaShadowAlpha,
    kMetaToolVersion, kMetaEmbreeVersion, kMetaMesaVersion, kMetaLlvmVersion, kMetaCpuIsa,
    kMetaGlRenderer,  kMetaGlVersion,     kMetaSubpixelBits};

/// The value of kMetaShadowAlpha for a scene without a shadow.
inline constexpr const char* kNoShadow = "none";

/// What every renderer records about how an image was made: the metadata both write alike.
struct Provenance {
    std::string renderer;                      ///< "raytrace" or "raster"
    int spp = 1;                               ///< samples per pixel
    std::span<const glm::vec2> sampleOffsets;  ///< the offsets of those samples, in [0,1)²
    int maxDepth = 1;                          ///< mirror levels drawn
    bool layers = false;                       ///< whether shadowLayers counts distinct surfaces
    std::string sceneFile;                     ///< the scene file as given
    std::string sceneHash;                     ///< FNV-1a 64 of its bytes
    std::optional<float> shadowAlpha;          ///< nullopt: the scene has no shadow
};

/// Writes the common keys of `provenance`, plus toolVersion and cpuIsa, into `metadata`.
/// Renderer-specific keys (variant, toggles, library versions) are the renderer's to add.
void writeCommonMetadata(std::map<std::string, std::string>& metadata,
                         const Provenance& provenance);

/// A float in the metadata's one spelling: the shortest decimal that reads back to the same
/// float ("0.3" for 0.3f), as strtof reads it.
std::string formatFloat(float value);
/// The float of formatFloat's text (as strtof reads it); nullopt unless the whole text is one
/// finite number.
std::optional<float> parseFloat(std::string_view text);
/// "x,y;x,y;..." with formatFloat: the metadata form of sample offsets.
std::string formatOffsets(std::span<const glm::vec2> offsets);
/// The offsets of formatOffsets' text, each in [0,1)²; nullopt (and the first item that is not
/// an offset x,y in `bad`) when the text is not such a list.
std::optional<std::vector<glm::vec2>> parseOffsets(std::string_view text,
                                                   std::string* bad = nullptr);

}  // namespace stencilref::aov
