#pragma once
// Test support: the check of a located error, `FILE: /json/pointer: message`, that the readers'
// tests make of every refused input.

#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "core/error.h"

namespace stencilref::testing {

/// Runs `call` and expects it to throw a stencilref::Error at JSON pointer `pointer` whose
/// message is `message`, naming `file` where one is given.
template <class Call>
void expectErrorAt(Call&& call, const std::optional<std::string>& file, const std::string& pointer,
                   const std::string& message) {
    try {
        call();
        ADD_FAILURE() << "expected an error at " << pointer;
    } catch (const Error& e) {
        if (file) {
            EXPECT_EQ(e.file(), *file) << e.what();
        }
        EXPECT_EQ(e.location(), pointer) << e.what();
        EXPECT_EQ(e.message(), message) << e.what();
    }
}

}  // namespace stencilref::testing
