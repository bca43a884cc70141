#version 330 core
// Stateless particles: particle i of an instance (a ship or an exploding planet) is computed
// from the time and the instance's data alone, so any frame can be drawn without the frames
// before it. One instanced draw per kind: gl_InstanceID picks the ship or planet, gl_VertexID
// the particle (six vertices, one camera-facing quad each). A particle that does not exist at
// this instant is moved outside the clip volume.
//
// Kinds (u_kind): 0 exhaust behind every ship, 1 dust thrown up under ships lifting off,
// 2 missiles and their trails, 3 crust debris, 4 shockwave ring, 5 flash and glow.
in mat4 in_model;   // ship: its model matrix; planet: centre, rotation and radius
in vec4 in_ship;    // variation, opacity, launch arc, progress (launch or explosion)
in vec4 in_ground;  // the planet a ship lifts off: centre and its resting radius (0: flying)
in vec3 in_target;  // where the ship's missile flies

uniform mat4 u_view;
uniform mat4 u_proj;
uniform vec3 u_camera_pos;
uniform int u_kind;
uniform float u_time;
uniform int u_count;       // particles per instance
uniform float u_lifetime;  // seconds (exhaust, dust) or share of the flight / explosion
uniform float u_speed;
uniform float u_spread;
uniform vec2 u_size;       // size at birth and at death
uniform vec3 u_color_birth;
uniform vec3 u_color_mid;
uniform vec3 u_color_death;
uniform float u_intensity;
uniform sampler2D u_texture;  // debris: the exploding planet's surface

out vec2 v_corner;
out vec3 v_color;
flat out int v_kind;

const float TAU = 6.283185307179586;
// The ship mesh's engines sit at its tail, about this far down its -y axis (mesh units).
const float SHIP_TAIL = 1.6;
const vec2 CORNERS[6] = vec2[6](vec2(-1, -1), vec2(1, -1), vec2(1, 1),
                                vec2(-1, -1), vec2(1, 1), vec2(-1, 1));

// A well-mixed integer hash (the same every run and on every driver): [0, 1).
float hash(uint x) {
    x ^= x >> 16u;
    x *= 0x7FEB352Du;
    x ^= x >> 15u;
    x *= 0x846CA68Bu;
    x ^= x >> 16u;
    return float(x >> 8u) / 16777216.0;
}

vec3 ramp(float age) {
    return age < 0.5 ? mix(u_color_birth, u_color_mid, age * 2.0)
                     : mix(u_color_mid, u_color_death, age * 2.0 - 1.0);
}

// A unit vector from two numbers in [0, 1): even over the sphere.
vec3 sphere_point(float a, float b) {
    float z = a * 2.0 - 1.0;
    float r = sqrt(max(1.0 - z * z, 0.0));
    return vec3(r * cos(TAU * b), r * sin(TAU * b), z);
}

// Two unit vectors perpendicular to n.
void basis(vec3 n, out vec3 t, out vec3 b) {
    t = normalize(abs(n.y) < 0.9 ? cross(n, vec3(0, 1, 0)) : cross(n, vec3(1, 0, 0)));
    b = cross(n, t);
}

