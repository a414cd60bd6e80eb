// The OpenImageIO plugin (core/detail/oiio_plugin.h): everything stencilref asks of OpenImageIO
// at run time, built as its own module so that only the commands that need it load it.

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "core/detail/oiio_plugin.h"
#include "core/detail/quiet_stderr.h"

namespace stencilref::detail {

namespace {

/// OpenImageIO's text for the last failure of `io` (or the global one), never empty, on one
/// line: OpenImageIO gathers one line per report ("PNG read error: IDAT: CRC error", then "PNG
/// library error"); they are joined with "; ", leaving out a line another one already holds.
template <typename IO>
std::string oiioError(IO* io) {
    std::string text = io ? io->geterror() : std::string();
    if (text.empty()) text = OIIO::geterror();
    std::vector<std::string> lines;
    for (std::size_t start = 0; start <= text.size();) {
        const std::size_t end = std::min(text.find('\n', start), text.size());
        std::string line = text.substr(start, end - start);
        while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.pop_back();
        if (!line.empty()) lines.push_back(std::move(line));
        start = end + 1;
    }
    std::string joined;
    for (std::size_t i = 0; i < lines.size(); ++i) {
        bool heldElsewhere = false;
        for (std::size_t k = 0; k < lines.size() && !heldElsewhere; ++k)
            heldElsewhere = k != i && (lines[k].find(lines[i]) != std::string::npos &&
                                       (lines[k] != lines[i] || k < i));
        if (heldElsewhere) continue;
        if (!joined.empty()) joined += "; ";
        joined += lines[i];
    }
    return joined.empty() ? std::string("unknown OpenImageIO error") : joined;
}

/// The shortest text that reads back as `x`.
std::string shortest(float x) {
    char text[32];
    const auto end = std::to_chars(text, text + sizeof text, x).ptr;
    return std::string(text, end);
}

class Input final : public OiioInput {
public:
    Input(std::unique_ptr<OIIO::ImageInput> in) : m_in(std::move(in)), m_spec(m_in->spec()) {
        m_png = m_in->format_name() == std::string("png");
        formatName = m_in->format_name();
        x = m_spec.x;
        y = m_spec.y;
        width = m_spec.width;
        height = m_spec.height;
        depth = m_spec.depth;
        for (int c = 0; c < m_spec.nchannels; ++c) channelNames.push_back(m_spec.channel_name(c));
        floatingPoint = m_spec.format.is_floating_point();
        for (const OIIO::ParamValue& attribute : m_spec.extra_attribs) {
            const std::string name = attribute.name().string();
            if (attribute.type() == OIIO::TypeString)
                strings[name] = attribute.get_string();
            else if (attribute.type() == OIIO::TypeInt)
                numbers[name] = std::to_string(attribute.get_int());
            else if (attribute.type() == OIIO::TypeFloat)
                numbers[name] = shortest(attribute.get_float());
            else
                otherTypes[name] = attribute.type().c_str();
        }
    }

    ~Input() override {
        const QuietStderr quiet(m_png);
        m_in.reset();
    }

    bool readRows(int y0, int y1, float* into, std::string& error) override {
        // A file whose channels share one type other than float (8- and 16-bit PNGs) is read in
        // that type and converted here: asked for float, OpenImageIO's read_scanlines converts
        // through 64 MB of scratch allocated on every call, whatever the rows asked for (under
        // AddressSanitizer reading a 16×12 PNG took a second). Files of mixed channel types are
        // converted by OpenImageIO.
        const bool convert =
            m_spec.channelformats.empty() && m_spec.format != OIIO::TypeDesc::FLOAT;
        const std::size_t values =
            std::size_t(y1 - y0) * std::size_t(m_spec.width) * std::size_t(m_spec.nchannels);
        if (convert) m_native.resize(values * m_spec.format.size());
        const QuietStderr quiet(m_png);
        const bool read =
            m_in->read_scanlines(0, 0, y0, y1, 0, 0, m_spec.nchannels,
                                 convert ? OIIO::TypeDesc::UNKNOWN : OIIO::TypeDesc::FLOAT,
                                 convert ? static_cast<void*>(m_native.data()) : into) &&
            (!convert || OIIO::convert_pixel_values(m_spec.format, m_native.data(),
                                                    OIIO::TypeDesc::FLOAT, into, int(values)));
        if (!read) error = oiioError(m_in.get());
        return read;
    }

private:
    std::unique_ptr<OIIO::ImageInput> m_in;
    OIIO::ImageSpec m_spec;
    bool m_png = false;  ///< libpng is speaking (QuietStderr around every call)
    /// One strip in the file's own type, for files of one channel type other than float.
    std::vector<unsigned char> m_native;
};

std::unique_ptr<OiioInput> open(const std::string& file, std::string& error) {
    std::unique_ptr<OIIO::ImageInput> in;
    {
        const QuietStderr quiet(hasPngSignature(file));
        in = OIIO::ImageInput::open(file);
    }
    if (!in) {
        error = oiioError<OIIO::ImageInput>(nullptr);
        return nullptr;
    }
    return std::make_unique<Input>(std::move(in));
}

YeeResult compareYee(const float* a, const float* b, int width, int height, int threads) {
    const OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::FLOAT);
    // Wrapped, not copied: the callers' buffers outlive the call.
    const OIIO::ImageBuf bufferA(spec, const_cast<float*>(a));
    const OIIO::ImageBuf bufferB(spec, const_cast<float*>(b));
    OIIO::ImageBufAlgo::CompareResults yee;
    YeeResult r;
    r.failed =
        OIIO::ImageBufAlgo::compare_Yee(bufferA, bufferB, yee, 100.0f, 45.0f, OIIO::ROI(), threads);
    if (r.failed < 0) r.error = oiioError<OIIO::ImageBuf>(nullptr);
    r.maxError = yee.maxerror;
    r.x = yee.maxx;
    r.y = yee.maxy;
    return r;
}

const OiioPlugin kPlugin{kOiioPluginVersion, open, compareYee};

}  // namespace

}  // namespace stencilref::detail

extern "C" __attribute__((visibility("default"))) const stencilref::detail::OiioPlugin*
stencilref_oiio_plugin() {
    return &stencilref::detail::kPlugin;
}
