// The renderer's shading of a stream's hits: scenes::shadeSurface on four SSE lanes where it can,
// on one float where a texture must be sampled.

#include <algorithm>

#include "core/error.h"
#include "raytrace/detail/shade.h"
#include "scenes/texture.h"

namespace stencilref::raytrace::detail {
namespace {

using OIIO::simd::vfloat4;
using Lanes = scenes::Vec3Of<vfloat4>;

scenes::Vec3Of<float> toVec3Of(const glm::vec3& v) { return {v.x, v.y, v.z}; }

/// Normal `i` of an object as (x, y, z, junk): one unaligned load where the next normal
/// follows it in the array, three scalar loads for the last one.
template <class Object>
__m128 loadNormal(const Object& object, unsigned i) {
    const glm::vec3& n = object.normals[i];
    if (__builtin_expect(i + 1 < object.normalCount, 1)) return _mm_loadu_ps(&n.x);
    return _mm_setr_ps(n.x, n.y, n.z, 0.0f);
}

}  // namespace

HitShader::HitShader(const TracerState& state) : m_state(state), m_scene(*state.scene) {
    for (const ObjectInfo& o : state.objects) {
        const scenes::Mesh& mesh = *o.mesh;
        // scenes::validateScene guarantees one normal per vertex: loadNormal relies on it.
        STENCILREF_CHECK_EQ(mesh.normals.size(), mesh.positions.size());
        const glm::vec3& a = o.material->albedo;
        m_objects.push_back({!o.material->texture,
                             o.mirror && o.reflectance == 1.0f,
                             mesh.triangles.data(),
                             mesh.normals.data(),
                             mesh.normals.size(),
                             {a.r, a.g, a.b, 0.0f}});
    }
}

glm::vec3 HitShader::shadeOne(const RTCRayHit& rh, const Path& path) const {
    const ObjectInfo& object = m_state.objects[rh.hit.geomID];
    const scenes::Mesh& mesh = *object.mesh;
    const glm::uvec3 tri = mesh.triangles[rh.hit.primID];
    const float u = rh.hit.u;
    const float v = rh.hit.v;
    const scenes::Vec3Of<float> normal =
        scenes::interpolateNormal(toVec3Of(mesh.normals[tri.x]), toVec3Of(mesh.normals[tri.y]),
                                  toVec3Of(mesh.normals[tri.z]), u, v);
    const scenes::Material& material = *object.material;
    glm::vec3 albedo = material.albedo;
    if (material.texture) {
        // Embree's barycentrics: u weighs vertex 1, v vertex 2.
        const glm::vec2 uv =
            (1.0f - u - v) * mesh.uvs[tri.x] + u * mesh.uvs[tri.y] + v * mesh.uvs[tri.z];
        albedo *= scenes::sampleTexture(*material.texture, material.filter, material.wrap, uv);
    }
    const scenes::Vec3Of<float> lit = scenes::shadeSurface(
        toVec3Of(albedo), normal, pointOnRay(toVec3Of(path.org), toVec3Of(path.dir), rh.ray.tfar),
        m_scene.ambient, m_scene.lights);
    return {lit.x, lit.y, lit.z};
}

void HitShader::shadeHits(const RTCRayHit* rayhits, const Path* paths, int n, int maxDepth,
                          float (*lit)[4]) const {
    int fast[kTilePixels];
    int fastCount = 0;
    for (int i = 0; i < n; ++i) {
        const RTCRayHit& rh = rayhits[i];
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
        const ShadeObject& object = m_objects[rh.hit.geomID];
        if (object.perfectMirror && paths[i].depth < maxDepth) continue;
        if (object.simd) {
            // Fetch the hit's triangle now, non-temporally: it is read once, and the BVH needs
            // the caches more (docs/performance.md).
            _mm_prefetch(reinterpret_cast<const char*>(&object.triangles[rh.hit.primID]),
                         _MM_HINT_NTA);
            fast[fastCount++] = i;
        } else {
            const glm::vec3 c = shadeOne(rh, paths[i]);
            lit[i][0] = c.r;
            lit[i][1] = c.g;
            lit[i][2] = c.b;
        }
    }
    for (int first = 0; first < fastCount; first += 4) {
        // A short last group repeats its last hit (written twice, the same value).
        int lane[4];
        for (int k = 0; k < 4; ++k) lane[k] = fast[std::min(first + k, fastCount - 1)];
        // Gather each lane's inputs as (x, y, z, junk) rows, then transpose rows to lanes.
        __m128 n0[4], n1[4], n2[4], org[4], dir[4];
        const RTCRayHit* rh[4];
        for (int k = 0; k < 4; ++k) rh[k] = &rayhits[lane[k]];
        const unsigned geomID[4] = {rh[0]->hit.geomID, rh[1]->hit.geomID, rh[2]->hit.geomID,
                                    rh[3]->hit.geomID};
        for (int k = 0; k < 4; ++k) {
            const ShadeObject& object = m_objects[geomID[k]];
            const glm::uvec3 tri = object.triangles[rh[k]->hit.primID];
            n0[k] = loadNormal(object, tri.x);
            n1[k] = loadNormal(object, tri.y);
            n2[k] = loadNormal(object, tri.z);
            const Path& path = paths[lane[k]];
            org[k] = _mm_loadu_ps(&path.org.x);  // org, then dir.x
            dir[k] = _mm_loadu_ps(&path.dir.x);  // dir, then tnear
        }
        // Read straight from the ray hits: no scalar copies loaded back as a vector (a
        // store-forwarding stall each).
        const vfloat4 u = _mm_setr_ps(rh[0]->hit.u, rh[1]->hit.u, rh[2]->hit.u, rh[3]->hit.u);
        const vfloat4 v = _mm_setr_ps(rh[0]->hit.v, rh[1]->hit.v, rh[2]->hit.v, rh[3]->hit.v);
        const vfloat4 t =
            _mm_setr_ps(rh[0]->ray.tfar, rh[1]->ray.tfar, rh[2]->ray.tfar, rh[3]->ray.tfar);
        for (__m128* rows : {n0, n1, n2, org, dir})
            _MM_TRANSPOSE4_PS(rows[0], rows[1], rows[2], rows[3]);
        Lanes albedo;
        if (geomID[0] == geomID[1] && geomID[0] == geomID[2] && geomID[0] == geomID[3]) {
            const float* a = m_objects[geomID[0]].albedo;
            albedo = {vfloat4(a[0]), vfloat4(a[1]), vfloat4(a[2])};
        } else {
            const auto component = [&](int d) {
                return vfloat4(m_objects[geomID[0]].albedo[d], m_objects[geomID[1]].albedo[d],
                               m_objects[geomID[2]].albedo[d], m_objects[geomID[3]].albedo[d]);
            };
            albedo = {component(0), component(1), component(2)};
        }
        const Lanes normal =
            scenes::interpolateNormal(Lanes{n0[0], n0[1], n0[2]}, Lanes{n1[0], n1[1], n1[2]},
                                      Lanes{n2[0], n2[1], n2[2]}, u, v);
        const Lanes p = pointOnRay(Lanes{org[0], org[1], org[2]}, Lanes{dir[0], dir[1], dir[2]}, t);
        const Lanes c = scenes::shadeSurface(albedo, normal, p, m_scene.ambient, m_scene.lights);
        // Lanes back to (r, g, b, junk) rows, one 16-byte store per hit.
        __m128 rows[4] = {c.x, c.y, c.z, _mm_setzero_ps()};
        _MM_TRANSPOSE4_PS(rows[0], rows[1], rows[2], rows[3]);
        for (int k = 0; k < 4; ++k) _mm_store_ps(lit[lane[k]], rows[k]);
    }
}

}  // namespace stencilref::raytrace::detail
