// The slice-based baseline's raster pipeline (docs/design.md §7.1), placed after
// `common.wgsl` by the host (`shader.rs`, `slices/pipeline.rs`).
//
// The host draws, back to front, each block's slice polygons (plane `k` of the block's
// level clipped to a box a little larger than the block's, in NDC) with the slice's
// block and k as flat attributes. A fragment does not trust the polygon for its sample:
// it recomputes its pixel's ray as `Frame::ray` (`camera_ray`), meets plane k exactly
// (`z = (k + ½) h_l`, depth along the camera's forward vector from its position), keeps
// the point only if it lies in the block's half-open box (so coverage is the CPU's rule,
// not the rasteriser's edge ties; the larger polygon covers every such pixel), and
// samples, reconstructs and classifies it as the ray caster does. It writes the slab's
// premultiplied colour `c · scale` and its opacity `α`, per channel; hardware blending
// does `C ← c + (1 − α) C` and `T ← (1 − α) T` in the target's precision.
//
// Per-channel opacity without dual-source blending: the colour channel and the
// transmittance share one target, the transmittance in the alpha channel, whose blend
// factor is `1 − src.α`. The grey optics (projection, colormap table) have one opacity
// for all channels, so one target holds (C_r, C_g, C_b, T); the physical model has three,
// so three targets hold (C_c, 0, 0, T_c), one per channel c.

// The block's cell box in its level's index space: `lo` then `hi` (exclusive), as
// `IBox`; two entries per block.
@group(1) @binding(0) var<storage, read> boxes: array<vec4<i32>>;

struct SliceParams {
    // Radiance to frame-buffer units (`scale` in §7.1).
    scale: f32,
    pad0: f32,
    pad1: f32,
    pad2: f32,
};
@group(1) @binding(1) var<uniform> slice_params: SliceParams;

struct VertexOut {
    @builtin(position) position: vec4<f32>,
    // The block and the plane index k (i32 bits).
    @location(0) @interpolate(flat) slice: vec2<u32>,
};

@vertex
fn vs(@location(0) ndc: vec2<f32>, @location(1) slice: vec2<u32>) -> VertexOut {
    var out: VertexOut;
    out.position = vec4<f32>(ndc, 0.5, 1.0);
    out.slice = slice;
    return out;
}

// One slice's sample: premultiplied colour (in radiance units) and opacity per channel.
struct SliceSample {
    colour: vec3<f32>,
    alpha: vec3<f32>,
};

fn slice_sample(position: vec4<f32>, slice: vec2<u32>) -> SliceSample {
    // `position.xy` is the pixel's centre, x + ½ and y + ½, rows from the top as the
    // image's.
    var o: vec3<real>;
    var d: vec3<real>;
    camera_ray(u32(position.x), u32(position.y), &o, &d);
    let blk = slice.x;
    let rec = block_record(blk);
    let lvl = fr.levels[rec.level];
    let h = lvl.step;
    let z = (real(bitcast<i32>(slice.y)) + real(0.5)) * h;
    let f = fr.forward;
    let df = d.x * f.x + d.y * f.y + d.z * f.z;
    let q = o - fr.position;
    let t = (z - (q.x * f.x + q.y * f.y + q.z * f.z)) / df;
    let p = o + t * d;
    let cell = (p - fr.domain_lo) / lvl.dx;
    let lo = vec3<real>(boxes[2u * blk].xyz);
    let hi = vec3<real>(boxes[2u * blk + 1u].xyz);
    if (t < real(0.0) || any(cell < lo) || any(cell >= hi)) {
        discard;
    }
    let c = vec3<f32>(cell - rec.lo - vec3<real>(real(params.shift)));
    // The slab this slice stands for, along the ray.
    let dt = f32(h / abs(df));
    let b = rec.brick;
    let at = locate(b, c);
    let v = fetch(false, b, at);
    var s: SliceSample;
    if (OPTICS == 0u) {
        s.colour = vec3<f32>(v * dt);
        s.alpha = vec3<f32>(0.0);
        return s;
    }
    if (OPTICS == 2u) {
        let ph = physical(b, at, v);
        let seg = physical_segment(ph.k, dt);
        s.colour = ph.emission * seg.w;
        s.alpha = vec3<f32>(1.0) - seg.ex;
        return s;
    }
    let e = lookup(v);
    let seg = grey_segment(e.w, dt);
    s.colour = e.xyz * seg.w.x;
    s.alpha = vec3<f32>(1.0 - seg.ex.x);
    return s;
}

@fragment
fn fs_grey(in: VertexOut) -> @location(0) vec4<f32> {
    let s = slice_sample(in.position, in.slice);
    return vec4<f32>(s.colour * slice_params.scale, s.alpha.x);
}

struct PerChannel {
    @location(0) r: vec4<f32>,
    @location(1) g: vec4<f32>,
    @location(2) b: vec4<f32>,
};

@fragment
fn fs_physical(in: VertexOut) -> PerChannel {
    let s = slice_sample(in.position, in.slice);
    let c = s.colour * slice_params.scale;
    var out: PerChannel;
    out.r = vec4<f32>(c.x, 0.0, 0.0, s.alpha.x);
    out.g = vec4<f32>(c.y, 0.0, 0.0, s.alpha.y);
    out.b = vec4<f32>(c.z, 0.0, 0.0, s.alpha.z);
    return out;
}
