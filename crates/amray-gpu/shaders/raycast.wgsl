// The GPU ray caster: one invocation per pixel, mirroring amray's CPU renderer
// (crates/amray/src/render/cpu/) step for step so that the images agree:
//
// - ray generation as `camera::Frame::ray`, orthographic rays moved back as `cpu::cast`;
// - kD-tree traversal as `Partition::traverse_pruned`, with the same near/far tie rule
//   (`o < plane || (o == plane && d < 0)`) and the same t-interval splitting;
// - per block the same march: brick coordinates set up in `real`, samples stepped in
//   f32 from `start` by `step`, the exact last interval at `last_mid` over `last_dt`;
// - the same reconstruction (nearest or trilinear, ghost layer in the brick), the same
//   table look-up, the same exact emission–absorption segment, early termination and
//   macrocell skipping;
// - for the physical model, density and log10 T fetched with one located stencil,
//   `PhysicalOptics::eval` (colour table as `ColourTable::lookup`) and `Segment::exact`
//   per channel with `fast_exp::exp_neg`'s formula (so the images agree bit for bit
//   where the compiler contracts nothing).
//
// The shared part (bindings, reads, reconstruction, optics, rays) is `common.wgsl`,
// which the host places in front of this file.

// Replaced by the host with the tree's depth (the stack never holds more entries).
const STACK: u32 = 64u;
// Replaced by the host: the workgroup's edges in pixels (`GpuOptions::workgroup`).
const WG_X: u32 = 8u;
const WG_Y: u32 = 8u;
// Pipeline constant: prune invisible subtrees and skip invisible macrocells.
override SKIP: bool;
// Pipeline constant: a pass of a frame drawn region by region under a device budget:
// the node flags skip what is outside the region (whatever SKIP), the pass covers the
// region's pixel rectangle, and it continues the rays the pixel buffer holds.
override REGION: bool;

// The frame's output (group 1: bound per target, the scene's group 0 is kept between
// frames). Radiance RGB of every pixel, then transmittance RGB of every pixel (two
// planes, so that the host copies each into its image as it is).
@group(1) @binding(0) var<storage, read_write> out_px: array<f32>;
// Per workgroup: samples taken and sample positions skipped.
@group(1) @binding(1) var<storage, read_write> wg_stats: array<u32>;

var<workgroup> wg_taken: atomic<u32>;
var<workgroup> wg_skipped: atomic<u32>;

struct Ray {
    radiance: vec3<f32>,
    transmittance: vec3<f32>,
};

fn max_t(r: Ray) -> f32 {
    return max(max(r.transmittance.x, r.transmittance.y), r.transmittance.z);
}

// The sample at brick coordinate `c` over length `dt`: `RayState::segment_grey` (and the
// projection's pure emission), or for the physical model `PhysicalOptics::eval` and
// `Segment::exact` per channel.
fn shade(ray: ptr<function, Ray>, b: Brick, c: vec3<f32>, dt: f32) {
    let at = locate(b, c);
    let v = fetch(false, b, at);
    if (OPTICS == 0u) {
        (*ray).radiance += (*ray).transmittance * v * dt;
        return;
    }
    if (OPTICS == 2u) {
        let s = physical(b, at, v);
        let emission = s.emission;
        let k = s.k;
        let seg = physical_segment(k, dt);
        (*ray).radiance += (*ray).transmittance * (emission * seg.w);
        (*ray).transmittance *= seg.ex;
        return;
    }
    let e = lookup(v);
    let seg = grey_segment(e.w, dt);
    (*ray).radiance += (*ray).transmittance * e.xyz * seg.w.x;
    (*ray).transmittance *= seg.ex.x;
}

fn invisible(b: Brick, q: vec3<u32>) -> bool {
    if (!SKIP) {
        return false;
    }
    let m = q >> vec3<u32>(MACRO_SHIFT);
    let i = m.x + b.macro_dims.x * (m.y + b.macro_dims.y * m.z);
    return tf_flag(params.macro_base + b.macro_offset + i) != 0u;
}

// Samples taken and skipped by this invocation.
struct Counters {
    taken: u32,
    skipped: u32,
};

// `cpu::march` for block `blk` over [t0, t1].
fn march(
    blk: u32,
    t0: real,
    t1: real,
    o: vec3<real>,
    d: vec3<real>,
    ray: ptr<function, Ray>,
    counters: ptr<function, Counters>,
) {
    let rec = block_record(blk);
    let b = rec.brick;
    let level = rec.level;
    let lo = rec.lo;

    let dx = fr.levels[level].dx;
    let h = fr.levels[level].step;
    let prob_lo = fr.domain_lo;
    let shift = real(params.shift);
    // Brick coordinates c(t) = c0 + t·cd, with c = 0 at the first sample.
    let c0 = (o - prob_lo) / dx - lo - vec3<real>(shift);
    let cd = d / dx;
    let n = max(u32(ceil((t1 - t0) / h)), 1u);
    let start = vec3<f32>(c0 + (t0 + real(0.5) * h) * cd);
    let step = vec3<f32>(h * cd);
    let t_last = t0 + real(n - 1u) * h;
    let last_mid = vec3<f32>(c0 + real(0.5) * (t_last + t1) * cd);
    let last_dt = f32(t1 - t_last);
    let hf = f32(h);

    let full = n - 1u;
    for (var i = 0u; i < full; i++) {
        let c = start + f32(i) * step;
        if (invisible(b, corner(b, c))) {
            (*counters).skipped += 1u;
            continue;
        }
        shade(ray, b, c, hf);
        (*counters).taken += 1u;
        if (max_t(*ray) < params.stop_below) {
            return;
        }
    }
    if (invisible(b, corner(b, last_mid))) {
        (*counters).skipped += 1u;
    } else {
        shade(ray, b, last_mid, last_dt);
        (*counters).taken += 1u;
    }
}

