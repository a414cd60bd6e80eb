// compare from an installed stencilref, built with pkg-config's flags alone: an image against
// itself passes, against a copy with one black pixel it fails on exactly that pixel.

#include <cstdio>

#include "compare/compare.h"
#include "core/image.h"

int main() {
    using namespace stencilref;
    Image reference(4, 4);
    for (float& v : reference.channel(1)) v = 0.5f;
    Image test = reference;
    test.at(1, 2, 3) = 0.0f;
    const compare::CompareResult same = compare::compare(reference, reference, {});
    const compare::CompareResult differ = compare::compare(reference, test, {});
    std::printf("same: %s, one black pixel: %s (%zu failing)\n", compare::statusName(same.status),
                compare::statusName(differ.status), differ.metrics.pixelsOverFail);
    return same.status == compare::Status::Pass && differ.status == compare::Status::Fail &&
                   differ.metrics.pixelsOverFail == 1
               ? 0
               : 1;
}
