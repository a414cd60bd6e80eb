#pragma once
/// The JSON outputs of the subcommands (`--json FILE`), written one way. Their conventions
/// (docs/cli.md): every key is camelCase, units are in the key or documented; a value that does
/// not apply is null. Result structs are serialised with NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE, so a
/// member's name is its key; a `to_json` written out by hand is left for keys that are C++
/// keywords (`virtual`) and for keys present only sometimes.

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace stencilref::cli {

/// `value` as the text of a JSON output: indented by 2, a final newline. A string that is not
/// valid UTF-8 (a file name in another encoding) has its bad bytes replaced by U+FFFD, instead of
/// failing the whole output.
std::string jsonText(const nlohmann::json& value);

/// Writes jsonText(value) to `path` through writeTextOutput (atomically; "-" is stdout). Throws
/// stencilref::Error when the file cannot be written.
void writeJsonOutput(const std::string& path, const nlohmann::json& value);

}  // namespace stencilref::cli

NLOHMANN_JSON_NAMESPACE_BEGIN
/// std::optional as JSON: null when empty, else the value (nlohmann 3.11 has no serializer for it).
template <typename T>
struct adl_serializer<std::optional<T>> {
    /// Empty: null; otherwise the value's JSON.
    static void to_json(json& j, const std::optional<T>& value) {
        if (value)
            j = *value;
        else
            j = nullptr;
    }
    /// Null: empty; otherwise the value read as T.
    static void from_json(const json& j, std::optional<T>& value) {
        if (j.is_null())
            value.reset();
        else
            value = j.get<T>();
    }
};
NLOHMANN_JSON_NAMESPACE_END
