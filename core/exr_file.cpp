// OpenEXR files through OpenEXR (core/detail/exr_file.h).

#include "core/detail/exr_file.h"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>

#include "core/aov.h"
#include "core/error.h"
#include "core/image.h"
#include "core/threads.h"

namespace stencilref::detail {

void useEveryCoreForExr() {
    static std::once_flag once;
    std::call_once(once, [] { Imf::setGlobalThreadCount(usableThreads(0)); });
}

namespace {

/// An OpenEXR output stream on a stdio file whose failures carry errno's text, so that a full
/// disk reads "No space left on device". OpenEXR names the stream `file` in its messages.
class FileStream final : public Imf::OStream {
public:
    FileStream(std::FILE* f, const std::string& file) : Imf::OStream(file.c_str()), m_file(f) {}

    void write(const char c[], int n) override {
        errno = 0;
        if (std::fwrite(c, 1, std::size_t(n), m_file) != std::size_t(n)) fail();
    }
    std::uint64_t tellp() override {
        errno = 0;
        const off_t at = ftello(m_file);
        if (at < 0) fail();
        return std::uint64_t(at);
    }
    void seekp(std::uint64_t pos) override {
        errno = 0;
        if (fseeko(m_file, off_t(pos), SEEK_SET) != 0) fail();
    }

    /// errno of the first failure (OpenEXR drops those of the writes its destructor makes).
    int failure() const { return m_failure; }

private:
    [[noreturn]] void fail() {
        if (m_failure == 0) m_failure = errno != 0 ? errno : EIO;
        throw std::runtime_error(std::strerror(m_failure));
    }
    std::FILE* m_file;
    int m_failure = 0;
};

}  // namespace

void writeExr(const Image& image, const std::filesystem::path& temporary, const std::string& file) {
    useEveryCoreForExr();
    Imf::Header header(image.width(), image.height());
    header.compression() = Imf::ZIP_COMPRESSION;
    // OpenImageIO wrote an empty capture date (asked for an empty DateTime, which kept the
    // bytes of an image the same run after run); the same bytes keep it.
    header.insert("capDate", Imf::StringAttribute(""));
    for (const auto& [key, value] : image.metadata())
        if (!value.empty())
            header.insert(std::string(aov::kMetadataPrefix) + key, Imf::StringAttribute(value));
    // One slice per plane, written in one call: OpenEXR compresses the chunks on every core,
    // straight from the planes.
    Imf::FrameBuffer frame;
    const std::size_t rowBytes = std::size_t(image.width()) * sizeof(float);
    for (std::size_t c = 0; c < image.channelNames().size(); ++c) {
        const std::string& name = image.channelNames()[c];
        header.channels().insert(name, Imf::Channel(Imf::FLOAT));
        frame.insert(
            name,
            Imf::Slice(Imf::FLOAT,
                       const_cast<char*>(reinterpret_cast<const char*>(image.channel(c).data())),
                       sizeof(float), rowBytes));
    }
    std::FILE* f = std::fopen(temporary.c_str(), "wb");
    if (!f) throw Error(file, std::string("cannot write EXR: ") + std::strerror(errno));
    FileStream stream(f, file);
    try {
        {
            Imf::OutputFile out(stream, header, Imf::globalThreadCount());
            out.setFrameBuffer(frame);
            out.writePixels(image.height());
        }  // the line offset table is written when the file object ends
        if (stream.failure() != 0) throw std::runtime_error(std::strerror(stream.failure()));
        errno = 0;
        if (std::fflush(f) != 0) throw std::runtime_error(std::strerror(errno ? errno : EIO));
    } catch (const std::exception& e) {
        std::fclose(f);
        throw Error(file, std::string("cannot write EXR: ") + e.what());
    }
    errno = 0;
    if (std::fclose(f) != 0)
        throw Error(file, std::string("cannot write EXR: ") + std::strerror(errno ? errno : EIO));
}

}  // namespace stencilref::detail
