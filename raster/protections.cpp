// The protection table (docs/technique.md, "The protections") and the names derived from it.

#include <algorithm>
#include <iterator>
#include <string>
#include <vector>

#include "raster/raster.h"

namespace stencilref::raster {

std::span<const ProtectionInfo> protectionTable() {
    static constexpr ProtectionInfo kTable[] = {
        {"no-mirror-stencil",
         "Draw the reflected scene without the mirror's stencil mask: the reflection is painted "
         "outside the mirror",
         &Protections::mirrorStencil, true},
        {"no-clip-plane",
         "No clip plane at the mirror in the reflected pass: what is behind the mirror appears "
         "in it",
         &Protections::clipPlane, false},
        {"no-cull-flip",
         "Keep glFrontFace(GL_CCW) in the reflected pass: the reflected objects are drawn inside "
         "out",
         &Protections::cullFlip, false},
        {"no-depth-reset",
         "Do not reset depth inside the mirror: the reflection is hidden behind the mirror's own "
         "depth (the mirror shows only its surface)",
         &Protections::depthReset, false},
        {"no-shadow-stencil",
         "No accept-once stencil bit: where flattened polygons overlap the shadow is blended "
         "again, darker ((1 - alpha)^layers: double blending)",
         &Protections::shadowStencil, true},
        {"no-receiver-stencil",
         "Do not confine shadows to the receiver's pixels: the shadow hangs off the receiver's "
         "edge",
         &Protections::receiverStencil, true},
        {"no-caster-clip",
         "Do not clip casters at the receiver plane: caster parts below the plane cast false "
         "shadows",
         &Protections::casterClip, false},
    };
    static_assert(std::size(kTable) == kProtectionCount);
    return kTable;
}

Protections Protections::naive() {
    Protections p;
    for (const ProtectionInfo& info : protectionTable())
        if (info.offInNaive) p.*info.flag = false;
    return p;
}

std::vector<std::string> Protections::disabledNames() const {
    std::vector<std::string> names;
    for (const ProtectionInfo& info : protectionTable())
        if (!(this->*info.flag)) names.emplace_back(info.toggle);
    return names;
}

std::string variantName(const Protections& protections) {
    if (protections == Protections{}) return kStencilVariant;
    if (protections == Protections::naive()) return kNaiveVariant;
    std::string name;
    for (const std::string& toggle : protections.disabledNames())
        name += (name.empty() ? "" : ",") + toggle;
    return name;
}

std::optional<Protections> protectionsFromName(std::string_view name) {
    if (name == kStencilVariant) return Protections{};
    if (name == kNaiveVariant) return Protections::naive();
    if (name.empty()) return std::nullopt;
    Protections protections;
    while (!name.empty()) {
        const std::size_t comma = name.find(',');
        const std::string_view toggle = name.substr(0, comma);
        const auto table = protectionTable();
        const auto row = std::find_if(table.begin(), table.end(),
                                      [&](const ProtectionInfo& p) { return toggle == p.toggle; });
        if (row == table.end() || !(protections.*(row->flag))) return std::nullopt;
        protections.*(row->flag) = false;
        name = comma == std::string_view::npos ? std::string_view{} : name.substr(comma + 1);
        if (comma != std::string_view::npos && name.empty()) return std::nullopt;
    }
    return protections;
}

}  // namespace stencilref::raster
