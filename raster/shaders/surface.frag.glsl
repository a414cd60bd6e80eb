#version 330 core
// The rasterizer's surface fragment shader, used by every pass: the shaded colour or a constant
// one, and the AOVs. MAX_LIGHTS and DRAW_AOV_COUNT are defined by the C++ code (raster/shaders.cpp)
// after the #version line, from raster::kMaxLights and aov::Aov.
in vec3 vWorldPosition;
in vec3 vNormal;
in vec2 vUv;
in float vViewDepth;

uniform int uConstantColor;  // 1: colour uColor and Z uZ, no shading (reset, shadows, layers)
uniform vec4 uColor;
uniform float uZ;
uniform vec3 uAlbedo;
uniform int uTextured;
uniform sampler2D uTexture;  // linear RGB32F, nearest or bilinear, no mipmaps
uniform vec3 uAmbient;
uniform int uLightCount;
uniform vec4 uLightVector[MAX_LIGHTS];  // (position, 1) or (towards the light, 0)
uniform vec3 uLightColor[MAX_LIGHTS];
// The AOVs a draw sets, in aov::Aov order: mirror, bounces, objectId, receiver, shadow,
// shadowLayers (Z, the last AOV, is the fragment's own depth).
uniform float uAov[DRAW_AOV_COUNT];

// Attachment 0 is the colour; attachment 1 + aov::Aov holds each AOV (Mirror..Z).
layout(location = 0) out vec4 oColor;
layout(location = 1) out float oMirror;
layout(location = 2) out float oBounces;
layout(location = 3) out float oObjectId;
layout(location = 4) out float oReceiver;
layout(location = 5) out float oShadow;
layout(location = 6) out float oShadowLayers;
layout(location = 7) out float oZ;

void main() {
    if (uConstantColor == 1) {
        oColor = uColor;
        oZ = uZ;
    } else {
        // c = albedo(uv) * (ambient + sum colour * max(0, n.l)), no fall-off
        // (docs/architecture.md, "What both renderers implement").
        vec3 n = normalize(vNormal);
        vec3 albedo = uAlbedo;
        if (uTextured == 1) albedo *= texture(uTexture, vUv).rgb;
        vec3 light = uAmbient;
        for (int i = 0; i < uLightCount; ++i) {
            vec3 l = uLightVector[i].w != 0.0 ? normalize(uLightVector[i].xyz - vWorldPosition)
                                              : uLightVector[i].xyz;
            light += uLightColor[i] * max(0.0, dot(n, l));
        }
        oColor = vec4(albedo * light, 1.0);
        oZ = vViewDepth;
    }
    oMirror = uAov[0];
    oBounces = uAov[1];
    oObjectId = uAov[2];
    oReceiver = uAov[3];
    oShadow = uAov[4];
    oShadowLayers = uAov[5];
}
