struct Uniforms {
    view_proj: mat4x4<f32>,
    // xyz: eye (world); w: how far lines are lifted towards the eye (world units)
    eye: vec4<f32>,
    // x: cos θ, y: sin θ, z: highlighted patch (< 0: none), w: 1 when the target is sRGB
    fold: vec4<f32>,
    // xy: target size in pixels; z: line half-width in pixels
    viewport: vec4<f32>,
    paper_h: vec4<f32>,
    paper_v: vec4<f32>,
};
@group(0) @binding(0) var<uniform> u: Uniforms;

// Eq. 2 in the card frame, then card (x, y, z) -> world (x, z, y).
fn pose(p: vec3<f32>) -> vec3<f32> {
    let c = vec3<f32>(p.x, p.y + p.z * u.fold.x, p.z * u.fold.y);
    return vec3<f32>(c.x, c.z, c.y);
}

fn card_to_world(v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(v.x, v.z, v.y);
}

fn shade(normal: vec3<f32>, world: vec3<f32>) -> f32 {
    var n = normalize(normal);
    if (dot(n, u.eye.xyz - world) < 0.0) {
        n = -n;
    }
    // Key light from above, a little from the front left; a weak fill from the front right.
    let key = normalize(vec3<f32>(-0.3, 1.0, 0.45));
    let fill = normalize(vec3<f32>(0.6, 0.25, 0.8));
    return 0.5 + 0.42 * max(dot(n, key), 0.0) + 0.15 * max(dot(n, fill), 0.0);
}

fn out_color(c: vec3<f32>, a: f32) -> vec4<f32> {
    let s = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    if (u.fold.w > 0.5) {
        return vec4<f32>(pow(s, vec3<f32>(2.2)), a);
    }
    return vec4<f32>(s, a);
}

struct FaceIn {
    @location(0) pos: vec3<f32>,
    // x: 0 horizontal / 1 vertical; y: patch index
    @location(1) attr: vec2<f32>,
    // The face's colour (sRGB) when a = 1; a = 0: the paper tints.
    @location(2) colour: vec4<f32>,
};

struct FaceOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) base: vec3<f32>,
};

@vertex
fn vs_face(v: FaceIn) -> FaceOut {
    var out: FaceOut;
    let w = pose(v.pos);
    var n = vec3<f32>(0.0, 0.0, 1.0);
    var base = u.paper_h.rgb;
    if (v.attr.x > 0.5) {
        n = vec3<f32>(0.0, u.fold.y, -u.fold.x);
        base = u.paper_v.rgb;
    }
    if (v.colour.a > 0.5) {
        base = v.colour.rgb;
    }
    if (u.fold.z >= 0.0 && abs(v.attr.y - u.fold.z) < 0.5) {
        base = mix(base, vec3<f32>(1.0, 0.62, 0.22), 0.5);
    }
    out.clip = u.view_proj * vec4<f32>(w, 1.0);
    out.world = w;
    out.normal = card_to_world(n);
    out.base = base;
    return out;
}

@fragment
fn fs_face(f: FaceOut) -> @location(0) vec4<f32> {
    return out_color(f.base * shade(f.normal, f.world), 1.0);
}

struct LineIn {
    @location(0) a: vec3<f32>,
    @location(1) b: vec3<f32>,
    @location(2) kind: f32,
};

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec3<f32>,
};

fn lift(p: vec3<f32>) -> vec3<f32> {
    let d = u.eye.xyz - p;
    let l = length(d);
    if (l < 1e-6) {
        return p;
    }
    return p + d * (u.eye.w / l);
}

// One screen-space quad per segment (instanced), 6 vertices.
@vertex
fn vs_line(l: LineIn, @builtin(vertex_index) vi: u32) -> LineOut {
    var out: LineOut;
    let t = select(0.0, 1.0, vi == 1u || vi == 2u || vi == 4u);
    let side = select(-1.0, 1.0, vi == 2u || vi == 4u || vi == 5u);
    let ca = u.view_proj * vec4<f32>(lift(pose(l.a)), 1.0);
    let cb = u.view_proj * vec4<f32>(lift(pose(l.b)), 1.0);
    let half = u.viewport.xy * 0.5;
    let sa = ca.xy / max(ca.w, 1e-6) * half;
    let sb = cb.xy / max(cb.w, 1e-6) * half;
    var d = sb - sa;
    if (length(d) < 1e-4) {
        d = vec2<f32>(1.0, 0.0);
    } else {
        d = normalize(d);
    }
    let nrm = vec2<f32>(-d.y, d.x);
    var c = select(ca, cb, t > 0.5);
    let off = (nrm * side + d * (t * 2.0 - 1.0)) * u.viewport.z;
    c = vec4<f32>(c.xy + off / half * c.w, c.z, c.w);
    if (ca.w <= 0.0 || cb.w <= 0.0) {
        c = vec4<f32>(0.0, 0.0, -2.0, 1.0);
    }
    out.clip = c;
    var col = vec3<f32>(0.12, 0.12, 0.13);
    if (l.kind > 1.5) {
        col = vec3<f32>(0.12, 0.32, 0.86);
    } else if (l.kind > 0.5) {
        col = vec3<f32>(0.86, 0.13, 0.11);
    }
    out.color = col;
    return out;
}

@fragment
fn fs_line(f: LineOut) -> @location(0) vec4<f32> {
    return out_color(f.color, 1.0);
}

struct GhostIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct GhostOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_ghost(g: GhostIn) -> GhostOut {
    var out: GhostOut;
    let w = card_to_world(g.pos);
    out.clip = u.view_proj * vec4<f32>(w, 1.0);
    out.world = w;
    out.normal = card_to_world(g.normal);
    return out;
}

@fragment
fn fs_ghost(f: GhostOut) -> @location(0) vec4<f32> {
    return out_color(vec3<f32>(0.32, 0.48, 0.78) * shade(f.normal, f.world), 0.3);
}
