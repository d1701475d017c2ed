#version 330 core
layout(location = 0) in vec2 a_pos;      // px, top-left origin
layout(location = 1) in vec4 a_colour;
layout(location = 2) in vec2 a_edge;     // distance across the line [px], half width [px]
uniform vec2 u_fb;
out vec4 v_colour;
out vec2 v_edge;
void main() {
  v_colour = a_colour;
  v_edge = a_edge;
  gl_Position = vec4(a_pos.x / u_fb.x * 2.0 - 1.0, 1.0 - a_pos.y / u_fb.y * 2.0, 0.0, 1.0);
}
