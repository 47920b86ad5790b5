// What the GPU ray caster (`raycast.wgsl`) and the slice renderer (`slices.wgsl`) share,
// placed by the host (`shader.rs`) in front of either: the scene's bindings (group 0, one
// bind group for both), the reads of bricks, tables and the kD-tree's block records,
// reconstruction (nearest or trilinear, ghost layer in the brick), the table look-ups,
// the physical model's classification, `fast_exp::exp_neg`, the integrator's segment
// weight and the camera's rays, each mirroring amray's CPU code (named at each function)
// so that the images agree.
//
// `real` is f64 where the adapter has SHADER_F64 and f32 elsewhere (the host replaces
// the `alias` line). Everything per sample is f32, as on the CPU.
//
// Bricks are words: f32 bits, or (F16) per brick `lo`, `scale` as f32 bits then the
// samples' positions in the brick's range as f16, two per word, low half first
// (`crates/amray-gpu/src/format.rs`, which states the error bound). Halves are read with
// the core `unpack2x16float`, so no shader-f16 feature is needed; they are interpolated
// as they are and decoded once (`lo + h * scale` is affine, trilinear weights sum to 1).

alias real = f64;

// Replaced by the host: true for f16 bricks.
const F16: bool = false;
// Replaced by the host with the brick bindings the field uses (most fit one, and then
// no load has to choose its binding).
const CHUNKS: u32 = 4u;
// Pipeline constants, one pipeline per combination, so that the sample loop holds only
// the code its frame runs:
// - OPTICS: 0 projection (ε = v, κ = 0), 1 colormap table (grey κ), 2 the physical
//   model (density from `data*`, log10 T from `temp*`, colour table, per-channel κ);
// - NEAREST: nearest sampling (cell-centred data), else trilinear;
// - SKIP (the ray caster's, `raycast.wgsl`): prune invisible subtrees and skip
//   invisible macrocells.
override OPTICS: u32;
override NEAREST: bool;
// The host's values (`amray::brick::MACRO_SHIFT`, `layout::LEAF`, `layout::BLOCK_WORDS`),
// checked equal to these by `shader::tests`, as are the bindings below.
// Macrocells are 2^MACRO_SHIFT samples a side.
const MACRO_SHIFT: u32 = 3u;
// Node kinds in `words`: 0, 1, 2 = split on that axis; 3 = leaf.
const LEAF: u32 = 3u;
// Words per block record in `words` (a node is one vec4 of words).
const BLOCK_WORDS: u32 = 16u;

// Per-frame reals (`FrameUniform` in `uniform.rs`, which the host writes in f64 and
// narrows to f32 where `real` is f32: every member is four reals).
struct Level {
    dx: vec3<real>,
    // The ray step in this level.
    step: real,
};

struct Frame {
    position: vec3<real>,
    half_width: real,
    right: vec3<real>,
    half_height: real,
    up: vec3<real>,
    width: real,
    forward: vec3<real>,
    height: real,
    domain_lo: vec3<real>,
    pad0: real,
    domain_hi: vec3<real>,
    pad1: real,
    levels: array<Level, 32>,
};

// `Params` in `uniform.rs`.
struct Params {
    width: u32,
    height: u32,
    perspective: u32,
    root: u32,
    // First word of the block records in `words`.
    block_base: u32,
    table_lo: f32,
    table_inv_span: f32,
    stop_below: f32,
    // 0.5 for cell-centred samples, 0 for vertex-centred.
    shift: f32,
    // First word of the macrocell flags in `tf` (after the node flags, at word 0).
    macro_base: u32,
    // Entries in the table (at least 2).
    table_len: u32,
    // The physical model (`PhysicalOptics`): ε per unit density, κ per unit density per
    // channel, the density clamp, and the colour table's mapping (`ColourTable::mapping`).
    emission_per_density: f32,
    extinction_r: f32,
    extinction_g: f32,
    extinction_b: f32,
    density_limit: f32,
    colour_lo: f32,
    colour_inv_step: f32,
    colour_last: f32,
    // The pixels a pass casts, [origin, end) (the whole image but under a device budget,
    // where a pass draws one region's rectangle), and whether it continues the rays the
    // pixel buffer holds (a budgeted frame's passes after the first) instead of starting
    // them.
    origin_x: u32,
    origin_y: u32,
    end_x: u32,
    end_y: u32,
    resume: u32,
};

