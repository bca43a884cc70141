// What a bake pass with `@level` writes while the cache measures its field (u_measure = 1):
// the field (in [0, 1]) split over red and green, so that an 8-bit target keeps 16 bits of it.
// The cache measures into a target of the pass's own format: drivers that compile a program
// again for each target format (llvmpipe does, ~0.5 s for Earth) then compile it once a save.
vec4 level_field(float field) {
    float scaled = clamp(field, 0.0, 1.0) * 255.0;
    return vec4(floor(scaled) / 255.0, fract(scaled), 0.0, 1.0);
}
