// An example WebGL 2 engine: it loads a scene written by `stencilref export` (glTF 2.0) and draws
// it with the stencil technique, as docs/engines.md describes it. Nothing here comes from
// stencilref's rasterizer; it is the template to adapt to your own engine (README.md).
//
//   renderScene(url, variant, scale = 1, {aovs: false})
//       -> Promise<{png: "data:image/png;base64,...", aovs: Float32Array | null, ...}>
//
// variant: "stencil" (every protection), "naive" (the three stencil tests off), or protection
// toggles joined by commas ("no-clip-plane", "no-mirror-stencil,no-cull-flip"; TOGGLES).
// scale > 1 (odd) renders scale × scale times the pixels and keeps each pixel's centre sample:
// the same sample positions, with the rasterizer's vertex snapping scale times finer (a
// diagnostic, not the engine's own precision). With aovs, it also returns the float colour and
// the AOVs at the pixel centres, in the channel groups of AOV_GROUPS.
"use strict";

// ---------------------------------------------------------------------------------------------
// glTF: just what an export holds (one buffer, float attributes, uint32 indices, PNG images).

async function loadGltf(url) {
  const bytes = new Uint8Array(await (await fetch(url)).arrayBuffer());
  let doc, bin;
  const view = new DataView(bytes.buffer);
  if (bytes.length >= 12 && view.getUint32(0, true) === 0x46546c67) {  // "glTF": GLB
    const jsonLength = view.getUint32(12, true);
    doc = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength)));
    const binStart = 20 + jsonLength;
    bin = bytes.slice(binStart + 8, binStart + 8 + view.getUint32(binStart, true));
  } else {
    doc = JSON.parse(new TextDecoder().decode(bytes));
    const uri = doc.buffers[0].uri;
    const base64 = uri.substring(uri.indexOf(",") + 1);
    const text = atob(base64);
    bin = new Uint8Array(text.length);
    for (let i = 0; i < text.length; ++i) bin[i] = text.charCodeAt(i);
  }
  const slice = (viewIndex, byteOffset, length) => {
    const v = doc.bufferViews[viewIndex];
    const start = (v.byteOffset || 0) + (byteOffset || 0);
    return bin.slice(start, start + length);
  };
  const accessor = (index) => {
    const a = doc.accessors[index];
    const components = {SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4}[a.type];
    const size = a.componentType === 5126 || a.componentType === 5125 ? 4 : 2;
    const raw = slice(a.bufferView, a.byteOffset, a.count * components * size).buffer;
    if (a.componentType === 5126) return new Float32Array(raw);
    if (a.componentType === 5125) return new Uint32Array(raw);
    if (a.componentType === 5123) return new Uint16Array(raw);
    throw new Error(`accessor ${index}: component type ${a.componentType} is not read`);
  };
  const images = await Promise.all((doc.images || []).map(async (image) => {
    const v = doc.bufferViews[image.bufferView];
    const blob = new Blob([slice(image.bufferView, 0, v.byteLength)], {type: image.mimeType});
    // The image's own 8-bit values: no colour management, no premultiplication.
    return createImageBitmap(blob, {premultiplyAlpha: "none", colorSpaceConversion: "none"});
  }));
  return {doc, accessor, images};
}

// ---------------------------------------------------------------------------------------------
// Column-major 4 × 4 matrices (as glTF and GLSL store them) and planes (a, b, c, d).

