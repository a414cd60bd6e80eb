# cli tests: the stencilref executable as a user meets it (exit codes, messages, JSON outputs).
stencilref_add_test(cli
    cli_test.cpp
    export_cli_test.cpp
    messages_test.cpp
    trace_cli_test.cpp
)
target_link_libraries(cli_test PRIVATE stencilref::core nlohmann_json::nlohmann_json)
