// The display pass: the ray caster's output (`out_px`: the radiance plane, then the
// transmittance plane, three f32 a pixel each) tone-mapped into a storage texture, as
// `amray::image::ToneMap::apply`: c = exposure * radiance + background * transmittance
// per channel, clamped to [0, 1] (NaN to 0), sRGB-encoded or left linear; alpha 1.
// Where the CPU scales by 255 and rounds, an 8-bit texture's store quantises.

// `ToneUniform` in `tone.rs`.
struct Tone {
    exposure: f32,
    background_r: f32,
    background_g: f32,
    background_b: f32,
    srgb: u32,
    width: u32,
    height: u32,
    pad0: u32,
};

@group(0) @binding(0) var<storage, read> px: array<f32>;
@group(0) @binding(1) var<uniform> tone: Tone;
// The caller's texture; the host replaces `rgba8unorm` with its format.
@group(0) @binding(2) var display: texture_storage_2d<rgba8unorm, write>;

fn clamp01(v: f32) -> f32 {
    return select(0.0, min(v, 1.0), v > 0.0);
}

fn srgb_oetf(v: f32) -> f32 {
    if (v <= 0.0031308) {
        return 12.92 * v;
    }
    return 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}

fn encode(radiance: f32, background: f32, transmittance: f32) -> f32 {
    let c = clamp01(tone.exposure * radiance + background * transmittance);
    if (tone.srgb != 0u) {
        return srgb_oetf(c);
    }
    return c;
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= tone.width || gid.y >= tone.height) {
        return;
    }
    let p = 3u * (gid.y * tone.width + gid.x);
    let t = 3u * tone.width * tone.height + p;
    let c = vec4<f32>(
        encode(px[p], tone.background_r, px[t]),
        encode(px[p + 1u], tone.background_g, px[t + 1u]),
        encode(px[p + 2u], tone.background_b, px[t + 2u]),
        1.0,
    );
    textureStore(display, gid.xy, c);
}
