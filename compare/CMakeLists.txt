# compare: image differences, the technique's diagnosis and the verdict (compare/compare.h).
add_library(stencilref_compare
    compare.cpp
    diagnosis.cpp
    files.cpp
    hints.cpp
    maps.cpp
    metadata.cpp
    metrics.cpp
    perceptual.cpp
)
add_library(stencilref::compare ALIAS stencilref_compare)
target_link_libraries(stencilref_compare
    PUBLIC stencilref::core
    PRIVATE $<BUILD_INTERFACE:stencilref::oiio_headers> TBB::tbb fmt::fmt stencilref::warnings)
