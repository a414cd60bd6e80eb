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
    vec4 eye = uEyeFromWorld * flattened;
    gl_ClipDistance[0] = dot(uMirrorPlane, flattened);
    gl_ClipDistance[1] = dot(uCasterPlane, world);
    vWorldPosition = aPosition;
    vNormal = aNormal;
    vUv = aUv;
    vViewDepth = -eye.z / eye.w;
}
