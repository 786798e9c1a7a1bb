// The viewport's shaders: the skinned mannequin (GPU linear blend skinning), the floor (grid
// and a soft contact shadow), and flat-coloured triangles and lines (trackers, axes, links).

struct Globals {
    clip_from_world: mat4x4<f32>,
    // xyz: direction towards the light (world), w: unused
    light_dir: vec4<f32>,
    // linear RGBA of the mannequin
    body_color: vec4<f32>,
    // xy: the pelvis over the floor (world x, z), z: shadow radius (m), w: shadow strength
    shadow: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
// world_from_rest per joint: the posed joint times the inverse of its rest transform (a
// uniform array, not a storage buffer: GL and older GPUs have none in the vertex stage)
@group(0) @binding(1) var<uniform> skin: array<mat4x4<f32>, 128>;

struct SkinnedIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) joints: vec4<u32>,
    @location(3) weights: vec4<f32>,
};

struct SkinnedOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
};

@vertex
fn vs_skinned(v: SkinnedIn) -> SkinnedOut {
    let m = skin[v.joints.x] * v.weights.x + skin[v.joints.y] * v.weights.y
          + skin[v.joints.z] * v.weights.z + skin[v.joints.w] * v.weights.w;
    var out: SkinnedOut;
    out.clip = globals.clip_from_world * (m * vec4<f32>(v.position, 1.0));
    out.normal = normalize((m * vec4<f32>(v.normal, 0.0)).xyz);
    return out;
}

@fragment
fn fs_skinned(in: SkinnedOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    let l = normalize(globals.light_dir.xyz);
    let diffuse = max(dot(n, l), 0.0);
    // sky above, floor bounce below
    let ambient = mix(0.22, 0.38, n.y * 0.5 + 0.5);
    let lit = globals.body_color.rgb * (ambient + 0.75 * diffuse);
    return vec4<f32>(lit, globals.body_color.a);
}

struct FloorOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_xz: vec2<f32>,
};

@vertex
fn vs_floor(@builtin(vertex_index) i: u32) -> FloorOut {
    // two triangles covering 40 x 40 m around the origin
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0));
    let xz = corners[i] * 20.0;
    var out: FloorOut;
    out.clip = globals.clip_from_world * vec4<f32>(xz.x, 0.0, xz.y, 1.0);
    out.world_xz = xz;
    return out;
}

// the window's clear colour (app.rs VIEWPORT_BACKGROUND, 38, 40, 46)
const BACKGROUND: vec3<f32> = vec3<f32>(0.149, 0.157, 0.180);

fn grid_line(coord: vec2<f32>, spacing: f32) -> f32 {
    let g = abs(fract(coord / spacing - 0.5) - 0.5) / fwidth(coord / spacing);
    return 1.0 - min(min(g.x, g.y), 1.0);
}

@fragment
fn fs_floor(in: FloorOut) -> @location(0) vec4<f32> {
    let base = vec3<f32>(0.30, 0.31, 0.33);
    let fine = grid_line(in.world_xz, 0.1) * 0.25;
    let coarse = grid_line(in.world_xz, 1.0) * 0.6;
    var color = mix(base, vec3<f32>(0.55, 0.56, 0.6), max(fine, coarse));
    let d = length(in.world_xz - globals.shadow.xy) / max(globals.shadow.z, 1e-3);
    let shadow = globals.shadow.w * exp(-d * d * 2.0);
    color = color * (1.0 - shadow);
    // fade into the background towards the horizon (opaque: no blending, cheaper on a
    // software renderer)
    let fade = clamp(1.0 - length(in.world_xz) / 20.0, 0.0, 1.0);
    return vec4<f32>(mix(BACKGROUND, color, fade), 1.0);
}

struct FlatIn {
    @location(0) position: vec3<f32>,
    @location(1) color: vec4<f32>,
};

struct FlatOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_flat(v: FlatIn) -> FlatOut {
    var out: FlatOut;
    out.clip = globals.clip_from_world * vec4<f32>(v.position, 1.0);
    out.color = v.color;
    return out;
}

@fragment
fn fs_flat(in: FlatOut) -> @location(0) vec4<f32> {
    return in.color;
}
