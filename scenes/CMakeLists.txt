# scenes: the scene model, its JSON format, the D3DX matrices, textures and built-in meshes.
add_library(stencilref_scenes
    camera.cpp
    gltf.cpp
    limits.cpp
    matrices.cpp
    meshes.cpp
    obj.cpp
    parse.cpp
    scene.cpp
    teapot.cpp
    texture.cpp
)
add_library(stencilref::scenes ALIAS stencilref_scenes)
target_link_libraries(stencilref_scenes
    PUBLIC stencilref::core glm::glm
    PRIVATE nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF
            stencilref::warnings)