@group(0) @binding(0) var<uniform> fr: Frame;
@group(0) @binding(1) var<uniform> params: Params;
// Split planes per node (physical coordinates).
@group(0) @binding(2) var<storage, read> planes: array<real>;
// The read-only arrays `words`, `tf`, `data*`, `temp*` and `tf_table` are written here as
// storage buffers; for `Storage::Texture` the host declares each as a linear texture
// (`storage.rs`) and reads `return x[i];` as `return tex_…(x, i);` (`shader.rs`).
//
// Nodes (4 words, one vec4, each) then block records (16 words, four vec4s, each), read
// a vec4 at a time.
@group(0) @binding(3) var<storage, read> words: array<vec4<u32>>;
// Per transfer function: node pruning flags, macrocell invisibility flags.
@group(0) @binding(4) var<storage, read> tf: array<u32>;
// Brick words (see the head of this file for the two formats).
@group(0) @binding(5) var<storage, read> data0: array<u32>;
@group(0) @binding(6) var<storage, read> data1: array<u32>;
@group(0) @binding(7) var<storage, read> data2: array<u32>;
@group(0) @binding(8) var<storage, read> data3: array<u32>;
// The second field of the physical model (log10 T), laid out exactly as `data*`.
@group(0) @binding(9) var<storage, read> temp0: array<u32>;
@group(0) @binding(10) var<storage, read> temp1: array<u32>;
@group(0) @binding(11) var<storage, read> temp2: array<u32>;
@group(0) @binding(12) var<storage, read> temp3: array<u32>;
// The optics table, an entry (ε_R, ε_G, ε_B, κ), or for the physical model
// (F̂_R, F̂_G, F̂_B, 0), in one exact load.
@group(0) @binding(13) var<storage, read> tf_table: array<vec4<f32>>;


// Texel `i` of a linear texture (`storage.rs`): column, row, and layer by shifts that the
// host replaces with the adapter's.
const TEX_ROW_SHIFT: u32 = 11u;
const TEX_LAYER_SHIFT: u32 = 19u;

fn tex_at(i: u32) -> vec2<u32> {
    let rows = (1u << (TEX_LAYER_SHIFT - TEX_ROW_SHIFT)) - 1u;
    return vec2<u32>(i & ((1u << TEX_ROW_SHIFT) - 1u), (i >> TEX_ROW_SHIFT) & rows);
}

fn tex_word(t: texture_2d_array<u32>, i: u32) -> u32 {
    return textureLoad(t, tex_at(i), i >> TEX_LAYER_SHIFT, 0).x;
}

fn tex_word4(t: texture_2d_array<u32>, i: u32) -> vec4<u32> {
    return textureLoad(t, tex_at(i), i >> TEX_LAYER_SHIFT, 0);
}

fn tex_entry(t: texture_2d_array<f32>, i: u32) -> vec4<f32> {
    return textureLoad(t, tex_at(i), i >> TEX_LAYER_SHIFT, 0);
}

fn table_entry(i: u32) -> vec4<f32> {
    return tf_table[i];
}

fn word4(i: u32) -> vec4<u32> {
    return words[i];
}

fn tf_flag(i: u32) -> u32 {
    return tf[i];
}


fn load(chunk: u32, i: u32) -> u32 {
    if (CHUNKS == 1u) {
        return data0[i];
    }
    switch chunk {
        case 0u: { return data0[i]; }
        case 1u: { return data1[i]; }
        case 2u: { return data2[i]; }
        default: { return data3[i]; }
    }
}

