// The pinhole camera, its rays, the shared sub-pixel sample offsets and the lights' vectors.

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "core/error.h"
#include "scenes/scenes.h"
#include "scenes/shading.h"

namespace stencilref::scenes {

glm::vec3 Camera::forward() const { return glm::normalize(target - eye); }

glm::vec3 Camera::right() const { return glm::normalize(glm::cross(forward(), up)); }

glm::vec3 Camera::trueUp() const { return glm::cross(right(), forward()); }

glm::mat4 Camera::view() const { return glm::lookAt(eye, target, up); }

glm::mat4 Camera::projection() const {
    return glm::perspective(glm::radians(fovYDeg), float(width) / float(height), nearClip, farClip);
}

glm::vec3 Camera::rayDirection(float px, float py) const {
    return CameraRays(*this).direction(px, py);
}

float Camera::viewDepth(const glm::vec3& p) const { return glm::dot(p - eye, forward()); }

CameraRays::CameraRays(const Camera& camera)
    : m_forward(camera.forward()),
      m_right(camera.right()),
      m_up(camera.trueUp()),
      m_tanHalf(std::tan(glm::radians(camera.fovYDeg) * 0.5f)),
      m_aspect(float(camera.width) / float(camera.height)),
      m_width(float(camera.width)),
      m_height(float(camera.height)) {}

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
    const Vec3Of<float> d = directionToLight(*this, Vec3Of<float>{p.x, p.y, p.z});
    return {d.x, d.y, d.z};
}

}  // namespace stencilref::scenes
