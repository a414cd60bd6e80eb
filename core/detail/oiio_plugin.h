#pragma once
/// The OpenImageIO plugin: a module of our own (stencilref_oiio.so, core/oiio_module.cpp),
/// loaded with dlopen the first time a command needs OpenImageIO (a format other than EXR and
/// PNG, a PNG the direct reader leaves to it, Yee's metric), so that no other command pays for
/// loading OpenImageIO's 270 libraries. The interface speaks only the standard library's types
/// and reports failures as text: the module holds no copy of core and throws nothing across.
/// docs/architecture.md gives the lookup of the file.

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace stencilref::detail {

/// A file opened by OpenImageIO (subimage 0): its header, then its rows as interleaved float.
class OiioInput {
public:
    virtual ~OiioInput() = default;

    std::string formatName;  ///< OpenImageIO's name of the format: "png", "openexr", "tiff", ...
    int x = 0, y = 0;        ///< the origin of the data window
    int width = 0, height = 0, depth = 0;
    std::vector<std::string> channelNames;       ///< in the file's order
    bool floatingPoint = false;                  ///< the pixels are stored as floating-point values
    std::map<std::string, std::string> strings;  ///< the string attributes, by name
    /// The scalar int and float attributes as text (the shortest that reads back), by name.
    std::map<std::string, std::string> numbers;
    /// The type (OpenImageIO's name of it) of every other attribute, by name.
    std::map<std::string, std::string> otherTypes;

    /// Reads the file's rows y0 .. y1 − 1 (file coordinates) into `into`, channels interleaved,
    /// converted to float as OpenImageIO converts them; false with `error` (one line) if not.
    virtual bool readRows(int y0, int y1, float* into, std::string& error) = 0;
};

/// What Yee's metric gives (OpenImageIO's compare_Yee).
struct YeeResult {
    int failed = 0;       ///< pixels that fail, or −1 with `error` set
    double maxError = 0;  ///< the largest perceptual difference
    int x = 0, y = 0;     ///< where it is
    std::string error;
};

/// The module's entry points. `version` is kOiioPluginVersion of the build that made it.
struct OiioPlugin {
    int version = 0;
    /// Opens `file`; null with `error` set (one line) when OpenImageIO cannot.
    std::unique_ptr<OiioInput> (*open)(const std::string& file, std::string& error) = nullptr;
    /// Yee's metric over two width × height images of interleaved linear R, G, B floats.
    YeeResult (*compareYee)(const float* a, const float* b, int width, int height,
                            int threads) = nullptr;
};

/// The version of the interface above: a module of another version is refused.
inline constexpr int kOiioPluginVersion = 2;
/// The module's file name and its entry point (extern "C", returning const OiioPlugin*).
inline constexpr const char* kOiioPluginFile = "stencilref_oiio.so";
inline constexpr const char* kOiioPluginEntry = "stencilref_oiio_plugin";
/// The environment variable that names the folder to load the module from, instead of the
/// folders beside the executable (tests, a relocated install).
inline constexpr const char* kPluginDirVariable = "STENCILREF_PLUGIN_DIR";

/// The module, loaded on the first call. Throws stencilref::Error, one line naming the file,
/// where it was looked for, and the Debian package when a library of OpenImageIO is missing.
const OiioPlugin& oiioPlugin();

}  // namespace stencilref::detail
