// The HUD: screen-space quads in pixels (origin top left), textured from the
// built-in bitmap font atlas and tinted per vertex.
IN vec2 in_pos;
IN vec2 in_uv;
IN vec4 in_color;

uniform vec2 u_screen_size; // pixels

OUT vec2 v_uv;
OUT vec4 v_color;

void main() {
    vec2 ndc = vec2(in_pos.x / u_screen_size.x * 2.0 - 1.0,
                    1.0 - in_pos.y / u_screen_size.y * 2.0);
    v_uv = in_uv;
    v_color = in_color;
    gl_Position = vec4(ndc, 0.0, 1.0);
}
