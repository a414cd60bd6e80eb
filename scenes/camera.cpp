// The pinhole camera and the shared sub-pixel sample offsets.

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "core/error.h"
#include "scenes/scenes.h"

namespace stencilref::scenes {

glm::vec3 Camera::forward() const { return glm::normalize(target - eye); }

glm::vec3 Camera::right() const { return glm::normalize(glm::cross(forward(), up)); }

glm::vec3 Camera::trueUp() const { return glm::cross(right(), forward()); }

glm::mat4 Camera::view() const { return glm::lookAt(eye, target, up); }

glm::mat4 Camera::projection() const {
    return glm::perspective(glm::radians(fovYDeg), float(width) / float(height), nearClip, farClip);
}

glm::vec3 Camera::rayDirection(float px, float py) const {
    // The image plane at distance 1: NDC x in [-1, 1] left to right, y in [-1, 1] bottom to
    // top, so image row 0 (py = 0) is NDC y = +1.
    const float tanHalf = std::tan(glm::radians(fovYDeg) * 0.5f);
    const float aspect = float(width) / float(height);
    const float ndcX = 2.0f * px / float(width) - 1.0f;
    const float ndcY = 1.0f - 2.0f * py / float(height);
    return glm::normalize(forward() + (ndcX * tanHalf * aspect) * right() +
                          (ndcY * tanHalf) * trueUp());
}

float Camera::viewDepth(const glm::vec3& p) const { return glm::dot(p - eye, forward()); }

std::vector<glm::vec2> sampleOffsets(int spp) {
    STENCILREF_CHECK_LE(1, spp);
    // R2: the additive recurrence with the plastic number's powers (Roberts 2018); its first
    // point is the pixel centre, so the centre sample (the AOVs' sample) is always sample 0.
    constexpr double kPlastic = 1.32471795724474602596;
    constexpr double kA1 = 1.0 / kPlastic;
    constexpr double kA2 = 1.0 / (kPlastic * kPlastic);
    std::vector<glm::vec2> offsets;
    offsets.reserve(std::size_t(spp));
    for (int i = 0; i < spp; ++i) {
        const double x = 0.5 + kA1 * i;
        const double y = 0.5 + kA2 * i;
        offsets.emplace_back(float(x - std::floor(x)), float(y - std::floor(y)));
    }
    return offsets;
}

glm::vec4 Light::homogeneous() const {
    if (type == LightType::Point) return glm::vec4(position, 1.0f);
    return glm::vec4(-direction, 0.0f);
}

glm::vec3 Light::directionTo(const glm::vec3& p) const {
    if (type == LightType::Point) return glm::normalize(position - p);
    return -direction;
}

}  // namespace stencilref::scenes