function mul(a, b) {
  const out = new Float64Array(16);
  for (let c = 0; c < 4; ++c)
    for (let r = 0; r < 4; ++r) {
      let s = 0;
      for (let k = 0; k < 4; ++k) s += a[k * 4 + r] * b[c * 4 + k];
      out[c * 4 + r] = s;
    }
  return out;
}
const identity = () => Float64Array.from([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
const dot4 = (p, l) => p[0] * l[0] + p[1] * l[1] + p[2] * l[2] + p[3] * l[3];

function normalizePlane(p) {
  const n = Math.hypot(p[0], p[1], p[2]);
  return [p[0] / n, p[1] / n, p[2] / n, p[3] / n];
}

// The reflection about plane P: p' = p - 2 (n.p + d) n.
function reflectMatrix(plane) {
  const [a, b, c, d] = normalizePlane(plane);
  return Float64Array.from([
    1 - 2 * a * a, -2 * b * a, -2 * c * a, 0,
    -2 * a * b, 1 - 2 * b * b, -2 * c * b, 0,
    -2 * a * c, -2 * b * c, 1 - 2 * c * c, 0,
    -2 * a * d, -2 * b * d, -2 * c * d, 1]);
}

// The planar shadow matrix M = (P.L) I - L P^T, P normalised and turned towards the light L
// (L = (position, 1) or (towards the light, 0)). Kept homogeneous: GL divides by w.
function shadowMatrix(light, plane) {
  const p = plane;
  const pl = dot4(p, light);
  const m = new Float64Array(16);
  for (let c = 0; c < 4; ++c)
    for (let r = 0; r < 4; ++r) m[c * 4 + r] = (r === c ? pl : 0) - light[r] * p[c];
  return m;
}

// ---------------------------------------------------------------------------------------------
// The shaders: one program for every pass.

const VERTEX = `#version 300 es
in vec3 aPosition;
in vec3 aNormal;
in vec2 aUv;
uniform mat4 uFlatten;       // the shadow matrix, identity outside the shadow passes
uniform mat4 uClipFromWorld; // P * V * R
uniform mat4 uEyeFromWorld;  // V * R: the depth AOV, unfolded through the mirror
uniform vec4 uMirrorPlane;   // keep n.p + d >= 0 (WebGL has no clip distances: the fragment
uniform vec4 uCasterPlane;   // shader discards instead)
out vec3 vWorld;
out vec3 vNormal;
out vec2 vUv;
out float vClipMirror;
out float vClipCaster;
out float vDepth;
invariant gl_Position;       // the mark pass must meet the scene pass's depths exactly
void main() {
  vec4 world = vec4(aPosition, 1.0);
  vec4 flattened = uFlatten * world;
  gl_Position = uClipFromWorld * flattened;
  vClipMirror = dot(uMirrorPlane, flattened);
  vClipCaster = dot(uCasterPlane, world);
  vDepth = -(uEyeFromWorld * flattened).z;
  vWorld = aPosition;        // reflected surfaces are lit where they really are
  vNormal = aNormal;
  vUv = aUv;
}`;

const FRAGMENT = `#version 300 es
precision highp float;
in vec3 vWorld;
in vec3 vNormal;
in vec2 vUv;
in float vClipMirror;
in float vClipCaster;
in float vDepth;
uniform bool uConstant;      // a constant colour: the depth reset and the shadows
uniform vec4 uColor;
uniform vec3 uAlbedo;
uniform bool uTextured;
uniform sampler2D uTexture;  // SRGB8_ALPHA8: decoded to linear before filtering
uniform vec3 uAmbient;
uniform int uLightCount;
uniform vec4 uLightVector[8];
uniform vec3 uLightColor[8];
uniform vec4 uIds;           // objectId, bounces, receiver, mirror
uniform bool uLayer;         // the shadowLayers count: 1 per flattened fragment
uniform bool uFarZ;          // the depth reset: Z = +inf, as for the background
// The colour and the AOVs (docs/engines.md, section 6), one render target each. A pass picks
// the targets it writes with drawBuffers; see state() for which.
layout(location = 0) out vec4 oColor;
layout(location = 1) out vec4 oIds;    // objectId, bounces, receiver, mirror
layout(location = 2) out vec4 oLit;    // 1 - shadow: the shadow blend takes it to 0
layout(location = 3) out vec4 oCounts; // shadowLayers, Z, stencil (added at the end)
void main() {
  if (vClipMirror < 0.0 || vClipCaster < 0.0) discard;
  oIds = uIds;
  oLit = vec4(1.0);
  float z = uFarZ ? uintBitsToFloat(0x7f800000u) : vDepth;
  oCounts = uLayer ? vec4(1.0, 0.0, 0.0, 0.0) : vec4(0.0, z, 0.0, 0.0);
  if (uConstant) { oColor = uColor; return; }
  // albedo(uv) * (ambient + sum colour * max(0, n.l)), linear RGB, no fall-off
  vec3 n = normalize(vNormal);
  vec3 albedo = uAlbedo;
  if (uTextured) albedo *= texture(uTexture, vUv).rgb;
  vec3 light = uAmbient;
  for (int i = 0; i < uLightCount; ++i) {
    vec3 l = uLightVector[i].w != 0.0 ? normalize(uLightVector[i].xyz - vWorld)
                                      : uLightVector[i].xyz;
    light += uLightColor[i] * max(0.0, dot(n, l));
  }
  oColor = vec4(albedo * light, 1.0);
}`;

function compile(gl, type, source) {
  const s = gl.createShader(type);
  gl.shaderSource(s, source);
  gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
  return s;
}

function link(gl, vertex, fragment, attributes) {
  const program = gl.createProgram();
  gl.attachShader(program, compile(gl, gl.VERTEX_SHADER, vertex));
  gl.attachShader(program, compile(gl, gl.FRAGMENT_SHADER, fragment));
  attributes.forEach((name, location) => gl.bindAttribLocation(program, location, name));
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(program));
  return program;
}

// The stencil AOV: WebGL cannot read the stencil buffer back, so one full-screen quad per bit,
// drawn where that bit is set, adds the bit's value into target 3's third channel.
const QUAD_VERTEX = `#version 300 es
in vec2 aCorner;
void main() { gl_Position = vec4(aCorner, 0.0, 1.0); }`;
const QUAD_FRAGMENT = `#version 300 es
precision highp float;
uniform float uBit;
layout(location = 3) out vec4 oCounts;
void main() { oCounts = vec4(0.0, 0.0, uBit, 0.0); }`;

// ---------------------------------------------------------------------------------------------
// The stencil bits (docs/engines.md): mirror id 0-2, receiver id 3-6, accept-once 7.
const MIRROR_MASK = 0x07, RECEIVER_MASK = 0x78, RECEIVER_SHIFT = 3, ACCEPT_ONCE = 0x80;
const NO_CLIP = [0, 0, 0, 1];

// The protections of docs/technique.md, by toggle: each variant turns some of them off.
const TOGGLES = {
  "no-mirror-stencil": "mirrorStencil",
  "no-clip-plane": "clipPlane",
  "no-cull-flip": "cullFlip",
  "no-depth-reset": "depthReset",
  "no-shadow-stencil": "shadowStencil",
  "no-receiver-stencil": "receiverStencil",
  "no-caster-clip": "casterClip",
};
const NAIVE = ["no-mirror-stencil", "no-shadow-stencil", "no-receiver-stencil"];

// "stencil" (every protection on), "naive" (the three stencil tests off), or toggles joined by
// commas ("no-clip-plane", "no-mirror-stencil,no-cull-flip"); null for anything else.
function protectionsOf(variant) {
  const on = {};
  for (const p of Object.values(TOGGLES)) on[p] = true;
  if (variant === "stencil") return on;
  const toggles = variant === "naive" ? NAIVE : variant.split(",");
  for (const t of toggles) {
    if (!(t in TOGGLES)) return null;
    on[TOGGLES[t]] = false;
  }
  return on;
}

async function renderScene(url, variant, scale = 1, options = {}) {
  const protections = protectionsOf(variant);
  if (!protections) throw new Error(`unknown variant ${variant}`);
  const {doc, accessor, images} = await loadGltf(url);
  const extras = doc.scenes[0].extras.stencilref;
  const cam = doc.cameras[0].extras.stencilref;
  const width = cam.width, height = cam.height;
  if (!(scale >= 1 && scale % 2 === 1)) throw new Error("scale must be an odd whole number");
  const fineWidth = width * scale, fineHeight = height * scale;

  const canvas = document.createElement("canvas");
  canvas.width = 1;
  canvas.height = 1;
  const gl = canvas.getContext("webgl2", {antialias: false, depth: true, stencil: true});
  if (!gl) throw new Error("no WebGL 2 context");
  const floatTarget = gl.getExtension("EXT_color_buffer_float");
  if (!floatTarget) throw new Error("EXT_color_buffer_float is missing: no float render target");
  // Blending into RGBA32F needs EXT_float_blend; RGBA16F blends without it.
  const colourFormat = gl.getExtension("EXT_float_blend") ? gl.RGBA32F : gl.RGBA16F;

  // An off-screen framebuffer, one sample: linear float colour and the three AOV targets of the
  // fragment shader, depth 24 + stencil 8.
  const fbo = gl.createFramebuffer();
  gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
  const TARGETS = 4;
  if (gl.getParameter(gl.MAX_DRAW_BUFFERS) < TARGETS) throw new Error("fewer than 4 draw buffers");
  for (let t = 0; t < TARGETS; ++t) {
    const target = gl.createRenderbuffer();
    gl.bindRenderbuffer(gl.RENDERBUFFER, target);
    gl.renderbufferStorage(gl.RENDERBUFFER, colourFormat, fineWidth, fineHeight);
    gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0 + t, gl.RENDERBUFFER, target);
  }
  const drawTo = (targets) => gl.drawBuffers(
      [...Array(TARGETS).keys()].map((t) => targets.includes(t) ? gl.COLOR_ATTACHMENT0 + t : gl.NONE));
  const depthStencil = gl.createRenderbuffer();
  gl.bindRenderbuffer(gl.RENDERBUFFER, depthStencil);
  gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH24_STENCIL8, fineWidth, fineHeight);
  gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_STENCIL_ATTACHMENT, gl.RENDERBUFFER,
                             depthStencil);
  if (gl.checkFramebufferStatus(gl.FRAMEBUFFER) !== gl.FRAMEBUFFER_COMPLETE)
    throw new Error("the framebuffer is incomplete");
  gl.viewport(0, 0, fineWidth, fineHeight);

  const program = link(gl, VERTEX, FRAGMENT, ["aPosition", "aNormal", "aUv"]);
  gl.useProgram(program);
  const u = (name) => gl.getUniformLocation(program, name);

  // Textures: the images' sRGB bytes, sampled as glTF's samplers say (no mipmaps).
  gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
  gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
  gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
  const textures = (doc.textures || []).map((t) => {
    const sampler = doc.samplers[t.sampler];
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, tex);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.SRGB8_ALPHA8, gl.RGBA, gl.UNSIGNED_BYTE, images[t.source]);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, sampler.magFilter);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, sampler.minFilter);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, sampler.wrapS);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, sampler.wrapT);
    return tex;
  });

  // The objects: node i is objectId i + 1, its mesh world space.
  const objects = [];
  let mirrorCount = 0, receiverCount = 0;
  for (let i = 0; i < extras.objectCount; ++i) {
    const node = doc.nodes[i];
    const role = node.extras.stencilref;
    const primitive = doc.meshes[node.mesh].primitives[0];
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    ["POSITION", "NORMAL", "TEXCOORD_0"].forEach((name, location) => {
      const buffer = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
      gl.bufferData(gl.ARRAY_BUFFER, accessor(primitive.attributes[name]), gl.STATIC_DRAW);
      gl.enableVertexAttribArray(location);
      gl.vertexAttribPointer(location, name === "TEXCOORD_0" ? 2 : 3, gl.FLOAT, false, 0, 0);
    });
    const indices = accessor(primitive.indices);
    const ibo = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ibo);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, indices, gl.STATIC_DRAW);
    gl.bindVertexArray(null);
    const material = doc.materials[primitive.material];
    const texInfo = material.pbrMetallicRoughness.baseColorTexture;
    objects.push({
      vao, count: indices.length, role,
      albedo: material.extras.stencilref.albedo,
      texture: texInfo ? textures[texInfo.index] : null,
      mirrorId: role.mirror ? ++mirrorCount : 0,
      receiverId: role.receiver ? ++receiverCount : 0,
    });
  }
  if (mirrorCount > 7 || receiverCount > 15) throw new Error("too many mirrors or receivers");

  // The lights, as homogeneous vectors: (position, 1), or (towards the light, 0).
  const lights = doc.extensions && doc.extensions.KHR_lights_punctual
                     ? doc.extensions.KHR_lights_punctual.lights.map((l) => l.extras.stencilref)
                     : [];
  if (lights.length > 8) throw new Error("more than 8 lights");
  const lightVector = (l) => l.position ? [...l.position, 1] : [-l.direction[0], -l.direction[1], -l.direction[2], 0];
  gl.uniform3fv(u("uAmbient"), extras.ambient);
  gl.uniform1i(u("uLightCount"), lights.length);
  if (lights.length) {
    gl.uniform4fv(u("uLightVector"), lights.flatMap(lightVector));
    gl.uniform3fv(u("uLightColor"), lights.flatMap((l) => l.color));
  }
  gl.uniform1i(u("uTexture"), 0);

  const view = Float64Array.from(cam.view), projection = Float64Array.from(cam.projection);
  const eye = cam.eye;

  // One draw of object o.
  // ids: the objectId, bounces, receiver and mirror AOVs it writes (where its pass writes them).
  const draw = (o, {clipFromWorld, eyeFromWorld = view, flatten = identity(), mirrorPlane = NO_CLIP,
                    casterPlane = NO_CLIP, constant = null, ids = [0, 0, 0, 0], layer = false,
                    farZ = false}) => {
    gl.uniformMatrix4fv(u("uClipFromWorld"), false, new Float32Array(clipFromWorld));
    gl.uniformMatrix4fv(u("uEyeFromWorld"), false, new Float32Array(eyeFromWorld));
    gl.uniform4fv(u("uIds"), ids);
    gl.uniform1i(u("uLayer"), layer ? 1 : 0);
    gl.uniform1i(u("uFarZ"), farZ ? 1 : 0);
    gl.uniformMatrix4fv(u("uFlatten"), false, new Float32Array(flatten));
    gl.uniform4fv(u("uMirrorPlane"), mirrorPlane);
    gl.uniform4fv(u("uCasterPlane"), casterPlane);
    gl.uniform1i(u("uConstant"), constant ? 1 : 0);
    if (constant) gl.uniform4fv(u("uColor"), constant);
    gl.uniform3fv(u("uAlbedo"), o.albedo);
    gl.uniform1i(u("uTextured"), o.texture ? 1 : 0);
    if (o.texture) {
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_2D, o.texture);
    }
    gl.bindVertexArray(o.vao);
    gl.drawElements(gl.TRIANGLES, o.count, gl.UNSIGNED_INT, 0);
  };

  // Everything a pass sets, from one default, so that nothing leaks from one pass to the next.
  const state = (s = {}) => {
    const depthFunc = s.depthFunc ?? gl.LEQUAL;
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(depthFunc);
    gl.depthMask(s.depthWrite ?? true);
    gl.depthRange(s.farDepth ? 1 : 0, 1);
    if (s.stencil) {
      gl.enable(gl.STENCIL_TEST);
      gl.stencilFunc(s.stencil.func, s.stencil.ref, s.stencil.mask ?? 0xff);
      gl.stencilMask(s.stencil.writeMask ?? 0xff);
      gl.stencilOp(gl.KEEP, gl.KEEP, s.stencil.pass ?? gl.KEEP);
    } else {
      gl.disable(gl.STENCIL_TEST);
    }
    if (s.cull === "none") gl.disable(gl.CULL_FACE);
    else {
      gl.enable(gl.CULL_FACE);
      gl.cullFace(gl.BACK);
      gl.frontFace(s.cull === "cw" ? gl.CW : gl.CCW);
    }
    // The targets a pass writes: 0 colour, 1 (objectId, bounces, receiver, mirror), 2 lit
    // (1 - shadow), 3 (shadowLayers, Z, stencil). The colour mask is one for every target, so
    // keepMirror (the passes inside a mirror) masks alpha: target 1's mirror, which only the
    // scene pass writes; the colour's alpha is not read.
    drawTo(s.targets ?? [0, 1, 2, 3]);
    const colourWrite = s.colourWrite ?? true;
    gl.colorMask(colourWrite, colourWrite, colourWrite, colourWrite && !s.blend && !s.keepMirror);
    if (s.blend === "add") {  // dst + src: counting
      gl.enable(gl.BLEND);
      gl.blendEquation(gl.FUNC_ADD);
      gl.blendFunc(gl.ONE, gl.ONE);
    } else if (s.blend === "shadow") {  // dst * (1 - alpha)
      gl.enable(gl.BLEND);
      gl.blendEquation(gl.FUNC_ADD);
      gl.blendFunc(gl.ZERO, gl.ONE_MINUS_SRC_ALPHA);
    } else if (s.blend === "mirror") {  // dst * r + src * (1 - r)
      gl.enable(gl.BLEND);
      gl.blendEquation(gl.FUNC_ADD);
      gl.blendColor(0, 0, 0, 1 - s.reflectance);
      gl.blendFunc(gl.CONSTANT_ALPHA, gl.ONE_MINUS_CONSTANT_ALPHA);
    } else {
      gl.disable(gl.BLEND);
    }
    if (s.polygonOffset) {
      gl.enable(gl.POLYGON_OFFSET_FILL);
      gl.polygonOffset(-1, -4);
    } else {
      gl.disable(gl.POLYGON_OFFSET_FILL);
    }
  };

  // 0. Clear: colour to the background (linear), each AOV to its fill (aov.md: 0, Z +inf),
  //    depth to 1, stencil to 0.
  gl.colorMask(true, true, true, true);
  gl.depthMask(true);
  gl.stencilMask(0xff);
  drawTo([0, 1, 2, 3]);
  gl.clearBufferfv(gl.COLOR, 0, [...extras.background, 1]);
  gl.clearBufferfv(gl.COLOR, 1, [0, 0, 0, 0]);
  gl.clearBufferfv(gl.COLOR, 2, [1, 1, 1, 1]);
  gl.clearBufferfv(gl.COLOR, 3, [0, Infinity, 0, 0]);
  gl.clearBufferfi(gl.DEPTH_STENCIL, 0, 1, 0);

  const direct = mul(projection, view);

  // 1. The scene; each object writes its receiver id into bits 3-6.
  state({depthFunc: gl.LESS, stencil: {func: gl.ALWAYS, ref: 0, writeMask: RECEIVER_MASK, pass: gl.REPLACE}});
  objects.forEach((o, i) => {
    gl.stencilFunc(gl.ALWAYS, o.receiverId << RECEIVER_SHIFT, 0xff);
    draw(o, {clipFromWorld: direct, ids: [i + 1, 0, o.role.receiver ? 1 : 0, o.role.mirror ? 1 : 0]});
  });

  // 2. The planar shadows, on every receiver the shadow light reaches from the front.
  const drawShadows = (reflect, mirrorId, mirrorPlane) => {
    if (!extras.shadow) return;
    const light = lightVector(lights[extras.shadow.light]);
    const alpha = extras.shadow.alpha;
    const reflected = mirrorId > 0;
    objects.forEach((receiver, r) => {
      if (!receiver.role.receiver) return;
      const normalised = normalizePlane(receiver.role.plane);
      const side = dot4(normalised, light);
      if (side <= 0) return;  // lit from behind: no shadow
      const plane = normalised;  // already on the light's side
      const ref = (receiver.receiverId << RECEIVER_SHIFT) | mirrorId;
      const params = {
        clipFromWorld: mul(direct, reflect),
        eyeFromWorld: mul(view, reflect),
        flatten: shadowMatrix(light, plane),
        mirrorPlane: reflected && protections.clipPlane ? mirrorPlane : NO_CLIP,
        casterPlane: protections.casterClip ? plane : NO_CLIP,
        constant: [0, 0, 0, alpha],
      };
      const drawCasters = (extra) => objects.forEach((c, ci) => {
        if (ci !== r && c.role.castsShadow) draw(c, {...params, ...extra});
      });
      // a. The shadowLayers AOV (not the technique): every flattened fragment on this
      //    receiver's pixels counted, never accept-once, whatever the variant.
      state({cull: "none", depthWrite: false, polygonOffset: true, blend: "add", targets: [3],
             stencil: {func: gl.EQUAL, ref, mask: RECEIVER_MASK | MIRROR_MASK, writeMask: 0}});
      drawCasters({layer: true});
      // b. Darken, into the colour and the shadow AOV.
      let mask = 0;
      if (protections.shadowStencil) mask |= ACCEPT_ONCE;
      if (protections.receiverStencil) mask |= RECEIVER_MASK;
      if (reflected && protections.mirrorStencil) mask |= MIRROR_MASK;
      state({
        cull: "none", depthWrite: false, polygonOffset: true, blend: "shadow", targets: [0, 2],
        stencil: mask ? {func: gl.EQUAL, ref, mask,
                         writeMask: protections.shadowStencil ? ACCEPT_ONCE : 0,
                         pass: gl.INVERT} : null,
      });
      drawCasters({});
    });
  };
  drawShadows(identity(), 0, NO_CLIP);

  // 3. Every mirror that faces the eye.
  const query = gl.createQuery();
  for (let m = 0; m < objects.length; ++m) {
    const mirror = objects[m];
    if (!mirror.role.mirror) continue;
    const mp = mirror.role.plane;
    if (mp[0] * eye[0] + mp[1] * eye[1] + mp[2] * eye[2] + mp[3] <= 0) continue;  // from behind
    const id = mirror.mirrorId;
    const inside = {func: gl.EQUAL, ref: id, mask: MIRROR_MASK, writeMask: 0};

    // a. Mark: the mirror's visible pixels get its id (the whole stencil byte).
    state({colourWrite: false, depthWrite: false, stencil: {func: gl.ALWAYS, ref: id, pass: gl.REPLACE}});
    gl.beginQuery(gl.ANY_SAMPLES_PASSED, query);
    draw(mirror, {clipFromWorld: direct});
    gl.endQuery(gl.ANY_SAMPLES_PASSED);
    // WebGL gives a query's result only after the page has yielded to the browser.
    while (!gl.getQueryParameter(query, gl.QUERY_RESULT_AVAILABLE))
      await new Promise((resolve) => setTimeout(resolve, 1));
    if (!gl.getQueryParameter(query, gl.QUERY_RESULT)) continue;  // hidden: nothing to reflect

    // b. Reset the depth inside the mirror: the far plane, in the background colour (a
    //    reflection of nothing: bounces 1, objectId 0, Z +inf).
    if (protections.depthReset) {
      state({depthFunc: gl.ALWAYS, farDepth: true, stencil: inside, keepMirror: true});
      draw(mirror, {clipFromWorld: direct, constant: [...extras.background, 1], ids: [0, 1, 0, 0],
                    farZ: true});
    }

    // c. The reflected scene, fronts clockwise, clipped at the mirror, inside the mirror.
    const reflect = reflectMatrix(mp);
    const clipFromWorld = mul(direct, reflect), eyeFromWorld = mul(view, reflect);
    state({depthFunc: gl.LESS, cull: protections.cullFlip ? "cw" : "ccw", keepMirror: true,
           stencil: {func: protections.mirrorStencil ? gl.EQUAL : gl.ALWAYS, ref: id,
                     mask: MIRROR_MASK, writeMask: RECEIVER_MASK, pass: gl.REPLACE}});
    objects.forEach((o, i) => {
      if (i === m) return;
      gl.stencilFunc(protections.mirrorStencil ? gl.EQUAL : gl.ALWAYS,
                     (o.receiverId << RECEIVER_SHIFT) | id, MIRROR_MASK);
      draw(o, {clipFromWorld, eyeFromWorld, mirrorPlane: protections.clipPlane ? mp : NO_CLIP,
               ids: [i + 1, 1, o.role.receiver ? 1 : 0, 0]});
    });

    // d. The shadows in the reflection.
    drawShadows(reflect, id, mp);

    // e. The mirror's own surface over the reflection, weight 1 - reflectance (colour only).
    state({depthFunc: gl.ALWAYS, blend: "mirror", reflectance: mirror.role.reflectance,
           stencil: inside, targets: [0]});
    draw(mirror, {clipFromWorld: direct});
  }

  // The stencil AOV: bit b's value added where the final stencil has bit b set.
  if (options.aovs) {
    const quad = link(gl, QUAD_VERTEX, QUAD_FRAGMENT, ["aCorner"]);
    gl.useProgram(quad);
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 1, -1, -1, 1, 1, 1]), gl.STATIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 0, 0);
    state({depthFunc: gl.ALWAYS, depthWrite: false, cull: "none", blend: "add", targets: [3]});
    gl.enable(gl.STENCIL_TEST);
    gl.stencilMask(0);
    for (let bit = 1; bit < 256; bit <<= 1) {
      gl.stencilFunc(gl.EQUAL, bit, bit);
      gl.uniform1f(gl.getUniformLocation(quad, "uBit"), bit);
      gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
    }
  }

  // Read back target t at each pixel's centre sample, in GL's row order (bottom row first).
  const half = (scale - 1) / 2;
  const fine = new Float32Array(fineWidth * fineHeight * 4);
  const readTarget = (t) => {
    gl.readBuffer(gl.COLOR_ATTACHMENT0 + t);
    gl.readPixels(0, 0, fineWidth, fineHeight, gl.RGBA, gl.FLOAT, fine);
    const out = new Float32Array(width * height * 4);
    for (let y = 0; y < height; ++y)
      for (let x = 0; x < width; ++x) {
        // The centre sample of pixel (x, y) at scale s is fine pixel (s x + (s - 1) / 2,
        // s y + (s - 1) / 2), whose centre is the pixel's centre.
        const src = ((y * scale + half) * fineWidth + x * scale + half) * 4;
        out.set(fine.subarray(src, src + 4), (y * width + x) * 4);
      }
    return out;
  };
  const colourPixels = readTarget(0);

  // Encode the linear colour as an 8-bit sRGB screenshot, row 0 at the top.
  const encode = (v) => {
    const x = Math.min(1, Math.max(0, v || 0));
    const s = x <= 0.0031308 ? 12.92 * x : 1.055 * Math.pow(x, 1 / 2.4) - 0.055;
    return Math.round(s * 255);
  };
  const out = document.createElement("canvas");
  out.width = width;
  out.height = height;
  const ctx = out.getContext("2d");
  const img = ctx.createImageData(width, height);
  for (let y = 0; y < height; ++y)
    for (let x = 0; x < width; ++x) {
      const src = ((height - 1 - y) * width + x) * 4, dst = (y * width + x) * 4;  // GL: bottom up
      for (let k = 0; k < 3; ++k) img.data[dst + k] = encode(colourPixels[src + k]);
      img.data[dst + 3] = 255;
    }
  ctx.putImageData(img, 0, 0);

  // The AOVs and the float colour, pixel-interleaved in the groups of AOV_GROUPS, rows bottom
  // up (GL's order, and the Portable Float Map's).
  let aovs = null;
  if (options.aovs) {
    const targets = [colourPixels, readTarget(1), readTarget(2), readTarget(3)];
    const total = AOV_GROUPS.reduce((n, g) => n + g.length, 0);
    aovs = new Float32Array(width * height * total);
    let at = 0;
    for (const group of AOV_GROUPS)
      for (let p = 0; p < width * height; ++p)
        for (const name of group) {
          const [t, k, complement] = AOV_SOURCE[name];
          const v = targets[t][p * 4 + k];
          aovs[at++] = complement ? 1 - v : v;
        }
  }
  const error = gl.getError();
  const lose = gl.getExtension("WEBGL_lose_context");
  if (lose) lose.loseContext();
  if (error !== gl.NO_ERROR) throw new Error(`WebGL error ${error}`);
  return {png: out.toDataURL("image/png"), aovs, width, height, scale,
          renderer: colourFormat === gl.RGBA32F ? "RGBA32F" : "RGBA16F"};
}

// Where each channel of the EXR comes from: [target, component, stored as 1 - value].
const AOV_SOURCE = {
  R: [0, 0], G: [0, 1], B: [0, 2],
  objectId: [1, 0], bounces: [1, 1], receiver: [1, 2], mirror: [1, 3],
  shadow: [2, 0, true],
  shadowLayers: [3, 0], Z: [3, 1], stencil: [3, 2],
};
// The channels in groups of 3 or 1 (a Portable Float Map holds 3 or 1), in EXR channel names.
const AOV_GROUPS = [["R", "G", "B"], ["objectId", "bounces", "receiver"],
                    ["mirror", "shadow", "shadowLayers"], ["Z"], ["stencil"]];

window.renderScene = renderScene;
window.TOGGLES = TOGGLES;
window.AOV_GROUPS = AOV_GROUPS;
