// D3DXMatrixReflect and D3DXMatrixShadow as GLM column-vector matrices (see matrices.h).

#include <glm/glm.hpp>

#include "core/error.h"
#include "scenes/matrices.h"

namespace stencilref::scenes {

glm::vec4 normalizePlane(const glm::vec4& plane) {
    const float length = glm::length(glm::vec3(plane));
    STENCILREF_CHECK_LT(0.0f, length);
    return plane / length;
}

glm::mat4 reflect(const glm::vec4& plane) {
    const glm::vec4 p = normalizePlane(plane);
    const glm::vec3 n(p);
    // m[column][row]: the linear part I - 2 n n^T is symmetric; the translation is -2 d n.
    glm::mat4 m(1.0f);
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) m[c][r] -= 2.0f * n[r] * n[c];
    m[3] = glm::vec4(-2.0f * p.w * n, 1.0f);
    return m;
}

glm::mat4 shadow(const glm::vec4& light, const glm::vec4& plane) {
    const glm::vec4 p = normalizePlane(plane);
    const float d = glm::dot(p, light);
    // Column-vector M[row r][col c] = d δrc − L_r P_c; GLM stores m[c][r].
    glm::mat4 m(0.0f);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m[c][r] = (r == c ? d : 0.0f) - light[r] * p[c];
    return m;
}

float lightSide(const glm::vec4& plane, const glm::vec4& light) {
    return glm::dot(normalizePlane(plane), light);
}

glm::vec4 orientTowards(const glm::vec4& plane, const glm::vec4& light) {
    const glm::vec4 p = normalizePlane(plane);
    const float side = glm::dot(p, light);
    STENCILREF_CHECK(side != 0.0f);
    return side > 0.0f ? p : -p;
}

}  // namespace stencilref::scenes
