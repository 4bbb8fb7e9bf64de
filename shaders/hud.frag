// The font atlas holds coverage in red; solid quads sample its white cell.
uniform sampler2D u_font;
IN vec2 v_uv;
IN vec4 v_color;

void main() {
    float coverage = texture2D(u_font, v_uv).r;
    FRAG_COLOR = vec4(v_color.rgb, v_color.a * coverage);
}
