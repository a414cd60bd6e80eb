# The stencilref executable: a thin layer of CLI11 subcommands over the libraries.
add_executable(stencilref
    main.cpp
    info.cpp
    export.cpp
    raster.cpp
    bench_raster.cpp
    trace.cpp
    compare.cpp
    validate.cpp
    bench_compare.cpp
    bench_trace.cpp
    bench_scene.cpp
    bundled.cpp
    outputs.cpp
    progress.cpp
    reproduce.cpp
    util.cpp
)
target_link_libraries(stencilref PRIVATE
    stencilref::scenes stencilref::core stencilref::raster stencilref::raytrace stencilref::compare stencilref::validate CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt
    stencilref::warnings)
# CLI11 is header-only and, with nlohmann-json and fmt, about two thirds of the compile time of
# each subcommand's file: parsed once here instead of in every file.
target_precompile_headers(stencilref PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <fmt/format.h>)
