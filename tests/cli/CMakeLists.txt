stencilref_add_test(cli
    cli_test.cpp
)
target_link_libraries(cli_test PRIVATE nlohmann_json::nlohmann_json)