fn load_temp(chunk: u32, i: u32) -> u32 {
    if (CHUNKS == 1u) {
        return temp0[i];
    }
    switch chunk {
        case 0u: { return temp0[i]; }
        case 1u: { return temp1[i]; }
        case 2u: { return temp2[i]; }
        default: { return temp3[i]; }
    }
}

// Word `i` of the primary field (`data*`) or of the second one (`temp*`).
fn load_word(second: bool, chunk: u32, i: u32) -> u32 {
    if (second) {
        return load_temp(chunk, i);
    }
    return load(chunk, i);
}

// Sample `s` of the brick whose words start at `offset`: the f32 value, or (F16) the
// undecoded half.
fn load_field(second: bool, chunk: u32, offset: u32, s: u32) -> f32 {
    if (F16) {
        let pair = unpack2x16float(load_word(second, chunk, offset + 2u + (s >> 1u)));
        return select(pair.x, pair.y, (s & 1u) == 1u);
    }
    return bitcast<f32>(load_word(second, chunk, offset + s));
}

// What one block visit needs about its brick.
struct Brick {
    chunk: u32,
    offset: u32,
    dims: vec3<u32>,
    macro_dims: vec3<u32>,
    macro_offset: u32,
    // F16: the decoding `lo + h * scale` of the primary field (x, y) and of the second
    // one (z, w).
    decode: vec4<f32>,
};

// `Table::lookup`: linear interpolation over the clamped table position.
fn lookup(v: f32) -> vec4<f32> {
    var t = clamp((v - params.table_lo) * params.table_inv_span, 0.0, 1.0);
    if (t != t) {
        t = 0.0;
    }
    let x = t * f32(params.table_len - 1u);
    let i = min(u32(x), params.table_len - 2u);
    let f = x - f32(i);
    let a = table_entry(i);
    let b = table_entry(i + 1u);
    return a + f * (b - a);
}

// The lowest sample a look-up at brick coordinate `c` reads (as `Reconstruct::corner`).
fn corner(b: Brick, c: vec3<f32>) -> vec3<u32> {
    let max_c = vec3<f32>(b.dims - vec3<u32>(1u));
    if (NEAREST) {
        return vec3<u32>(vec3<i32>(clamp(c + vec3<f32>(0.5), vec3<f32>(0.0), max_c)));
    }
    let lim = vec3<i32>(max(vec3<i32>(b.dims) - vec3<i32>(2), vec3<i32>(0)));
    let v = clamp(c, vec3<f32>(0.0), max_c);
    return vec3<u32>(min(vec3<i32>(v), lim));
}

// A located sample (`Reconstruct::locate`): the first element read, the offsets of the
// neighbours along each axis, and the trilinear weights. Located once, fetched from
// both fields of the physical model.
struct At {
    chunk: u32,
    // The brick's first word and the first sample read (relative to the brick).
    offset: u32,
    base: u32,
    ox: u32,
    oy: u32,
    oz: u32,
    f: vec3<f32>,
};

fn locate(b: Brick, c: vec3<f32>) -> At {
    let sy = b.dims.x;
    let sz = b.dims.x * b.dims.y;
    var at: At;
    at.chunk = b.chunk;
    at.offset = b.offset;
    let q = corner(b, c);
    at.base = q.x + sy * q.y + sz * q.z;
    if (NEAREST) {
        at.ox = 0u;
        at.oy = 0u;
        at.oz = 0u;
        at.f = vec3<f32>(0.0);
        return at;
    }
    let max_c = vec3<f32>(b.dims - vec3<u32>(1u));
    let v = clamp(c, vec3<f32>(0.0), max_c);
    at.f = v - vec3<f32>(q);
    at.ox = select(0u, 1u, b.dims.x > 1u);
    at.oy = select(0u, sy, b.dims.y > 1u);
    at.oz = select(0u, sz, b.dims.z > 1u);
    return at;
}

// `Reconstruct::fetch`: nearest or trilinear, from the primary or the second field.
fn fetch(second: bool, b: Brick, at: At) -> f32 {
    let raw = fetch_raw(second, at);
    if (F16) {
        let d = select(b.decode.xy, b.decode.zw, second);
        return d.x + raw * d.y;
    }
    return raw;
}

