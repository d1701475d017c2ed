#version 330 core
in vec2 v_local;
in float v_r;
in vec4 v_colour;
uniform int u_ring;
out vec4 o_colour;
void main() {
  float d = length(v_local);
  vec3 c = v_colour.rgb;
  float a;
  if (u_ring == 1) {
    float w = max(2.0, 0.2 * v_r);
    a = clamp(0.5 * w + 0.5 - abs(d - (v_r - 0.5 * w)), 0.0, 1.0);
  } else {
    a = clamp(v_r + 0.5 - d, 0.0, 1.0);
    // large discs get a thin darker rim so that touching discs stay apart (Fig. 2)
    if (v_r >= 5.0) c = mix(c, c * 0.55, clamp(d - (v_r - 1.5), 0.0, 1.0));
  }
  if (a <= 0.0) discard;
  o_colour = vec4(c, a * v_colour.a);
}
