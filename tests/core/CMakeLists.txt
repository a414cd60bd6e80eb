stencilref_add_test(core
    aov_test.cpp
    atomic_file_test.cpp
    image_backends_test.cpp
    image_hardening_test.cpp
    image_test.cpp
    json_test.cpp
    suggest_test.cpp
)
# OpenImageIO writes the half-float files that stencilref itself never writes.
target_link_libraries(core_test PRIVATE stencilref::core OpenImageIO::OpenImageIO)
# OpenEXR writes the headers stencilref itself never writes (data windows, typed attributes).
target_link_libraries(core_test PRIVATE OpenEXR::OpenEXR)