// Where the particle is (xyz, world) and how big (w, world units); its colour in `colour`.
// w <= 0: the particle does not exist now.
vec4 particle(int i, out vec3 colour) {
    uint seed = uint(gl_InstanceID) * 7919u + uint(i) * 104729u + uint(u_kind) * 15485863u;
    float r0 = hash(seed), r1 = hash(seed + 1u), r2 = hash(seed + 2u), r3 = hash(seed + 3u);
    float scale = length(in_model[0].xyz);  // ship size, or planet radius
    vec3 centre = in_model[3].xyz;
    float opacity = in_ship.y;
    float fraction = (float(i) + 0.5) / float(u_count);
    colour = vec3(0.0);

    if (u_kind == 0 || u_kind == 1) {
        // Height above the ground in ship sizes: the engines wake up as a ship leaves it.
        float height = 1e3;
        vec3 up = vec3(0.0, 1.0, 0.0);
        if (in_ground.w > 0.0) {
            up = normalize(centre - in_ground.xyz);
            height = (length(centre - in_ground.xyz) - in_ground.w) / scale;
        }
        float age = fract(u_time / u_lifetime + r0);
        float life = smoothstep(0.0, 0.08, age) * (1.0 - age);
        if (u_kind == 0) {
            float throttle = smoothstep(0.02, 0.5, height);
            vec3 jitter = (vec3(r1, r2, r3) - 0.5) * u_spread * age;
            vec3 local = vec3(jitter.x, -SHIP_TAIL - u_speed * u_lifetime * age, jitter.z);
            colour = ramp(age) * life * throttle;
            return vec4((in_model * vec4(local, 1.0)).xyz, scale * mix(u_size.x, u_size.y, age));
        }
        if (in_ground.w <= 0.0) return vec4(0.0);
        // Dust: strongest just after lift-off, gone once the ship is a few sizes up.
        float thrown = smoothstep(0.02, 0.4, height) * (1.0 - smoothstep(1.5, 6.0, height));
        vec3 t, b;
        basis(up, t, b);
        vec3 ground = centre - up * (height + 0.5) * scale;
        float angle = TAU * r1;
        float reach = u_speed * u_lifetime * age * (0.4 + 0.6 * r2) + u_spread * r3;
        vec3 offset = (cos(angle) * t + sin(angle) * b) * reach + up * (0.6 * age * r3 + 0.1);
        colour = ramp(age) * life * thrown;
        return vec4(ground + offset * scale, scale * mix(u_size.x, u_size.y, age));
    }

    if (u_kind == 2) {
        float launched = in_ship.w;
        if (launched <= 0.0) return vec4(0.0);
        // Each ship fires after its own short delay; all arrive by the event's end.
        float delay = 0.3 * in_ship.x;
        float head = clamp((launched - delay) / (1.0 - delay), 0.0, 1.0);
        float along = head - fraction * u_lifetime;  // this particle's place on the path
        if (head <= 0.0 || along < 0.0) return vec4(0.0);
        vec3 start = centre;
        float distance = length(in_target - start);
        vec3 bend = (start + in_target) * 0.5 + normalize(in_model[1].xyz) * in_ship.z * distance;
        float u = along;
        vec3 p = mix(mix(start, bend, u), mix(bend, in_target, u), u);
        p += (sphere_point(r1, r2) * r3) * u_spread * fraction;
        float arrive = 1.0 - smoothstep(0.9, 1.0, head);
        colour = ramp(fraction) * (1.0 - fraction) * arrive;
        return vec4(p, mix(u_size.x, u_size.y, fraction));
    }

    // The explosion: in_ship.w runs 0..1 over the event; sizes are in planet radii.
    float boom = in_ship.w;
    if (boom <= 0.0 || boom >= 1.0) return vec4(0.0);
    mat3 turn = mat3(in_model) / scale;
    if (u_kind == 3) {
        // Debris: a piece of the crust breaks off after its own delay and flies outward,
        // glowing in the surface's colour, then cooling and fading.
        vec3 dir = sphere_point(r1, r2);
        float breaks = 0.02 + 0.08 * r3;
        float flown = max(boom - breaks, 0.0);
        float age = flown / u_lifetime;
        if (boom < breaks || age >= 1.0) return vec4(0.0);
        float polar = acos(clamp(dir.y, -1.0, 1.0));
        float azimuth = atan(-dir.z, dir.x);
        azimuth = azimuth < 0.0 ? azimuth + TAU : azimuth;
        vec3 crust = texture(u_texture, vec2(azimuth / TAU, 1.0 - polar / 3.141592653589793)).rgb;
        float reach = 1.0 + u_speed * (0.15 + 0.85 * r0 * r0) * (1.0 - exp(-3.0 * flown)) / 3.0;
        vec3 wobble = (vec3(r0, r3, r1) - 0.5) * u_spread * flown;
        colour = mix(crust * 2.0, ramp(age), smoothstep(0.0, 0.35, age)) * (1.0 - age);
        vec3 p = centre + turn * (dir * reach + wobble) * scale;
        return vec4(p, scale * mix(u_size.x, u_size.y, age) * (0.5 + r0));
    }
    if (u_kind == 4) {
        // The shockwave: a thin ring in the planet's equatorial plane racing outward.
        float age = boom / u_lifetime;
        if (age >= 1.0) return vec4(0.0);
        float angle = TAU * (float(i) + r0) / float(u_count);
        float radius = 1.0 + u_speed * sqrt(age) + u_spread * (r1 - 0.5);
        vec3 local = vec3(cos(angle) * radius, u_spread * 0.2 * (r2 - 0.5), sin(angle) * radius);
        colour = ramp(age) * (1.0 - age) * (0.6 + 0.8 * r3);
        return vec4(centre + turn * local * scale, scale * mix(u_size.x, u_size.y, age));
    }
    // Flash (particle 0, in the first share of the event) and glow (the others, the whole
    // event), in front of the planet so that its own surface does not hide them.
    float age = i == 0 ? boom / u_lifetime : boom;
    if (age >= 1.0) return vec4(0.0);
    vec3 towards = normalize(u_camera_pos - centre);
    float fade = i == 0 ? (1.0 - age) * (1.0 - age) : smoothstep(0.0, 0.05, age) * (1.0 - age);
    float grow = i == 0 ? mix(u_size.x, u_size.y, sqrt(age)) : mix(u_size.x, u_size.y, age) * 0.5;
    colour = (i == 0 ? u_color_birth : mix(u_color_mid, u_color_death, age)) * fade;
    return vec4(centre + towards * scale * 1.2, scale * grow);
}

void main() {
    int i = gl_VertexID / 6;
    v_corner = CORNERS[gl_VertexID % 6];
    v_kind = u_kind;
    vec3 colour;
    vec4 p = particle(i, colour);
    v_color = colour * u_intensity * in_ship.y;
    if (p.w <= 0.0 || max(v_color.r, max(v_color.g, v_color.b)) <= 0.0) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // outside the clip volume: nothing drawn
        return;
    }
    vec4 view = u_view * vec4(p.xyz, 1.0);
    view.xy += v_corner * p.w;
    gl_Position = u_proj * view;
}
