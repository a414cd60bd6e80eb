add_executable(render_both render_both.cpp)
target_link_libraries(render_both PRIVATE stencilref::scenes stencilref::warnings)
