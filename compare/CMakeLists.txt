# compare: image differences, maps, the technique-aware diagnosis and the verdict (to come).
add_library(stencilref_compare INTERFACE)
add_library(stencilref::compare ALIAS stencilref_compare)
target_link_libraries(stencilref_compare INTERFACE stencilref::core)
