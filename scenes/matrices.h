#pragma once
/// The D3DX planar matrices as GLM column-vector matrices (v' = M * v). D3DX's row-vector
/// matrices (v' = v * M) are their transposes: the same 16 floats in memory, so m[i][j] here
/// equals D3DX's M._(i+1)(j+1). The lecture's World * Reflect * View * Projection is, in GLM,
/// P * V * R * W.
///
/// A plane is glm::vec4(a, b, c, d): points p with a x + b y + c z + d = 0. Both functions
/// normalise it first, as D3DX does.

#include <glm/glm.hpp>

namespace stencilref::scenes {

/// The plane scaled so that its normal (a, b, c) is unit. The normal must be non-zero.
glm::vec4 normalizePlane(const glm::vec4& plane);

/// D3DXMatrixReflect: the reflection about `plane`, p' = p - 2 (n.p + d) n. An involution with
/// determinant -1 that fixes the plane's points.
glm::mat4 reflect(const glm::vec4& plane);

/// D3DXMatrixShadow: flattens geometry onto `plane` from `light`, M = (P.L) I - L P^T with P the
/// normalised plane and L = (x, y, z, w): w = 1 a point light at (x, y, z), w = 0 a directional
/// light, (x, y, z) pointing TOWARDS it. The lecture prints the opposite sign (an error); this is
/// the geometry. After the division by w a point lands where the line from the light through it
/// meets the plane; points on the plane map to themselves. The output is homogeneous and must
/// stay undivided for GL: with the plane oriented towards a point light (orientTowards),
///   w' = P.L - P.v, positive for points nearer the plane than the light (points below the plane
///   included), zero at the light's height, negative beyond it (GL clips those, correctly).
/// For a directional light w' = P.L, constant.
glm::mat4 shadow(const glm::vec4& light, const glm::vec4& plane);

/// The normalised plane, negated if needed so that the light lies on its positive side
/// (P.L > 0). The light must not lie in the plane (P.L = 0).
glm::vec4 orientTowards(const glm::vec4& plane, const glm::vec4& light);

/// Signed distance-like value P.L of the normalised plane and the light vector: > 0 when the
/// light is in front of the plane, 0 when it lies in it (or, directional, is parallel to it).
float lightSide(const glm::vec4& plane, const glm::vec4& light);

}  // namespace stencilref::scenes