// `partition::clip_ray_to_box`: the parametric interval inside the box, if any.
fn clip(o: vec3<real>, d: vec3<real>, lo: vec3<real>, hi: vec3<real>, out_t: ptr<function, vec2<real>>) -> bool {
    var t0 = real(-3.0e38);
    var t1 = real(3.0e38);
    var entered = false;
    for (var a = 0u; a < 3u; a++) {
        if (d[a] == real(0.0)) {
            if (o[a] < lo[a] || o[a] > hi[a]) {
                return false;
            }
            continue;
        }
        let inv = real(1.0) / d[a];
        var ta = (lo[a] - o[a]) * inv;
        var tb = (hi[a] - o[a]) * inv;
        if (ta > tb) {
            let s = ta;
            ta = tb;
            tb = s;
        }
        if (entered) {
            t0 = max(t0, ta);
            t1 = min(t1, tb);
        } else {
            t0 = ta;
            t1 = tb;
            entered = true;
        }
    }
    if (!entered) {
        // A zero direction: the CPU's interval is (-inf, inf), never taken by a ray.
        return false;
    }
    *out_t = vec2<real>(t0, t1);
    return t0 < t1;
}

fn pruned(node: u32) -> bool {
    return (SKIP || REGION) && tf_flag(node) != 0u;
}

// `Partition::traverse_pruned` over t in [0, inf), marching every visited block, from
// the ray state `start` (the identity, or where the last region's pass left it).
fn integrate(o: vec3<real>, d: vec3<real>, start: Ray, counters: ptr<function, Counters>) -> Ray {
    var ray = start;
    var span: vec2<real>;
    if (!clip(o, d, fr.domain_lo, fr.domain_hi, &span)) {
        return ray;
    }
    var ta = max(span.x, real(0.0));
    var tb = span.y;
    if (ta >= tb) {
        return ray;
    }
    var st_node: array<u32, STACK>;
    var st_a: array<real, STACK>;
    var st_b: array<real, STACK>;
    var top = 0u;
    var node = params.root;
    loop {
        let skip = pruned(node);
        let rec = word4(node);
        let kind = rec.x;
        if (!skip && kind != LEAF) {
            let low = rec.y;
            let high = rec.z;
            let plane = planes[node];
            let oa = o[kind];
            let da = d[kind];
            let low_is_near = oa < plane || (oa == plane && da < real(0.0));
            var near = high;
            var far = low;
            if (low_is_near) {
                near = low;
                far = high;
            }
            // Parallel to the plane, or starting on it: the ray stays on the near side
            // (chosen by its direction), as the CPU traversal decides.
            if (da == real(0.0) || oa == plane) {
                node = near;
                continue;
            }
            let ts = (plane - oa) / da;
            if (ts >= tb || ts < real(0.0)) {
                node = near;
            } else if (ts <= ta) {
                node = far;
            } else {
                st_node[top] = far;
                st_a[top] = ts;
                st_b[top] = tb;
                top += 1u;
                node = near;
                tb = ts;
            }
            continue;
        }
        if (!skip && ta < tb) {
            march(rec.y, ta, tb, o, d, &ray, counters);
            if (max_t(ray) < params.stop_below) {
                return ray;
            }
        }
        if (top == 0u) {
            return ray;
        }
        top -= 1u;
        node = st_node[top];
        ta = st_a[top];
        tb = st_b[top];
    }
    return ray;
}

@compute @workgroup_size(WG_X, WG_Y, 1)
fn main(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
) {
    if (lid == 0u) {
        atomicStore(&wg_taken, 0u);
        atomicStore(&wg_skipped, 0u);
    }
    workgroupBarrier();
    var counters: Counters;
    counters.taken = 0u;
    counters.skipped = 0u;
    let px = gid.x + params.origin_x;
    let py = gid.y + params.origin_y;
    let resume = REGION && params.resume != 0u;
    if (px < params.end_x && py < params.end_y) {
        let p = 3u * (py * params.width + px);
        let t = 3u * params.width * params.height + p;
        var ray: Ray;
        ray.radiance = vec3<f32>(0.0);
        ray.transmittance = vec3<f32>(1.0);
        if (resume) {
            ray.radiance = vec3<f32>(out_px[p], out_px[p + 1u], out_px[p + 2u]);
            ray.transmittance = vec3<f32>(out_px[t], out_px[t + 1u], out_px[t + 2u]);
        }
        // A ray already opaque stays as it is (the whole-frame cast stopped it there).
        if (!resume || max_t(ray) >= params.stop_below) {
            var o: vec3<real>;
            var d: vec3<real>;
            camera_ray(px, py, &o, &d);
            ray = integrate(o, d, ray, &counters);
            out_px[p] = ray.radiance.x;
            out_px[p + 1u] = ray.radiance.y;
            out_px[p + 2u] = ray.radiance.z;
            out_px[t] = ray.transmittance.x;
            out_px[t + 1u] = ray.transmittance.y;
            out_px[t + 2u] = ray.transmittance.z;
        }
    }
    atomicAdd(&wg_taken, counters.taken);
    atomicAdd(&wg_skipped, counters.skipped);
    workgroupBarrier();
    if (lid == 0u) {
        // A budgeted frame's later passes add to the counts of the first, which covered
        // the whole image (so had the most workgroups).
        let w = wid.y * nwg.x + wid.x;
        var taken = atomicLoad(&wg_taken);
        var skipped = atomicLoad(&wg_skipped);
        if (resume) {
            taken += wg_stats[2u * w];
            skipped += wg_stats[2u * w + 1u];
        }
        wg_stats[2u * w] = taken;
        wg_stats[2u * w + 1u] = skipped;
    }
}