// The reconstruction of the stored numbers (f32 values, or undecoded f16 halves).
fn fetch_raw(second: bool, at: At) -> f32 {
    let ch = at.chunk;
    let o = at.offset;
    let base = at.base;
    if (NEAREST) {
        return load_field(second, ch, o, base);
    }
    let ox = at.ox;
    let oy = at.oy;
    let oz = at.oz;
    let f = at.f;
    let v000 = load_field(second, ch, o, base);
    let v100 = load_field(second, ch, o, base + ox);
    let v010 = load_field(second, ch, o, base + oy);
    let v110 = load_field(second, ch, o, base + oy + ox);
    let v001 = load_field(second, ch, o, base + oz);
    let v101 = load_field(second, ch, o, base + oz + ox);
    let v011 = load_field(second, ch, o, base + oz + oy);
    let v111 = load_field(second, ch, o, base + oz + oy + ox);
    let x00 = v000 + f.x * (v100 - v000);
    let x10 = v010 + f.x * (v110 - v010);
    let x01 = v001 + f.x * (v101 - v001);
    let x11 = v011 + f.x * (v111 - v011);
    let y0 = x00 + f.y * (x10 - x00);
    let y1 = x01 + f.y * (x11 - x01);
    return y0 + f.z * (y1 - y0);
}

// `fast_exp::exp_neg`: e^{-x} for x >= 0 (Cody–Waite reduction, degree-6 series in Estrin's
// scheme, grouped as there).
fn exp_neg(x_in: f32) -> f32 {
    let LN2_HI = 0.69314575;
    let LN2_LO = 1.4286068e-6;
    let x = select(87.0, x_in, x_in < 87.0);
    let n = i32(x * 1.4426950408889634 + 0.5);
    let nf = f32(n);
    let r = (x - nf * LN2_HI) - nf * LN2_LO;
    let t = -r;
    let t2 = t * t;
    let t4 = t2 * t2;
    let low = (1.0 + t) + t2 * (0.5 + t * (1.0 / 6.0));
    let high = (1.0 / 24.0 + t * (1.0 / 120.0)) + t2 * (1.0 / 720.0);
    let p = low + t4 * high;
    let scale = bitcast<f32>(u32(127 - n) << 23u);
    return select(0.0, p * scale, x < 87.0);
}

// `integrator::emitted`: (1 − e)·(1/κ), or its series below τ = 0.01.
fn emitted(e: f32, k: f32, tau: f32, dt: f32) -> f32 {
    if (tau > 0.01) {
        return (1.0 - e) * (1.0 / k);
    }
    return dt * (1.0 - tau * (0.5 - tau * (1.0 / 6.0)));
}

// `ColourTable::lookup`: position clamped to [0, last] (NaN → 0), linear between entries.
fn colour_lookup(log10_t: f32) -> vec3<f32> {
    var x = (log10_t - params.colour_lo) * params.colour_inv_step;
    x = select(0.0, x, x > 0.0);
    x = min(x, params.colour_last);
    let i = min(u32(x), params.table_len - 2u);
    let f = x - f32(i);
    let a = table_entry(i).xyz;
    let b = table_entry(i + 1u).xyz;
    return a + f * (b - a);
}

// `Frame::ray` plus `cpu::cast`'s move back of orthographic origins.
fn camera_ray(px: u32, py: u32, o_out: ptr<function, vec3<real>>, d_out: ptr<function, vec3<real>>) {
    let x = real(px) + real(0.5);
    let y = real(py) + real(0.5);
    let sx = (real(2.0) * x / fr.width - real(1.0)) * fr.half_width;
    let sy = (real(1.0) - real(2.0) * y / fr.height) * fr.half_height;
    let pos = fr.position;
    let right = fr.right;
    let up = fr.up;
    let fwd = fr.forward;
    if (params.perspective == 1u) {
        let v = fwd + sx * right + sy * up;
        let n = sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
        *o_out = pos;
        *d_out = v / n;
        return;
    }
    let o = pos + sx * right + sy * up;
    let lo = fr.domain_lo;
    let hi = fr.domain_hi;
    let centre = real(0.5) * (lo + hi);
    let e = hi - lo;
    let diag = sqrt(e.x * e.x + e.y * e.y + e.z * e.z);
    let c = centre - o;
    let to_centre = sqrt(c.x * c.x + c.y * c.y + c.z * c.z);
    let back = diag + to_centre;
    *o_out = o - back * fwd;
    *d_out = fwd;
}


