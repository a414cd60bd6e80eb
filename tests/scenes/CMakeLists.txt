stencilref_add_test(scenes
    camera_test.cpp
    gltf_test.cpp
    matrices_test.cpp
    meshes_test.cpp
    parse_test.cpp
    shading_test.cpp
    texture_test.cpp
)
target_link_libraries(scenes_test PRIVATE stencilref::scenes fmt::fmt)
