#pragma once
// TEMPORARY stand-in until the validate-scenes branch lands (its version replaces this file).
#include "scenes/scenes.h"
namespace stencilref::validate {
void checkExpectations(const scenes::Scene& scene);
}