// A block's record in `words` (`layout.rs`): its level, its brick, and the brick's
// first sample's cell index.
struct BlockRecord {
    level: u32,
    brick: Brick,
    lo: vec3<real>,
};

fn block_record(blk: u32) -> BlockRecord {
    let r = (params.block_base + BLOCK_WORDS * blk) / 4u;
    let w0 = word4(r);
    let w1 = word4(r + 1u);
    let w2 = word4(r + 2u);
    let w3 = word4(r + 3u);
    let level = w0.x;
    var b: Brick;
    b.chunk = w0.y;
    b.offset = w0.z;
    b.dims = vec3<u32>(w0.w, w1.x, w1.y);
    let lo = vec3<real>(bitcast<vec3<i32>>(vec3<u32>(w1.z, w1.w, w2.x)));
    b.macro_dims = vec3<u32>(w2.y, w2.z, w2.w);
    b.macro_offset = w3.x;
    if (F16) {
        b.decode = vec4<f32>(
            bitcast<f32>(load_word(false, b.chunk, b.offset)),
            bitcast<f32>(load_word(false, b.chunk, b.offset + 1u)),
            0.0,
            1.0,
        );
        if (OPTICS == 2u) {
            b.decode.z = bitcast<f32>(load_word(true, b.chunk, b.offset));
            b.decode.w = bitcast<f32>(load_word(true, b.chunk, b.offset + 1u));
        }
    }
    return BlockRecord(level, b, lo);
}

// The physical model's classification (`PhysicalOptics::eval`) of the sample located at
// `at`, whose density is `v`: emission per channel and extinction per channel.
struct Physical {
    emission: vec3<f32>,
    k: vec3<f32>,
};

fn physical(b: Brick, at: At, v: f32) -> Physical {
    // NaN and negative densities count as 0.
    let rho = min(select(0.0, v, v > 0.0), params.density_limit);
    let colour = colour_lookup(fetch(true, b, at));
    let e = rho * params.emission_per_density;
    let emission = colour * e;
    let k = vec3<f32>(params.extinction_r, params.extinction_g, params.extinction_b) * rho;
    return Physical(emission, k);
}

// A segment of length `dt`: the emission's weight `w` and the transmittance's factor
// `ex = e^{−κ dt}`, per channel (grey segments fill x only).
struct Segment {
    w: vec3<f32>,
    ex: vec3<f32>,
};

// `RayState::segment_grey`: `w = (1 − e^{−τ})/κ`, or its series below τ = 0.01.
fn grey_segment(k: f32, dt: f32) -> Segment {
    let tau = k * dt;
    let ex = exp(-tau);
    var w: f32;
    if (tau > 0.01) {
        w = (1.0 - ex) / k;
    } else {
        w = dt * (1.0 - tau * (0.5 - tau / 6.0));
    }
    return Segment(vec3<f32>(w, 0.0, 0.0), vec3<f32>(ex, 0.0, 0.0));
}

// `Segment::exact` per channel, with `fast_exp::exp_neg`'s formula.
fn physical_segment(k: vec3<f32>, dt: f32) -> Segment {
    let tau = k * dt;
    let ex = vec3<f32>(exp_neg(tau.x), exp_neg(tau.y), exp_neg(tau.z));
    let w = vec3<f32>(
        emitted(ex.x, k.x, tau.x, dt),
        emitted(ex.y, k.y, tau.y, dt),
        emitted(ex.z, k.z, tau.z, dt),
    );
    return Segment(w, ex);
}
