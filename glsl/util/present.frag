#version 330 core
// @vertex util/fullscreen.vert
// Shows the base buffer in the desktop window: the premultiplied image over the background,
// opaque, in linear light (the imgui renderer encodes sRGB on output, so the window gets the
// same 8-bit values a headless PNG has).
uniform sampler2D tex0;
uniform vec3 background;
in vec2 v_uv;
out vec4 frag_color;

vec3 to_linear(vec3 c) {
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(0.04045, c));
}

void main() {
    vec4 c = textureLod(tex0, v_uv, 0.0);
    float a = clamp(c.a, 0.0, 1.0);
    vec3 rgb = clamp(c.rgb + background * (1.0 - a), 0.0, 1.0);
    frag_color = vec4(to_linear(rgb), 1.0);
}
