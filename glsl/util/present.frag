#version 330 core
// @vertex util/fullscreen.vert
// Shows the base buffer in the desktop window. The base buffer is already opaque over the
// background (cleared to (bg, 1), the output blended on with SRC_ALPHA / ONE_MINUS_SRC_ALPHA,
// reference §2.15): its RGB is the image, as FluoRender's ReadPixels copies it, so nothing is
// composited here. In linear light (the imgui renderer encodes sRGB on output, so the window
// gets the same 8-bit values a headless PNG has).
uniform sampler2D tex0;
in vec2 v_uv;
out vec4 frag_color;

vec3 to_linear(vec3 c) {
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(0.04045, c));
}

void main() {
    vec3 rgb = clamp(textureLod(tex0, v_uv, 0.0).rgb, 0.0, 1.0);
    frag_color = vec4(to_linear(rgb), 1.0);
}
