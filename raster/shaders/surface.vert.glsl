#version 330 core
// The rasterizer's surface vertex shader, used by every pass. Positions are world space: the
// scene's meshes are already there, so the lecture's World matrix is the identity.
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;

uniform mat4 uFlatten;       // shadow(L, plane), undivided; identity outside the shadow passes
uniform mat4 uClipFromWorld; // P (jittered) * V * R
uniform mat4 uEyeFromWorld;  // V * R, for the positive view depth Z
uniform vec4 uMirrorPlane;   // clip distance 0: keep n.p + d >= 0 (the mirror's front side)
uniform vec4 uCasterPlane;   // clip distance 1: keep the caster's side of the light
// Sub-pixel snapping (RasterConfig::subpixelBits): (width / 2, height / 2, 2^bits) of the
// viewport; z = 0 leaves positions as they are. A vertex in front of the eye (w > 0) has its
// window position rounded to the nearest 1/2^bits pixel, as a rasterizer with that precision
// does; vertices the clipper makes are not snapped again.
uniform vec3 uSnap;

out vec3 vWorldPosition;     // the REAL (unreflected) point: reflected surfaces are lit as real ones
out vec3 vNormal;
out vec2 vUv;
out float vViewDepth;
out float gl_ClipDistance[2];
invariant gl_Position;       // the mark pass must reproduce the scene pass's depths exactly

void main() {
    vec4 world = vec4(aPosition, 1.0);
    vec4 flattened = uFlatten * world;
    gl_Position = uClipFromWorld * flattened;
    if (uSnap.z > 0.0 && gl_Position.w > 0.0) {
        vec2 window = (gl_Position.xy / gl_Position.w + 1.0) * uSnap.xy;
        window = floor(window * uSnap.z + 0.5) / uSnap.z;
        gl_Position.xy = (window / uSnap.xy - 1.0) * gl_Position.w;
    }
    vec4 eye = uEyeFromWorld * flattened;
    gl_ClipDistance[0] = dot(uMirrorPlane, flattened);
    gl_ClipDistance[1] = dot(uCasterPlane, world);
    vWorldPosition = aPosition;
    vNormal = aNormal;
    vUv = aUv;
    vViewDepth = -eye.z / eye.w;
}
