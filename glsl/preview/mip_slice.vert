#version 330 core
// Axis-aligned slice quads of one channel's box, in voxel coordinates.
layout(location = 0) in vec3 a_pos;   // voxel coordinates in the full volume
layout(location = 1) in vec3 a_tex;   // texture coordinates in the channel's box texture
uniform mat4 u_clip_from_voxel;
out vec3 v_tex;
void main() {
    v_tex = a_tex;
    gl_Position = u_clip_from_voxel * vec4(a_pos, 1.0);
}
