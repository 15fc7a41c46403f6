#version 330 core
// @vertex util/fullscreen.vert
// Gradient of the weighted mean depth r/g, perturbed towards the shadow direction
// (FluoRender IMG_SHADER_CODE_DEPTH_TO_GRADIENT on the accumulated depth, §2.9):
// out = (grad, clamp(|grad|² · scale, 0, 1), 1).
uniform sampler2D tex0;   // depth accumulation (r = Σ z·w, g = Σ w)
uniform vec4 loc0;        // (1/width, 1/height, scale, 0)
uniform vec4 loc1;        // (shadow dir x, y, 0, 0)
in vec2 v_uv;
out vec4 frag_color;
float depth_at(vec2 uv) {
    vec4 d = texture(tex0, uv);
    return d.g > 0.0 ? d.r / d.g : 1.0;
}
void main() {
    float c2 = depth_at(vec2(v_uv.x, v_uv.y - loc0.y));
    float c4 = depth_at(vec2(v_uv.x - loc0.x, v_uv.y));
    float c5 = depth_at(vec2(v_uv.x + loc0.x, v_uv.y));
    float c7 = depth_at(vec2(v_uv.x, v_uv.y + loc0.y));
    vec2 grad = vec2(c5 - c4, c7 - c2);
    vec2 pert = loc1.xy;
    float ang = length(grad) > 0.0 ? max(dot(normalize(grad), pert) * 2.0, -1.0) : 0.0;
    grad += grad * ang;
    float c = clamp((grad.x * grad.x + grad.y * grad.y) * loc0.z, 0.0, 1.0);
    frag_color = vec4(grad, c, 1.0);
}
