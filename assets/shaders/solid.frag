#version 330 core
in vec4 v_colour;
in vec2 v_edge;
out vec4 o_colour;
void main() {
  float a = clamp(v_edge.y + 0.5 - abs(v_edge.x), 0.0, 1.0);
  o_colour = vec4(v_colour.rgb, v_colour.a * a);
}
