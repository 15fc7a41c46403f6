#version 330 core
// @vertex util/fullscreen.vert
// Fills the target with u_value, optionally modulated by a horizontal/vertical ramp:
// out = u_value * mix(1, (x + 0.5) / w, u_ramp.x) * mix(1, (y + 0.5) / h, u_ramp.y).
// Used to set float buffers to values outside [0, 1] and by the RGBA32F read-back tests.
uniform vec4 u_value;
uniform vec2 u_ramp;
uniform vec2 u_size;
out vec4 frag_color;
void main() {
    vec2 t = (gl_FragCoord.xy) / u_size;
    float k = mix(1.0, t.x, u_ramp.x) * mix(1.0, t.y, u_ramp.y);
    frag_color = u_value * k;
}
