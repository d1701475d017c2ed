#version 330 core
layout(location = 0) in vec2 a_corner;   // -1..1
layout(location = 1) in vec3 a_disc;     // centre x, y [m], radius [m]
layout(location = 2) in vec4 a_colour;
uniform vec2 u_centre_m;        // world point at the panel centre
uniform float u_px_per_m;
uniform vec2 u_panel_centre;    // panel centre in framebuffer pixels, GL (bottom-up)
uniform vec2 u_fb;              // framebuffer size [px]
uniform float u_min_r_px;       // discs never smaller than this
uniform float u_r_scale;        // 1, or larger for the highlight ring
out vec2 v_local;
out float v_r;
out vec4 v_colour;
void main() {
  float r = max(a_disc.z * u_px_per_m, u_min_r_px) * u_r_scale + (u_r_scale > 1.0 ? 2.0 : 0.0);
  float ext = r + 1.0;
  vec2 c = u_panel_centre + (a_disc.xy - u_centre_m) * u_px_per_m;
  v_local = a_corner * ext;
  v_r = r;
  v_colour = a_colour;
  gl_Position = vec4((c + v_local) / u_fb * 2.0 - 1.0, 0.0, 1.0);
}
