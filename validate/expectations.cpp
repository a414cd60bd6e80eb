#include "validate/expectations.h"
namespace stencilref::validate {
void checkExpectations(const scenes::Scene&) {}
}  // namespace stencilref::validate
